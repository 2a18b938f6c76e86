//! Task scenes: Fig. 6.7's falling boxes come to rest, the run is
//! deterministic, frames are written, bad scenes are clear errors.

mod common;
use common::{result, simrun};

#[test]
fn falling_boxes_come_to_rest_deterministically() {
    let base = std::env::temp_dir().join(format!("grasplab-scene-{}", std::process::id()));
    let (a, b) = (base.join("a"), base.join("b"));
    // Once headless with a few small frames, once physics only.
    for (d, extra) in [
        (&a, ["--fps", "1", "--size", "160x120"].as_slice()),
        (&b, ["--no-render"].as_slice()),
    ] {
        let mut args = vec![
            "scenes/falling_boxes.ron",
            "--out",
            d.to_str().unwrap(),
            "-q",
        ];
        args.extend_from_slice(extra);
        let (code, out, err) = simrun(&args);
        assert_eq!(code, 0, "{out}{err}");
    }
    assert_eq!(result(&a)["frames"], 13);
    assert!(a.join("frames/frame_000012.png").exists());
    let (ra, rb) = (result(&a), result(&b));
    assert_eq!(ra["passed"], true);
    assert_eq!(ra["bodies"], 502);
    assert_eq!(ra["steps"], 1440);
    // Same inputs, same numbers (wall time aside).
    assert_eq!(ra["checks"], rb["checks"]);
    for c in ra["checks"].as_array().unwrap() {
        assert_eq!(c["passed"], true, "{c}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn frames_are_written_and_bad_scenes_name_the_place() {
    let base = std::env::temp_dir().join(format!("grasplab-scene2-{}", std::process::id()));
    std::fs::create_dir_all(&base).unwrap();
    let small = base.join("small.ron");
    std::fs::write(
        &small,
        r#"(name: "small", world: (duration: 0.5),
            bodies: [(name: "floor", shape: Box(size: (20.0, 20.0, 1.0)), kind: Static, pose: (xyz: (0.0, 0.0, -0.5)))],
            generators: [Grid(name: "b", body: (name: "b", shape: Box(size: (1.0, 1.0, 1.0)), kind: Dynamic), origin: (0.0, 0.0, 1.0), counts: (2, 1, 2), spacing: (1.5, 1.0, 1.5))],
            camera: (eye: (10.0, -10.0, 6.0), target: (0.0, 0.0, 0.0)),
            frames: (fps: 4.0, size: (160, 120)),
            checks: [NoneBelow(z_min: 0.0, during: true)])"#,
    )
    .unwrap();
    let out = base.join("out");
    let (code, o, err) = simrun(&[
        "run",
        small.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{o}{err}");
    let r = result(&out);
    assert_eq!(r["frames"], 3);
    assert!(out.join("frames/frame_000002.png").exists());
    for (name, text, needle) in [
        (
            "syntax.ron",
            "(name: \"x\", world: (duration: 1.0) camera: ())",
            "line 1, column",
        ),
        (
            "dup.ron",
            r#"(name: "x", world: (duration: 1.0), camera: (eye: (1.0, 1.0, 1.0), target: (0.0, 0.0, 0.0)),
                bodies: [(name: "a", shape: Sphere(radius: 1.0), kind: Static), (name: "a", shape: Sphere(radius: 1.0), kind: Static)])"#,
            "duplicate body name",
        ),
        (
            "dt.ron",
            r#"(name: "x", world: (duration: 1.0, dt: 0.0), camera: (eye: (1.0, 1.0, 1.0), target: (0.0, 0.0, 0.0)))"#,
            "dt must be",
        ),
    ] {
        let p = base.join(name);
        std::fs::write(&p, text).unwrap();
        let (code, _, err) = simrun(&[p.to_str().unwrap(), "--no-render"]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(name) && err.contains(needle), "{name}: {err}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// Copies of `scenes/pick_place.ron` with one bad value each are refused with
/// the file and the field, exit 2, before anything runs or is written (these
/// ran and passed, or panicked, before the inputs were hardened).
#[test]
fn non_finite_and_out_of_range_scene_values_are_refused_by_place() {
    let base = std::env::temp_dir().join(format!("grasplab-scene3-{}", std::process::id()));
    std::fs::create_dir_all(&base).unwrap();
    let hands = std::fs::canonicalize("hands").unwrap();
    let good = std::fs::read_to_string("scenes/pick_place.ron")
        .unwrap()
        .replace("../hands/", &format!("{}/", hands.display()));
    let cases = [
        (
            "pose_nan",
            "pose: (xyz: (-20.0, 0.0, 16.0))",
            "pose: (xyz: (-20.0, NaN, 16.0))",
            "bodies[3].pose.xyz[1]",
        ),
        (
            "target_inf",
            "target: (xyz: (20.0, 0.0, 16.0))",
            "target: (xyz: (inf, 0.0, 16.0))",
            "bodies[3].target.xyz[0]",
        ),
        (
            "gravity",
            "world: (bounds:",
            "world: (gravity: (0.0, 0.0, -inf), bounds:",
            "world.gravity[2]",
        ),
        (
            "fov",
            "target: (0.0, 0.0, 24.0))",
            "target: (0.0, 0.0, 24.0), fov_y_deg: 0.0)",
            "camera.fov_y_deg",
        ),
        (
            "size",
            "size: (640, 480)",
            "size: (200000, 200000)",
            "frames.size",
        ),
        (
            "palm",
            "palm: (xyz: (-20.0, 0.0, 45.0)",
            "palm: (xyz: (-20.0, 0.0, NaN)",
            "hand.palm.xyz[2]",
        ),
        (
            "grasp_palm",
            "palm: (xyz: (0.0, 0.0, 4.01)",
            "palm: (xyz: (0.0, 0.0, NaN)",
            "tasks[0] Synthesize.palm.xyz[2]",
        ),
        (
            "eye",
            "eye: (35.0, -90.0, 50.0)",
            "eye: (0.0, 0.0, 24.0)",
            "eye and target must differ",
        ),
        (
            "dt",
            "world: (bounds:",
            "world: (dt: NaN, bounds:",
            "world.dt",
        ),
    ];
    for (name, from, to, needle) in cases {
        assert!(good.contains(from), "{name}: {from}");
        let p = base.join(format!("{name}.ron"));
        std::fs::write(&p, good.replacen(from, to, 1)).unwrap();
        let out = base.join(format!("out_{name}"));
        let (code, _, err) = simrun(&[p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(
            err.contains(&format!("{name}.ron")) && err.contains(needle),
            "{name}: {err}"
        );
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(!out.exists(), "{name}: nothing is written");
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// A two-finger gripper written in millimetres (`length_unit: 1000.0`).
const MM_GRIPPER: &str = r#"(name: "mm_gripper", length_unit: 1000.0,
  palm: [(shape: Box(size: (40.0, 120.0, 10.0)), pose: (xyz: (0.0, 0.0, -5.0)))],
  fingers: [
    (name: "left", base: (xyz: (0.0, 50.0, 10.0), rpy: (1.5708, 0.0, 0.0)),
     joints: [(a: 0.0, alpha: 0.0, kind: Prismatic, limits: (0.0, 60.0), geometry: [(shape: Sphere(radius: 5.0, segments: 12))])]),
    (name: "right", base: (xyz: (0.0, -50.0, 10.0), rpy: (-1.5708, 0.0, 0.0)),
     joints: [(a: 0.0, alpha: 0.0, kind: Prismatic, limits: (0.0, 60.0), geometry: [(shape: Sphere(radius: 5.0, segments: 12))])]),
  ])"#;

/// A scene around `MM_GRIPPER` with `world` settings and `drive`.
fn mm_scene(world: &str, drive: &str) -> String {
    format!(
        r#"(name: "mm", world: (duration: 0.05, gravity: (0.0, 0.0, -9810.0){world}),
  bodies: [(name: "floor", shape: Box(size: (400.0, 400.0, 20.0)), kind: Static, pose: (xyz: (0.0, 0.0, -10.0)))],
  hand: (file: "mm_gripper.ron", palm: (xyz: (0.0, 0.0, 200.0), rpy: (3.1416, 0.0, 0.0)), drive: {drive}),
  camera: (eye: (600.0, -600.0, 400.0), target: (0.0, 0.0, 0.0)))"#
    )
}

#[test]
fn a_scene_without_a_length_unit_takes_its_hands() {
    let d = common::fresh_dir("scene-units");
    common::write(&d, "mm_gripper.ron", MM_GRIPPER);
    let load = |name: &str, text: &str| {
        let f = common::write(&d, name, text);
        grasplab::scene::Scene::load(std::path::Path::new(&f)).unwrap()
    };
    // Left out: the hand file's millimetres, for the world and the servos.
    let s = load("left_out.ron", &mm_scene("", "actuated"));
    assert_eq!(s.spec.world.length_unit, Some(1000.0));
    assert_eq!(
        s.spec.hand.as_ref().unwrap().actuators.length_unit,
        Some(1000.0)
    );
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    // Given and different: kept, and a warning names the hand file and both units.
    let s = load("given.ron", &mm_scene(", length_unit: 100.0", "kinematic"));
    assert_eq!(s.spec.world.length_unit, Some(100.0));
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    let w = &s.warnings[0];
    assert!(
        w.contains("mm_gripper.ron") && w.contains("1000") && w.contains("world.length_unit 100"),
        "{w}"
    );
    // No hand: centimetres, as before.
    let f = common::write(
        &d,
        "no_hand.ron",
        r#"(name: "n", world: (duration: 0.05), bodies: [(name: "b", shape: Box(size: (1.0, 1.0, 1.0)), kind: Static)], camera: (eye: (10.0, 10.0, 10.0), target: (0.0, 0.0, 0.0)))"#,
    );
    let s = grasplab::scene::Scene::load(std::path::Path::new(&f)).unwrap();
    assert_eq!(s.spec.world.length_unit, Some(100.0));
    // The run is in the filled-in unit: the states file says so.
    let states = d.join("states.jsonl");
    let (code, out, err) = simrun(&[
        "run",
        d.join("left_out.ron").to_str().unwrap(),
        "--no-render",
        "-q",
        "--out",
        d.join("out").to_str().unwrap(),
        "--states",
        states.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let header: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(&states)
            .unwrap()
            .lines()
            .next()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(header["length_unit"], 1000.0);
}
