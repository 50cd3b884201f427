//! Helpers shared by the integration tests.
#![allow(dead_code, reason = "each test file uses a subset")]

use std::path::{Path, PathBuf};

use perigrain::prelude::*;

/// A scene under `tests/scenes/ok/`.
pub fn ok_scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/scenes/ok")
        .join(name);
    perigrain::scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// A scene under `scenes/`.
pub fn shipped_scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    perigrain::scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `f` on a rayon pool of `n` threads.
pub fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

/// A fresh temporary folder.
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("perigrain-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
