//! `simrun grasp SCENE.ron` and `simrun experiments`: two-stage synthesis on
//! grasp scenes, with the thesis's views and wrench-space pictures as frames.

use anyhow::{anyhow, Result};
use grasplab::error::{create_dir, write_json};
use grasplab::model::HandState;
use grasplab::render::frames::FrameWriter;
use grasplab::render::grasp::{grasp_scene, wrench_scene, GraspMeshes, Overlay};
use grasplab::render::Backend;
use grasplab::synthesis::scene::LoadedScene;
use grasplab::synthesis::{GraspContact, GraspResult, StageReport};
use std::path::Path;
use std::path::PathBuf;

/// How frames are rendered.
#[derive(Debug, Clone, Copy)]
pub struct View {
    /// Graphics backend (None: `WGPU_BACKEND` or auto).
    pub backend: Option<Backend>,
    /// Width × height, pixels.
    pub size: (u32, u32),
    /// 4× multisampling.
    pub msaa: bool,
}

fn stage_line(st: &StageReport) -> String {
    format!(
        "stage {}: {} ε {:.4} in {:.3} s, fingers searched {}, {} CCD sweeps, {} candidates, {} quality evaluations",
        st.stage,
        if st.force_closure { "FC" } else { "not FC" },
        st.epsilon,
        st.time_s,
        st.fingers_searched,
        st.ccd_sweeps,
        st.candidates,
        st.quality_evaluations
    )
}

/// `simrun grasp SCENE [--json OUT] [--frames DIR]`: exit 0 with a
/// force-closure grasp, 1 without.
pub fn run(
    scene: &Path,
    json: Option<&Path>,
    volume: bool,
    frames: Option<(&Path, View)>,
) -> Result<u8> {
    let writer = frames
        .map(|(_, v)| super::open_writer(v.backend))
        .transpose()?;
    let s = LoadedScene::load(scene)?;
    let r = s
        .run(volume)
        .map_err(|e| anyhow!("{}: {e}", scene.display()))?;
    for st in &r.stages {
        println!("{}", stage_line(st));
        if st.unconverged > 0 {
            eprintln!(
                "simrun: warning: {}: stage {}: {} force-closure tests or sweeps stopped at their iteration caps",
                scene.display(),
                st.stage,
                st.unconverged
            );
        }
    }
    if let Some(out) = json {
        write_json(out, &s.report(&r))?;
    }
    if let (Some(w), Some((dir, view))) = (writer, frames) {
        views(&s, &r, dir, &w, view)?;
        let n = w.finish()?;
        println!(
            "{n} images in {} (frames/ and the wrench-space pictures)",
            dir.display()
        );
    }
    if let Some(why) = &r.failure {
        eprintln!("simrun: {}: {why}", scene.display());
        return Ok(1);
    }
    Ok(0)
}

