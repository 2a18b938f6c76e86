//! `simrun run SCENE.ron [--out DIR] [--video FILE]` (also `simrun SCENE.ron`).

use anyhow::{bail, Result};
use grasplab::render::Backend;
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
    if let Some(g) = &opts.gltf {
        super::check_glb(g)?;
    }
    // Their folders exist before anything is simulated (an unwritable place
    // is refused now, not after the run).
    for p in [&opts.states, &opts.gltf].into_iter().flatten() {
        grasplab::error::create_parent(p)?;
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
    for p in [&opts.states, &opts.gltf].into_iter().flatten() {
        println!("{}: written", p.display());
    }
    if let Some(v) = video {
        let fps = opts.fps.unwrap_or(scene.spec.frames.fps);
        let n = grasplab::render::video::write_video(&opts.out.join("frames"), v, fps, 300, 320)?;
        println!("{}: {n} frames", v.display());
    }
    Ok(if passed { 0 } else { 1 })
}

/// Runs a task scene (`scenes/*.ron`): frames in DIR/frames/, verdicts in
/// DIR/result.json; exit 0 only when every check passes. `simrun SCENE.ron` is the same.
#[derive(clap::Args)]
pub struct Args {
    /// Task scene.
    pub scene: PathBuf,
    /// Output folder (default out/<scene name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Skip rendering frames.
    #[arg(long)]
    pub no_render: bool,
    /// Frames per simulated second (default: the scene's).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Frame size WIDTHxHEIGHT (default: the scene's).
    #[arg(long, value_parser = crate::args::size)]
    pub size: Option<(u32, u32)>,
    /// Graphics backend (auto, vulkan, gl).
    #[arg(long, value_parser = crate::args::backend)]
    pub backend: Option<Backend>,
    /// No progress bar (it is shown only when standard error is a terminal).
    #[arg(long, short)]
    pub quiet: bool,
    /// Also write an animated preview of the frames: `.gif` (≤ 300 frames,
    /// ≤ 320 px wide) or `.mp4` (ffmpeg, every frame).
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// Write every body's pose and velocity, the palm, the joints and the
    /// contact forces on each hand link: JSON Lines, or NumPy `.npz` when
    /// FILE ends in `.npz` (docs/states.md).
    #[arg(long, value_name = "FILE")]
    pub states: Option<PathBuf>,
    /// Steps between states samples (default: one per frame, the scene's
    /// or --fps's rate).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub states_every: Option<u64>,
    /// Write the run as an animated glTF 2.0 binary (`.glb`; node poses
    /// sampled at the frame rate; docs/gltf.md).
    #[arg(long, value_name = "FILE.glb")]
    pub gltf: Option<PathBuf>,
}

/// `simrun run` (and `simrun SCENE.ron`).
pub fn exec(a: Args) -> Result<u8> {
    let opts = RunOptions {
        out: PathBuf::new(),
        no_render: a.no_render,
        fps: a.fps,
        size: a.size,
        backend: a.backend,
        quiet: a.quiet,
        states: a.states,
        states_every: a.states_every,
        gltf: a.gltf,
    };
    run(&a.scene, a.out, a.video.as_deref(), opts)
}
