//! `simrun batch` with task-scene templates (every item filled into the
//! template, planned, validated and simulated; its verdict in the record;
//! objects set down on their lowest point; frames per item) and item ids that
//! follow the mesh files a URDF hand names.

mod common;

use common::{repo, simrun, simrun_ok as run_ok, write};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn items(dir: &Path) -> Vec<PathBuf> {
    common::files_in(&dir.join("items"))
}

/// A manifest over the pick-and-place template (a copy in `dir`, so tests
/// can edit it): the sphere and the rook × Rowdy and the Three Finger hand.
fn template_manifest(dir: &Path, template: &str) -> String {
    write(dir, "template.ron", template);
    write(
        dir,
        "scenes.ron",
        &format!(
            r#"(name: "scenes",
  objects: [(path: "{}"), (path: "{}")],
  hands: [(path: "{}", length_unit: 100.0), (path: "{}", length_unit: 100.0)],
  plan: (grasps: 5, attempts: 64),
  scene: Some((file: "template.ron", body: "object", rest_z: Some(12.0))))"#,
            repo("objects/sphere.stl"),
            repo("objects/rook.stl"),
            repo("hands/rowdy.ron"),
            repo("hands/three_finger.ron")
        ),
    )
}

#[test]
fn a_scene_template_runs_every_item_as_a_task_scene_and_records_its_verdict() {
    let d = common::fresh_dir("batch-template");
    let template = std::fs::read_to_string(repo("scenes/batch/pick_place_template.ron")).unwrap();
    let m = template_manifest(&d, &template);
    let out = d.join("out");
    let o = out.to_str().unwrap();
    run_ok(&["batch", "run", "--manifest", &m, "--out", o]);
    run_ok(&["batch", "merge", "--manifest", &m, "--out", o]);
    let recs: Vec<Value> = std::fs::read_to_string(out.join("records.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(recs.len(), 4);
    let mut verdicts = Vec::new();
    for r in &recs {
        assert_eq!(r["status"], "ok", "{r}");
        let sc = &r["scene"];
        // The record's verdict is the scene's own result.json, check by check.
        let res: Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(sc["result"].as_str().unwrap())).unwrap(),
        )
        .unwrap();
        assert_eq!(sc["passed"], res["passed"]);
        let checks = sc["checks"].as_array().unwrap();
        assert_eq!(checks.len(), res["checks"].as_array().unwrap().len());
        for c in checks {
            let rc = common::check(&res, c["name"].as_str().unwrap());
            assert_eq!(c["passed"], rc["passed"]);
            assert_eq!(c["value"], rc["value"]);
        }
        let all = checks.iter().all(|c| c["passed"] == true);
        assert_eq!(sc["passed"], all);
        // The scene grasped with one of the planner's ranked grasps (the
        // item's planning), the best one within 20° of straight down.
        let rank = sc["grasp_rank"].as_u64().unwrap() as usize;
        let g = &r["plan"]["grasps"][rank - 1];
        assert_eq!(sc["grasp_epsilon"], g["epsilon"], "{r}");
        let eps = res["grasp"]["grasp"]["epsilon"].as_f64().unwrap();
        assert_eq!(Some(eps), g["epsilon"].as_f64());
        for k in 0..3 {
            let a = res["grasp"]["grasp"]["palm_in_object"]["xyz"][k]
                .as_f64()
                .unwrap();
            let b = g["palm_in_object"]["xyz"][k].as_f64().unwrap();
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        assert!(r["plan"]["grasps_found"].as_u64().unwrap() >= rank as u64);
        verdicts.push(all);
    }
    // The verdict discriminates: some items hold, some do not.
    assert!(
        verdicts.contains(&true) && verdicts.contains(&false),
        "{verdicts:?}"
    );
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(
        csv.lines().next().unwrap().ends_with(",scene_pass_rate"),
        "{csv}"
    );
    for l in csv.lines().skip(1) {
        let rate: f64 = l.rsplit(',').next().unwrap().parse().unwrap();
        assert!(rate == 0.0 || rate == 1.0, "{l}");
    }
    // Editing the template gives new ids: the old results are stale.
    let m2 = template_manifest(
        &d,
        &template.replace("Wait(duration: 1.0)", "Wait(duration: 0.5)"),
    );
    let (code, stdout, err) = simrun(&["batch", "merge", "--manifest", &m2, "--out", o]);
    assert_eq!(code, 2, "{stdout}\n{err}");
    assert!(err.contains("different manifest"), "{err}");
    // A template without the named body is refused at load, naming the template.
    let m3 = template_manifest(&d, &template.replace("name: \"object\"", "name: \"thing\""));
    let (code, _, err) = simrun(&["batch", "run", "--manifest", &m3, "--out", o]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("template.ron") && err.contains("no body named \"object\""),
        "{err}"
    );
}

#[test]
fn a_template_sets_each_object_down_on_its_lowest_point() {
    use grasplab::scene::template::{fill, Fill};
    let text = std::fs::read_to_string(repo("scenes/batch/pick_place_template.ron")).unwrap();
    let spec: grasplab::scene::TaskScene = grasplab::error::parse_ron("t.ron", &text).unwrap();
    let rook = PathBuf::from(repo("objects/rook.stl"));
    let hand = PathBuf::from(repo("hands/rowdy.ron"));
    let plan = grasplab::synthesis::planner::PlanSettings::default();
    let f = |rest_z| Fill {
        object: &rook,
        scale: 2.0,
        hand: &hand,
        package_root: None,
        contact: None,
        plan: &plan,
        rest_z,
    };
    let s = fill(&spec, "t.ron", "object", &f(Some(12.0))).unwrap();
    let b = s.bodies.iter().find(|b| b.name == "object").unwrap();
    // The rook spans z ±5.25 (×2): its centre 10.5 above the pedestal top.
    assert!((b.pose.xyz[2] - 22.5).abs() < 0.01, "{:?}", b.pose);
    assert!(b.pose.xyz[0] == -20.0 && b.pose.xyz[1].abs() < 1e-9);
    let t = b.target.unwrap();
    assert!((t.xyz[2] - 22.5).abs() < 0.01 && t.xyz[0] == 20.0, "{t:?}");
    assert_eq!(s.hand.as_ref().unwrap().file, hand.display().to_string());
    let grasplab::scene::task::Action::Synthesize { palm, planner, .. } = &s.tasks[0] else {
        panic!("the first task synthesizes");
    };
    assert!(palm.is_none() && planner.as_deref() == Some(&plan));
    // Without rest_z the mesh's origin stays at the body's pose.
    let s = fill(&spec, "t.ron", "object", &f(None)).unwrap();
    let b = s.bodies.iter().find(|b| b.name == "object").unwrap();
    assert_eq!(b.pose.xyz, [-20.0, 0.0, 16.0]);
}

#[test]
fn item_ids_follow_the_mesh_files_a_urdf_hand_names() {
    let d = common::fresh_dir("batch-meshes");
    let copy = |to: &Path| {
        std::fs::create_dir_all(to.join("meshes")).unwrap();
        for f in ["robot16.urdf", "meshes/palm.stl"] {
            std::fs::copy(repo(&format!("hands/robot16/{f}")), to.join(f)).unwrap();
        }
        std::fs::copy(repo("objects/sphere.stl"), to.join("sphere.stl")).unwrap();
        write(
            to,
            "m.ron",
            r#"(objects: [(path: "sphere.stl", scale: 0.01)],
  hands: [(path: "robot16.urdf", package_root: ".", length_unit: 1.0)])"#,
        )
    };
    let ids = |m: &str| -> Vec<String> {
        grasplab::batch::Batch::load(Path::new(m))
            .unwrap()
            .items
            .iter()
            .map(|i| i.id.clone())
            .collect()
    };
    let (a, b) = (d.join("a"), d.join("b"));
    let (ma, mb) = (copy(&a), copy(&b));
    let hand = grasplab::model::hand::Hand::load(&a.join("robot16.urdf"), Some(&a)).unwrap();
    assert_eq!(
        hand.sources,
        vec![a.join("meshes/palm.stl")],
        "{:?}",
        hand.sources
    );
    // The same content in another folder: the same ids.
    assert_eq!(ids(&ma), ids(&mb));
    // One float of the palm mesh changed (still a valid STL): new ids.
    let stl = b.join("meshes/palm.stl");
    let mut bytes = std::fs::read(&stl).unwrap();
    bytes[84 + 12] ^= 1; // lowest mantissa byte of the first vertex's x
    std::fs::write(&stl, &bytes).unwrap();
    grasplab::model::hand::Hand::load(&b.join("robot16.urdf"), Some(&b)).unwrap();
    assert_ne!(ids(&ma), ids(&mb));
}

