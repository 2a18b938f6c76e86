//! Library side of the `simrun` subcommands (the binary only parses arguments).

use crate::mechanics::json::{parse_quality_request, quality_json};
use crate::mechanics::{evaluate, QualityOptions, WrenchSpace};
use std::io::Read;
use std::path::Path;

/// An error for the command line: one line, naming the file and the place.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CliError(pub String);

fn read_input(file: &Path) -> Result<(String, String), CliError> {
    if file.as_os_str() == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .map_err(|e| CliError(format!("<stdin>: cannot read: {e}")))?;
        Ok(("<stdin>".into(), s))
    } else {
        let name = file.display().to_string();
        let bytes =
            std::fs::read(file).map_err(|e| CliError(format!("{name}: cannot read: {e}")))?;
        let s = String::from_utf8(bytes).map_err(|e| {
            CliError(format!(
                "{name}: not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ))
        })?;
        Ok((name, s))
    }
}

/// `simrun quality FILE|-`: prints the quality JSON; returns the exit code.
pub fn quality(file: &Path, no_volume: bool, pretty: bool) -> Result<u8, CliError> {
    let (name, text) = read_input(file)?;
    let req = parse_quality_request(&text).map_err(|e| CliError(format!("{name}: {e}")))?;
    for k in &req.unknown_keys {
        eprintln!("simrun: warning: {name}: unknown key {k:?} ignored");
    }
    let ws = WrenchSpace::new(&req.contacts, req.spec, req.center, req.torque_scale, None)
        .map_err(|(i, e)| CliError(format!("{name}: contacts[{i}]: {e}")))?;
    let opts = QualityOptions {
        volume: req.volume && !no_volume,
        ..Default::default()
    };
    let q = evaluate(&ws, opts).map_err(|e| CliError(format!("{name}: {e}")))?;
    let v = quality_json(&req, &q);
    let out = if pretty {
        serde_json::to_string_pretty(&v)
    } else {
        serde_json::to_string(&v)
    }
    .map_err(|e| CliError(format!("cannot encode result: {e}")))?;
    println!("{out}");
    Ok(0)
}

/// `simrun mesh FILE [--json]`.
pub fn mesh(file: &Path, json: bool) -> Result<u8, CliError> {
    let m = crate::model::TriMesh::load(file, 1.0).map_err(|e| CliError(e.to_string()))?;
    let (lo, hi) = m.bbox();
    let closed = m.is_closed();
    let degenerate = m.degenerate_count();
    if !closed {
        eprintln!(
            "simrun: warning: {}: mesh is not closed: inside/outside tests are unreliable",
            file.display()
        );
    }
    if json {
        let v = serde_json::json!({
            "triangles": m.triangles.len(),
            "vertices": m.vertices.len(),
            "bbox": {"min": lo, "max": hi},
            "closed": closed,
            "degenerate": degenerate,
            "volume": m.signed_volume(),
        });
        println!("{v}");
    } else {
        println!(
            "{}: {} triangles, {} vertices, bbox {:?} .. {:?}, closed {closed}, degenerate {degenerate}",
            file.display(),
            m.triangles.len(),
            m.vertices.len(),
            lo,
            hi
        );
    }
    Ok(0)
}

/// `simrun generate-objects DIR`: the thesis objects (see [`crate::model::generate`]).
pub fn generate_objects(dir: &Path) -> Result<u8, CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError(format!("{}: {e}", dir.display())))?;
    for (name, m) in crate::model::generate::objects() {
        let p = dir.join(name);
        m.write_stl(&p)
            .map_err(|e| CliError(format!("{}: {e}", p.display())))?;
        println!("{}: {} triangles", p.display(), m.triangles.len());
    }
    Ok(0)
}

/// `simrun generate-hands DIR`: the thesis hands as RON hand files.
pub fn generate_hands(dir: &Path) -> Result<u8, CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError(format!("{}: {e}", dir.display())))?;
    for (name, h) in crate::model::generate::hands() {
        let p = dir.join(name);
        crate::util::write_atomic(&p, h.to_ron().as_bytes())
            .map_err(|e| CliError(format!("{}: {e}", p.display())))?;
        println!("{}", p.display());
    }
    Ok(0)
}

