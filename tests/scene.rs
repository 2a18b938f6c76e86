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
