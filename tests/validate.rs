//! `simrun validate`: the six-direction disturbance test. Controls: μ = 0
//! fails a fingertip grasp that μ = 0.5 holds, moving the object in every
//! direction; a
//! two-finger point pinch (no torsional friction) fails the pushes that turn
//! the object about its contact axis while flat pads hold them; penetration of
//! a grasp planted 1 mm inside is reported; bad grasps are per-grasp errors
//! and bad files exit 2; results do not depend on the thread count. The
//! actuated drive holds a grasp at the hand's rated effort and drops it at
//! 1 % of it, its servos never pushing harder than their limit, and its
//! articulation places every link where forward kinematics does.

mod common;

use common::{simrun, write};
use grasplab::model::kinematics::Mat4;
use grasplab::validate::auc;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    common::fresh_dir(&format!("val-{name}"))
}

/// The controls' 4 × 2 × 2 box (cm) as `dir/box.stl`; its path.
fn box_stl(dir: &Path) -> String {
    let f = dir.join("box.stl");
    grasplab::model::TriMesh::cuboid(4.0, 2.0, 2.0)
        .write_stl(&f)
        .unwrap();
    f.display().to_string()
}

fn validate(args: &[&str], out: &Path) -> Value {
    let mut a = vec!["validate"];
    a.extend_from_slice(args);
    let o = out.display().to_string();
    a.extend_from_slice(&["--json", &o]);
    let (code, stdout, stderr) = simrun(&a);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

/// A parallel gripper (cm): two fingers sliding towards each other along y
/// from ±5, with sphere tips (point contacts) or flat pads.
fn gripper(tip: &str) -> String {
    gripper_rated(tip, "")
}

/// [`gripper`] with `effort` text in each joint (e.g. `"effort: 1.0,"`).
fn gripper_rated(tip: &str, effort: &str) -> String {
    let finger = |name: &str, y: f64, roll: f64| {
        format!(
            r#"(name: "{name}", base: (xyz: (0.0, {y:?}, 1.0), rpy: ({roll:?}, 0.0, 0.0)),
      joints: [(a: 0.0, alpha: 0.0, kind: Prismatic, limits: (0.0, 6.0), profile: (start: 0.0, end: 5.0, steps: 8),
                {effort} geometry: [{tip}])])"#
        )
    };
    format!(
        r#"(name: "gripper", palm: [(shape: Box(size: (4.0, 12.0, 1.0)), pose: (xyz: (0.0, 0.0, -0.5)))],
  fingers: [{}, {}])"#,
        finger("left", 5.0, std::f64::consts::FRAC_PI_2),
        finger("right", -5.0, -std::f64::consts::FRAC_PI_2)
    )
}

const SPHERE_TIP: &str = "(shape: Sphere(radius: 0.5, segments: 16))";
/// A 1.6 × 1.6 pad, 0.5 thick, its face 0.5 ahead of the joint frame.
const PAD_TIP: &str = "(shape: Box(size: (1.6, 1.6, 0.5)), pose: (xyz: (0.0, 0.0, 0.25)))";

/// A 4 × 2 × 2 box (cm) pinched across y, 1.5 off its centre along x, the
/// tips touching its faces at q = 3.5 (+ `extra`), the palm 0.2 below it.
fn pinch_grasp(extra: f64) -> String {
    format!(
        "{{\"palm_in_object\":{{\"xyz\":[1.5,0.0,-1.2],\"rpy\":[0.0,0.0,0.0]}},\"joints\":{{\"left\":[{q}],\"right\":[{q}]}}}}\n",
        q = 3.5 + extra
    )
}

const CM: &str = "(length_unit: 100.0, mu: 0.5)";

#[test]
fn a_point_pinch_fails_the_pushes_that_turn_it_about_its_contact_axis() {
    let d = tmp("pinch");
    let boxm = box_stl(&d);
    let b = boxm.as_str();
    let proto = write(&d, "cm.ron", CM);
    let grasps = write(&d, "g.jsonl", &pinch_grasp(0.0));
    let run = |tip: &str, name: &str| {
        let h = write(&d, &format!("{name}.ron"), &gripper(tip));
        validate(
            &[
                "--hand",
                &h,
                "--object",
                b,
                "--grasps",
                &grasps,
                "--protocol",
                &proto,
            ],
            &d.join(format!("{name}.json")),
        )
    };
    let points = run(SPHERE_TIP, "points");
    let g = &points["grasps"][0];
    assert_eq!(g["error"], Value::Null, "{g}");
    // Two point contacts: no torsional friction, not force closure (ε 0).
    assert_eq!(g["epsilon"].as_f64().unwrap(), 0.0, "{g}");
    let tests = g["tests"].as_array().unwrap();
    let by_dir = |dir: [f64; 3]| {
        tests
            .iter()
            .find(|t| (0..3).all(|k| t["direction"][k].as_f64().unwrap() == dir[k]))
            .unwrap()
    };
    // Pushed along +z the box (its centre 1.5 from the contact axis) swings
    // about that axis: nothing resists the turn (along −z the palm stops it).
    let t = by_dir([0.0, 0.0, 1.0]);
    assert_eq!(t["success"], false, "{t}");
    assert!(t["rotation_deg"].as_f64().unwrap() > 15.0, "{t}");
    assert_eq!(g["success"], false);
    // Flat pads (a contact patch each, faces as far ahead as the spheres')
    // resist the turn: every direction holds.
    let pads = run(PAD_TIP, "pads");
    let g = &pads["grasps"][0];
    assert_eq!(g["error"], Value::Null, "{g}");
    assert_eq!(g["success"], true, "{g}");
}