fn parse_floats(s: &str, what: &str) -> Result<Vec<f64>, CliError> {
    s.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| CliError(format!("{what}: {t:?} is not a finite number")))
        })
        .collect()
}

/// `simrun hand FILE [--joints finger=v1,v2,..]... [--palm x,y,z,r,p,y] [--json]`.
///
/// Joints not given are 0 clamped into their limits; given values outside the
/// limits are an error. JSON: one world frame per joint (DH row), 4×4 row-major.
pub fn hand(
    file: &Path,
    joints: &[String],
    palm: Option<&str>,
    package_root: Option<&Path>,
    json: bool,
) -> Result<u8, CliError> {
    use crate::model::hand::{palm_pose, Hand};
    let h = Hand::load(file, package_root).map_err(|e| CliError(e.to_string()))?;
    for w in &h.warnings {
        eprintln!("simrun: warning: {w}");
    }
    let pose = match palm {
        Some(s) => {
            let v = parse_floats(s, "--palm")?;
            let v: [f64; 6] = v
                .try_into()
                .map_err(|_| CliError("--palm: expected 6 numbers x,y,z,roll,pitch,yaw".into()))?;
            palm_pose(v)
        }
        None => crate::model::kinematics::IDENTITY,
    };
    let mut state = h.rest_state(pose);
    for spec in joints {
        let (name, vals) = spec
            .split_once('=')
            .ok_or_else(|| CliError(format!("--joints {spec:?}: expected finger=v1,v2,..")))?;
        let fi = h.finger(name).ok_or_else(|| {
            let names: Vec<&str> = h.fingers.iter().map(|f| f.name.as_str()).collect();
            CliError(format!(
                "--joints: no finger named {name:?} (fingers: {names:?})"
            ))
        })?;
        let v = parse_floats(vals, &format!("--joints {name}"))?;
        let f = &h.fingers[fi];
        if v.len() != f.dof() {
            return Err(CliError(format!(
                "--joints {name}: {} values given, the finger has {} actuated joints",
                v.len(),
                f.dof()
            )));
        }
        for (k, (x, l)) in v.iter().zip(f.limits()).enumerate() {
            if *x < l.0 - 1e-12 || *x > l.1 + 1e-12 {
                return Err(CliError(format!(
                    "--joints {name}: value {k} = {x} is outside the limits ({}, {})",
                    l.0, l.1
                )));
            }
        }
        state.joints[fi] = v;
    }
    // Joints coupled to another finger's (URDF <mimic>) follow their leader.
    h.apply_couplings(&mut state);
    let frames = h.frames(&state);
    if json {
        let fingers: Vec<serde_json::Value> = h
            .fingers
            .iter()
            .zip(&frames)
            .zip(&state.joints)
            .map(|((f, fr), q)| {
                serde_json::json!({
                    "name": f.name,
                    "dof": f.dof(),
                    "joints": q,
                    "links": fr.iter().zip(&f.joint_names).map(|(m, n)| serde_json::json!({"joint": n, "frame": m})).collect::<Vec<_>>(),
                })
            })
            .collect();
        let v = serde_json::json!({
            "name": h.name,
            "dof": h.dof(),
            "triangles": h.triangle_count(),
            "palm": pose,
            "search_order": h.search_order.iter().map(|&i| h.fingers[i].name.clone()).collect::<Vec<_>>(),
            "fingers": fingers,
        });
        println!("{v}");
    } else {
        println!(
            "{}: hand {:?}, {} fingers, {} DOF, {} triangles",
            file.display(),
            h.name,
            h.fingers.len(),
            h.dof(),
            h.triangle_count()
        );
        for (f, fr) in h.fingers.iter().zip(&frames) {
            let tip = fr
                .last()
                .map(|m| [m[0][3], m[1][3], m[2][3]])
                .unwrap_or_default();
            println!(
                "  {}: {} joints ({} actuated), tip at ({:.4}, {:.4}, {:.4})",
                f.name,
                f.chain.joints.len(),
                f.dof(),
                tip[0],
                tip[1],
                tip[2]
            );
        }
    }
    Ok(0)
}

