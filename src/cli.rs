//! Library side of the `simrun` subcommands (the binary only parses arguments).

use crate::mechanics::json::{parse_quality_request, quality_json};
use crate::mechanics::{evaluate, QualityOptions, WrenchSpace};
use std::io::Read;
use std::path::Path;

/// An error for the command line: one line, naming the file and the place.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CliError(pub String);

fn read_input(file: &Path) -> Result<(String, String), CliError> {
    if file.as_os_str() == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .map_err(|e| CliError(format!("<stdin>: cannot read: {e}")))?;
        Ok(("<stdin>".into(), s))
    } else {
        let name = file.display().to_string();
        let bytes =
            std::fs::read(file).map_err(|e| CliError(format!("{name}: cannot read: {e}")))?;
        let s = String::from_utf8(bytes).map_err(|e| {
            CliError(format!(
                "{name}: not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ))
        })?;
        Ok((name, s))
    }
}

/// `simrun quality FILE|-`: prints the quality JSON; returns the exit code.
pub fn quality(file: &Path, no_volume: bool, pretty: bool) -> Result<u8, CliError> {
    let (name, text) = read_input(file)?;
    let req = parse_quality_request(&text).map_err(|e| CliError(format!("{name}: {e}")))?;
    for k in &req.unknown_keys {
        eprintln!("simrun: warning: {name}: unknown key {k:?} ignored");
    }
    let ws = WrenchSpace::new(&req.contacts, req.spec, req.center, req.torque_scale, None)
        .map_err(|(i, e)| CliError(format!("{name}: contacts[{i}]: {e}")))?;
    let opts = QualityOptions {
        volume: req.volume && !no_volume,
        ..Default::default()
    };
    let q = evaluate(&ws, opts).map_err(|e| CliError(format!("{name}: {e}")))?;
    let v = quality_json(&req, &q);
    let out = if pretty {
        serde_json::to_string_pretty(&v)
    } else {
        serde_json::to_string(&v)
    }
    .map_err(|e| CliError(format!("cannot encode result: {e}")))?;
    println!("{out}");
    Ok(0)
}

/// `simrun mesh FILE [--json]`.
pub fn mesh(file: &Path, json: bool) -> Result<u8, CliError> {
    let m = crate::model::TriMesh::load_stl(file, 1.0).map_err(|e| CliError(e.to_string()))?;
    let (lo, hi) = m.bbox();
    let closed = m.is_closed();
    let degenerate = m.degenerate_count();
    if !closed {
        eprintln!(
            "simrun: warning: {}: mesh is not closed: inside/outside tests are unreliable",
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

/// `simrun generate-objects DIR`: the closed-form thesis objects.
///
/// `sphere.stl`: radius 4 (Table 5.1's 8 across), 60 × 31 UV sphere, 3,600 triangles.
/// `block.stl`: the Ch. 7 block, 6 × 32 × 8.
pub fn generate_objects(dir: &Path) -> Result<u8, CliError> {
    use crate::model::TriMesh;
    std::fs::create_dir_all(dir).map_err(|e| CliError(format!("{}: {e}", dir.display())))?;
    for (name, m) in [
        ("sphere.stl", TriMesh::uv_sphere(4.0, 60, 31)),
        ("block.stl", TriMesh::cuboid(6.0, 32.0, 8.0)),
    ] {
        let p = dir.join(name);
        m.write_stl(&p)
            .map_err(|e| CliError(format!("{}: {e}", p.display())))?;
        println!("{}: {} triangles", p.display(), m.triangles.len());
    }
    Ok(0)
}
