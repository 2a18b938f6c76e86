//! `simrun plan [PLAN.ron] [--hand H --object M] [flags] --json OUT [--frames DIR]`:
//! automatic grasp planning (library: `grasplab::synthesis::planner`).

use anyhow::{anyhow, bail, Result};
use grasplab::error::{create_dir, write_json};
use grasplab::mechanics::ContactModel;
use grasplab::model::HandState;
use grasplab::render::grasp::{contact_sheet, grasp_scene, GraspMeshes, Overlay};
use grasplab::render::Renderer;
use grasplab::synthesis::planner::{LoadedPlan, PlanFile, PlanReport, PlanSettings};
use std::path::{Path, PathBuf};

fn abs(dir: &Path, p: &str) -> String {
    dir.join(p).display().to_string()
}

/// The plan file (or an empty plan) with the flags applied; paths made
/// relative to the working directory.
fn plan_of(file: Option<&Path>, o: &Args) -> Result<(PlanFile, String)> {
    let (mut plan, name) = match file {
        Some(f) => {
            let mut p: PlanFile = grasplab::error::read_ron(f)?;
            let dir = f.parent().unwrap_or(Path::new(""));
            p.hand = abs(dir, &p.hand);
            p.object = abs(dir, &p.object);
            p.package_root = p.package_root.map(|r| abs(dir, &r));
            (p, f.display().to_string())
        }
        None => {
            let (Some(h), Some(m)) = (&o.hand, &o.object) else {
                bail!("simrun plan needs a plan file or both --hand and --object");
            };
            (
                PlanFile {
                    hand: h.display().to_string(),
                    object: m.display().to_string(),
                    scale: 1.0,
                    package_root: None,
                    root: None,
                    palm: None,
                    mjcf_angle: None,
                    contact: None,
                    torque_scale: Default::default(),
                    floor: None,
                    settings: PlanSettings::default(),
                },
                "command line".to_string(),
            )
        }
    };
    if let Some(h) = &o.hand {
        plan.hand = h.display().to_string();
    }
    if let Some(m) = &o.object {
        plan.object = m.display().to_string();
    }
    if let Some(r) = &o.package_root {
        plan.package_root = Some(r.display().to_string());
    }
    if let Some(r) = &o.hand_body.root {
        plan.root = Some(r.clone());
    }
    if let Some(p) = &o.hand_body.palm {
        plan.palm = Some(p.clone());
    }
    if let Some(u) = o.hand_body.mjcf_angle {
        plan.mjcf_angle = Some(u);
    }
    let s = &mut plan.settings;
    macro_rules! set {
        ($field:ident, $val:expr) => {
            if let Some(v) = $val {
                s.$field = v;
            }
        };
    }
    set!(grasps, o.grasps);
    set!(seed, o.seed);
    set!(attempts, o.attempts);
    if let Some(n) = o.max_attempts {
        s.max_attempts = Some(n);
    }
    set!(rolls, o.rolls);
    if let Some(a) = o.palm_axis {
        s.palm_axis = Some(a);
    }
    set!(standoffs, o.standoffs.clone());
    if o.no_improve {
        s.improve = false;
    }
    if let Some(n) = o.steps {
        s.steps = Some(n);
    }
    if let Some(b) = o.time_budget {
        s.time_budget_s = Some(b);
    }
    if let Some(v) = o.scale {
        plan.scale = v;
    }
    if let Some(f) = o.floor {
        plan.floor = Some(f);
    }
    Ok((plan, name))
}