fn write_json(out: &Path, v: &serde_json::Value) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(v)
        .map_err(|e| CliError(format!("cannot encode result: {e}")))?;
    crate::util::write_atomic(out, format!("{text}\n").as_bytes())
        .map_err(|e| CliError(format!("{}: cannot write: {e}", out.display())))
}

fn stage_line(st: &crate::synthesis::StageReport) -> String {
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

/// `simrun grasp SCENE.ron [--json OUT]`: exit 0 with a force-closure grasp, 1 without.
pub fn grasp(scene: &Path, json: Option<&Path>, volume: bool) -> Result<u8, CliError> {
    use crate::synthesis::scene::LoadedScene;
    let s = LoadedScene::load(scene).map_err(|e| CliError(e.to_string()))?;
    let r = s
        .run(volume)
        .map_err(|e| CliError(format!("{}: {e}", scene.display())))?;
    for st in &r.stages {
        println!("{}", stage_line(st));
    }
    for (f, o) in s.hand.fingers.iter().zip(&r.fingers) {
        match &o.joints {
            Some(q) => println!(
                "  {}: {:?}",
                f.name,
                q.iter()
                    .map(|v| (v * 1e4).round() / 1e4)
                    .collect::<Vec<_>>()
            ),
            None if o.stage > 0 => println!("  {}: not used ({})", f.name, o.note),
            None => println!("  {}: not searched", f.name),
        }
    }
    if let Some(out) = json {
        write_json(out, &s.result_json(&r))?;
    }
    if let Some(why) = &r.failure {
        eprintln!("simrun: {}: {why}", scene.display());
        return Ok(1);
    }
    Ok(0)
}

/// The experiment scenes in `dir`, sorted by file name.
pub fn experiment_scenes(dir: &Path) -> Result<Vec<std::path::PathBuf>, CliError> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| CliError(format!("{}: {e}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(CliError(format!("{}: no .ron scenes", dir.display())));
    }
    Ok(v)
}

/// `simrun experiments [--dir DIR] [--json OUT]`: every experiment scene, with a
/// table in the thesis's form beside the thesis's values. Exit 1 if any run
/// finds no force-closure grasp.
pub fn experiments(
    dir: &Path,
    json: Option<&Path>,
    volume: bool,
    frames: Option<(&Path, Option<&str>, &str, bool)>,
) -> Result<u8, CliError> {
    use crate::synthesis::scene::LoadedScene;
    let writer = match frames {
        Some((_, backend, _, _)) => Some(open_writer(backend)?),
        None => None,
    };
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
    for p in experiment_scenes(dir)? {
        let s = LoadedScene::load(&p).map_err(|e| CliError(e.to_string()))?;
        let r = s
            .run(volume)
            .map_err(|e| CliError(format!("{}: {e}", p.display())))?;
        let order: Vec<String> = s.order.iter().map(|&i| (i + 1).to_string()).collect();
        let obj = Path::new(&s.scene.object.file)
            .file_stem()
            .map(|x| x.to_string_lossy().into_owned())
            .unwrap_or_default();
        for (k, st) in r.stages.iter().enumerate() {
            let th = s.scene.thesis.map(|t| if k == 0 { t.0 } else { t.1 });
            println!(
                "{:<24} {:<10} {:>7} {:<26} {:<17} {:>9.4} {:>9.3} {:>8} | {:>8} {:>8} {:>7}",
                if k == 0 { s.scene.name.as_str() } else { "" },
                if k == 0 { obj.as_str() } else { "" },
                if k == 0 {
                    s.object.triangles.len().to_string()
                } else {
                    String::new()
                },
                if k == 0 {
                    format!("[{}]", order.join(" "))
                } else {
                    String::new()
                },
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
        let mut v = s.result_json(&r);
        v["name"] = serde_json::json!(s.scene.name);
        if let (Some(w), Some((root, _, size, msaa))) = (&writer, frames) {
            let stem = p
                .file_stem()
                .map(|x| x.to_string_lossy().into_owned())
                .unwrap_or_default();
            let sub = root.join(stem);
            let size = parse_size(size)?;
            let index = grasp_frames(&s, &r, &sub, w, size, msaa)?;
            wrench_pictures(&s, &r, &sub, w, size, msaa)?;
            write_json(
                &sub.join("frames/index.json"),
                &serde_json::json!({ "frames": index }),
            )?;
            v["frames"] = serde_json::json!(sub.join("frames").display().to_string());
        }
        runs.push(v);
    }
    if let Some(w) = writer {
        let n = w.finish().map_err(|e| CliError(e.to_string()))?;
        println!(
            "{n} images written under {}",
            frames
                .map(|f| f.0.display().to_string())
                .unwrap_or_default()
        );
    }
    if let Some(out) = json {
        write_json(out, &serde_json::json!({ "runs": runs }))?;
    }
    Ok(if failed > 0 { 1 } else { 0 })
}

/// `simrun generate-scenes DIR`: the experiment scenes (touching palm poses computed
/// from the hands and objects under the current folder).
pub fn generate_scenes(dir: &Path) -> Result<u8, CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError(format!("{}: {e}", dir.display())))?;
    for (name, s) in crate::synthesis::experiments::scenes(Path::new(".")).map_err(CliError)? {
        let p = dir.join(name);
        crate::util::write_atomic(&p, crate::synthesis::experiments::to_ron(&s).as_bytes())
            .map_err(|e| CliError(format!("{}: {e}", p.display())))?;
        println!("{}", p.display());
    }
    Ok(0)
}

/// The frames of a synthesis result: start posture, the stage-1 grasp and the
/// improved grasp, each from two viewpoints, with contact overlays.
/// Returns the frame descriptions written to `DIR/frames/index.json`.
pub fn grasp_frames(
    s: &crate::synthesis::scene::LoadedScene,
    r: &crate::synthesis::GraspResult,
    dir: &Path,
    writer: &crate::render::frames::FrameWriter,
    size: (u32, u32),
    msaa: bool,
) -> Result<Vec<serde_json::Value>, CliError> {
    use crate::render::grasp::{grasp_scene, GraspMeshes, Overlay};
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).map_err(|e| CliError(format!("{}: {e}", frames.display())))?;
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
    let ov = |cs: &[crate::synthesis::GraspContact]| {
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
        let state = crate::model::HandState {
            palm,
            joints: joints.clone(),
        };
        for view in 0..2 {
            let mut scene = grasp_scene(
                &s.hand,
                &meshes,
                &state,
                &s.scene.object.pose.matrix(),
                overlays,
                s.spec,
                s.mu,
                view,
                size,
            );
            scene.msaa = msaa;
            let name = format!("frame_{n:06}.png");
            writer
                .submit(frames.join(&name), scene)
                .map_err(|e| CliError(e.to_string()))?;
            index.push(serde_json::json!({"file": name, "what": label, "view": view, "contacts": overlays.len()}));
            n += 1;
        }
    }
    Ok(index)
}

