//! `simrun validate --hand H --object M --grasps FILE --json OUT [--protocol P.ron]
//! [--drive auto|kinematic|actuated] [--threads T] [--package-root DIR] [--scale S]`: the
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
    states: Option<&StatesOut>,
    plots: Option<&Path>,
) -> Result<u8> {
    let choice = super::parse_drive(drive)?;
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
    let drive_kind = choice.resolve(&h);
    if let Some(n) = super::drive_note(choice, drive_kind) {
        eprintln!("simrun validate: {n}");
    }
    let v = Validator::new(&h, &m)
        .protocol(protocol.clone())
        .drive(drive_kind)
        .frames_per_test(if frames.is_some() { FRAMES_PER_TEST } else { 0 })
        .states_every(states.map_or(0, |s| s.every));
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
            "drive": drive_kind,
            "drive_choice": drive,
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
    if let Some(s) = states {
        let n = write_states(&v, &out, s)?;
        println!("{n} states files in {}", s.dir.display());
    }
    if let Some(dir) = plots {
        write_plots(&v, &out, dir)?;
        println!("3 plots in {}", dir.display());
    }
    Ok(0)
}

/// `DIR/directions.svg` (the fraction of validated grasps held per push
/// direction), `DIR/epsilon.svg` and `DIR/robustness.svg` (each score
/// against success, with its ROC AUC).
fn write_plots(v: &Validator, out: &[grasplab::validate::GraspOutcome], dir: &Path) -> Result<()> {
    use grasplab::render::plots::{bars_svg, scatter_svg};
    use grasplab::validate::{auc, DIRECTIONS};
    grasplab::error::create_dir(dir)?;
    let validated: Vec<_> = out.iter().filter(|o| o.error.is_none()).collect();
    let sum = Summary::of(out);
    let bars: Vec<(String, f64, usize)> = DIRECTIONS
        .iter()
        .zip(sum.held_per_direction)
        .map(|(d, held)| {
            (
                direction_label(*d),
                held as f64 / sum.validated.max(1) as f64,
                sum.validated,
            )
        })
        .collect();
    let svg = bars_svg(
        &bars,
        "validation: grasps held per push direction",
        "held",
        (720, 420),
    )?;
    grasplab::error::write_file(&dir.join("directions.svg"), svg.as_bytes())?;
    let eps: Vec<(f64, bool)> = validated
        .iter()
        .filter_map(|o| o.epsilon.map(|e| (e, o.success)))
        .collect();
    let svg = scatter_svg(
        &eps,
        "ε (largest-ball quality)",
        "ε vs validated success",
        auc(&eps),
        (720, 420),
    )?;
    grasplab::error::write_file(&dir.join("epsilon.svg"), svg.as_bytes())?;
    let rob: Vec<(f64, bool)> = validated
        .iter()
        .map(|o| {
            (
                grasplab::validate::select::robustness(o, &v.protocol),
                o.success,
            )
        })
        .collect();
    let svg = scatter_svg(
        &rob,
        "robustness (1 − worst push motion / its limit)",
        "robustness vs validated success",
        auc(&rob),
        (720, 420),
    )?;
    grasplab::error::write_file(&dir.join("robustness.svg"), svg.as_bytes())?;
    Ok(())
}

/// Where and how `--states` writes.
pub struct StatesOut {
    /// The folder.
    pub dir: PathBuf,
    /// `.npz` files, not JSON Lines.
    pub npz: bool,
    /// Steps between samples.
    pub every: usize,
}

/// The label of a push direction in file names: `+x`, `-y`, ….
fn direction_label(d: [f64; 3]) -> String {
    let k = (0..3)
        .max_by(|&a, &b| d[a].abs().total_cmp(&d[b].abs()))
        .unwrap_or(0);
    format!(
        "{}{}",
        if d[k] < 0.0 { '-' } else { '+' },
        ["x", "y", "z"][k]
    )
}

/// `DIR/grasp_IIII_<dir>.jsonl|npz`: one states file per grasp and push
/// direction (the world of the test: `object` and the hand's bodies; world
/// frame = object frame at the start, the protocol's length unit).
fn write_states(
    v: &Validator,
    out: &[grasplab::validate::GraspOutcome],
    s: &StatesOut,
) -> Result<usize> {
    use grasplab::physics::states::{States, StatesHeader};
    grasplab::error::create_dir(&s.dir)?;
    let p = &v.protocol;
    let (closed, push) = v.phase_starts();
    let mut n = 0;
    for g in out {
        for t in &g.tests {
            if t.states.is_empty() {
                continue;
            }
            let label = direction_label(t.direction);
            let rec = States {
                header: StatesHeader {
                    source: format!("grasp {} {label}", g.index),
                    length_unit: p.unit(),
                    dt: p.dt,
                    every: s.every as u64,
                    gravity: [0.0; 3],
                    events: vec![("closed".into(), closed), ("push".into(), push)],
                },
                samples: t.states.clone(),
            };
            let ext = if s.npz { "npz" } else { "jsonl" };
            rec.write(&s.dir.join(format!("grasp_{:04}_{label}.{ext}", g.index)))?;
            n += 1;
        }
    }
    Ok(n)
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
    /// Hand drive: auto (the hand's own: actuated for hands whose file rates
    /// or servos their joints — URDF, MJCF — kinematic for the thesis's hand
    /// files), kinematic (joints follow exactly) or actuated (effort-limited
    /// joint servos of a rapier multibody).
    #[arg(long, default_value = "auto")]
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
    /// Write the states of every test (object and hand bodies, joints,
    /// link contact forces; closing, settling and the push to its end)
    /// into DIR/grasp_IIII_<+x|-x|..>.jsonl (docs/states.md).
    #[arg(long, value_name = "DIR")]
    pub states: Option<PathBuf>,
    /// Write plots (SVG) into DIR: held per push direction, and ε and the
    /// robustness score against success.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// With --states: NumPy `.npz` files instead of JSON Lines.
    #[arg(long, requires = "states")]
    pub states_npz: bool,
    /// With --states: steps between samples.
    #[arg(long, value_name = "N", default_value_t = 1, requires = "states", value_parser = clap::value_parser!(u64).range(1..))]
    pub states_every: u64,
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
        a.states
            .map(|dir| StatesOut {
                dir,
                npz: a.states_npz,
                every: a.states_every as usize,
            })
            .as_ref(),
        a.plots.as_deref(),
    )
}
