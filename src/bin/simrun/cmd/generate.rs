//! `simrun generate-objects|generate-hands|generate-scenes DIR`: the committed
//! generated files (objects, hands, experiment scenes).

use anyhow::Result;
use std::path::Path;
use std::path::PathBuf;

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

/// Writes the generated thesis objects (sphere, rook, rabbit, block STL) into DIR.
#[derive(clap::Args)]
pub struct ObjectsArgs {
    /// Output folder (created if missing).
    #[arg(default_value = "objects")]
    pub dir: PathBuf,
}

/// Writes the generated thesis hands (three_finger, rowdy, prototype1 RON) into DIR.
#[derive(clap::Args)]
pub struct HandsArgs {
    /// Output folder (created if missing).
    #[arg(default_value = "hands")]
    pub dir: PathBuf,
}

/// Writes the experiment scenes (the thesis's nine and the Ch. 7 block grasp) into DIR.
#[derive(clap::Args)]
pub struct ScenesArgs {
    /// Output folder (created if missing).
    #[arg(default_value = "scenes/experiments")]
    pub dir: PathBuf,
}

/// `simrun generate-objects`.
pub fn exec_objects(a: ObjectsArgs) -> Result<u8> {
    objects(&a.dir)
}

/// `simrun generate-hands`.
pub fn exec_hands(a: HandsArgs) -> Result<u8> {
    hands(&a.dir)
}

/// `simrun generate-scenes`.
pub fn exec_scenes(a: ScenesArgs) -> Result<u8> {
    scenes(&a.dir)
}
