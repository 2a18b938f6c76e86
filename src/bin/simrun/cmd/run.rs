//! `simrun run SCENE.ron [--out DIR]` (also `simrun SCENE.ron`).

use anyhow::Result;
use grasplab::scene::{RunOptions, Scene};
use std::path::{Path, PathBuf};

/// Loads (compiles once) and runs a task scene: exit 0 when every check
/// passes, 1 when not.
pub fn run(path: &Path, out: Option<PathBuf>, mut opts: RunOptions) -> Result<u8> {
    let scene = Scene::load(path)?;
    for w in &scene.warnings {
        eprintln!("simrun: warning: {w}");
    }
    opts.out = out.unwrap_or_else(|| Path::new("out").join(scene.name()));
    let passed = grasplab::scene::run(&scene, &opts)?;
    println!(
        "{}: {} — {}",
        path.display(),
        if passed { "passed" } else { "FAILED" },
        opts.out.join("result.json").display()
    );
    Ok(if passed { 0 } else { 1 })
}
