//! `simrun validate --hand H --object M --grasps FILE --json OUT [--protocol P.ron]
//! [--drive kinematic|actuated] [--threads T] [--package-root DIR] [--scale S]`: the
//! six-direction disturbance test (library: `grasplab::validate`).

use anyhow::{anyhow, bail, Result};
use grasplab::error::write_json;
use grasplab::model::hand::Hand;
use grasplab::model::hand::HandState;
use grasplab::model::TriMesh;
use grasplab::render::grasp::{contact_sheet, grasp_scene, GraspMeshes};
use grasplab::render::Renderer;
use grasplab::synthesis::Grasp;
use grasplab::validate::GraspOutcome;
use grasplab::validate::{read_grasps, validate_all_with, Protocol, ProxyKind, Summary, Validator};
use std::path::Path;
use std::path::PathBuf;
use std::time::Instant;

/// Snapshots rendered per direction with `--frames`.
const FRAMES_PER_TEST: usize = 8;

/// `+x`… as file-name labels, in [`grasplab::validate::DIRECTIONS`] order.
const LABELS: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

/// `DIR/grasp_III/<dir>_JJ.png` (each direction's snapshots, view 0) and
/// `DIR/grasp_III/contact_sheet.png` (the last snapshot of each direction).
fn pictures(
    v: &Validator,
    input: &[Grasp],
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
        let palm = *input[o.index].palm;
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
    hand_body: &super::HandBody,
    frames: Option<(&Path, super::grasp::View)>,
    exact: bool,
) -> Result<u8> {
    let drive_kind = super::parse_drive(drive)?;
    let protocol: Protocol = match protocol {
        Some(p) => super::read_protocol(p)?,
        None => Protocol::default(),
    };
    let protocol = Protocol {
        exact_geometry: protocol.exact_geometry || exact,
        ..protocol
    };
    let h = Hand::load_with(hand, &hand_body.options(package_root))?;
    if !(scale.is_finite() && scale > 0.0) {
        bail!("--scale: must be finite and positive");
    }
    let m = TriMesh::load(object, scale)?;
    if let Some(w) = grasplab::synthesis::planner::implausible_size(&h, &m) {
        eprintln!("simrun: warning: {}: {w}", object.display());
    }
    let input = read_grasps(grasps)?;
    let threads = super::threads(threads)?;
    let v = Validator::new(&h, &m)
        .protocol(protocol.clone())
        .drive(drive_kind)
        .frames_per_test(if frames.is_some() { FRAMES_PER_TEST } else { 0 });
    let renderer = frames
        .map(|(_, v)| -> Result<Renderer> {
            let r = Renderer::new(grasplab::render::Backend::from_env(v.backend)?)?;
            eprintln!("simrun: rendering with {}", r.adapter_info);
            Ok(r)
        })
        .transpose()?;
    // The protocol as run (its length_unit from the hand where left out).
    let protocol = v.protocol.clone();
    let unit = protocol.unit();
    let px = &v.proxy;
    eprintln!(
        "simrun validate: object simulated as {}",
        match px.kind {
            ProxyKind::Exact => format!(
                "its triangle mesh ({})",
                px.reason.as_deref().unwrap_or("exact")
            ),
            k => format!(
                "a {k:?} proxy ({} piece(s), {} vertices) within {:.3} mm of the mesh (bound {:.3} mm)",
                px.piece_count,
                px.vertices,
                1000.0 * px.deviation / unit,
                1000.0 * px.bound / unit
            )
            .to_lowercase(),
        }
    );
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
    let sum = Summary::of(&out);
    let (ok, rate, a) = (sum.succeeded, sum.success_rate, sum.epsilon_auc);
    println!(
        "{} grasps validated in {:.2} s on {threads} threads: {ok} of {} succeed{}, ε AUC {}",
        out.len(),
        time_s,
        sum.validated,
        if sum.validated < out.len() {
            format!(" ({} refused: see \"error\")", out.len() - sum.validated)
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
            "object_proxy": grasplab::validate::proxy_report(px, unit),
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

/// Validates grasps in physics: the hand closes on the free object, which
/// is then pushed along ±x, ±y, ±z in turn (docs/validate.md).
#[derive(clap::Args)]
pub struct Args {
    /// Hand: `.ron`, `.urdf` or MJCF `.xml`.
    #[arg(long)]
    pub hand: PathBuf,
    /// Object mesh (STL or OBJ).
    #[arg(long)]
    pub object: PathBuf,
    /// Uniform scale applied to the object on load.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// `simrun plan` output, or JSON Lines with one grasp per line.
    #[arg(long)]
    pub grasps: PathBuf,
    /// Write the result here (atomically).
    #[arg(long)]
    pub json: PathBuf,
    /// Protocol (RON; default: the one docs/validate.md gives).
    #[arg(long)]
    pub protocol: Option<PathBuf>,
    /// Hand drive: kinematic (joints follow exactly) or actuated
    /// (effort-limited joint servos of a rapier multibody).
    #[arg(long, default_value = "kinematic")]
    pub drive: String,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Folder that URDF `package://` paths resolve against.
    #[arg(long)]
    pub package_root: Option<PathBuf>,
    #[command(flatten)]
    pub hand_body: super::HandBody,
    /// Render each test into DIR/grasp_III/ (8 frames per direction) with
    /// a contact sheet per grasp (the last frame of each direction).
    #[arg(long, value_name = "DIR")]
    pub frames: Option<PathBuf>,
    /// Simulate the object's triangle mesh itself, not its physics proxy
    /// (a ball, a simplified hull or convex pieces within 1 % of its size).
    #[arg(long)]
    pub exact: bool,
    #[command(flatten)]
    pub view: super::FrameArgs,
}

/// `simrun validate`.
pub fn exec(a: Args) -> Result<u8> {
    run(
        &a.hand,
        &a.object,
        a.scale,
        &a.grasps,
        &a.json,
        a.protocol.as_deref(),
        &a.drive,
        a.threads,
        a.package_root.as_deref(),
        &a.hand_body,
        a.frames.as_deref().map(|d| (d, a.view.into())),
        a.exact,
    )
}
