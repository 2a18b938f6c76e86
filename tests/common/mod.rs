//! Helpers shared by the integration tests that run the `simrun` binary.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// A 0700 runtime folder for the software Vulkan driver (it complains without one).
pub fn runtime_dir() -> String {
    let d = std::env::temp_dir().join("grasplab-xdg-test");
    std::fs::create_dir_all(&d).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    d.display().to_string()
}

/// Runs `simrun args…`: exit code, stdout, stderr.
pub fn simrun(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_simrun"))
        .args(args)
        .env("XDG_RUNTIME_DIR", runtime_dir())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `DIR/result.json` of a scene run.
pub fn result(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap()
}