/// `simrun experiments [--dir DIR] [--json OUT] [--frames DIR]`: every
/// experiment scene, with a table in the thesis's form beside the thesis's
/// values. Exit 1 if any run finds no force-closure grasp.
pub fn experiments(
    dir: &Path,
    json: Option<&Path>,
    volume: bool,
    frames: Option<(&Path, View)>,
) -> Result<u8> {
    let writer = frames
        .map(|(_, v)| super::open_writer(v.backend))
        .transpose()?;
    let mut runs = Vec::new();
    let mut failed = 0;
    println!(
        "{:<24} {:<10} {:>7} {:<26} {:<17} {:>9} {:>9} {:>8} | {:>8} {:>8} {:>7}",
        "experiment",
        "object",
        "tri.",
        "order",
        "stage",
        "quality",
        "time (s)",
        "fingers",
        "thesis q",
        "time (s)",
        "fingers"
    );
    for p in grasplab::synthesis::experiments::scene_files(dir)? {
        let s = LoadedScene::load(&p)?;
        let r = s.run(volume).map_err(|e| anyhow!("{}: {e}", p.display()))?;
        let order: Vec<String> = s.order.iter().map(|&i| (i + 1).to_string()).collect();
        let obj = Path::new(&s.scene.object.file)
            .file_stem()
            .map(|x| x.to_string_lossy().into_owned())
            .unwrap_or_default();
        for (k, st) in r.stages.iter().enumerate() {
            let th = s.scene.thesis.map(|t| if k == 0 { t.0 } else { t.1 });
            let first = |v: String| if k == 0 { v } else { String::new() };
            println!(
                "{:<24} {:<10} {:>7} {:<26} {:<17} {:>9.4} {:>9.3} {:>8} | {:>8} {:>8} {:>7}",
                first(s.scene.name.clone()),
                first(obj.clone()),
                first(s.object.triangles.len().to_string()),
                first(format!("[{}]", order.join(" "))),
                if st.stage == 1 {
                    "1 - Find FC"
                } else {
                    "2 - Improve Grasp"
                },
                st.epsilon,
                st.time_s,
                st.fingers_searched,
                th.map(|t| format!("{:.4}", t.quality)).unwrap_or_default(),
                th.map(|t| format!("{:.2}", t.time_s)).unwrap_or_default(),
                th.map(|t| t.fingers.to_string()).unwrap_or_default(),
            );
        }
        if let Some(why) = &r.failure {
            failed += 1;
            eprintln!("simrun: {}: {why}", p.display());
        }
        let mut v = serde_json::to_value(s.report(&r))?;
        v["name"] = serde_json::json!(s.scene.name);
        if let (Some(w), Some((root, view))) = (&writer, frames) {
            let stem = p
                .file_stem()
                .map(|x| x.to_string_lossy().into_owned())
                .unwrap_or_default();
            let sub = root.join(stem);
            views(&s, &r, &sub, w, view)?;
            v["frames"] = serde_json::json!(sub.join("frames").display().to_string());
        }
        runs.push(v);
    }
    if let (Some(w), Some((root, _))) = (writer, frames) {
        let n = w.finish()?;
        println!("{n} images written under {}", root.display());
    }
    if let Some(out) = json {
        write_json(out, &serde_json::json!({ "runs": runs }))?;
    }
    Ok(if failed > 0 { 1 } else { 0 })
}

/// Every picture of a synthesis result under `dir`: the posture frames with
/// `frames/index.json`, and the wrench-space pictures.
fn views(
    s: &LoadedScene,
    r: &GraspResult,
    dir: &Path,
    writer: &FrameWriter,
    view: View,
) -> Result<()> {
    let index = grasp_frames(s, r, dir, writer, view)?;
    wrench_pictures(s, r, dir, writer, view)?;
    write_json(
        &dir.join("frames/index.json"),
        &serde_json::json!({ "frames": index }),
    )?;
    Ok(())
}

/// The frames of a synthesis result: start posture, the stage-1 grasp and the
/// improved grasp, each from two viewpoints, with contact overlays, written to
/// `DIR/frames/`. Returns the frame descriptions for `DIR/frames/index.json`.
fn grasp_frames(
    s: &LoadedScene,
    r: &GraspResult,
    dir: &Path,
    writer: &FrameWriter,
    view: View,
) -> Result<Vec<serde_json::Value>> {
    let frames = dir.join("frames");
    create_dir(&frames)?;
    let meshes = GraspMeshes::new(&s.hand, &s.object);
    let palm = s.scene.palm.matrix();
    let start: Vec<Vec<f64>> = s
        .profiles
        .iter()
        .map(|p| p.iter().map(|j| j.start).collect())
        .collect();
    let stage1: Vec<Vec<f64>> = (0..s.hand.fingers.len())
        .map(|f| match (&r.fingers[f].joints, r.fingers[f].stage) {
            (Some(q), 1) => q.clone(),
            _ => start[f].clone(),
        })
        .collect();
    let ov = |cs: &[GraspContact]| {
        cs.iter()
            .map(|c| Overlay { p: c.p, n: c.n })
            .collect::<Vec<_>>()
    };
    let mut states = vec![
        ("start posture", start, Vec::new()),
        ("stage 1: force closure", stage1, ov(&r.stage1_contacts)),
    ];
    if r.stages.len() > 1 {
        states.push((
            "stage 2: improved grasp",
            r.final_joints.clone(),
            ov(&r.contacts),
        ));
    }
    let mut index = Vec::new();
    let mut n = 0;
    for (label, joints, overlays) in &states {
        let state = HandState {
            palm,
            joints: joints.clone(),
        };
        for v in 0..2 {
            let mut scene = grasp_scene(
                &s.hand,
                &meshes,
                &state,
                &s.scene.object.pose.matrix(),
                overlays,
                s.spec,
                s.mu,
                v,
                view.size,
            );
            scene.msaa = view.msaa;
            let name = format!("frame_{n:06}.png");
            writer.submit(frames.join(&name), scene)?;
            index.push(serde_json::json!({"file": name, "what": label, "view": v, "contacts": overlays.len()}));
            n += 1;
        }
    }
    Ok(index)
}

