//! Records the git commit the crate is built from (`GRASPLAB_GIT_COMMIT`,
//! empty when unknown: no git or no repository) for batch provenance.
use std::path::Path;
use std::process::Command;

fn main() {
    let commit = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    println!("cargo:rustc-env=GRASPLAB_GIT_COMMIT={commit}");
    // Rebuild when HEAD moves (a missing path would rerun on every build).
    for p in [".git/HEAD", ".git/packed-refs"] {
        if Path::new(p).exists() {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    if let Ok(head) = std::fs::read_to_string(".git/HEAD") {
        if let Some(r) = head.strip_prefix("ref: ") {
            let r = format!(".git/{}", r.trim());
            if Path::new(&r).exists() {
                println!("cargo:rerun-if-changed={r}");
            }
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
