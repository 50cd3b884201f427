//! Reading a scene: RON text → [`Scene`], then [`Scene::validate`].

use std::path::{Path, PathBuf};

use super::{Scene, SceneError};

/// Reads, parses and validates the scene file at `path`.
///
/// # Errors
/// [`SceneError::Read`] if the file cannot be read, [`SceneError::Parse`] (with line and column)
/// if it is not a valid scene, [`SceneError::Invalid`] (with the field) if a value is out of range.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let bytes = std::fs::read(path).map_err(|source| SceneError::Read { path: path.into(), source })?;
    let text = String::from_utf8(bytes).map_err(|e| SceneError::Read {
        path: path.into(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text ({e})")),
    })?;
    from_str(&text).map_err(|e| e.with_path(path.into()))
}

/// Parses and validates a scene given as RON text.
///
/// # Errors
/// As [`load`], with the path `<string>`.
pub fn from_str(text: &str) -> Result<Scene, SceneError> {
    let scene: Scene =
        ron::from_str(text).map_err(|source| SceneError::Parse { path: PathBuf::from("<string>"), source })?;
    scene.validate()?;
    Ok(scene)
}