#[test]
fn pads_hold_every_direction_and_penetration_is_reported() {
    let d = tmp("pads");
    let boxm = box_stl(&d);
    let b = boxm.as_str();
    let proto = write(&d, "cm.ron", CM);
    let h = write(&d, "pads.ron", &gripper(PAD_TIP));
    // Pads touch at q = 3.5; a second grasp is planted 1 mm (0.1 cm) inside.
    let lines = [pinch_grasp(0.0), pinch_grasp(0.1)].concat();
    let grasps = write(&d, "g.jsonl", &lines);
    let r = validate(
        &[
            "--hand",
            &h,
            "--object",
            b,
            "--grasps",
            &grasps,
            "--protocol",
            &proto,
        ],
        &d.join("o.json"),
    );
    let g = &r["grasps"][0];
    assert_eq!(g["success"], true, "{g}");
    assert!(
        g["epsilon"].as_f64().unwrap() > 0.0,
        "patch contacts close: {g}"
    );
    assert!(g["penetration_depth"].as_f64().unwrap() < 1e-6, "{g}");
    let inside = &r["grasps"][1];
    let pen = inside["penetration_depth"].as_f64().unwrap();
    assert!((pen - 0.001).abs() < 2e-4, "1 mm inside reads {pen} m");
    assert_eq!(r["drive"], "kinematic");
    assert_eq!(r["protocol"]["length_unit"], 100.0);
}

