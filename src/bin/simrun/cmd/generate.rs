//! `simrun generate-objects|generate-hands|generate-scenes DIR`: the committed
//! generated files (objects, hands, experiment scenes).

use anyhow::Result;
use std::path::Path;

/// The thesis objects as binary STL.
pub fn objects(dir: &Path) -> Result<u8> {
    for (p, n) in grasplab::model::generate::write_objects(dir)? {
        println!("{}: {n} triangles", p.display());
    }
    Ok(0)
}

/// The thesis hands as RON hand files.
pub fn hands(dir: &Path) -> Result<u8> {
    for p in grasplab::model::generate::write_hands(dir)? {
        println!("{}", p.display());
    }
    Ok(0)
}

/// The experiment scenes (touching palm poses from the hands and objects under `.`).
pub fn scenes(dir: &Path) -> Result<u8> {
    for p in grasplab::synthesis::experiments::write_scenes(Path::new("."), dir)? {
        println!("{}", p.display());
    }
    Ok(0)
}