/// How a plot's subtitle names the contact model: `SFCE, 8 cone edges`
/// (and `, μ 0.5` when given).
pub fn cone_words(spec: grasplab::mechanics::ConeSpec, mu: Option<f64>) -> String {
    let mut s = format!("{}, {} cone edges", spec.model, spec.edges);
    if let Some(mu) = mu {
        s += &format!(", μ {mu}");
    }
    s
}

/// `DIR/wrench_stage1.png`, `DIR/wrench_stage2.png`: the grasp wrench
/// space of each stage (rendered), and `.svg` beside each (a plot with
/// axes, ticks, the largest ball and ε in the title).
fn wrench_pictures(
    s: &LoadedScene,
    r: &GraspResult,
    dir: &Path,
    writer: &FrameWriter,
    view: View,
) -> Result<()> {
    let mut lists = vec![(1, &r.stage1_contacts)];
    if r.stages.len() > 1 {
        lists.push((2, &r.contacts));
    }
    for ((stage, cs), st) in lists.into_iter().zip(&r.stages) {
        let ws = grasplab::synthesis::wrench_space(cs, s.spec, s.mu, r.torque_scale)?;
        let w: Vec<[f64; 6]> = ws
            .sets
            .iter()
            .flat_map(|s| s.wrenches.iter().copied())
            .collect();
        let mut scene = wrench_scene(&w, st.epsilon, view.size);
        scene.msaa = view.msaa;
        writer.submit(dir.join(format!("wrench_stage{stage}.png")), scene)?;
        let svg = grasplab::render::plots::wrench_svg(
            &w,
            st.epsilon,
            st.force_closure,
            &format!("stage {stage}, {}", cone_words(s.spec, Some(s.mu))),
            (1000, 520),
        )?;
        grasplab::error::write_file(
            &dir.join(format!("wrench_stage{stage}.svg")),
            svg.as_bytes(),
        )?;
    }
    Ok(())
}

/// Two-stage grasp synthesis (thesis Ch. 5) on a grasp scene; exit 1 when no
/// force-closure grasp is found.
#[derive(clap::Args)]
pub struct Args {
    /// Grasp scene (`.ron`, see docs/grasp.md).
    pub scene: PathBuf,
    /// Write the result JSON here (atomically).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also compute each stage's wrench-space volume (full hull; slower).
    #[arg(long)]
    pub volume: bool,
    /// Write the views (start posture, stage-1 and improved grasp, two viewpoints
    /// each, with contacts and friction cones) to DIR/frames/frame_NNNNNN.png.
    #[arg(long, value_name = "DIR")]
    pub frames: Option<PathBuf>,
    #[command(flatten)]
    pub view: super::FrameArgs,
}

/// Runs every experiment scene (the thesis's nine and the Ch. 7 block grasp)
/// and prints the table of Tables 5.3/5.5/5.7 beside the thesis's values.
#[derive(clap::Args)]
pub struct ExperimentsArgs {
    /// Folder of experiment scenes.
    #[arg(long, default_value = "scenes/experiments")]
    pub dir: PathBuf,
    /// Write `{"runs":[…]}` here (atomically).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also compute wrench-space volumes.
    #[arg(long)]
    pub volume: bool,
    /// Write each run's views and wrench-space pictures under DIR/<scene>/.
    #[arg(long, value_name = "DIR")]
    pub frames: Option<PathBuf>,
    #[command(flatten)]
    pub view: super::FrameArgs,
}

/// `simrun grasp`.
pub fn exec(a: Args) -> Result<u8> {
    run(
        &a.scene,
        a.json.as_deref(),
        a.volume,
        a.frames.as_deref().map(|d| (d, a.view.into())),
    )
}

/// `simrun experiments`.
pub fn exec_experiments(a: ExperimentsArgs) -> Result<u8> {
    experiments(
        &a.dir,
        a.json.as_deref(),
        a.volume,
        a.frames.as_deref().map(|d| (d, a.view.into())),
    )
}
