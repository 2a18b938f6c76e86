//! The grasps and protocol of a MuJoCo peer job (`benches/py/mujoco_validate.py`),
//! shared by `benches/validate.rs` and `examples/peer_job.rs`.

use grasplab::model::hand::Hand;
use grasplab::model::kinematics::JointKind;
use grasplab::synthesis::Grasp;
use grasplab::validate::{Protocol, Validator};

/// Per grasp: the object in the palm frame and every joint's pre-grasp and
/// closing target (`v`'s protocol: squeeze, overshoot), coupled followers at
/// their coupled values (a servo on a tendon-coupled joint then agrees with
/// its tendon; the script puts no servo on an `<equality joint>` follower).
pub fn grasp_jobs(hand: &Hand, v: &Validator, grasps: &[Grasp]) -> Vec<serde_json::Value> {
    grasps
        .iter()
        .map(|g| {
            let q = grasplab::validate::joint_vectors(hand, &g.joints, "joints").unwrap();
            let pre = match &g.pregrasp {
                None => hand.profile_starts(),
                Some(m) => grasplab::validate::joint_vectors(hand, m, "pregrasp").unwrap(),
            };
            let closed = v.closing_targets(&pre, &q);
            let mut joints = serde_json::Map::new();
            for (f, fin) in hand.fingers.iter().enumerate() {
                let (a, b) = (fin.chain.expand(&pre[f]), fin.chain.expand(&closed[f]));
                for (row, j) in fin.chain.joints.iter().enumerate() {
                    if j.kind != JointKind::Fixed {
                        joints.insert(
                            fin.joint_names[row].clone(),
                            serde_json::json!([a[row], b[row]]),
                        );
                    }
                }
            }
            let inv = grasplab::model::kinematics::inverse(&g.palm);
            serde_json::json!({"object_in_palm": inv, "joints": joints})
        })
        .collect()
}

/// The job's protocol: `p`'s timing, push, limits and material, MuJoCo's
/// stiff servos (kp 1000, kv 20), early failures with `early`, rest
/// decisions over 0.1 s with `rest`.
pub fn protocol_json(p: &Protocol, early: bool, rest: bool) -> serde_json::Value {
    serde_json::json!({
        "dt": p.dt,
        "close_steps": p.steps(p.close_time).max(1),
        "settle_steps": p.steps(p.settle),
        "push_steps": p.steps(p.duration),
        "acceleration": p.acceleration,
        "max_translation": p.max_translation,
        "max_rotation_deg": p.max_rotation_deg,
        "mu": p.mu,
        "density": p.density,
        "kp": 1000.0,
        "kv": 20.0,
        "armature": p.armature,
        "decide_early": early,
        "rest_window_steps": if rest { p.steps(0.1) } else { 0 },
        "rest_after_steps": p.steps(p.rest_after),
        "rest_margin": p.rest_margin,
        "rest_fraction": p.rest_fraction,
    })
}

/// The actuated drive's servos for MuJoCo (`v` an actuated validator of a
/// metre-unit hand, whose scene units are SI): per joint name, the position
/// servo's `kp` (N·m/rad or N/m), `kv`, force limit and armature — with
/// [`grasp_jobs`] of the same validator (targets past the squeeze by the
/// protocol's overshoot), the drive as simrun runs it.
pub fn servos_json(hand: &Hand, v: &Validator) -> serde_json::Value {
    let mut out = serde_json::Map::new();
    for (fin, servos) in hand.fingers.iter().zip(v.servos()) {
        for (row, (j, s)) in fin.chain.joints.iter().zip(servos).enumerate() {
            if j.kind != JointKind::Fixed {
                out.insert(
                    fin.joint_names[row].clone(),
                    serde_json::json!({
                        "kp": s.stiffness,
                        "kv": s.damping,
                        "force": s.max_force,
                        "armature": s.armature,
                    }),
                );
            }
        }
    }
    serde_json::Value::Object(out)
}
