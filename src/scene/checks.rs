//! The checks of a task scene, evaluated on the world at the end of the run
//! and on what the run observed (carries, the lowest body, a watchdog stop).
//! Each check gives `{"name","passed","value","limit"}` in `result.json`.

use super::load::Scene;
use super::spec::Check;
use super::task::Controller;
use crate::geom::Mat4;
use crate::model::kinematics::origin_distance;
use crate::physics::{BodyKind, World};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// What the run observed for the checks, beyond the final world.
#[derive(Debug, Clone, Default)]
pub struct Observed {
    /// The lowest dynamic body centre (z) over the run, when a check asks for
    /// it (else the start's).
    pub lowest_ever: f64,
    /// The watchdog's message when it stopped the run.
    pub failure: Option<String>,
    /// The hand's deepest penetration into a static body over the run and
    /// that body (tracked when a `HandClear` check asks).
    pub hand_depth: (f64, Option<usize>),
}

/// Whether `name` matches `pattern` (a name, or a prefix ending in `*`).
pub fn matches(pattern: &str, name: &str) -> bool {
    match pattern.strip_suffix('*') {
        Some(p) => name.starts_with(p),
        None => pattern == name,
    }
}

/// Yaw (about world z) of a pose, radians.
fn yaw_of(m: &Mat4) -> f64 {
    m[1][0].atan2(m[0][0])
}

/// The scene's dynamic bodies: dynamic and not the hand's (an actuated
/// hand's links are dynamic bodies named `hand/…`; the checks are about the
/// objects).
pub fn scene_dynamic(world: &World) -> Vec<usize> {
    (0..world.bodies.len())
        .filter(|&i| {
            world.bodies[i].kind == BodyKind::Dynamic && !world.bodies[i].name.starts_with("hand/")
        })
        .collect()
}

/// The lowest dynamic body centre (world z) now, the hand's left out; +∞
/// without dynamic bodies.
pub fn lowest(world: &World) -> f64 {
    scene_dynamic(world)
        .into_iter()
        .map(|i| world.pose(i)[2][3])
        .fold(f64::INFINITY, f64::min)
}

/// One verdict of `result.json` (fields in the order the file writes them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckResult {
    /// The limit it was held to (null for `tasks_done` and `watchdog`).
    pub limit: Option<f64>,
    /// The check's name (`held`, `at_target_position`, …).
    pub name: String,
    /// Whether it passed.
    pub passed: bool,
    /// `max_drift`: seconds since the last release (null: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub since_release_s: Option<Option<f64>>,
    /// The measured value (a number, or a boolean or text).
    pub value: Value,
    /// `hand_clear`, `max_drift`: the body that made the worst value (null: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst_body: Option<Option<String>>,
}

fn check(name: &str, passed: bool, value: Value, limit: f64) -> CheckResult {
    CheckResult {
        limit: Some(limit),
        name: name.into(),
        passed,
        since_release_s: None,
        value,
        worst_body: None,
    }
}

fn flag(name: &str, passed: bool, value: Value) -> CheckResult {
    CheckResult {
        limit: None,
        ..check(name, passed, value, 0.0)
    }
}

