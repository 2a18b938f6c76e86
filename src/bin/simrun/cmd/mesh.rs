//! `simrun mesh FILE [--json]`: a mesh summary.

use anyhow::Result;
use std::path::Path;
use std::path::PathBuf;

/// Prints counts, bounding box, closedness and degenerate triangles of `file`.
pub fn run(file: &Path, json: bool) -> Result<u8> {
    let m = grasplab::model::TriMesh::load(file, 1.0)?;
    let (lo, hi) = m.bbox();
    let closed = m.is_closed();
    let degenerate = m.degenerate_count();
    if !closed {
        eprintln!(
            "simrun: warning: {}: mesh is not closed: it has no inside of its own (the planner calls a point inside where the surface winds more than half around it)",
            file.display()
        );
    }
    if json {
        let v = serde_json::json!({
            "triangles": m.triangles.len(),
            "vertices": m.vertices.len(),
            "bbox": {"min": lo, "max": hi},
            "closed": closed,
            "degenerate": degenerate,
            "volume": m.signed_volume(),
        });
        println!("{v}");
    } else {
        println!(
            "{}: {} triangles, {} vertices, bbox {:?} .. {:?}, closed {closed}, degenerate {degenerate}",
            file.display(),
            m.triangles.len(),
            m.vertices.len(),
            lo,
            hi
        );
    }
    Ok(0)
}

/// Summary of a triangle mesh (STL, binary or ASCII, or OBJ): counts, bounding box,
/// closedness, degenerate triangles.
#[derive(clap::Args)]
pub struct Args {
    /// Mesh file.
    pub file: PathBuf,
    /// Print JSON `{"triangles","vertices","bbox":{"min","max"},"closed","degenerate"}`.
    #[arg(long)]
    pub json: bool,
}

/// `simrun mesh`.
pub fn exec(a: Args) -> Result<u8> {
    run(&a.file, a.json)
}
