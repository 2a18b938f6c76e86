//! `simrun validate --hand H --object M --grasps FILE --json OUT [--protocol P.ron]
//! [--drive kinematic|actuated] [--threads T] [--package-root DIR] [--scale S]`: the
//! six-direction disturbance test (library: `grasplab::validate`).

use anyhow::{anyhow, bail, Result};
use grasplab::error::{write_json, LoadError};
use grasplab::mechanics::ConeSpec;
use grasplab::model::hand::Hand;
use grasplab::model::hand::HandState;
use grasplab::model::TriMesh;
use grasplab::render::grasp::{contact_sheet, grasp_scene, GraspMeshes};
use grasplab::render::Renderer;
use grasplab::validate::GraspOutcome;
use grasplab::validate::{auc, validate_all_with, Drive, GraspInput, Protocol, Validator};
use std::path::Path;
use std::time::Instant;

/// Snapshots rendered per direction with `--frames`.
const FRAMES_PER_TEST: usize = 8;

/// `+x`… as file-name labels, in [`grasplab::validate::DIRECTIONS`] order.
const LABELS: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

/// `DIR/grasp_III/<dir>_JJ.png` (each direction's snapshots, view 0) and
/// `DIR/grasp_III/contact_sheet.png` (the last snapshot of each direction).
fn pictures(
    v: &Validator,
    input: &[GraspInput],
    out: &[GraspOutcome],
    r: &Renderer,
    dir: &Path,
    view: super::grasp::View,
) -> Result<usize> {
    let meshes = GraspMeshes::new(v.hand, v.object);
    let mut n = 0;
    for o in out.iter().filter(|o| o.error.is_none()) {
        let gdir = dir.join(format!("grasp_{:03}", o.index));
        std::fs::create_dir_all(&gdir)
            .map_err(|e| anyhow!("{}: cannot create: {e}", gdir.display()))?;
        let palm = input[o.index].palm_in_object.matrix();
        let mut last = Vec::new();
        // One camera and ground per grasp, framing the hand on the object
        // where it started: an object that flies off leaves the picture.
        let fixed = o.tests.first().and_then(|t| t.frames.first()).map(|s| {
            grasp_scene(
                v.hand,
                &meshes,
                &HandState {
                    palm,
                    joints: s.joints.clone(),
                },
                &grasplab::model::kinematics::IDENTITY,
                &[],
                v.spec,
                v.protocol.mu,
                0,
                view.size,
            )
        });
        for (t, label) in o.tests.iter().zip(LABELS) {
            for (j, s) in t.frames.iter().enumerate() {
                let state = HandState {
                    palm,
                    joints: s.joints.clone(),
                };
                let mut scene = grasp_scene(
                    v.hand,
                    &meshes,
                    &state,
                    &s.object,
                    &[],
                    v.spec,
                    v.protocol.mu,
                    0,
                    view.size,
                );
                scene.msaa = view.msaa;
                if let Some(f) = &fixed {
                    scene.camera = f.camera;
                    scene.ground = f.ground;
                    scene.grid = f.grid;
                }
                let img = r.render(&scene)?;
                img.save(&gdir.join(format!("{label}_{j:02}.png")))?;
                n += 1;
                if j + 1 == t.frames.len() {
                    last.push(img);
                }
            }
        }
        if !last.is_empty() {
            contact_sheet(&last).save(&gdir.join("contact_sheet.png"))?;
            n += 1;
        }
    }
    Ok(n)
}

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
    frames: Option<(&Path, super::grasp::View)>,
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
        frames_per_test: if frames.is_some() { FRAMES_PER_TEST } else { 0 },
    };
    let renderer = frames
        .map(|(_, v)| -> Result<Renderer> {
            let r = Renderer::new(grasplab::render::Backend::from_env(v.backend)?)?;
            eprintln!("simrun: rendering with {}", r.adapter_info);
            Ok(r)
        })
        .transpose()?;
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
    if let (Some(r), Some((dir, view))) = (renderer, frames) {
        let n = pictures(&v, &input, &out, &r, dir, view)?;
        println!("{n} pictures in {}", dir.display());
    }
    Ok(0)
}
