//! Task scenes with the kinematically driven hand: the tower (Ch. 7) and
//! pick-and-place (Fig. 6.9) pass their checks, are deterministic, match
//! their golden frames; bad task lists are clear errors before simulating.
//! With the actuated drive both carry, and a hand too weak for the tower's
//! blocks fails it.

use std::path::{Path, PathBuf};

mod common;
use common::{check, repo, result, simrun, write};

fn tmp(tag: &str) -> PathBuf {
    common::fresh_dir(&format!("tasks-{tag}"))
}

/// The result without its wall times (the only thing allowed to differ):
/// `wall_time_s` and the planner stages' `time_s`.
fn without_wall(mut v: serde_json::Value) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| !k.contains("wall_time") && k != "time_s");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut v);
    v
}

/// The whole frame folder of a run against its golden folder (`simrun diff A_DIR B_DIR`).
fn diff_golden_run(frames: &Path, golden: &str) {
    let (code, out, err) = simrun(&[
        "diff",
        frames.to_str().unwrap(),
        &format!("tests/golden/{golden}"),
    ]);
    assert_eq!(code, 0, "{golden}: {out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["within"], true);
    assert!(v["compared"].as_u64().unwrap() >= 15, "{v}");
}

fn diff_golden(frame: &Path, golden: &str) {
    let (code, out, err) = simrun(&[
        "diff",
        frame.to_str().unwrap(),
        &format!("tests/golden/{golden}"),
    ]);
    assert_eq!(code, 0, "{golden}: {out}{err}");
}

/// The scene's grasp entry has exactly the keys of `simrun grasp --json`, and
/// the `simrun quality` program on each of its contact lists reproduces the
/// reported ε bit for bit (the planner computes ε without a JSON round trip).
fn one_grasp_schema_and_quality_reproduces_epsilon(g: &serde_json::Value, dir: &Path) {
    let out = dir.join("grasp10.json");
    let (code, o, err) = simrun(&[
        "grasp",
        "scenes/experiments/10_rowdy_block.ron",
        "--json",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{o}{err}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let keys = |v: &serde_json::Value| {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(g), keys(&j), "one grasp schema");
    for (report, stage, list) in [
        (g, 1, "contacts"),
        (g, 0, "stage1_contacts"),
        (&j, 1, "contacts"),
        (&j, 0, "stage1_contacts"),
    ] {
        let f = dir.join(format!("{list}.json"));
        std::fs::write(&f, report[list].to_string()).unwrap();
        let (code, q, err) = simrun(&["quality", f.to_str().unwrap(), "--no-volume"]);
        assert_eq!(code, 0, "{err}");
        let q: serde_json::Value = serde_json::from_str(&q).unwrap();
        assert_eq!(q["force_closure"], true);
        assert_eq!(
            q["epsilon"].as_f64().unwrap(),
            report["stages"][stage]["epsilon"].as_f64().unwrap(),
            "{list}"
        );
    }
    assert_eq!(g["epsilon"], g["stages"][1]["epsilon"]);
}

/// The tower with small frames at 0.1 fps (the golden settings) into `dir`; it must pass.
fn tower_with_frames(dir: &Path) {
    let (code, out, err) = simrun(&[
        "scenes/tower.ron",
        "--out",
        dir.to_str().unwrap(),
        "--fps",
        "0.1",
        "--size",
        "320x240",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn tower_is_built_stands_and_is_deterministic() {
    let (a, b) = (tmp("tower-a"), tmp("tower-b"));
    // Once with a few small frames (goldens), once physics only: rendering
    // must not change a number.
    tower_with_frames(&a);
    let (code, out, err) = simrun(&[
        "run",
        "scenes/tower.ron",
        "--out",
        b.to_str().unwrap(),
        "--no-render",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let (ra, rb) = (result(&a), result(&b));
    assert_eq!(ra["passed"], true);
    let (mut fa, mut fb) = (ra.clone(), rb.clone());
    fa["frames"] = 0.into();
    fb["frames"] = 0.into();
    assert_eq!(without_wall(fa), without_wall(fb));
    // Ch. 7: 16 blocks, each carried once, none dropped; the tower stands.
    assert_eq!(ra["carries"].as_array().unwrap().len(), 16);
    assert!(check(&ra, "at_target_position")["value"].as_f64().unwrap() <= 0.5);
    assert!(check(&ra, "at_target_yaw_deg")["value"].as_f64().unwrap() <= 3.0);
    assert!(check(&ra, "held")["value"].as_f64().unwrap() <= 1.0);
    // No block ever tipped over or fell (checked at every step).
    assert!(check(&ra, "none_below")["value"].as_f64().unwrap() >= 3.5);
    let drift = check(&ra, "max_drift");
    assert!(drift["since_release_s"].as_f64().unwrap() >= 2.0 - 1e-6);
    assert!(drift["value"].as_f64().unwrap() <= 0.3);
    // The grasp was synthesized in-process and is force closure: the
    // strongest found from above (`simrun plan`, README), ε ≈ 0.057.
    let g = &ra["grasp"]["block"];
    assert_eq!(g["force_closure"], true);
    assert!(g["epsilon"].as_f64().unwrap() > 0.05, "{}", g["epsilon"]);
    // The squeeze is derived from the grip it needs (safety · m(|g| + a)/ε),
    // and the simulated hand delivers that grip in every carry.
    let sq = &ra["squeeze"]["block"];
    assert_eq!(sq["rule"], "motion.grip");
    assert_eq!(sq["epsilon"], g["epsilon"]);
    let needed = sq["grip_needed"].as_f64().unwrap();
    for c in ra["carries"].as_array().unwrap() {
        let n: f64 = c["grip"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x[1].as_f64().unwrap())
            .sum();
        assert!(n >= 0.9 * needed, "grip {n} of {needed} needed: {c}");
    }
    one_grasp_schema_and_quality_reproduces_epsilon(g, &a);
    // Friction alone holds: during every carry the hand's normal forces on the
    // block exceed its weight (μ < 1 needs more than m·g of normal force).
    for c in ra["carries"].as_array().unwrap() {
        let n: f64 = c["grip"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x[1].as_f64().unwrap())
            .sum();
        assert!(n > c["weight"].as_f64().unwrap(), "{c}");
    }
    let frames = ra["frames"].as_u64().unwrap();
    assert!(frames >= 20);
    diff_golden(&a.join("frames/frame_000008.png"), "tower_mid.png");
    diff_golden_run(&a.join("frames"), "tower_run");
    // Frames are byte-identical across processes: a third run, with frames.
    let c = tmp("tower-c");
    tower_with_frames(&c);
    for i in 0..frames {
        let f = format!("frames/frame_{i:06}.png");
        assert_eq!(
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(c.join(&f)).unwrap(),
            "{f}"
        );
    }
    let _ = std::fs::remove_dir_all(&c);
    diff_golden(
        &a.join(format!("frames/frame_{:06}.png", frames - 1)),
        "tower_end.png",
    );
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn pick_and_place_carries_the_sphere_with_identical_frames() {
    let (a, b) = (tmp("pp-a"), tmp("pp-b"));
    for d in [&a, &b] {
        let (code, out, err) = simrun(&[
            "scenes/pick_place.ron",
            "--out",
            d.to_str().unwrap(),
            "--fps",
            "2",
            "--size",
            "320x240",
            "-q",
        ]);
        assert_eq!(code, 0, "{out}{err}");
    }
    let (ra, rb) = (result(&a), result(&b));
    assert_eq!(ra["passed"], true);
    assert_eq!(without_wall(ra.clone()), without_wall(rb));
    assert_eq!(ra["carries"].as_array().unwrap().len(), 1);
    assert!(check(&ra, "held")["value"].as_f64().unwrap() <= 1.0);
    assert!(check(&ra, "at_target_position")["value"].as_f64().unwrap() <= 0.5);
    let frames = ra["frames"].as_u64().unwrap();
    assert!(frames >= 15);
    for i in 0..frames {
        let f = format!("frames/frame_{i:06}.png");
        assert_eq!(
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
            "{f}"
        );
    }
    diff_golden(&a.join("frames/frame_000008.png"), "pick_place_carry.png");
    diff_golden_run(&a.join("frames"), "pick_place_run");
    diff_golden(
        &a.join(format!("frames/frame_{:06}.png", frames - 1)),
        "pick_place_end.png",
    );
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn bad_task_lists_are_reported_before_simulating() {
    let base = tmp("bad");
    let scene = std::fs::read_to_string("scenes/pick_place.ron").unwrap();
    let cases: Vec<(String, &str)> = vec![
        (
            scene.replace(r#"PickPlace(grasp: "sphere""#, r#"PickPlace(grasp: "nope""#),
            "no grasp named \"nope\"",
        ),
        (
            scene.replace(r#"objects: ["sphere"]"#, r#"objects: ["ghost"]"#),
            "no dynamic body named \"ghost\"",
        ),
        (
            scene.replace(r#"object: "sphere","#, r#"object: "ghost","#),
            "no body named \"ghost\"",
        ),
        (
            scene.replace("xyz: (-20.0, 0.0, 16.0))", "xyz: (-20.0, 0.0, 12.0))"),
            "overlap",
        ),
        (
            scene.replace("../hands/three_finger.ron", "../hands/missing.ron"),
            "hand",
        ),
        (scene.replace("safe_z: 45.0, ", ""), "safe_z"),
        (
            scene.replace(r#"avoid: ["pedestal_a"],"#, r#"avoid: ["pedestal_a"], profiles: {"thumb": []},"#),
            "tasks[0] Synthesize \"sphere\".profiles[\"thumb\"]: no such finger",
        ),
        (
            scene.replace(
                r#"avoid: ["pedestal_a"],"#,
                r#"avoid: ["pedestal_a"], profiles: {"finger1": [(start: 0.0, end: 9.0, steps: 4), (start: 0.0, end: 1.0, steps: 4), (start: 0.0, end: 1.0, steps: 4)]},"#,
            ),
            "profiles[\"finger1\"][0]",
        ),
        (
            scene.replace(r#"avoid: ["pedestal_a"],"#, r#"avoid: ["pedestal_a"], from_above_deg: 20.0,"#),
            "settings of the automatic planner: leave out palm",
        ),
        (
            scene.replace(
                "palm: (xyz: (0.0, 0.0, 4.01), rpy: (3.141592653589793, 0.0, 0.0)),",
                "",
            ),
            "chooses the finger order and open posture itself",
        ),
        (
            scene
                .replace("palm: (xyz: (0.0, 0.0, 4.01), rpy: (3.141592653589793, 0.0, 0.0)),", "planner: (attempts: 0),")
                .replace(r#"search_order: ["finger2", "finger1", "finger3"],"#, ""),
            "Synthesize \"sphere\".planner.attempts: must be in 1..=10000000",
        ),
        (
            scene
                .replace("palm: (xyz: (0.0, 0.0, 4.01), rpy: (3.141592653589793, 0.0, 0.0)),", "planner: (attempts: 8), from_above_deg: 0.0,")
                .replace(r#"search_order: ["finger2", "finger1", "finger3"],"#, ""),
            "no triangle",
        ),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        assert_ne!(text, &scene, "case {i} did not change the scene");
        let f = Path::new("scenes").join(format!(".bad_{}_{i}.ron", std::process::id()));
        std::fs::write(&f, text).unwrap();
        let out = base.join(format!("out{i}"));
        let (code, o, err) = simrun(&[
            "run",
            f.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-render",
        ]);
        let _ = std::fs::remove_file(&f);
        assert_eq!(code, 2, "case {i}: {o}{err}");
        assert!(err.contains(f.to_str().unwrap()), "case {i}: {err}");
        assert!(err.contains(want), "case {i}: want {want:?} in {err}");
        assert!(
            !out.join("result.json").exists(),
            "case {i}: simulated anyway"
        );
        assert!(!err.contains("panicked"), "case {i}: {err}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// The actuated hand carries (its multibody root is welded to the moving
/// palm): pick-and-place passes with `drive: actuated`, and so does the tower
/// with joints rated 20 N·m, every block held with more normal force than
/// its weight over μ; at the default 1 N·m the Rowdy hand's grip is below
/// what a 1.5 kg block needs at μ 0.5 and the tower fails its checks.
#[test]
fn the_actuated_hand_carries_what_it_is_strong_enough_to_hold() {
    let d = tmp("actuated");
    let (code, out, err) = simrun(&[
        "run",
        "scenes/pick_place_actuated.ron",
        "--out",
        d.join("pp").to_str().unwrap(),
        "--no-render",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, err) = simrun(&[
        "run",
        "scenes/tower_actuated.ron",
        "--out",
        d.join("tower").to_str().unwrap(),
        "--no-render",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let r = result(&d.join("tower"));
    let carries = r["carries"].as_array().unwrap();
    assert_eq!(carries.len(), 16);
    // The carry's total normal force (the sum of its links' grip).
    let grip = |c: &serde_json::Value| -> f64 {
        c["grip"]
            .as_array()
            .unwrap()
            .iter()
            .map(|g| g[1].as_f64().unwrap())
            .sum()
    };
    for c in carries {
        let weight = c["weight"].as_f64().unwrap();
        assert!(grip(c) * 0.5 > weight, "{c}");
    }
    // At 1 N·m: the blocks slip out.
    let weak = std::fs::read_to_string(repo("scenes/tower_actuated.ron"))
        .unwrap()
        .replace("default_effort: 20.0", "default_effort: 1.0")
        .replace("\"../hands/", &format!("\"{}/", repo("hands")));
    let f = write(&d, "weak.ron", &weak);
    let (code, _, _) = simrun(&[
        "run",
        &f,
        "--out",
        d.join("weak").to_str().unwrap(),
        "--no-render",
    ]);
    assert_ne!(code, 0);
    let r = result(&d.join("weak"));
    assert_eq!(r["passed"], false);
    let c = &r["carries"][0];
    assert!(grip(c) * 0.5 < c["weight"].as_f64().unwrap(), "{c}");
}
