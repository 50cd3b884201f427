//! Checkpoints of a single run, so a long run survives a kill or a time limit: every
//! `--checkpoint-every N` steps `perigrain run` writes the mutable state of the world
//! ([`state::WorldState`]) to `checkpoint.bin` in its output folder, beside `scene.ron`, the scene
//! it runs. `perigrain run --resume DIR` rebuilds the world from `scene.ron` (deterministic),
//! overwrites its mutable state from the checkpoint and steps on: the result is bit-identical to
//! an uninterrupted run's.
//!
//! The file is `MAGIC`, the format version (`u32` LE), the payload length (`u64` LE), the payload's
//! 64-bit FNV-1a checksum (`u64` LE), then the payload: [`Meta`] and the state, in `postcard`.
//! It is written to a temporary file in the same folder, fsync'd and renamed over the old one, so
//! a kill leaves either the previous checkpoint or the new one, never a mix. A checkpoint of
//! another scene, format or engine version, or a damaged one, is refused with
//! [`CheckpointError::Invalid`].

pub mod state;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::scene::Scene;
use crate::sim::{Fnv, Sim};

/// The checkpoint's file name in a run's output folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";
/// The scene's file name in a run's output folder: what `--resume` rebuilds the world from.
pub const SCENE_FILE: &str = "scene.ron";
/// The first bytes of every checkpoint.
pub const MAGIC: [u8; 8] = *b"PGCKPT\r\n";
/// Version of the layout of [`Meta`] and [`state::WorldState`]; bumped whenever either changes.
/// 4: the tangential contact springs ([`crate::components::ContactSlip`], the energy ledger's
/// copy) and the tangential columns of the force samples. 5: the loading's state as the named
/// parts its plugin registers ([`crate::saved_state::SavedParts`]) instead of fixed fields. 6: the
/// per-test energies' state. 7: the Brazilian test's first central break left
/// [`crate::resources::FailureStats`] for the Brazilian loading's own part
/// ([`crate::loading::brazilian::FirstCentralBreak`]). 8: the grid stiffnesses in the force
/// loop's order, body cells only ([`crate::components::StencilBonds::k_at`]).
pub const FORMAT_VERSION: u32 = 8;
const HEADER_LEN: usize = 8 + 4 + 8 + 8;

/// What a checkpoint says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    /// `CARGO_PKG_VERSION` of the engine that wrote it: only the same engine promises the same bits.
    pub engine_version: String,
    /// [`scene_hash`] of the scene it belongs to.
    pub scene_hash: u64,
    /// The scene's name (for messages).
    pub scene_name: String,
    /// Steps done when it was written.
    pub step: u64,
    /// The checkpoint interval of the run (steps), which a resumed run keeps unless told otherwise.
    pub checkpoint_every: u64,
    /// Wall time of the stepping so far (s), so the resumed run's summary counts the whole run.
    pub wall_seconds: f64,
}

/// Why a checkpoint could not be written or used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The checkpoint could not be read (missing file, permissions).
    #[error("cannot read checkpoint {}: {source}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not a usable checkpoint of this scene and engine.
    #[error("{}: {message}", .path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The checkpoint could not be written.
    #[error("cannot write checkpoint {}: {source}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

impl CheckpointError {
    /// Whether the error is the user's input (exit status 2) rather than a failure.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, CheckpointError::Write { .. })
    }
}

/// A hash of every field of `scene` (of its RON form), the same on every platform.
pub fn scene_hash(scene: &Scene) -> u64 {
    let text = ron::to_string(scene).expect("a scene serializes");
    let mut h = Fnv::default();
    h.write_bytes(text.as_bytes());
    h.finish()
}

/// The RON text stored as [`SCENE_FILE`]; reading it back gives `scene` again.
pub fn scene_text(scene: &Scene) -> String {
    let pretty = ron::ser::PrettyConfig::new().struct_names(true);
    ron::ser::to_string_pretty(scene, pretty).expect("a scene serializes")
}

/// The checkpoint of `sim` in its current state.
pub fn encode(sim: &mut Sim, checkpoint_every: u64, wall_seconds: f64) -> Vec<u8> {
    let state = state::capture(&mut sim.world);
    let meta = Meta {
        engine_version: env!("CARGO_PKG_VERSION").into(),
        scene_hash: scene_hash(sim.scene()),
        scene_name: sim.scene().name.clone(),
        step: state.step(),
        checkpoint_every,
        wall_seconds,
    };
    let mut payload = postcard::to_stdvec(&meta).expect("in memory");
    payload.extend(postcard::to_stdvec(&state).expect("in memory"));
    let mut h = Fnv::default();
    h.write_bytes(&payload);
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&h.finish().to_le_bytes());
    out.extend(payload);
    out
}

