//! `simrun run SCENE.ron [--out DIR] [--video FILE]` (also `simrun SCENE.ron`).

use anyhow::{anyhow, bail, Result};
use grasplab::scene::{RunOptions, Scene};
use std::path::{Path, PathBuf};

/// Loads (compiles once) and runs a task scene: exit 0 when every check
/// passes, 1 when not. With `video`, the frames also become one animated
/// preview (GIF, or MP4 through ffmpeg).
pub fn run(
    path: &Path,
    out: Option<PathBuf>,
    video: Option<&Path>,
    mut opts: RunOptions,
) -> Result<u8> {
    if let Some(v) = video {
        if opts.no_render {
            bail!("--video needs frames: drop --no-render");
        }
        let ext = v.extension().map(|e| e.to_string_lossy().to_lowercase());
        if !matches!(ext.as_deref(), Some("gif") | Some("mp4")) {
            bail!("--video {}: must end in .gif or .mp4", v.display());
        }
    }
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
    if let Some(v) = video {
        let fps = opts.fps.unwrap_or(scene.spec.frames.fps);
        let n = grasplab::render::video::write_video(&opts.out.join("frames"), v, fps, 300, 320)
            .map_err(|e| anyhow!(e))?;
        println!("{}: {n} frames", v.display());
    }
    Ok(if passed { 0 } else { 1 })
}