#[test]
fn friction_zero_fails_a_planned_grasp_that_mu_half_holds_still() {
    let d = tmp("mu");
    let plan = d.join("plan.json");
    let (code, _, err) = simrun(&[
        "plan",
        "--no-validate",
        "--hand",
        "hands/rowdy.ron",
        "--object",
        "objects/rook.stl",
        "--attempts",
        "16",
        "--grasps",
        "1",
        "--json",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let p = plan.to_str().unwrap();
    let args = |proto: &str| {
        vec![
            "--hand".to_string(),
            "hands/rowdy.ron".into(),
            "--object".into(),
            "objects/rook.stl".into(),
            "--grasps".into(),
            p.into(),
            "--protocol".into(),
            proto.into(),
        ]
    };
    let run = |proto: &str, name: &str| {
        let a = args(proto);
        let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        validate(&a, &d.join(name))
    };
    let half = run(&write(&d, "half.ron", CM), "half.json");
    assert_eq!(half["grasps"][0]["success"], true, "{}", half["grasps"][0]);
    assert_eq!(half["success_rate"], 1.0);
    let zero = run(
        &write(&d, "zero.ron", "(length_unit: 100.0, mu: 0.0)"),
        "zero.json",
    );
    // Without friction the grasp fails, and no direction keeps the object
    // still: each moves it at least half a limit (1 cm or 7.5°) where
    // μ = 0.5 keeps it within 0.5 mm and 1°. (A frictionless grasp may cage
    // a push short of the limits: on this one the −y and +z pushes moved
    // the object 1.0–1.1 cm and 12–13° without passing them.)
    assert_eq!(zero["grasps"][0]["success"], false, "{}", zero["grasps"][0]);
    let tests = |v: &Value| v["grasps"][0]["tests"].as_array().unwrap().clone();
    for (z, h) in tests(&zero).iter().zip(tests(&half)) {
        let (tz, rz) = (
            z["translation"].as_f64().unwrap(),
            z["rotation_deg"].as_f64().unwrap(),
        );
        let (th, rh) = (
            h["translation"].as_f64().unwrap(),
            h["rotation_deg"].as_f64().unwrap(),
        );
        assert!(tz >= 0.01 || rz >= 7.5, "μ = 0 kept the object still: {z}");
        assert!(th < 0.0005 && rh < 1.0, "μ = 0.5 let it move: {h}");
    }
    let failed = tests(&zero)
        .iter()
        .filter(|t| t["success"] == false)
        .count();
    assert!(failed >= 3, "μ = 0 failed only {failed} of 6 directions");
}

#[test]
fn bad_grasps_are_per_grasp_errors_and_bad_files_exit_2() {
    let d = tmp("bad");
    let boxm = box_stl(&d);
    let b = boxm.as_str();
    let proto = write(&d, "cm.ron", CM);
    let h = write(&d, "pads.ron", &gripper(PAD_TIP));
    let lines = [
        pinch_grasp(0.0),
        "{\"palm_in_object\":{\"xyz\":[0,0,-1],\"rpy\":[0,0,0]},\"joints\":{\"thumb\":[1.0]}}\n".into(),
        "{\"palm_in_object\":{\"xyz\":[0,0,-1],\"rpy\":[0,0,0]},\"joints\":{\"left\":[9.0]}}\n".into(),
        // The palm planted 1.5 cm deep in the box.
        "{\"palm_in_object\":{\"xyz\":[0,0,0.5],\"rpy\":[0,0,0]},\"joints\":{\"left\":[0.0],\"right\":[0.0]}}\n".into(),
    ]
    .concat();
    let grasps = write(&d, "g.jsonl", &lines);
    let r = validate(
        &[
            "--hand",
            &h,
            "--object",
            b,
            "--grasps",
            &grasps,
            "--protocol",
            &proto,
            "--threads",
            "2",
        ],
        &d.join("o.json"),
    );
    let gs = r["grasps"].as_array().unwrap();
    assert_eq!(gs.len(), 4);
    assert_eq!(gs[0]["error"], Value::Null);
    assert!(
        gs[1]["error"].as_str().unwrap().contains("thumb"),
        "{}",
        gs[1]
    );
    assert!(
        gs[2]["error"].as_str().unwrap().contains("limits"),
        "{}",
        gs[2]
    );
    assert!(
        gs[3]["error"].as_str().unwrap().contains("inside"),
        "{}",
        gs[3]
    );
    // The same with one thread: identical outcomes.
    let one = validate(
        &[
            "--hand",
            &h,
            "--object",
            b,
            "--grasps",
            &grasps,
            "--protocol",
            &proto,
            "--threads",
            "1",
        ],
        &d.join("one.json"),
    );
    // The same results for any thread count (per-phase wall times aside).
    let untimed = |v: &Value| {
        let mut v = v.clone();
        for g in v.as_array_mut().unwrap() {
            g.as_object_mut().unwrap().remove("time");
        }
        v
    };
    assert_eq!(untimed(&one["grasps"]), untimed(&r["grasps"]));
    // Refused input: exit 2 with the message, nothing written.
    let out = d.join("never.json");
    let refused = |extra: &[&str]| -> String {
        let mut a = vec!["validate", "--hand", &h, "--object", b];
        a.extend_from_slice(extra);
        a.extend_from_slice(&["--json", out.to_str().unwrap()]);
        let (code, _, err) = simrun(&a);
        assert_eq!(code, 2, "{err}");
        assert!(!out.exists());
        err
    };
    // Unreadable files: naming the file and the line.
    for (text, needle) in [("", "empty"), ("{\"palm_in_object\": 3}\n", "line 1")] {
        let f = write(&d, "bad.jsonl", text);
        let err = refused(&["--grasps", &f]);
        assert!(err.contains("bad.jsonl") && err.contains(needle), "{err}");
    }
    // An unknown recycling phase: naming the protocol file, the field's line
    // and the phases.
    let bad = write(
        &d,
        "bad_recycle.ron",
        "(\n  length_unit: 100.0,\n  recycle_from: sometimes,\n)",
    );
    let err = refused(&["--grasps", &grasps, "--protocol", &bad]);
    assert!(
        err.contains("bad_recycle.ron") && err.contains("3") && err.contains("closing"),
        "{err}"
    );
    // An unknown drive: naming the choices.
    let f = write(&d, "ok.jsonl", "");
    let err = refused(&["--grasps", &f, "--drive", "telepathic"]);
    assert!(
        err.contains("\"telepathic\"") && err.contains("auto, kinematic or actuated"),
        "{err}"
    );
}

#[test]
fn auc_is_the_mann_whitney_probability() {
    assert_eq!(auc(&[(0.9, true), (0.1, false)]), Some(1.0));
    assert_eq!(auc(&[(0.1, true), (0.9, false)]), Some(0.0));
    assert_eq!(auc(&[(0.5, true), (0.5, false)]), Some(0.5));
    assert_eq!(
        auc(&[(0.9, true), (0.3, true), (0.5, false), (0.1, false)]),
        Some(0.75)
    );
    assert_eq!(auc(&[(0.9, true)]), None);
}

#[test]
fn the_actuated_hand_holds_at_its_rated_effort_and_drops_at_one_percent() {
    let d = tmp("actuated");
    let boxm = box_stl(&d);
    let b = boxm.as_str();
    // Pads rated 1 N (the hand file's `effort`); the 16 g box needs 0.16 N of
    // friction against the 1 g push, i.e. ≥ 0.16 N of squeeze per pad at μ 0.5.
    let h = write(&d, "pads.ron", &gripper_rated(PAD_TIP, "effort: 1.0,"));
    let grasps = write(&d, "g.jsonl", &pinch_grasp(0.0));
    let run = |proto: &str, name: &str| {
        let p = write(&d, &format!("{name}.ron"), proto);
        validate(
            &[
                "--hand",
                &h,
                "--object",
                b,
                "--grasps",
                &grasps,
                "--protocol",
                &p,
                "--drive",
                "actuated",
            ],
            &d.join(format!("{name}.json")),
        )
    };
    let rated = run(CM, "rated");
    assert_eq!(rated["drive"], "actuated");
    let g = &rated["grasps"][0];
    assert_eq!(g["error"], Value::Null, "{g}");
    assert_eq!(g["success"], true, "rated effort holds: {g}");
    let weak_p = write(
        &d,
        "weak.ron",
        "(length_unit: 100.0, mu: 0.5, effort_scale: 0.01)",
    );
    let frames = d.join("frames");
    let weak = validate(
        &[
            "--hand",
            &h,
            "--object",
            b,
            "--grasps",
            &grasps,
            "--protocol",
            &weak_p,
            "--drive",
            "actuated",
            "--frames",
            frames.to_str().unwrap(),
            "--size",
            "160x120",
        ],
        &d.join("weak.json"),
    );
    // --frames: 8 pictures per direction and a contact sheet of the last ones
    // (6 half-size tiles, 4 per row); the box leaves the +x pictures.
    let g0 = frames.join("grasp_000");
    let n = std::fs::read_dir(&g0).unwrap().count();
    assert_eq!(n, 6 * 8 + 1, "pictures in {}", g0.display());
    let load = |f: &str| grasplab::render::Image::load(&g0.join(f)).unwrap();
    let sheet = load("contact_sheet.png");
    assert_eq!((sheet.width, sheet.height), (320, 120));
    let (first, end) = (load("px_00.png"), load("px_07.png"));
    let changed = first
        .rgba
        .chunks(4)
        .zip(end.rgba.chunks(4))
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > 100,
        "the box left the picture: {changed} pixels changed"
    );
    let g = &weak["grasps"][0];
    assert_eq!(g["success"], false, "1 % of the effort drops it: {g}");
    let failed = g["tests"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["success"] == false)
        .count();
    assert!(failed >= 4, "only the push into the palm holds: {g}");
    // The servos squeeze at their limit, never harder: 0.01 N = 1 g·cm/s²… in
    // scene units (kg·cm/s²) 0.01 × 100 = 1.0 per pad.
    for c in g["contacts"].as_array().unwrap() {
        let f = c[1].as_f64().unwrap();
        assert!(f > 0.9 && f < 1.01, "pad force {f} vs the 1.0 limit: {g}");
    }
}

/// Two hinged fingers (cm; 4 × 1 × 1 links standing on a palm, axes along
/// ±x at y = ±2.2) that touch the 2 cm wide box at q ≈ 0.18.
const HINGED: &str = r#"(name: "hinged", palm: [(shape: Box(size: (4.0, 8.0, 1.0)), pose: (xyz: (0.0, 0.0, -0.5)))],
  fingers: [
    (name: "left", base: (xyz: (0.0, 2.2, 0.0), rpy: (0.0, 1.5707963267948966, 0.0)),
     joints: [(a: 0.0, alpha: 0.0, theta: 3.141592653589793, limits: (-1.0, 1.0), effort: 1.0,
               geometry: [(shape: Box(size: (4.0, 1.0, 1.0)), pose: (xyz: (2.0, 0.0, 0.0)))])]),
    (name: "right", base: (xyz: (0.0, -2.2, 0.0), rpy: (0.0, -1.5707963267948966, 0.0)),
     joints: [(a: 0.0, alpha: 0.0, limits: (-1.0, 1.0), effort: 1.0,
               geometry: [(shape: Box(size: (4.0, 1.0, 1.0)), pose: (xyz: (2.0, 0.0, 0.0)))])])])"#;

