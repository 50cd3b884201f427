//! Errors of reading and checking a scene.

use std::path::PathBuf;

/// Why a scene could not be used. Every variant names the file (where there is one) and the place
/// (RON line and column, or the field path) at fault.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("cannot read scene {}: {source}", .path.display())]
    Read {
        /// The scene file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// RON syntax or shape error (unknown field, wrong type, missing field …).
    #[error("{}:{}:{}: {}", .path.display(), .source.span.start.line, .source.span.start.col, .source.code)]
    Parse {
        /// The scene file (`<string>` for scenes given as text).
        path: PathBuf,
        /// The RON error, with its position.
        source: ron::error::SpannedError,
    },
    /// A value out of range or inconsistent with the others.
    #[error("{}: invalid value of `{field}`: {message}", .path.display())]
    Invalid {
        /// The scene file.
        path: PathBuf,
        /// The field path, e.g. `body.nodes_per_diameter`.
        field: String,
        /// What was expected.
        message: String,
    },
}

impl SceneError {
    /// The same error, attributed to `path`.
    pub fn with_path(self, path: PathBuf) -> Self {
        match self {
            SceneError::Read { source, .. } => SceneError::Read { path, source },
            SceneError::Parse { source, .. } => SceneError::Parse { path, source },
            SceneError::Invalid { field, message, .. } => SceneError::Invalid {
                path,
                field,
                message,
            },
        }
    }
}
