use grasplab::collision::search::*;
use grasplab::collision::*;
use grasplab::model::hand::Hand;
use grasplab::model::kinematics::*;
use grasplab::model::TriMesh;
use std::path::Path;
fn main() {
    let h = Hand::load(Path::new("hands/three_finger.ron"), None).unwrap();
    let m = TriMesh::load(Path::new("objects/sphere.stl"), 1.0).unwrap();
    let target = Target::new(&m, &translation(0.0, 0.0, 4.0)).unwrap();
    let mut env = Environment::default();
    env.push(pose_of(&IDENTITY), ConvexBody::from_geometry(&h.palm));
    let placed: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    if !placed.is_empty() {
        let f0 = &h.fingers[0];
        let b0 = finger_bodies(f0);
        for (b, fr) in b0.iter().zip(f0.frames(&IDENTITY, &placed)) {
            env.push(pose_of(&fr), b.clone());
        }
    }
    let f = &h.fingers[1];
    let bodies = finger_bodies(f);
    let t0 = std::time::Instant::now();
    let (c, st) = recursive_ccd_search(
        f,
        &bodies,
        &IDENTITY,
        &f.profiles,
        &target,
        &env,
        &SearchOptions::default(),
    );
    println!(
        "{} candidates {:?} in {:?}; target dist {} int {} man {}; env dist {} int {}",
        c.len(),
        st,
        t0.elapsed(),
        target.counters.distance.get(),
        target.counters.intersection.get(),
        target.counters.manifold.get(),
        env.counters.distance.get(),
        env.counters.intersection.get()
    );
    for x in c.iter().take(5) {
        println!("{:?} {}", x.q, x.contacts.len());
    }
}
#[allow(dead_code)]
fn unused() {}