#[test]
fn hinged_fingers_rated_1_nm_hold_and_at_1_percent_drop() {
    let d = tmp("hinged");
    let boxm = box_stl(&d);
    let b = boxm.as_str();
    let h = write(&d, "hinged.ron", HINGED);
    let g = write(
        &d,
        "g.jsonl",
        "{\"palm_in_object\":{\"xyz\":[0.0,0.0,-2.5],\"rpy\":[0.0,0.0,0.0]},\"joints\":{\"left\":[0.18],\"right\":[0.18]}}\n",
    );
    let run = |proto: &str, name: &str| {
        let p = write(&d, &format!("{name}.ron"), proto);
        let r = validate(
            &[
                "--hand",
                &h,
                "--object",
                b,
                "--grasps",
                &g,
                "--protocol",
                &p,
                "--drive",
                "actuated",
            ],
            &d.join(format!("{name}.json")),
        );
        r["grasps"][0].clone()
    };
    let rated = run(CM, "rated");
    assert_eq!(
        rated["success"], true,
        "1 N·m hinges hold the 16 g box: {rated}"
    );
    let weak = run("(length_unit: 100.0, mu: 0.5, effort_scale: 0.01)", "weak");
    assert_eq!(weak["success"], false, "0.01 N·m drops it: {weak}");
    // Without armature (reflected rotor inertia) the hinges still press at
    // far more than the box needs, so the grasp should hold — and does at the
    // actuated drive's default step (2 substeps of 1/120 s). At 1/120 s
    // rapier's servos on these light links sink into the soft contact
    // instead of pressing and the grasp is lost (measured, sessions 10 and
    // 30): the step is what `actuated_substeps` is for.
    let bare = run("(length_unit: 100.0, mu: 0.5, armature: 1e-12)", "bare");
    assert_eq!(bare["success"], true, "{bare}");
    let coarse = run(
        "(length_unit: 100.0, mu: 0.5, armature: 1e-12, actuated_substeps: 1)",
        "coarse",
    );
    assert_eq!(coarse["success"], false, "{coarse}");
}