#[test]
fn a_template_with_frames_writes_each_items_frames_beside_its_result() {
    let d = common::fresh_dir("batch-template-frames");
    let template = std::fs::read_to_string(repo("scenes/batch/pick_place_template.ron"))
        .unwrap()
        .replace(
            "frames: (fps: 30.0, size: (640, 480))",
            "frames: (fps: 1.0, size: (64, 48))",
        );
    write(&d, "template.ron", &template);
    let m = write(
        &d,
        "m.ron",
        &format!(
            r#"(objects: [(path: "{}")], hands: [(path: "{}", length_unit: 100.0)],
  plan: (grasps: 2, attempts: 32),
  scene: Some((file: "template.ron", body: "object", rest_z: Some(12.0), frames: true)))"#,
            repo("objects/sphere.stl"),
            repo("hands/rowdy.ron")
        ),
    );
    let out = d.join("out");
    run_ok(&[
        "batch",
        "run",
        "--manifest",
        &m,
        "--out",
        out.to_str().unwrap(),
    ]);
    let items = items(&out);
    assert_eq!(items.len(), 1);
    let rec: Value = serde_json::from_str(&std::fs::read_to_string(&items[0]).unwrap()).unwrap();
    let res_path = out.join(rec["scene"]["result"].as_str().unwrap());
    let res: Value = serde_json::from_str(&std::fs::read_to_string(&res_path).unwrap()).unwrap();
    let frames = std::fs::read_dir(res_path.parent().unwrap().join("frames"))
        .unwrap()
        .count() as u64;
    // One frame per simulated second (120 steps) plus the first, as result.json counts them.
    assert!(frames >= 2, "{frames}");
    assert_eq!(Some(frames), res["frames"].as_u64());
    assert_eq!(frames, res["steps"].as_u64().unwrap() / 120 + 1);
}