/// `DIR/wrench_stage1.png`, `DIR/wrench_stage2.png`: the grasp wrench space of each stage.
pub fn wrench_pictures(
    s: &crate::synthesis::scene::LoadedScene,
    r: &crate::synthesis::GraspResult,
    dir: &Path,
    writer: &crate::render::frames::FrameWriter,
    size: (u32, u32),
    msaa: bool,
) -> Result<(), CliError> {
    let mut lists = vec![(1, &r.stage1_contacts)];
    if r.stages.len() > 1 {
        lists.push((2, &r.contacts));
    }
    for ((stage, cs), st) in lists.into_iter().zip(&r.stages) {
        let text = crate::synthesis::contacts_json(cs, s.spec, s.mu, r.torque_scale).to_string();
        let req = crate::mechanics::json::parse_quality_request(&text)
            .map_err(|e| CliError(e.to_string()))?;
        let ws = crate::mechanics::WrenchSpace::new(
            &req.contacts,
            req.spec,
            req.center,
            req.torque_scale,
            None,
        )
        .map_err(|(i, e)| CliError(format!("contact {i}: {e}")))?;
        let w: Vec<[f64; 6]> = ws
            .sets
            .iter()
            .flat_map(|s| s.wrenches.iter().copied())
            .collect();
        let mut scene = crate::render::grasp::wrench_scene(&w, st.epsilon, size);
        scene.msaa = msaa;
        writer
            .submit(dir.join(format!("wrench_stage{stage}.png")), scene)
            .map_err(|e| CliError(e.to_string()))?;
    }
    Ok(())
}

