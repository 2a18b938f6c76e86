//! The MuJoCo peer job of `benches/py/mujoco_validate.py` for any MJCF hand
//! and a plan file (how README's public-hand MuJoCo numbers were made):
//!
//! `cargo run --release --example peer_job -- HAND.xml OBJECT.stl SCALE PLAN.json PALM_BODY JOB.json`
//! then `target/benchvenv/bin/python benches/py/mujoco_validate.py JOB.json`.
//!
//! Per grasp: the object in the palm body's frame, and every joint's
//! pre-grasp and closing target (the default protocol's squeeze), coupled
//! followers at their coupled values (so that a servo on a tendon-coupled
//! joint agrees with its tendon); the default protocol, full pushes.
use grasplab::model::hand::Hand;
use grasplab::model::TriMesh;
use grasplab::validate::{Protocol, Validator};
use std::path::Path;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    assert!(
        a.len() == 7,
        "usage: peer_job HAND.xml OBJECT.stl SCALE PLAN.json PALM_BODY JOB.json"
    );
    let (hand_f, obj_f, scale, plan_f, palm_body, out) = (
        &a[1],
        &a[2],
        a[3].parse::<f64>().unwrap(),
        &a[4],
        &a[5],
        &a[6],
    );
    let hand = Hand::load(Path::new(hand_f), None).unwrap();
    let object = TriMesh::load(Path::new(obj_f), scale).unwrap();
    let grasps = grasplab::validate::read_grasps(Path::new(plan_f)).unwrap();
    let fast = Validator::new(&hand, &object);
    let p = Protocol::default();
    let mut js = Vec::new();
    for g in &grasps {
        let q = grasplab::validate::joint_vectors(&hand, &g.joints, "joints").unwrap();
        let pre = match &g.pregrasp {
            None => hand.profile_starts(),
            Some(m) => grasplab::validate::joint_vectors(&hand, m, "pregrasp").unwrap(),
        };
        let closed = fast.closing_targets(&pre, &q);
        let mut joints = serde_json::Map::new();
        for (f, fin) in hand.fingers.iter().enumerate() {
            let (a, b) = (fin.chain.expand(&pre[f]), fin.chain.expand(&closed[f]));
            for row in 0..fin.chain.joints.len() {
                if fin.chain.joints[row].kind == grasplab::model::kinematics::JointKind::Fixed {
                    continue;
                }
                joints.insert(
                    fin.joint_names[row].clone(),
                    serde_json::json!([a[row], b[row]]),
                );
            }
        }
        let inv = grasplab::model::kinematics::inverse(&g.palm.matrix());
        js.push(serde_json::json!({"object_in_palm": inv, "joints": joints}));
    }
    let job = serde_json::json!({
        "model": std::fs::canonicalize(hand_f).unwrap(),
        "drop_equalities": false,
        "mesh": std::fs::canonicalize(obj_f).unwrap(),
        "scale": scale,
        "palm_body": palm_body,
        "protocol": {
            "dt": p.dt, "close_steps": p.steps(p.close_time).max(1), "settle_steps": p.steps(p.settle),
            "push_steps": p.steps(p.duration), "acceleration": p.acceleration,
            "max_translation": p.max_translation, "max_rotation_deg": p.max_rotation_deg,
            "mu": p.mu, "density": p.density, "kp": 1000.0, "kv": 20.0, "armature": p.armature,
            "decide_early": false, "rest_window_steps": 0, "rest_after_steps": p.steps(p.rest_after),
            "rest_margin": p.rest_margin, "rest_fraction": p.rest_fraction,
        },
        "grasps": js,
    });
    std::fs::write(out, job.to_string()).unwrap();
}
