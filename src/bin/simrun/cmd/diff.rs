//! `simrun diff A.png B.png` and `simrun golden DIR`.

use anyhow::{anyhow, Result};
use grasplab::render::diff::Tolerance;
use grasplab::render::{Backend, Image};
use std::path::Path;
use std::path::PathBuf;

/// Compares two frames, or two frame folders (frames matched by name):
/// exit 0 within tolerance, 1 not (2: unreadable, sizes differ, or a file
/// against a folder).
pub fn run(a: &Path, b: &Path, out: Option<&Path>, tol: Tolerance, worst: usize) -> Result<u8> {
    match (a.is_dir(), b.is_dir()) {
        (true, true) => return folders(a, b, out, tol, worst),
        (false, false) => {}
        _ => anyhow::bail!(
            "{} vs {}: compare two PNG files or two folders, not one of each",
            a.display(),
            b.display()
        ),
    }
    let ia = Image::load(a)?;
    let ib = Image::load(b)?;
    let r = grasplab::render::diff::diff(&ia, &ib, tol)
        .map_err(|e| anyhow!("{} vs {}: {e}", a.display(), b.display()))?;
    if let Some(o) = out {
        r.image.save(o)?;
    }
    println!(
        "{}",
        serde_json::json!({
            "differing_pixels": r.differing,
            "fraction": r.fraction,
            "max_delta": r.max_delta,
            "threshold": tol.threshold,
            "max_pixels": tol.max_pixels,
            "within_tolerance": r.within,
        })
    );
    Ok(if r.within { 0 } else { 1 })
}

/// `simrun diff A_DIR B_DIR [--out DIR]`: a JSON summary (missing and extra
/// frames, failing frames, the first and the worst, every frame's count); the
/// diff images of the `worst` worst failing frames go to `--out`.
fn folders(a: &Path, b: &Path, out: Option<&Path>, tol: Tolerance, worst: usize) -> Result<u8> {
    let r = grasplab::render::diff::diff_folders(a, b, tol, out.map(|o| (o, worst)))?;
    let mut v = serde_json::to_value(&r)?;
    v["threshold"] = tol.threshold.into();
    v["max_pixels"] = tol.max_pixels.into();
    println!("{v}");
    Ok(if r.within { 0 } else { 1 })
}

/// Renders the golden scenes into `dir` (deliberate refresh only).
pub fn golden(dir: &Path, backend: Option<Backend>) -> Result<u8> {
    grasplab::error::create_dir(dir)?;
    let writer = super::open_writer(backend)?;
    for (name, s) in grasplab::render::golden::scenes()? {
        writer.submit(dir.join(name), s)?;
        println!("{}", dir.join(name).display());
    }
    writer.finish()?;
    Ok(0)
}

/// Compares two PNG frames, or two runs' frame folders (frames matched by
/// name): a pixel differs when a channel differs by more than --threshold, a
/// frame when more than --max-pixels differ. Exit 0 when everything matches,
/// 1 when not (or frames are missing or extra), 2 when unreadable or of
/// different sizes (files). Prints JSON.
#[derive(clap::Args)]
pub struct Args {
    /// First image or frame folder.
    pub a: PathBuf,
    /// Second image or frame folder.
    pub b: PathBuf,
    /// Files: write a difference image here (differing pixels red). Folders:
    /// write the difference images of the --worst worst frames into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Folders: how many difference images --out receives.
    #[arg(long, default_value_t = 3)]
    pub worst: usize,
    /// Channel difference (0–255) above which a pixel differs.
    #[arg(long, default_value_t = 8)]
    pub threshold: u8,
    /// Differing pixels tolerated.
    #[arg(long, default_value_t = 16)]
    pub max_pixels: usize,
}

/// Renders the golden frames of tests/golden into DIR (refresh them deliberately:
/// scripts/refresh-goldens.sh; tests never write them).
#[derive(clap::Args)]
pub struct GoldenArgs {
    /// Output folder.
    #[arg(default_value = "tests/golden")]
    pub dir: PathBuf,
    /// Graphics backend (auto, vulkan, gl).
    #[arg(long, value_parser = crate::args::backend)]
    pub backend: Option<Backend>,
}

/// `simrun diff`.
pub fn exec(a: Args) -> Result<u8> {
    let tol = Tolerance {
        threshold: a.threshold,
        max_pixels: a.max_pixels,
    };
    run(&a.a, &a.b, a.out.as_deref(), tol, a.worst)
}

/// `simrun golden`.
pub fn exec_golden(a: GoldenArgs) -> Result<u8> {
    golden(&a.dir, a.backend)
}
