//! `simrun diff A.png B.png` and `simrun golden DIR`.

use anyhow::{anyhow, Result};
use grasplab::render::diff::Tolerance;
use grasplab::render::{Backend, Image};
use std::path::Path;

/// Compares two frames: exit 0 within tolerance, 1 not (2: unreadable or sizes differ).
pub fn run(a: &Path, b: &Path, out: Option<&Path>, tol: Tolerance) -> Result<u8> {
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