/// Runs the planner; exit 0 with at least one force-closure grasp, 1 without.
pub fn run(
    file: Option<&Path>,
    o: &Args,
    threads: Option<usize>,
    json: &Path,
    frames: Option<(&Path, super::grasp::View)>,
) -> Result<u8> {
    let (plan, name) = plan_of(file, o)?;
    let mut lp = LoadedPlan::from_file(&plan, &name, Path::new(""))?;
    if let Some(m) = &o.contact {
        lp.spec.model = ContactModel::parse(m).ok_or_else(|| {
            anyhow!("--contact: unknown contact model {m:?} (FPC, PF, SFCL, SFCE)")
        })?;
    }
    if let Some(mu) = o.mu {
        if !(mu.is_finite() && mu >= 0.0) {
            bail!("--mu: must be finite and ≥ 0");
        }
        lp.mu = mu;
    }
    if let Some(e) = o.edges {
        if !(3..=1000).contains(&e) {
            bail!("--edges: must be in 3..=1000");
        }
        lp.spec.edges = e;
    }
    for w in &lp.warnings {
        eprintln!("simrun: warning: {w}");
    }
    let threads = super::threads(threads)?;
    let renderer = frames
        .map(|(_, v)| -> Result<Renderer> {
            let r = Renderer::new(grasplab::render::Backend::from_env(v.backend)?)?;
            eprintln!("simrun: rendering with {}", r.adapter_info);
            Ok(r)
        })
        .transpose()?;
    // Physics in the loop: the planner offers `POOL` × the grasps wanted,
    // the validator keeps those that hold (docs/plan.md).
    let wanted = lp.settings.grasps;
    let validate = !o.no_validate;
    if validate {
        lp.settings.grasps = wanted.saturating_mul(POOL);
    }
    let max_attempts = lp.settings.max_attempts.unwrap_or(0);
    // The validator, built once for every round (its object proxy too).
    let mut drive_choice = None;
    let validator = if validate {
        let protocol = match &o.validate {
            Some(f) => super::read_protocol(f)?,
            None => grasplab::validate::Protocol::default(),
        };
        if protocol.length_unit.is_none() {
            eprintln!(
                "simrun: validating at length_unit {} (the hand's unit; a protocol's length_unit overrides it, --no-validate skips physics)",
                lp.hand.length_unit
            );
        }
        let choice = match &o.drive {
            None => grasplab::validate::DriveChoice::Auto,
            Some(d) => super::parse_drive(d)?,
        };
        let drive = choice.resolve(&lp.hand);
        if let Some(n) = super::drive_note(choice, drive) {
            eprintln!("simrun: validating with {n}");
        }
        drive_choice = Some(o.drive.clone().unwrap_or_else(|| "auto".into()));
        Some(
            grasplab::validate::Validator::new(&lp.hand, &lp.object)
                .protocol(protocol)
                .spec(lp.spec)
                .drive(drive),
        )
    } else {
        None
    };
    let mut rounds: Vec<usize> = Vec::new();
    let mut spent = 0.0;
    // A round's first attempts and first candidates are the previous
    // round's: their results are taken, not recomputed (the same result).
    let mut attempts_done = grasplab::synthesis::planner::AttemptCache::default();
    let mut outcomes = grasplab::validate::select::OutcomeCache::default();
    let (mut report, offered) = loop {
        let mut report = lp.planner().run_cached(threads, &mut attempts_done)?;
        rounds.push(report.attempts);
        if rounds.len() == 1 {
            for w in &report.warnings {
                eprintln!("simrun: warning: {w}");
            }
        }
        let offered = report.grasps.len();
        let Some(v) = &validator else {
            break (report, offered);
        };
        let held = grasplab::validate::select::keep_holding_cached(
            v,
            &report.grasps,
            wanted,
            threads,
            &mut outcomes,
        );
        let c = &held.check;
        println!(
            "physics ({} drive): {} of {} candidates validated in {:.2} s, {} held, {} returned{}",
            c.drive,
            c.validated,
            c.candidates,
            c.time_s,
            c.held,
            c.returned,
            if c.dropped.is_empty() {
                String::new()
            } else {
                format!(
                    "; dropped: {}",
                    c.dropped
                        .iter()
                        .map(|(k, n)| format!("{n} {k}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        );
        let short = c.returned < wanted && !report.stopped_by_budget;
        let next = report.attempts.saturating_mul(4).min(max_attempts);
        report.time_s += c.time_s;
        if short && next > report.attempts {
            // Another round: its result is exactly that of `--attempts
            // next` (the same samples, in index order; the attempts and
            // outcomes of this round are taken from the caches).
            eprintln!(
                "simrun: {} of the {wanted} grasps wanted held with {} attempts; planning again with {next} (--max-attempts {max_attempts})",
                c.returned, report.attempts
            );
            spent += report.time_s;
            lp.settings.attempts = next;
            continue;
        }
        if short {
            // Measured (BENCHMARKS.md): on the rabbit, 64 attempts give the
            // thesis hands 0–4 holding grasps, 256 give 3–10.
            eprintln!(
                "simrun: {} of the {wanted} grasps wanted held; more attempts (--attempts {}, or --max-attempts) offer more candidates",
                c.returned,
                report.attempts.saturating_mul(4)
            );
        }
        let mut check = held.check;
        check.rounds = rounds.clone();
        check.drive_choice = drive_choice.clone();
        report.validation = Some(check);
        report.grasps = held.grasps;
        break (report, offered);
    };
    // Earlier rounds' planning and validation count in the time.
    report.time_s += spent;
    println!(
        "{} attempts{} in {:.2} s on {} threads: {} reached force closure, {} distinct grasps {} (best ε {}), {} palms not placed, {} closing paths blocked ({} blocked finger candidates passed over), {} with a link inside at the open posture (not searched), {} at the grasp",
        report.attempts,
        if report.stopped_by_budget {
            format!(" of {} (time budget)", report.attempts_requested)
        } else {
            String::new()
        },
        report.time_s,
        report.threads,
        report.force_closure_attempts,
        if validate { offered } else { report.grasps.len() },
        if validate { "validated as candidates" } else { "kept" },
        report
            .grasps
            .first()
            .and_then(|g| g.epsilon)
            .map(|e| format!("{e:.4}"))
            .unwrap_or_else(|| "–".into()),
        report.unplaced_attempts,
        report.closing_rejected,
        report.closing_blocked_candidates,
        report.open_inside_rejected,
        report.inside_rejected,
    );
    write_json(json, &report)?;
    if let (Some(r), Some((dir, view))) = (renderer, frames) {
        let n = pictures(&lp, &report, &r, dir, view)?;
        println!("{n} pictures in {}", dir.display());
    }
    if let Some(dir) = &o.gltf {
        let n = gltf_files(&lp, &report, dir, o.gltf_cones)?;
        println!("{n} glTF scenes in {}", dir.display());
    }
    Ok(if report.grasps.is_empty() { 1 } else { 0 })
}

/// The hand state of a returned grasp (object frame; joints in hand order).
fn state_of(lp: &LoadedPlan, g: &grasplab::synthesis::Grasp) -> HandState {
    HandState {
        palm: *g.palm,
        joints: lp
            .hand
            .fingers
            .iter()
            .map(|f| g.joints[&f.name].clone())
            .collect(),
    }
}

/// The contacts of a returned grasp as picture overlays (object frame).
fn overlays_of(g: &grasplab::synthesis::Grasp) -> Vec<Overlay> {
    g.contacts["contacts"]
        .as_array()
        .map(|cs| {
            cs.iter()
                .filter_map(|c| {
                    let v = |k: &str| -> Option<[f64; 3]> {
                        let a = c[k].as_array()?;
                        Some([a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?])
                    };
                    Some(Overlay {
                        p: v("p")?,
                        n: v("n")?,
                    })
                })
                .collect()
        })
        .unwrap_or_default()
}

/// `DIR/grasp_RRR.glb` for each kept grasp: the hand (`hand/palm`,
/// `hand/<finger>/<link>`), the object (`object`, at the origin: the object
/// frame is the world) and the contacts (`contact/<k>`; with `cones`, the
/// friction cones `cone/<k>` of the plan's μ).
fn gltf_files(lp: &LoadedPlan, report: &PlanReport, dir: &Path, cones: bool) -> Result<usize> {
    use grasplab::render::gltf::{contact_parts, hand_parts, size_of, GltfScene, Part};
    create_dir(dir)?;
    let object = std::sync::Arc::new(lp.object.clone());
    let mut n = 0;
    for g in &report.grasps {
        let state = state_of(lp, g);
        let mut parts = hand_parts(&lp.hand, &state, &[grasplab::render::grasp::HAND]);
        parts.push(Part {
            name: "object".into(),
            mesh: object.clone(),
            color: grasplab::render::grasp::OBJECT,
            alpha: 1.0,
            pose: grasplab::model::kinematics::IDENTITY,
        });
        let size = size_of(&parts);
        let id = grasplab::model::kinematics::IDENTITY;
        parts.extend(contact_parts(&overlays_of(g), &id, lp.mu, size, cones));
        let rank = g.rank.unwrap_or(0);
        let scene = GltfScene {
            name: format!("grasp {rank}"),
            parts,
            length_unit: lp.hand.length_unit,
            animation: None,
        };
        scene.write(&dir.join(format!("grasp_{rank:03}.glb")))?;
        n += 1;
    }
    Ok(n)
}

/// Candidates the planner offers physics per grasp wanted.
const POOL: usize = 4;

/// `DIR/grasp_RRR_view_V.png` (two views of each kept grasp) and
/// `DIR/contact_sheet.png` (view 0 of every kept grasp, 4 per row, half size).
fn pictures(
    lp: &LoadedPlan,
    report: &PlanReport,
    r: &Renderer,
    dir: &Path,
    view: super::grasp::View,
) -> Result<usize> {
    create_dir(dir)?;
    let meshes = GraspMeshes::new(&lp.hand, &lp.object);
    let mut thumbs = Vec::new();
    let mut n = 0;
    for g in &report.grasps {
        let state = state_of(lp, g);
        let overlays = overlays_of(g);
        for v in 0..2 {
            let mut scene = grasp_scene(
                &lp.hand,
                &meshes,
                &state,
                &grasplab::model::kinematics::IDENTITY,
                &overlays,
                lp.spec,
                lp.mu,
                v,
                view.size,
            );
            scene.msaa = view.msaa;
            let img = r.render(&scene)?;
            img.save(&dir.join(format!("grasp_{:03}_view_{v}.png", g.rank.unwrap_or(0))))?;
            n += 1;
            if v == 0 {
                thumbs.push(img);
            }
        }
    }
    if !thumbs.is_empty() {
        contact_sheet(&thumbs).save(&dir.join("contact_sheet.png"))?;
        n += 1;
        // The same views with each grasp's numbers under it.
        let tiles = thumbs
            .iter()
            .zip(&report.grasps)
            .map(|(img, g)| -> Result<grasplab::render::plots::Tile> {
                let num = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.3}"));
                let mut lines = vec![format!(
                    "rank {} · ε {}",
                    g.rank.unwrap_or(0),
                    num(g.epsilon)
                )];
                lines.push(match g.robustness {
                    Some(r) => format!("robustness {r:.3} · held"),
                    None => "not validated (--no-validate)".into(),
                });
                lines.push(format!("fingers: {}", g.fingers_used.join(", ")));
                Ok((img.png()?, (img.width, img.height), lines))
            })
            .collect::<Result<Vec<_>>>()?;
        let svg = grasplab::render::plots::captioned_sheet_svg(
            &format!("{} × {}: the returned grasps", lp.hand.name, lp.object_name),
            &tiles,
            4,
        );
        grasplab::error::write_file(&dir.join("contact_sheet.svg"), svg.as_bytes())?;
        n += 1;
    }
    Ok(n)
}

/// Automatic grasp planning: palm poses sampled around the object, finger
/// order chosen by rule, both stages at each pose; writes the ranked,
/// distinct force-closure grasps as JSON. Exit 1 when none is found.
#[derive(clap::Args)]
pub struct Args {
    /// Plan file (RON, see docs/plan.md); the flags override it.
    pub plan: Option<PathBuf>,
    /// Hand: `.ron` hand file or `.urdf`.
    #[arg(long)]
    pub hand: Option<PathBuf>,
    /// Object mesh (STL or OBJ).
    #[arg(long)]
    pub object: Option<PathBuf>,
    /// Uniform scale applied to the object on load.
    #[arg(long)]
    pub scale: Option<f64>,
    /// Distinct grasps wanted (default 10).
    #[arg(long)]
    pub grasps: Option<usize>,
    /// Seed of the surface samples (default 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Stop starting attempts after this many seconds (the finished prefix is reported).
    #[arg(long, value_name = "SECONDS")]
    pub time_budget: Option<f64>,
    /// Approaches tried, exactly (default 64).
    #[arg(long)]
    pub attempts: Option<usize>,
    /// With physics in the loop: when fewer grasps than wanted hold, plan
    /// again with 4 × the attempts, up to this many (each round's result is
    /// exactly that of `--attempts` at its count; docs/plan.md).
    #[arg(long, value_name = "N")]
    pub max_attempts: Option<usize>,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Folder that URDF `package://` paths resolve against (then $ROS_PACKAGE_PATH).
    #[arg(long)]
    pub package_root: Option<PathBuf>,
    #[command(flatten)]
    pub hand_body: super::HandBody,
    /// Contact model: FPC, PF, SFCL or SFCE (default: the hand's).
    #[arg(long)]
    pub contact: Option<String>,
    /// Friction coefficient μ (default: the hand's).
    #[arg(long)]
    pub mu: Option<f64>,
    /// Friction-cone edges (default: the hand's).
    #[arg(long)]
    pub edges: Option<usize>,
    /// Roll angles per surface sample (default 4).
    #[arg(long)]
    pub rolls: Option<usize>,
    /// Palm-frame approach direction x,y,z (the palm normal; default: inferred from the fingers).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = crate::args::vec3)]
    pub palm_axis: Option<[f64; 3]>,
    /// Palm standoffs beyond touching, comma-separated (default 0).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub standoffs: Option<Vec<f64>>,
    /// A floor: object-frame z of its top face; no link may reach below it.
    #[arg(long, allow_hyphen_values = true)]
    pub floor: Option<f64>,
    /// Steps of every joint profile (default: the hand's; fewer is faster).
    #[arg(long)]
    pub steps: Option<u32>,
    /// Stop at stage 1 (force closure with the fewest fingers; no ε improvement).
    #[arg(long)]
    pub no_improve: bool,
    /// Validate the candidates with this protocol (RON, docs/validate.md);
    /// default: the default protocol at the hand's length unit.
    #[arg(long, value_name = "PROTOCOL", conflicts_with = "no_validate")]
    pub validate: Option<PathBuf>,
    /// Planning alone: return the ε-ranked force-closure grasps without
    /// validating them in physics.
    #[arg(long)]
    pub no_validate: bool,
    /// Hand drive of the validation: auto (default: actuated for hands whose
    /// file rates or servos their joints — URDF, MJCF — kinematic for the
    /// thesis's hand files), kinematic or actuated.
    #[arg(long)]
    pub drive: Option<String>,
    /// Write the result here (atomically).
    #[arg(long)]
    pub json: PathBuf,
    /// Write two views of each kept grasp and a contact sheet into DIR.
    #[arg(long, value_name = "DIR")]
    pub frames: Option<PathBuf>,
    /// Write each kept grasp as a glTF 2.0 binary `DIR/grasp_RRR.glb`:
    /// hand, object and contact markers (docs/gltf.md).
    #[arg(long, value_name = "DIR")]
    pub gltf: Option<PathBuf>,
    /// With --gltf: also each contact's friction cone (the plan's μ).
    #[arg(long, requires = "gltf")]
    pub gltf_cones: bool,
    #[command(flatten)]
    pub view: super::FrameArgs,
}

/// `simrun plan`.
pub fn exec(a: Args) -> Result<u8> {
    let view = super::grasp::View {
        backend: a.view.backend,
        size: a.view.size,
        msaa: a.view.msaa,
    };
    let frames = a.frames.as_deref().map(|d| (d, view));
    run(a.plan.as_deref(), &a, a.threads, &a.json, frames)
}
