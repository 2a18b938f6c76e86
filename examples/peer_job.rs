//! The MuJoCo peer job of `benches/py/mujoco_validate.py` for any MJCF hand
//! and a plan file (how README's public-hand MuJoCo numbers were made):
//!
//! `cargo run --release --example peer_job -- HAND.xml OBJECT.stl SCALE PLAN.json PALM_BODY JOB.json`
//! then `target/benchvenv/bin/python benches/py/mujoco_validate.py JOB.json`.
//!
//! Per grasp: the object in the palm body's frame, and every joint's
//! pre-grasp and closing target (the default protocol's squeeze), coupled
//! followers at their coupled values (so that a servo on a tendon-coupled
//! joint agrees with its tendon); the default protocol, full pushes. With a
//! last argument `actuated`: the actuated drive's targets (past the squeeze
//! by the overshoot) and its servos (gains, force limits, armature) instead
//! of the stiff unlimited servos that stand in for the kinematic drive.
use grasplab::model::hand::Hand;
use grasplab::model::TriMesh;
use grasplab::validate::{Protocol, Validator};
use std::path::Path;

#[path = "../benches/common/peer_job.rs"]
mod peer_job;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    assert!(
        a.len() == 7 || a.len() == 8 && a[7] == "actuated",
        "usage: peer_job HAND.xml OBJECT.stl SCALE PLAN.json PALM_BODY JOB.json [actuated]"
    );
    let actuated = a.len() == 8;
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
    let fast = Validator::new(&hand, &object).drive(grasplab::validate::Drive::Kinematic);
    let act = Validator::new(&hand, &object).drive(grasplab::validate::Drive::Actuated);
    let v = if actuated { &act } else { &fast };
    let js = peer_job::grasp_jobs(&hand, v, &grasps);
    let mut job = serde_json::json!({
        "model": std::fs::canonicalize(hand_f).unwrap(),
        "drop_equalities": false,
        "mesh": std::fs::canonicalize(obj_f).unwrap(),
        "scale": scale,
        "palm_body": palm_body,
        "protocol": peer_job::protocol_json(&Protocol::default(), false, false),
        "grasps": js,
    });
    if actuated {
        job["servos"] = peer_job::servos_json(&hand, &act);
    }
    std::fs::write(out, job.to_string()).unwrap();
}
