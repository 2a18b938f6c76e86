//! `simrun validate --hand H --object M --grasps FILE --json OUT [--protocol P.ron]
//! [--drive kinematic|actuated] [--threads T] [--package-root DIR] [--scale S]`: the
//! six-direction disturbance test (library: `grasplab::validate`).

use anyhow::{anyhow, bail, Result};
use grasplab::error::{write_json, LoadError};
use grasplab::mechanics::ConeSpec;
use grasplab::model::hand::Hand;
use grasplab::model::TriMesh;
use grasplab::validate::{auc, validate_all_with, Drive, GraspInput, Protocol, Validator};
use std::path::Path;
use std::time::Instant;

/// Grasps from `simrun plan`'s JSON (`{"grasps":[..]}`) or JSON Lines (one
/// grasp per line); errors name the file and the line.
pub fn read_grasps(path: &Path) -> Result<Vec<GraspInput>, LoadError> {
    let file = path.display().to_string();
    let text = grasplab::error::read_text(path)?;
    if text.trim().is_empty() {
        return Err(LoadError::new(&file, "", "no grasps (the file is empty)"));
    }
    let trimmed = text.trim_start();
    if trimmed.starts_with('{') {
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
            if let Some(gs) = v.get("grasps").and_then(|g| g.as_array()) {
                let mut out = Vec::new();
                for (i, g) in gs.iter().enumerate() {
                    out.push(serde_json::from_value(g.clone()).map_err(|e| {
                        LoadError::new(&file, format!("grasps[{i}]"), e.to_string())
                    })?);
                }
                if out.is_empty() {
                    return Err(LoadError::new(&file, "grasps", "no grasps"));
                }
                return Ok(out);
            }
        }
    }
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        out.push(
            serde_json::from_str(line)
                .map_err(|e| LoadError::new(&file, format!("line {}", i + 1), e.to_string()))?,
        );
    }
    Ok(out)
}

/// Runs the test; exit 0 when every grasp was validated (whatever the
/// outcomes), 2 for refused input.
#[allow(clippy::too_many_arguments)]
pub fn run(
    hand: &Path,
    object: &Path,
    scale: f64,
    grasps: &Path,
    json: &Path,
    protocol: Option<&Path>,
    drive: &str,
    threads: Option<usize>,
    package_root: Option<&Path>,
) -> Result<u8> {
    let drive_kind = Drive::parse(drive)
        .ok_or_else(|| anyhow!("--drive {drive:?}: expected kinematic or actuated"))?;
    let protocol: Protocol = match protocol {
        Some(p) => {
            let pr: Protocol = grasplab::error::read_ron(p)?;
            pr.check()
                .map_err(|(f, m)| anyhow!("{}: {f}: {m}", p.display()))?;
            pr
        }
        None => Protocol::default(),
    };
    let h = Hand::load(hand, package_root)?;
    if !(scale.is_finite() && scale > 0.0) {
        bail!("--scale: must be finite and positive");
    }
    let m = TriMesh::load(object, scale)?;
    let input = read_grasps(grasps)?;
    let threads = super::threads(threads)?;
    let v = Validator {
        hand: &h,
        object: &m,
        protocol: protocol.clone(),
        spec: ConeSpec {
            model: h.contact_model,
            edges: h.edges,
            q: 2,
        },
        convex: grasplab::validate::is_convex(&m),
        drive: drive_kind,
    };
    let t0 = Instant::now();
    // A progress line on a terminal (standard error), none otherwise.
    let tty = {
        use std::io::IsTerminal;
        std::io::stderr().is_terminal()
    };
    let out = validate_all_with(&v, &input, threads, &|done, total| {
        if tty {
            eprint!("\rsimrun validate: {done}/{total} grasps");
            if done == total {
                eprintln!();
            }
        }
    });
    let time_s = t0.elapsed().as_secs_f64();
    let valid: Vec<_> = out.iter().filter(|o| o.error.is_none()).collect();
    let ok = valid.iter().filter(|o| o.success).count();
    let rate = if valid.is_empty() {
        None
    } else {
        Some(ok as f64 / valid.len() as f64)
    };
    let pairs: Vec<(f64, bool)> = valid
        .iter()
        .filter_map(|o| o.epsilon.map(|e| (e, o.success)))
        .collect();
    let a = auc(&pairs);
    println!(
        "{} grasps validated in {:.2} s on {threads} threads: {ok} of {} succeed{}, ε AUC {}",
        out.len(),
        time_s,
        valid.len(),
        if valid.len() < out.len() {
            format!(" ({} refused: see \"error\")", out.len() - valid.len())
        } else {
            String::new()
        },
        a.map(|x| format!("{x:.3}"))
            .unwrap_or_else(|| "– (one class only)".into())
    );
    write_json(
        json,
        &serde_json::json!({
            "protocol": protocol,
            "drive": drive,
            "threads": threads,
            "grasps": out,
            "success_rate": rate,
            "epsilon_auc": a,
            "time_s": time_s,
        }),
    )?;
    Ok(0)
}