/// Checks `bytes` against `sim` (built from the checkpoint's scene, not stepped) and overwrites
/// the state of `sim` with it; `path` is for the messages.
///
/// # Errors
/// [`CheckpointError::Invalid`] for anything but a checkpoint of this scene by this engine; `sim`
/// is left as it was then.
pub fn decode(bytes: &[u8], sim: &mut Sim, path: &Path) -> Result<Meta, CheckpointError> {
    let invalid = |message: String| CheckpointError::Invalid {
        path: path.into(),
        message,
    };
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(invalid("not a perigrain checkpoint".into()));
    }
    if bytes.len() < HEADER_LEN {
        return Err(invalid(format!(
            "truncated: {} bytes, shorter than the {HEADER_LEN}-byte header",
            bytes.len()
        )));
    }
    let word = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"));
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(invalid(format!(
            "written in checkpoint format {version}, this perigrain reads format {FORMAT_VERSION}"
        )));
    }
    let (len, sum) = (word(12), word(20));
    let payload = &bytes[HEADER_LEN..];
    if payload.len() as u64 != len {
        return Err(invalid(format!(
            "truncated or damaged: the header announces {len} bytes of state, the file holds {}",
            payload.len()
        )));
    }
    let mut h = Fnv::default();
    h.write_bytes(payload);
    if h.finish() != sum {
        return Err(invalid(
            "damaged: the checksum of its state does not match (delete it to start the run afresh)"
                .into(),
        ));
    }
    let corrupt = |e: postcard::Error| invalid(format!("damaged: cannot decode its state ({e})"));
    let (meta, rest): (Meta, _) = postcard::take_from_bytes(payload).map_err(corrupt)?;
    if meta.engine_version != env!("CARGO_PKG_VERSION") {
        return Err(invalid(format!(
            "written by perigrain {}, this is {}: only the same version resumes to the same bits",
            meta.engine_version,
            env!("CARGO_PKG_VERSION")
        )));
    }
    let hash = scene_hash(sim.scene());
    if meta.scene_hash != hash {
        return Err(invalid(format!(
            "written for another scene (`{}`, hash {:016x}) than the one given (`{}`, hash {hash:016x})",
            meta.scene_name,
            meta.scene_hash,
            sim.scene().name
        )));
    }
    let (state, rest): (state::WorldState, _) = postcard::take_from_bytes(rest).map_err(corrupt)?;
    if !rest.is_empty() {
        return Err(invalid(format!(
            "damaged: {} bytes after its state",
            rest.len()
        )));
    }
    if state.step() != meta.step {
        return Err(invalid(format!(
            "damaged: its header says step {}, its state step {}",
            meta.step,
            state.step()
        )));
    }
    state::restore(&mut sim.world, state)
        .map_err(|m| invalid(format!("does not fit the world of its scene: {m}")))?;
    Ok(meta)
}

/// Writes the checkpoint of `sim` into `dir` atomically (temporary file, fsync, rename, fsync of
/// the folder).
///
/// # Errors
/// [`CheckpointError::Write`].
pub fn save(
    dir: &Path,
    sim: &mut Sim,
    checkpoint_every: u64,
    wall_seconds: f64,
) -> Result<(), CheckpointError> {
    let bytes = encode(sim, checkpoint_every, wall_seconds);
    write_durably(&dir.join(CHECKPOINT_FILE), &bytes)
}

/// Reads the checkpoint at `path` into `sim` (see [`decode`]).
///
/// # Errors
/// [`CheckpointError::Read`] if the file cannot be read, else [`decode`]'s.
pub fn load(path: &Path, sim: &mut Sim) -> Result<Meta, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Read {
        path: path.into(),
        source,
    })?;
    decode(&bytes, sim, path)
}

/// Writes `bytes` to `path` through a temporary file in the same folder, fsync'd and renamed
/// over `path`, then fsyncs the folder so the rename itself survives a power cut.
///
/// # Errors
/// [`CheckpointError::Write`].
pub fn write_durably(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    use crate::atomic_file::{Durability, write_atomic};
    write_atomic(path, Durability::Synced, |w| w.write_all(bytes)).map_err(|source| {
        CheckpointError::Write {
            path: path.into(),
            source,
        }
    })
}
