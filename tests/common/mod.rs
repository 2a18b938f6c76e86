//! Helpers shared by the integration tests: running the `simrun` binary
//! (with or without standard input), fresh temporary folders, files written
//! into them, repository paths, result.json checks, an LP force-closure test
//! and cofactor hyperplane normals (independent checks).
#![allow(dead_code, clippy::needless_range_loop)]

use grasplab::convex::PointSet;
use minilp::{ComparisonOp, OptimizationDirection, Problem};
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

/// An empty folder `grasplab-TAG-PID` under the temporary directory.
pub fn fresh_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("grasplab-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `text` to `dir/name`; returns the path as a string.
pub fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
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

/// Runs `simrun args…` with `stdin` on its standard input; the whole output.
pub fn simrun_with_stdin(args: &[&str], stdin: &str) -> std::process::Output {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_simrun"))
        .args(args)
        .env("XDG_RUNTIME_DIR", runtime_dir())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

/// A path inside the repository (absolute), for files written elsewhere.
pub fn repo(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(p)
        .display()
        .to_string()
}

/// Runs `simrun args…`, asserting exit 0; its standard output.
pub fn simrun_ok(args: &[&str]) -> String {
    let (code, out, err) = simrun(args);
    assert_eq!(code, 0, "simrun {args:?}\n{out}\n{err}");
    out
}

/// The files of `dir`, sorted.
pub fn files_in(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}

/// The check `name` of a result.json (panics when absent).
pub fn check<'a>(r: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    r["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no check {name} in {r}"))
}

/// `DIR/result.json` of a scene run.
pub fn result(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap()
}

/// LP formulation of force closure: the origin is in the relative interior of
/// conv(W) iff it is a convex combination with all weights ≥ t for some t > 0.
/// Together with rank 6, that is "origin in the interior".
pub fn lp_closure_margin(w: &PointSet) -> f64 {
    let mut pb = Problem::new(OptimizationDirection::Maximize);
    let t = pb.add_var(1.0, (f64::NEG_INFINITY, 1.0));
    let lam: Vec<_> = (0..w.len())
        .map(|_| pb.add_var(0.0, (0.0, f64::INFINITY)))
        .collect();
    for k in 0..6 {
        let expr: Vec<_> = lam
            .iter()
            .enumerate()
            .map(|(i, &l)| (l, w.point(i)[k]))
            .collect();
        pb.add_constraint(&expr[..], ComparisonOp::Eq, 0.0);
    }
    let ones: Vec<_> = lam.iter().map(|&l| (l, 1.0)).collect();
    pb.add_constraint(&ones[..], ComparisonOp::Eq, 1.0);
    for &l in &lam {
        pb.add_constraint([(l, 1.0), (t, -1.0)], ComparisonOp::Ge, 0.0);
    }
    match pb.solve() {
        Ok(s) => s.objective(),
        Err(_) => -1.0,
    }
}

/// Hyperplane normal through 6 points by cofactor expansion (independent of the
/// library's Gram–Schmidt): n_j = (−1)^j det(M without column j).
pub fn cofactor_normal(rows: &[[f64; 6]; 5]) -> [f64; 6] {
    let mut n = [0.0; 6];
    for j in 0..6 {
        let mut m = [[0.0; 5]; 5];
        for r in 0..5 {
            let mut c2 = 0;
            for c in 0..6 {
                if c != j {
                    m[r][c2] = rows[r][c];
                    c2 += 1;
                }
            }
        }
        n[j] = if j % 2 == 0 { 1.0 } else { -1.0 } * det5(m);
    }
    n
}

pub fn det5(mut m: [[f64; 5]; 5]) -> f64 {
    let mut det = 1.0;
    for c in 0..5 {
        let p = (c..5)
            .max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))
            .unwrap();
        if m[p][c] == 0.0 {
            return 0.0;
        }
        if p != c {
            m.swap(p, c);
            det = -det;
        }
        det *= m[c][c];
        for r in c + 1..5 {
            let f = m[r][c] / m[c][c];
            for k in c..5 {
                m[r][k] -= f * m[c][k];
            }
        }
    }
    det
}