/// Every check of the scene, in file order, after `tasks_done` (when there
/// are tasks) and before `watchdog` (when it stopped the run).
pub fn evaluate(
    scene: &Scene,
    world: &World,
    ctrl: &Controller,
    seen: &Observed,
) -> Vec<CheckResult> {
    let s = &scene.spec;
    let names: Vec<&str> = world.bodies.iter().map(|b| b.name.as_str()).collect();
    let dynamic = scene_dynamic(world);
    let mut checks = Vec::new();
    if !s.tasks.is_empty() {
        let done = ctrl.done();
        checks.push(flag("tasks_done", done, done.into()));
    }
    for c in &s.checks {
        match c {
            Check::AllAtRest { max_speed } => {
                let v = dynamic.iter().map(|&b| world.speed(b)).fold(0.0, f64::max);
                checks.push(check("all_at_rest", v <= *max_speed, v.into(), *max_speed));
            }
            Check::NoneBelow { z_min, during } => {
                let z = if *during {
                    seen.lowest_ever
                } else {
                    lowest(world)
                };
                checks.push(check("none_below", z >= *z_min, z.into(), *z_min));
            }
            Check::AtTarget {
                bodies: pat,
                position_tol,
                yaw_tol_deg,
                tilt_tol_deg,
            } => {
                let (mut worst, mut worst_yaw, mut worst_tilt, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
                for &b in &dynamic {
                    let (Some(t), true) = (scene.target(b), matches(pat, names[b])) else {
                        continue;
                    };
                    n += 1;
                    let p = world.pose(b);
                    worst = worst.max(origin_distance(&p, &t));
                    let mut dy = (yaw_of(&p) - yaw_of(&t)).to_degrees().rem_euclid(360.0);
                    if dy > 180.0 {
                        dy = 360.0 - dy;
                    }
                    worst_yaw = worst_yaw.max(dy);
                    let cz = (0..3).map(|k| p[k][2] * t[k][2]).sum::<f64>();
                    worst_tilt = worst_tilt.max(cz.clamp(-1.0, 1.0).acos().to_degrees());
                }
                checks.push(check(
                    "at_target_position",
                    n > 0 && worst <= *position_tol,
                    worst.into(),
                    *position_tol,
                ));
                if let Some(y) = yaw_tol_deg {
                    checks.push(check(
                        "at_target_yaw_deg",
                        n > 0 && worst_yaw <= *y,
                        worst_yaw.into(),
                        *y,
                    ));
                }
                if let Some(y) = tilt_tol_deg {
                    checks.push(check(
                        "at_target_tilt_deg",
                        n > 0 && worst_tilt <= *y,
                        worst_tilt.into(),
                        *y,
                    ));
                }
            }
            Check::Held {
                max_slip,
                max_rotation_deg,
            } => {
                let some = !ctrl.carries.is_empty();
                let v = ctrl.carries.iter().map(|c| c.max_slip).fold(0.0, f64::max);
                checks.push(check("held", some && v <= *max_slip, v.into(), *max_slip));
                let r = ctrl
                    .carries
                    .iter()
                    .map(|c| c.max_slip_deg)
                    .fold(0.0, f64::max);
                checks.push(check(
                    "held_rotation_deg",
                    some && r <= *max_rotation_deg,
                    r.into(),
                    *max_rotation_deg,
                ));
            }
            Check::HandClear { max_depth } => {
                let (d, b) = seen.hand_depth;
                let mut c = check("hand_clear", d <= *max_depth, d.into(), *max_depth);
                c.worst_body = Some(b.map(|b| names[b].to_string()));
                checks.push(c);
            }
            Check::MaxDrift {
                bodies: pat,
                max_drift,
            } => checks.push(drift_check(world, ctrl, &dynamic, &names, pat, *max_drift)),
        }
    }
    if let Some(f) = &seen.failure {
        checks.push(flag("watchdog", false, f.as_str().into()));
    }
    checks
}

/// `MaxDrift`: the largest drift of a matching body since the last release,
/// and the body that made it.
fn drift_check(
    world: &World,
    ctrl: &Controller,
    dynamic: &[usize],
    names: &[&str],
    pat: &str,
    limit: f64,
) -> CheckResult {
    let worst = ctrl.last_release.as_ref().map(|(_, poses)| {
        dynamic
            .iter()
            .filter(|&&b| matches(pat, names[b]))
            .map(|&b| (origin_distance(&world.pose(b), &poses[b]), b))
            .fold(
                (0.0, None),
                |acc, (d, b)| {
                    if d >= acc.0 {
                        (d, Some(b))
                    } else {
                        acc
                    }
                },
            )
    });
    let v = worst.map(|w| w.0);
    let worst = worst.and_then(|w| w.1).map(|b| names[b].to_string());
    let ok = v.is_some_and(|v| v <= limit);
    let stood = ctrl.last_release.as_ref().map(|(t, _)| world.time - t);
    let mut c = check("max_drift", ok, v.into(), limit);
    c.since_release_s = Some(stood);
    c.worst_body = Some(worst);
    c
}