#[test]
fn the_articulation_places_links_where_forward_kinematics_does() {
    use grasplab::model::hand::{palm_pose, Hand, HandState};
    use grasplab::physics::hand::SimHand;
    use grasplab::physics::{Material, World, WorldSettings};
    use grasplab::validate::{Drive, Protocol, Validator};
    for (path, unit) in [
        ("hands/rowdy.ron", 100.0),
        ("hands/robot16/robot16.urdf", 1.0),
        ("hands/robot16/robot16.xml", 1.0),
    ] {
        let h = Hand::load(Path::new(path), None).unwrap();
        let m = grasplab::model::TriMesh::cuboid(1.0, 1.0, 1.0);
        let v = Validator::new(&h, &m)
            .protocol(Protocol {
                length_unit: Some(unit),
                ..Default::default()
            })
            .drive(Drive::Actuated);
        let mut settings = WorldSettings::cm();
        settings.gravity = [0.0; 3];
        settings.bounds = ([-1e4; 3], [1e4; 3]);
        let mut w = World::new(settings);
        let mat = Material {
            density: 1000.0 / (unit * unit * unit),
            friction: 0.5,
            restitution: 0.0,
            angular_damping: 0.0,
            mass: None,
        };
        let palm = palm_pose([0.1, 0.2, 0.3, 0.3, -0.2, 0.5]);
        let at = |t: f64| -> Vec<Vec<f64>> {
            h.fingers
                .iter()
                .map(|f| f.limits().iter().map(|l| l.0 + t * (l.1 - l.0)).collect())
                .collect()
        };
        let (from, to) = (at(0.4), at(0.7));
        let r = 0.005 * unit;
        let mut sh = SimHand::add_actuated(
            &mut w,
            h.clone(),
            HandState {
                palm,
                joints: from.clone(),
            },
            "hand",
            mat,
            &v.servos(),
            1e-4,
            r,
            None,
        )
        .unwrap();
        let dev_at = |w: &World, sh: &SimHand, palm: Mat4, q: &[Vec<f64>]| {
            let fk = h.frames(&HandState {
                palm,
                joints: q.to_vec(),
            });
            let mut d: f64 = 0.0;
            for (f, ids) in sh.links.iter().enumerate() {
                for (l, id) in ids.iter().enumerate() {
                    if let Some(id) = id {
                        let p = w.pose(*id);
                        for i in 0..3 {
                            for j in 0..4 {
                                d = d.max((p[i][j] - fk[f][l][i][j]).abs());
                            }
                        }
                    }
                }
            }
            d
        };
        let dev = |w: &World, sh: &SimHand, q: &[Vec<f64>]| dev_at(w, sh, palm, q);
        assert!(dev(&w, &sh, &from) < 1e-9 * unit, "{path}: start pose");
        for _ in 0..240 {
            sh.drive(
                &mut w,
                HandState {
                    palm,
                    joints: to.clone(),
                },
            );
            w.step().unwrap();
        }
        let q = sh.joint_values(&w);
        for (a, b) in q.iter().flatten().zip(to.iter().flatten()) {
            assert!((a - b).abs() < 1e-6, "{path}: joint {a} vs target {b}");
        }
        assert!(dev(&w, &sh, &q) < 1e-9 * unit, "{path}: links off their FK");
        // A moving palm carries the fingers (the multibody's kinematic root
        // follows it): 5 cm and a turn over 0.5 s, then a hold.
        let palm2 = palm_pose([0.1 + 0.05 * unit, 0.2, 0.3 - 0.02 * unit, 0.4, -0.2, 0.5]);
        for k in 0..60 {
            let u = (k + 1) as f64 / 60.0;
            let mut p = palm;
            for i in 0..3 {
                for j in 0..4 {
                    p[i][j] = palm[i][j] + u * (palm2[i][j] - palm[i][j]);
                }
            }
            let p = if k == 59 { palm2 } else { reorthonormal(p) };
            sh.drive(
                &mut w,
                HandState {
                    palm: p,
                    joints: to.clone(),
                },
            );
            w.step().unwrap();
        }
        for _ in 0..60 {
            sh.drive(
                &mut w,
                HandState {
                    palm: palm2,
                    joints: to.clone(),
                },
            );
            w.step().unwrap();
        }
        let q = sh.joint_values(&w);
        let d = dev_at(&w, &sh, palm2, &q);
        assert!(
            d < 1e-6 * unit,
            "{path}: links left behind by the moving palm by {d}"
        );
    }
}