/// The palm's rotation's third column (its z axis) from an xyzw quaternion.
fn z_axis(q: &[f64]) -> [f64; 3] {
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    [
        2.0 * (x * z + w * y),
        2.0 * (y * z - w * x),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

#[test]
fn an_automatic_grasp_is_approached_along_its_normal() {
    use grasplab::scene::template::{fill, Fill};
    // The example batch's Rowdy × sphere item, run on its own with states.
    let d = common::fresh_dir("batch-pregrasp");
    let text = std::fs::read_to_string(repo("scenes/batch/pick_place_template.ron")).unwrap();
    let spec: grasplab::scene::TaskScene = grasplab::error::parse_ron("t.ron", &text).unwrap();
    let object = PathBuf::from(repo("objects/sphere.stl"));
    let hand = PathBuf::from(repo("hands/rowdy.ron"));
    let plan = grasplab::synthesis::planner::PlanSettings {
        grasps: 5,
        attempts: 64,
        ..Default::default()
    };
    let item = Fill {
        object: &object,
        scale: 1.0,
        hand: &hand,
        package_root: None,
        contact: None,
        plan: &plan,
        rest_z: Some(12.0),
    };
    let s = fill(&spec, "t.ron", "object", &item).unwrap();
    let scene = write(&d, "scene.ron", &ron::ser::to_string(&s).unwrap());
    let states = d.join("s.jsonl");
    let out = d.join("out");
    let (code, o, e) = simrun(&[
        "run",
        &scene,
        "--no-render",
        "--out",
        out.to_str().unwrap(),
        "--states",
        states.to_str().unwrap(),
        "--states-every",
        "1",
    ]);
    assert!(code == 0 || code == 1, "{o}\n{e}");
    let lines: Vec<Value> = std::fs::read_to_string(&states)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let obj = lines[0]["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .position(|b| b == "object")
        .unwrap();
    let v3 = |v: &Value| -> [f64; 3] { [0, 1, 2].map(|k| v[k].as_f64().unwrap()) };
    let samples = &lines[1..];
    let palm: Vec<[f64; 3]> = samples.iter().map(|s| v3(&s["palm_position"])).collect();
    // The grasp pose: where the palm first stands still after it has moved.
    let mut moved = false;
    let mut g = None;
    for k in 0..palm.len() - 1 {
        let step: f64 = (0..3).map(|i| (palm[k + 1][i] - palm[k][i]).powi(2)).sum();
        if step > 1e-18 {
            moved = true;
        } else if moved {
            g = Some(k);
            break;
        }
    }
    let g = g.expect("the palm reaches the grasp");
    let q: Vec<f64> = samples[g]["palm_quaternion"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // Rowdy approaches along its palm's +z: backing off is along −z.
    let back = z_axis(&q).map(|v| -v);
    let tilt = back[2].acos().to_degrees();
    assert!(
        tilt > 2.0,
        "the grasp must be tilted for this test: {tilt}°"
    );
    // The last, slow leg (clearance 5): every palm position within it lies on
    // the line through the grasp along the back-off direction — the
    // pre-grasp is backed off along the normal, not straight up (straight
    // up, the leg's start would lie 5 · sin(tilt) off that line).
    let mut checked = 0;
    for k in (0..g).rev() {
        let dv: [f64; 3] = [0, 1, 2].map(|i| palm[k][i] - palm[g][i]);
        let n = dv.iter().map(|v| v * v).sum::<f64>().sqrt();
        if n > 4.99 {
            break;
        }
        let along: f64 = (0..3).map(|i| dv[i] * back[i]).sum();
        let perp = (n * n - along * along).max(0.0).sqrt();
        // Within 0.1° of the line (straight up it would be `tilt` off it).
        assert!(
            perp < 2e-3 * n + 1e-6,
            "{perp} off the line at {n} from the grasp (tilt {tilt}°)"
        );
        checked += 1;
    }
    assert!(checked > 100, "{checked} samples in the last leg");
    // The open hand comes in without touching the sphere before that leg.
    let first_touch = samples
        .iter()
        .position(|s| {
            s["contacts"]
                .as_array()
                .unwrap()
                .iter()
                .any(|c| c[1].as_u64() == Some(obj as u64))
        })
        .unwrap_or(samples.len());
    assert!(first_touch > g - checked, "touched at sample {first_touch}");
}
