//! Reading a scene: RON text → [`Scene`], then [`Scene::validate`].

use std::io::Read;
use std::path::{Path, PathBuf};

use super::{Scene, SceneError};

/// The largest scene file read (bytes).
const MAX_SCENE_BYTES: u64 = 16 << 20;

/// Reads, parses and validates the scene file at `path`.
///
/// # Errors
/// [`SceneError::Read`] if the file cannot be read, [`SceneError::Parse`] (with line and column)
/// if it is not a valid scene, [`SceneError::Invalid`] (with the field) if a value is out of range.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    // Read at most one byte past the limit, so a device like /dev/zero or a huge file given by
    // mistake is refused instead of exhausting the memory.
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|file| file.take(MAX_SCENE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|source| SceneError::Read {
            path: path.into(),
            source,
        })?;
    from_bytes(&bytes).map_err(|e| e.with_path(path.into()))
}

/// Parses and validates a scene given as the bytes of a file: what [`load`] does once the file
/// is read.
///
/// # Errors
/// As [`load`], with the path `<string>`: [`SceneError::Read`] for more than the size limit or
/// bytes that are not UTF-8.
pub fn from_bytes(bytes: &[u8]) -> Result<Scene, SceneError> {
    let read_error = |message: String| SceneError::Read {
        path: PathBuf::from("<string>"),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, message),
    };
    if bytes.len() as u64 > MAX_SCENE_BYTES {
        return Err(read_error(format!(
            "larger than {} MiB, expected a scene of a few kB",
            MAX_SCENE_BYTES >> 20
        )));
    }
    let text =
        std::str::from_utf8(bytes).map_err(|e| read_error(format!("not UTF-8 text ({e})")))?;
    from_str(text)
}

/// Parses and validates a scene given as RON text.
///
/// # Errors
/// As [`load`], with the path `<string>`.
pub fn from_str(text: &str) -> Result<Scene, SceneError> {
    let mut scene: Scene = ron_options()
        .from_str(text)
        .map_err(|source| SceneError::Parse {
            path: PathBuf::from("<string>"),
            source: super::integer_hint::explain(text, source),
        })?;
    scene.migrate();
    scene.validate()?;
    Ok(scene)
}

/// How scenes and studies are parsed: optional values may be written bare (`lattice: Square`
/// for `Some(Square)`; `Some(..)` still reads).
pub fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

impl Scene {
    /// Reads an older format as it was meant: a version-1 body without a lattice is on the
    /// square grid (the only one version 1 had), a version-2 material without edge weights has
    /// full cells, a body of version 3 or older without a horizon has 3.015 spacings. Writes
    /// the horizon factor out where the body gives no horizon in metres, so a scene's
    /// serialization names its discretization.
    pub fn migrate(&mut self) {
        if self.version == 1 {
            self.body
                .lattice_mut()
                .get_or_insert(super::LatticeKind::Square);
        }
        if self.version <= 2 {
            self.material
                .edge_weights
                .get_or_insert(super::EdgeWeights::Full);
        }
        let old = self.version <= 3;
        let (horizon, factor) = self.body.horizon_fields_mut();
        if horizon.is_some() {
            // Versions up to 3 wrote the default factor out beside a horizon in metres.
            if old && *factor == Some(super::OLD_HORIZON_FACTOR) {
                *factor = None;
            }
        } else {
            factor.get_or_insert(if old {
                super::OLD_HORIZON_FACTOR
            } else {
                super::DEFAULT_HORIZON_FACTOR
            });
        }
    }
}