/// `m` with its rotation re-orthonormalised (Gram–Schmidt on the columns).
fn reorthonormal(mut m: Mat4) -> Mat4 {
    let col = |m: &Mat4, j: usize| [m[0][j], m[1][j], m[2][j]];
    let n = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|x| x / l)
    };
    let x = n(col(&m, 0));
    let y0 = col(&m, 1);
    let d = x[0] * y0[0] + x[1] * y0[1] + x[2] * y0[2];
    let y = n([y0[0] - d * x[0], y0[1] - d * x[1], y0[2] - d * x[2]]);
    let z = [
        x[1] * y[2] - x[2] * y[1],
        x[2] * y[0] - x[0] * y[2],
        x[0] * y[1] - x[1] * y[0],
    ];
    for i in 0..3 {
        m[i][0] = x[i];
        m[i][1] = y[i];
        m[i][2] = z[i];
    }
    m
}

/// Early decisions give the verdicts of pushes run to the end on the pinch
/// control (a failing and a holding hand; the point pinch's slow turn along
/// +y is no early "held"), every early decision is reported with its
/// moment; a 12-triangle box is simulated as its mesh (fewer triangles than
/// `proxy_min_triangles`), and `--exact` says so too.
#[test]
fn early_decisions_keep_the_controls_verdicts() {
    let d = tmp("fast");
    let boxm = box_stl(&d);
    let b = boxm.as_str();
    let fast = write(&d, "fast.ron", CM);
    let full = write(
        &d,
        "full.ron",
        "(length_unit: 100.0, mu: 0.5, decide_early: false)",
    );
    let rest = write(
        &d,
        "rest.ron",
        "(length_unit: 100.0, mu: 0.5, rest_window: 0.1)",
    );
    // Every pair recomputed every step (no contact recycling at all).
    let fresh = write(
        &d,
        "fresh.ron",
        "(length_unit: 100.0, mu: 0.5, recycle_distance: 0.0)",
    );
    // A grasp stopped at its first failed direction.
    let stop = write(
        &d,
        "stop.ron",
        "(length_unit: 100.0, mu: 0.5, stop_at_failure: true)",
    );
    // Recycling in the pushes only (the closing recomputes every pair).
    let pushes = write(
        &d,
        "pushes.ron",
        "(length_unit: 100.0, mu: 0.5, recycle_from: pushes)",
    );
    let grasps = write(&d, "g.jsonl", &pinch_grasp(0.0));
    for (tip, name) in [(SPHERE_TIP, "points"), (PAD_TIP, "pads")] {
        let h = write(&d, &format!("{name}.ron"), &gripper(tip));
        let run = |proto: &str, extra: &[&str], out: &str| {
            let mut a = vec![
                "--hand",
                &h,
                "--object",
                b,
                "--grasps",
                &grasps,
                "--protocol",
                proto,
            ];
            a.extend_from_slice(extra);
            validate(&a, &d.join(out))
        };
        let f = run(&fast, &[], &format!("{name}-fast.json"));
        let x = run(&full, &[], &format!("{name}-full.json"));
        let e = run(&fast, &["--exact"], &format!("{name}-exact.json"));
        // 12 triangles: the mesh itself, the reason given.
        assert_eq!(f["object_proxy"]["kind"], "exact", "{}", f["object_proxy"]);
        let why = f["object_proxy"]["reason"].as_str().unwrap();
        assert!(why.contains("12 triangles"), "{why}");
        assert_eq!(e["object_proxy"]["kind"], "exact");
        assert!(e["object_proxy"]["reason"]
            .as_str()
            .unwrap()
            .contains("exact geometry"));
        let (tf, tx) = (
            f["grasps"][0]["tests"].as_array().unwrap(),
            x["grasps"][0]["tests"].as_array().unwrap(),
        );
        for (a, c) in tf.iter().zip(tx) {
            assert_eq!(a["success"], c["success"], "{name}: {a} vs {c}");
            // Run to the end: no decision moment; decided early: before
            // the push's 1 s ended, and a failure over a limit.
            assert_eq!(c["decided_at"], Value::Null);
            // By default only failures are decided early (rest decisions
            // are opt-in).
            if let Some(at) = a["decided_at"].as_f64() {
                assert!(at > 0.0 && at < 1.0, "{a}");
                assert_eq!(a["success"], false, "{a}");
                assert!(
                    a["translation"].as_f64().unwrap() >= 0.02
                        || a["rotation_deg"].as_f64().unwrap() >= 15.0,
                    "{a}"
                );
            }
        }
        // Contact recycling (on by default from the closing's first step,
        // 0.1 mm) keeps every direction's verdict, and held objects move as
        // much as with fresh contacts or with recycling in the pushes only
        // (within 0.1 mm).
        let n = run(&fresh, &[], &format!("{name}-fresh.json"));
        let u = run(&pushes, &[], &format!("{name}-pushes.json"));
        assert_eq!(n["protocol"]["recycle_distance"], 0.0);
        assert_eq!(f["protocol"]["recycle_distance"], 0.0001);
        assert_eq!(f["protocol"]["recycle_from"], "closing");
        assert_eq!(u["protocol"]["recycle_from"], "pushes");
        for (other, what) in [(&n, "fresh"), (&u, "pushes")] {
            let tn = other["grasps"][0]["tests"].as_array().unwrap();
            for (a, c) in tf.iter().zip(tn) {
                assert_eq!(a["success"], c["success"], "{name} ({what}): {a} vs {c}");
                if a["success"] == true {
                    let (ta, tc) = (
                        a["translation"].as_f64().unwrap(),
                        c["translation"].as_f64().unwrap(),
                    );
                    assert!((ta - tc).abs() < 1e-4, "{name} ({what}): {ta} vs {tc} m");
                }
            }
        }
        // Stopping at the first failed direction: the same verdict, the same
        // tests up to and including that direction, the rest skipped (not
        // run, not a success); left out, every direction runs.
        assert_eq!(f["protocol"]["stop_at_failure"], Value::Null);
        assert!(tf.iter().all(|t| t.get("skipped").is_none()), "{name}");
        let st = run(&stop, &[], &format!("{name}-stop.json"));
        assert_eq!(st["protocol"]["stop_at_failure"], true);
        assert_eq!(st["grasps"][0]["success"], f["grasps"][0]["success"]);
        let ts = st["grasps"][0]["tests"].as_array().unwrap();
        assert_eq!(ts.len(), 6);
        let first_fail = tf.iter().position(|t| t["success"] == false);
        for (k, (a, c)) in tf.iter().zip(ts).enumerate() {
            if first_fail.is_some_and(|i| k > i) {
                assert_eq!(c["skipped"], true, "{name}: {c}");
                assert_eq!(c["success"], false, "{name}: {c}");
                assert_eq!(c["direction"], a["direction"]);
            } else {
                assert_eq!(a, c, "{name}: direction {k}");
            }
        }
        if name == "points" {
            // The point pinch fails a direction before the last: some skipped.
            assert!(first_fail.is_some_and(|i| i < 5), "{tf:?}");
        }
        // Opt-in rest decisions: held directions stop at rest, no sooner than
        // `rest_after`, with the same verdicts here (the slow +y turn of the
        // point pinch is not called held).
        let r = run(&rest, &[], &format!("{name}-rest.json"));
        let tr = r["grasps"][0]["tests"].as_array().unwrap();
        for (a, c) in tr.iter().zip(tx) {
            assert_eq!(a["success"], c["success"], "{name} (rest): {a} vs {c}");
            if a["success"] == true {
                let at = a["decided_at"].as_f64().unwrap_or(1.0);
                assert!(at >= 0.5 - 1e-9, "{a}");
            }
        }
        if name == "pads" {
            assert!(tr
                .iter()
                .any(|t| t["decided_at"].as_f64().is_some_and(|x| x < 1.0)));
        }
        assert_eq!(f["grasps"][0]["success"], x["grasps"][0]["success"]);
        // Per-phase wall times are written.
        let t = &f["grasps"][0]["time"];
        for k in ["setup", "close", "push"] {
            assert!(t[k].as_f64().unwrap() >= 0.0, "{t}");
        }
    }
}