fn parse_size(s: &str) -> Result<(u32, u32), CliError> {
    let (w, h) = s
        .split_once('x')
        .ok_or_else(|| CliError(format!("--size {s:?}: expected WIDTHxHEIGHT")))?;
    let p = |v: &str| {
        v.parse::<u32>()
            .ok()
            .filter(|x| (16..=8192).contains(x))
            .ok_or_else(|| CliError(format!("--size {s:?}: sides must be 16..=8192 pixels")))
    };
    Ok((p(w)?, p(h)?))
}

/// Opens the frame writer, logging the adapter.
pub fn open_writer(backend: Option<&str>) -> Result<crate::render::frames::FrameWriter, CliError> {
    let b = crate::render::Backend::from_env(backend).map_err(|e| CliError(e.to_string()))?;
    let w = crate::render::frames::FrameWriter::new(b, 4).map_err(|e| CliError(e.to_string()))?;
    eprintln!("simrun: rendering with {}", w.adapter_info);
    Ok(w)
}

/// `simrun grasp SCENE --frames DIR`: run, then write the thesis's views.
pub fn grasp_with_frames(
    scene: &Path,
    json: Option<&Path>,
    volume: bool,
    frames: &Path,
    backend: Option<&str>,
    size: &str,
    msaa: bool,
) -> Result<u8, CliError> {
    use crate::synthesis::scene::LoadedScene;
    let size = parse_size(size)?;
    let writer = open_writer(backend)?;
    let s = LoadedScene::load(scene).map_err(|e| CliError(e.to_string()))?;
    let r = s
        .run(volume)
        .map_err(|e| CliError(format!("{}: {e}", scene.display())))?;
    for st in &r.stages {
        println!("{}", stage_line(st));
    }
    if let Some(out) = json {
        write_json(out, &s.result_json(&r))?;
    }
    let index = grasp_frames(&s, &r, frames, &writer, size, msaa)?;
    wrench_pictures(&s, &r, frames, &writer, size, msaa)?;
    let n = writer.finish().map_err(|e| CliError(e.to_string()))?;
    write_json(
        &frames.join("frames/index.json"),
        &serde_json::json!({"frames": index}),
    )?;
    println!(
        "{n} images in {} (frames/ and the wrench-space pictures)",
        frames.display()
    );
    if let Some(why) = &r.failure {
        eprintln!("simrun: {}: {why}", scene.display());
        return Ok(1);
    }
    Ok(0)
}

/// `simrun diff A.png B.png [--out DIFF.png]`: 0 within tolerance, 1 not, 2 unreadable/mismatched.
pub fn diff(
    a: &Path,
    b: &Path,
    out: Option<&Path>,
    tol: crate::render::diff::Tolerance,
) -> Result<u8, CliError> {
    use crate::render::Image;
    let ia = Image::load(a).map_err(CliError)?;
    let ib = Image::load(b).map_err(CliError)?;
    let r = crate::render::diff::diff(&ia, &ib, tol)
        .map_err(|e| CliError(format!("{} vs {}: {e}", a.display(), b.display())))?;
    if let Some(o) = out {
        r.image.save(o).map_err(|e| CliError(e.to_string()))?;
    }
    println!(
        "{}",
        serde_json::json!({
            "differing_pixels": r.differing,
            "fraction": r.fraction,
            "max_delta": r.max_delta,
            "threshold": tol.threshold,
            "max_pixels": tol.max_pixels,
            "within_tolerance": r.within,
        })
    );
    Ok(if r.within { 0 } else { 1 })
}

