//! Every check kind can come out false: for each, a scene where it fails
//! (exit 1, `passed: false`, that check failed with its measured value), and
//! the negative control of "held by friction alone" (μ = 0 drops the body).
//! A watchdog stop is a failed run with result.json, not bad input.

use std::path::{Path, PathBuf};

mod common;
use common::{check, result, simrun};

fn tmp(tag: &str) -> PathBuf {
    common::fresh_dir(&format!("verdicts-{tag}"))
}

/// Runs scene text (written to DIR/NAME.ron), physics only; exit code and result.json.
fn run(dir: &Path, name: &str, text: &str) -> (i32, serde_json::Value, String) {
    let p = dir.join(format!("{name}.ron"));
    std::fs::write(&p, text).unwrap();
    let out = dir.join(format!("out_{name}"));
    let (code, o, err) = simrun(&[
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-render",
        "--quiet",
    ]);
    assert!(out.join("result.json").exists(), "{name}: {o}{err}");
    (code, result(&out), err)
}

/// `scenes/pick_place.ron` with its hand path made absolute.
fn pick_place() -> String {
    let hands = std::fs::canonicalize("hands").unwrap();
    std::fs::read_to_string("scenes/pick_place.ron")
        .unwrap()
        .replace("../hands/", &format!("{}/", hands.display()))
}

fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