#[test]
fn noisy_poses_repeat_a_grasp_and_count_the_repetitions_that_hold() {
    let d = tmp("noise");
    let boxm = box_stl(&d);
    let b = boxm.as_str();
    let h = write(&d, "pads.ron", &gripper(PAD_TIP));
    let grasps = write(&d, "g.jsonl", &pinch_grasp(0.0));
    let run = |proto: &str, threads: &str, out: &str| {
        let p = write(&d, &format!("{out}.ron"), proto);
        validate(
            &[
                "--hand",
                &h,
                "--object",
                b,
                "--grasps",
                &grasps,
                "--protocol",
                &p,
                "--threads",
                threads,
            ],
            &d.join(format!("{out}.json")),
        )
    };
    // Off by default: no `noise` entry.
    let plain = run(CM, "2", "plain");
    assert!(plain["grasps"][0].get("noise").is_none());
    // Pads pinching a 4 cm box hold it when it starts 0.5 mm and 2° off.
    let small = "(length_unit: 100.0, mu: 0.5, noise_trials: 4, noise_translation: 0.0005, noise_rotation_deg: 2.0)";
    let a = run(small, "2", "small");
    let n = &a["grasps"][0]["noise"];
    assert_eq!(n["trials"], 4, "{n}");
    assert_eq!(n["held"], 4, "{n}");
    assert_eq!(n["fraction"], 1.0);
    assert_eq!(a["grasps"][0]["success"], plain["grasps"][0]["success"]);
    // Moved 6 cm (past its 2 cm half-length) the box has left the pads: no
    // repetition holds, while the nominal run still does.
    let far = "(length_unit: 100.0, mu: 0.5, noise_trials: 3, noise_translation: 0.06, noise_rotation_deg: 0.0)";
    let f = run(far, "2", "far");
    assert_eq!(f["grasps"][0]["noise"]["held"], 0, "{}", f["grasps"][0]);
    assert_eq!(f["grasps"][0]["success"], true);
    // Deterministic from the seed, for any thread count.
    let one = run(small, "1", "one");
    assert_eq!(one["grasps"][0]["noise"], a["grasps"][0]["noise"]);
    assert_eq!(one["grasps"][0]["tests"], a["grasps"][0]["tests"]);
}