/// The golden scenes (`tests/golden/`): a hand and an object at fixed joint
/// values, and a grasp with overlays, 320×240.
pub fn golden_scenes() -> Result<Vec<(&'static str, crate::render::frames::OwnedScene)>, CliError> {
    use crate::model::hand::Hand;
    use crate::render::grasp::{grasp_scene, GraspMeshes, Overlay};
    let hand =
        Hand::load(Path::new("hands/rowdy.ron"), None).map_err(|e| CliError(e.to_string()))?;
    let sphere = crate::model::TriMesh::load(Path::new("objects/sphere.stl"), 1.0)
        .map_err(|e| CliError(e.to_string()))?;
    let meshes = GraspMeshes::new(&hand, &sphere);
    let mut state = hand.rest_state(crate::model::kinematics::IDENTITY);
    state.joints[3] = vec![0.0, 0.6, 0.5, 0.4];
    state.joints[1] = vec![0.2, 0.3, 0.3, 0.3];
    let obj = crate::model::kinematics::translation(0.0, 0.0, 4.0);
    let spec = crate::mechanics::ConeSpec::pf(8);
    let plain = grasp_scene(&hand, &meshes, &state, &obj, &[], spec, 0.5, 0, (320, 240));
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let overlays = [
        Overlay {
            p: [0.0, 0.0, -4.0],
            n: [0.0, 0.0, 1.0],
        },
        Overlay {
            p: [0.0, -4.0, 0.0],
            n: [0.0, 1.0, 0.0],
        },
        Overlay {
            p: [0.0, 4.0 * h, 4.0 * h],
            n: [0.0, -h, -h],
        },
    ];
    let grasp = grasp_scene(
        &hand,
        &meshes,
        &state,
        &obj,
        &overlays,
        spec,
        0.5,
        1,
        (320, 240),
    );
    Ok(vec![
        ("rowdy_sphere.png", plain),
        ("rowdy_sphere_contacts.png", grasp),
    ])
}

/// `simrun golden DIR`: renders the golden scenes into DIR (deliberate refresh only).
pub fn golden(dir: &Path, backend: Option<&str>) -> Result<u8, CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError(format!("{}: {e}", dir.display())))?;
    let writer = open_writer(backend)?;
    for (name, s) in golden_scenes()? {
        writer
            .submit(dir.join(name), s)
            .map_err(|e| CliError(e.to_string()))?;
        println!("{}", dir.join(name).display());
    }
    writer.finish().map_err(|e| CliError(e.to_string()))?;
    Ok(0)
}

/// `simrun run SCENE.ron [--out DIR]` (also `simrun SCENE.ron`): exit 0 when every check passes, 1 when not.
pub fn run_scene(
    scene: &Path,
    out: Option<&Path>,
    no_render: bool,
    fps: Option<f64>,
    size: Option<&str>,
    backend: Option<&str>,
    quiet: bool,
) -> Result<u8, CliError> {
    let name = crate::scene::load(scene).map_err(CliError)?.0.name;
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(&name));
    let opts = crate::scene::RunOptions {
        out: out.clone(),
        no_render,
        fps,
        size: size.map(parse_size).transpose()?,
        backend: backend.map(str::to_string),
        quiet,
    };
    let passed = crate::scene::run(scene, &opts).map_err(CliError)?;
    println!(
        "{}: {} — {}",
        scene.display(),
        if passed { "passed" } else { "FAILED" },
        out.join("result.json").display()
    );
    Ok(if passed { 0 } else { 1 })
}