#[test]
fn pick_and_place_checks_fail_when_the_outcome_is_wrong() {
    let dir = tmp("pick");
    let good = pick_place();
    // The control: as committed, every check passes.
    let (code, r, err) = run(&dir, "good", &good);
    assert_eq!(code, 0, "{err}");
    assert_eq!(r["passed"], true);

    // μ = 0 on the fingers and the sphere: the three fingers close below the
    // sphere's equator, so normal forces alone cage it — still held (the
    // friction-alone control is the tower's side pinch, below).
    let slick = edit(
        &good,
        "friction: 1.0, angular_damping",
        "friction: 0.0, angular_damping",
    );
    let slick = edit(
        &slick,
        "three_finger.ron\", friction: 1.0",
        "three_finger.ron\", friction: 0.0",
    );
    let (code, r, _) = run(&dir, "mu0", &slick);
    assert_eq!(code, 0, "{r}");

    // The target moved 3 units while the tasks still place the sphere on the
    // pedestal: at_target measures the 3 units and fails; nothing else does.
    let far = edit(
        &good,
        "target: (xyz: (20.0, 0.0, 16.0))",
        "target: (xyz: (20.0, 3.0, 16.0))",
    );
    let far = edit(
        &far,
        "PickPlace(grasp: \"sphere\", objects: [\"sphere\"]),",
        "Approach(grasp: \"sphere\", object: \"sphere\"), Close(grasp: \"sphere\", object: \"sphere\"), \
         Place(grasp: \"sphere\", object: \"sphere\", target: (xyz: (20.0, 0.0, 16.0))),",
    );
    let (code, r, err) = run(&dir, "moved", &far);
    assert_eq!(code, 1, "{err}");
    let at = check(&r, "at_target_position");
    assert_eq!(at["passed"], false, "{at}");
    assert!((at["value"].as_f64().unwrap() - 3.0).abs() < 0.5, "{at}");
    assert_eq!(check(&r, "held")["passed"], true);
    assert_eq!(check(&r, "none_below")["passed"], true);
    let moved = good.clone();
    let moved_check = edit(
        &moved,
        "AtTarget(bodies: \"sphere\", position_tol: 0.5)",
        "AtTarget(bodies: \"sphere\", position_tol: 0.5, yaw_tol_deg: 3.0)",
    );
    let (code, r, _) = run(&dir, "yaw_ok", &moved_check);
    assert_eq!(code, 0, "the sphere is placed without turning: yaw passes");
    assert_eq!(check(&r, "at_target_yaw_deg")["passed"], true);
    // The target turned 90° about z while the tasks place the sphere unturned.
    let turned = edit(
        &moved_check,
        "target: (xyz: (20.0, 0.0, 16.0))",
        "target: (xyz: (20.0, 0.0, 16.0), rpy: (0.0, 0.0, 1.5707963267948966))",
    );
    let turned = edit(
        &turned,
        "PickPlace(grasp: \"sphere\", objects: [\"sphere\"]),",
        "Approach(grasp: \"sphere\", object: \"sphere\"), Close(grasp: \"sphere\", object: \"sphere\"), \
         Place(grasp: \"sphere\", object: \"sphere\", target: (xyz: (20.0, 0.0, 16.0))),",
    );
    let (code, r, _) = run(&dir, "yaw", &turned);
    assert_eq!(code, 1);
    let yaw = check(&r, "at_target_yaw_deg");
    assert_eq!(yaw["passed"], false);
    assert!((yaw["value"].as_f64().unwrap() - 90.0).abs() < 5.0, "{yaw}");

    // Held rotation has its own limit: 0.01° fails on the same good run.
    let strict = edit(
        &good,
        "Held(max_slip: 1.0)",
        "Held(max_slip: 1.0, max_rotation_deg: 0.01)",
    );
    let (code, r, _) = run(&dir, "rot", &strict);
    assert_eq!(code, 1);
    assert_eq!(check(&r, "held")["passed"], true);
    assert_eq!(check(&r, "held_rotation_deg")["passed"], false);

    // Placed off the pedestal's edge: the sphere rolls off after release.
    let edge = edit(
        &good,
        "target: (xyz: (20.0, 0.0, 16.0))",
        "target: (xyz: (24.0, 0.0, 16.0))",
    );
    let edge = edit(
        &edge,
        "Held(max_slip: 1.0),",
        "Held(max_slip: 1.0), MaxDrift(bodies: \"sphere\", max_drift: 0.3),",
    );
    let (code, r, _) = run(&dir, "edge", &edge);
    assert_eq!(code, 1);
    assert_eq!(
        check(&r, "none_below")["passed"],
        false,
        "{}",
        check(&r, "none_below")
    );
    assert_eq!(
        check(&r, "max_drift")["passed"],
        false,
        "{}",
        check(&r, "max_drift")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `scenes/tower.ron` reduced to its first block (one carry to the first
/// target), with `friction` on the blocks and the fingers.
fn one_block_tower(friction: f64) -> String {
    let hands = std::fs::canonicalize("hands").unwrap();
    let t = std::fs::read_to_string("scenes/tower.ron")
        .unwrap()
        .replace("../hands/", &format!("{}/", hands.display()));
    let t = edit(&t, "per_row: 8,", "per_row: 1,");
    let t = edit(&t, "rows: 2,", "rows: 1,");
    let t = edit(
        &t,
        "density: 1.0, friction: 0.5",
        &format!("density: 1.0, friction: {friction:?}"),
    );
    edit(
        &t,
        "rowdy.ron\", friction: 0.5",
        &format!("rowdy.ron\", friction: {friction:?}"),
    )
}

#[test]
fn a_pinch_at_zero_friction_drops_the_block() {
    let dir = tmp("mu0");
    // The control: the same one-block carry at the scene's friction (0.5) holds.
    let (code, r, err) = run(&dir, "mu05", &one_block_tower(0.5));
    assert_eq!(code, 0, "{err} {r}");
    assert!(check(&r, "held")["value"].as_f64().unwrap() < 1.0);
    // μ = 0: nothing but friction could hold a side pinch; the block is not
    // carried, and the run says so (exit 1).
    let (code, r, err) = run(&dir, "mu0", &one_block_tower(0.0));
    assert_eq!(code, 1, "{err}");
    assert_eq!(r["passed"], false);
    let held = check(&r, "held");
    assert_eq!(held["passed"], false, "{held}");
    assert!(held["value"].as_f64().unwrap() > 1.0, "{held}");
    assert_eq!(check(&r, "at_target_position")["passed"], false);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_squeeze_below_the_derived_grip_drops_the_block() {
    let dir = tmp("grip");
    // The tower's squeeze comes from the grip its grasp needs (safety 1);
    // 0.3 of that squeeze is not enough to carry the block: `held` fails.
    // (The grip rapier's contacts make grows steeply with the squeeze:
    // measured on this carry, safety 0.3 presses 1.1e6 in all, μ times that
    // below the block's weight, and the block drops; 0.4 presses 11–13e6 and
    // sits at the edge — it held or dropped as the rule waking sleeping
    // bodies before they are touched changed, so the control uses 0.3.)
    let t = edit(
        &one_block_tower(0.5),
        "grip: Some((safety: 1.0,",
        "grip: Some((safety: 0.3,",
    );
    let (code, r, err) = run(&dir, "weak", &t);
    assert_eq!(code, 1, "{err}");
    let sq = &r["squeeze"]["block"];
    assert!(sq["value"].as_f64().unwrap() < 0.1, "{sq}");
    let held = check(&r, "held");
    assert_eq!(held["passed"], false, "{held}");
    // Why: friction from the grip it makes cannot carry the weight.
    let carry = &r["carries"][0];
    let grip: f64 = carry["grip"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g[1].as_f64().unwrap())
        .sum();
    let weight = carry["weight"].as_f64().unwrap();
    assert!(0.5 * grip < weight, "grip {grip}, weight {weight}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_hand_driven_into_the_floor_fails_hand_clear() {
    let dir = tmp("clear");
    let hands = std::fs::canonicalize("hands").unwrap();
    let scene = |z: f64| {
        format!(
            r#"(name: "clear", world: (),
  bodies: [(name: "floor", shape: Box(size: (60.0, 60.0, 2.0)), kind: Static, pose: (xyz: (0.0, 0.0, -1.0)))],
  hand: (file: "{}/three_finger.ron", palm: (xyz: (0.0, 0.0, 30.0), rpy: (3.141592653589793, 0.0, 0.0))),
  tasks: [Move(to: (xyz: (0.0, 0.0, {z:?}), rpy: (3.141592653589793, 0.0, 0.0)))],
  camera: (eye: (40.0, -40.0, 30.0), target: (0.0, 0.0, 0.0)),
  checks: [HandClear(max_depth: 0.05)])"#,
            hands.display()
        )
    };
    // Lowered to 20 above the floor: clear.
    let (code, r, err) = run(&dir, "above", &scene(20.0));
    assert_eq!(code, 0, "{err} {r}");
    assert_eq!(check(&r, "hand_clear")["value"], 0.0);
    // Lowered to 5: the fingers (15 long) pass through the floor, which
    // rapier never reports for a kinematic body; the check measures it.
    let (code, r, _) = run(&dir, "through", &scene(5.0));
    assert_eq!(code, 1);
    let c = check(&r, "hand_clear");
    assert_eq!(c["passed"], false, "{c}");
    assert!(c["value"].as_f64().unwrap() > 1.0, "{c}");
    assert_eq!(c["worst_body"], "floor");
    let _ = std::fs::remove_dir_all(&dir);
}

const BOX: &str = r#"(name: "x", world: (duration: DURATION, bounds: ((-50.0, -50.0, BOTTOM), (50.0, 50.0, 50.0))),
  bodies: [FLOOR(name: "b", shape: Box(size: (2.0, 4.0, 1.0)), kind: Dynamic, pose: (xyz: (0.0, 0.0, Z), rpy: (ROLL, 0.0, 0.0)),
            target: (xyz: (0.0, 0.0, 0.5)))],
  camera: (eye: (10.0, -10.0, 6.0), target: (0.0, 0.0, 0.0)),
  TASKS
  checks: [CHECKS])"#;

fn box_scene(
    duration: f64,
    bottom: f64,
    floor: bool,
    z: f64,
    roll: f64,
    tasks: &str,
    checks: &str,
) -> String {
    BOX.replace("DURATION", &format!("{duration:?}"))
        .replace("BOTTOM", &format!("{bottom:?}"))
        .replace(
            "FLOOR",
            if floor {
                r#"(name: "floor", shape: Box(size: (40.0, 40.0, 1.0)), kind: Static, pose: (xyz: (0.0, 0.0, -0.5))), "#
            } else {
                ""
            },
        )
        .replace("ROLL", &format!("{roll:?}"))
        .replace("Z", &format!("{z:?}"))
        .replace("TASKS", tasks)
        .replace("CHECKS", checks)
}

#[test]
fn world_checks_fail_and_a_watchdog_stop_is_a_failed_run() {
    let dir = tmp("box");
    // Resting flat on the floor at its target: every check passes.
    let all = "AtTarget(bodies: \"b\", position_tol: 0.1, tilt_tol_deg: 3.0), AllAtRest(max_speed: 1.0), NoneBelow(z_min: 0.4, during: true)";
    let (code, r, err) = run(
        &dir,
        "rest",
        &box_scene(1.0, -10.0, true, 0.5, 0.0, "", all),
    );
    assert_eq!(code, 0, "{err} {r}");
    // Still falling when the run ends: not at rest.
    let (code, r, _) = run(
        &dir,
        "moving",
        &box_scene(0.1, -10.0, true, 30.0, 0.0, "", "AllAtRest(max_speed: 1.0)"),
    );
    assert_eq!(code, 1);
    let c = check(&r, "all_at_rest");
    assert!(
        c["passed"] == false && c["value"].as_f64().unwrap() > 50.0,
        "{c}"
    );
    // Lying on its long side: the position may pass, the tilt (90°) fails.
    let (code, r, _) = run(
        &dir,
        "tilt",
        &box_scene(
            1.0,
            -10.0,
            true,
            2.0,
            std::f64::consts::FRAC_PI_2,
            "",
            "AtTarget(bodies: \"b\", position_tol: 2.0, tilt_tol_deg: 3.0)",
        ),
    );
    assert_eq!(code, 1);
    let t = check(&r, "at_target_tilt_deg");
    assert!(
        t["passed"] == false && (t["value"].as_f64().unwrap() - 90.0).abs() < 2.0,
        "{t}"
    );
    // Dropped onto the floor from 10: below a z_min of 5 once it lands.
    let (code, r, _) = run(
        &dir,
        "below",
        &box_scene(
            1.0,
            -10.0,
            true,
            10.0,
            0.0,
            "",
            "NoneBelow(z_min: 5.0, during: true)",
        ),
    );
    assert_eq!(code, 1);
    assert_eq!(check(&r, "none_below")["passed"], false);
    // A task list longer than the run: tasks_done fails.
    let (code, r, _) = run(
        &dir,
        "tasks",
        &box_scene(
            0.5,
            -10.0,
            true,
            0.5,
            0.0,
            "tasks: [Wait(duration: 2.0)],",
            "",
        ),
    );
    assert_eq!(code, 1);
    assert_eq!(check(&r, "tasks_done")["passed"], false);
    // No floor: the box falls out of the world's bounds; the watchdog stops
    // the run, result.json says why, exit 1 (not 2: the input was fine).
    let (code, r, err) = run(
        &dir,
        "watchdog",
        &box_scene(5.0, -5.0, false, 0.5, 0.0, "", "NoneBelow(z_min: -100.0)"),
    );
    assert_eq!(code, 1, "{err}");
    assert_eq!(r["passed"], false);
    let w = check(&r, "watchdog");
    assert_eq!(w["passed"], false);
    let why = r["stopped"].as_str().unwrap();
    assert!(why.contains("\"b\"") && why.contains("bounds"), "{why}");
    assert!(r["sim_time_s"].as_f64().unwrap() < 5.0);
    assert!(err.contains("watchdog"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