#[test]
fn the_hand_files_length_unit_sets_the_protocols_and_a_misscaled_object_is_named() {
    // The gripper's file declares no unit: hand files are centimetres unless
    // they say otherwise, so no protocol runs the same test as `CM`.
    let d = tmp("units");
    let boxm = box_stl(&d);
    let grasps = write(&d, "g.jsonl", &pinch_grasp(0.0));
    let cm = write(&d, "cm.ron", CM);
    let run = |hand: &str, extra: &[&str], name: &str| {
        let h = write(&d, &format!("{name}.ron"), hand);
        let mut a = vec!["--hand", &h, "--object", &boxm, "--grasps", &grasps];
        a.extend_from_slice(extra);
        validate(&a, &d.join(format!("{name}.json")))
    };
    let pads = gripper(PAD_TIP);
    let given = run(&pads, &["--protocol", &cm], "given");
    let from_hand = run(&pads, &[], "from_hand");
    assert_eq!(from_hand["protocol"]["length_unit"], 100.0);
    let untimed = |v: &Value| {
        let mut g = v["grasps"].clone();
        for x in g.as_array_mut().unwrap() {
            x.as_object_mut().unwrap().remove("time");
        }
        g
    };
    assert_eq!(untimed(&given), untimed(&from_hand), "the same test");
    assert_eq!(from_hand["grasps"][0]["success"], true);
    // Declared as millimetres the same numbers are a 4 mm box in a 12 mm
    // palm: the unit travels (the protocol says 1000) and the test differs.
    let mm = pads.replacen(
        "(name: \"gripper\",",
        "(name: \"gripper\", length_unit: 1000.0,",
        1,
    );
    let small = run(&mm, &[], "mm");
    assert_eq!(small["protocol"]["length_unit"], 1000.0);
    assert_ne!(untimed(&small), untimed(&from_hand));
    // A hand file's unit must be positive; the error names the field.
    let bad = write(
        &d,
        "bad.ron",
        &pads.replacen(
            "(name: \"gripper\",",
            "(name: \"gripper\", length_unit: 0.0,",
            1,
        ),
    );
    let (code, _, err) = simrun(&[
        "validate",
        "--hand",
        &bad,
        "--object",
        &boxm,
        "--grasps",
        &grasps,
        "--json",
        d.join("bad.json").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.ron") && err.contains("length_unit"),
        "{err}"
    );
    // An object 1/100 of its size for the hand is named in a warning.
    let h = write(&d, "warn.ron", &pads);
    let (code, _, err) = simrun(&[
        "validate",
        "--hand",
        &h,
        "--object",
        &boxm,
        "--scale",
        "0.01",
        "--grasps",
        &grasps,
        "--json",
        d.join("warn.json").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("box.stl") && err.contains("implausible for the hand"),
        "{err}"
    );
    // MJCF and URDF hands are metres.
    for f in ["hands/robot16/robot16.xml", "hands/robot16/robot16.urdf"] {
        let h = grasplab::model::Hand::load(Path::new(f), None).unwrap();
        assert_eq!(h.length_unit, 1.0, "{f}");
    }
    for f in [
        "hands/rowdy.ron",
        "hands/three_finger.ron",
        "hands/prototype1.ron",
    ] {
        let h = grasplab::model::Hand::load(Path::new(f), None).unwrap();
        assert_eq!(h.length_unit, 100.0, "{f}");
    }
}
