//! The two-stage planner on the ten experiment scenes: force closure in stage 1,
//! ε never decreasing in stage 2, every ε reproduced by the `simrun quality`
//! path from the reported contacts, physically valid grasps, determinism; and
//! the negative results (unreachable object, no force closure).

use grasplab::collision::search::finger_bodies;
use grasplab::collision::{ConvexBody, Obstacle, Target};
use grasplab::geom::pose_of;
use grasplab::mechanics::json::parse_quality_request;
use grasplab::mechanics::{evaluate, QualityOptions, WrenchSpace};
use grasplab::synthesis::scene::LoadedScene;
use parry3d_f64::query::PointQuery;
use std::path::Path;
use std::sync::OnceLock;

type Run = (
    LoadedScene,
    grasplab::synthesis::GraspResult,
    serde_json::Value,
);

fn runs() -> &'static Vec<Run> {
    static RUNS: OnceLock<Vec<Run>> = OnceLock::new();
    RUNS.get_or_init(|| {
        grasplab::synthesis::experiments::scene_files(Path::new("scenes/experiments"))
            .unwrap()
            .into_iter()
            .map(|p| {
                let s = LoadedScene::load(&p).unwrap();
                let r = s.run(false).unwrap();
                let j = serde_json::to_value(s.report(&r)).unwrap();
                (s, r, j)
            })
            .collect()
    })
}

fn epsilon_via_quality(v: &serde_json::Value) -> (bool, f64) {
    let req = parse_quality_request(&v.to_string()).unwrap();
    let ws = WrenchSpace::new(&req.contacts, req.spec, req.center, req.torque_scale, None).unwrap();
    let q = evaluate(
        &ws,
        QualityOptions {
            volume: false,
            ..Default::default()
        },
    )
    .unwrap();
    (q.force_closure, q.epsilon)
}

#[test]
fn ten_experiments_reach_force_closure_and_stage_two_never_lowers_epsilon() {
    let rs = runs();
    assert_eq!(rs.len(), 10);
    for (s, r, _) in rs {
        let name = &s.scene.name;
        assert!(r.failure.is_none(), "{name}: {:?}", r.failure);
        assert_eq!(r.stages.len(), 2, "{name}");
        assert!(
            r.stages[0].force_closure && r.stages[0].epsilon > 0.0,
            "{name}"
        );
        assert!(r.stages[1].force_closure, "{name}");
        assert!(
            r.stages[1].epsilon >= r.stages[0].epsilon,
            "{name}: {:?}",
            r.stages
        );
        // The thesis's table counts: stage 2 has searched every finger.
        assert_eq!(r.stages[1].fingers_searched, s.hand.fingers.len(), "{name}");
        assert!(r.stages[0].fingers_searched >= 1);
    }
}

#[test]
fn every_reported_epsilon_is_reproduced_by_simrun_quality_on_the_reported_contacts() {
    for (s, r, j) in runs() {
        let (fc1, e1) = epsilon_via_quality(&j["stage1_contacts"]);
        let (fc2, e2) = epsilon_via_quality(&j["contacts"]);
        assert!(fc1 && fc2, "{}", s.scene.name);
        assert_eq!(e1, r.stages[0].epsilon, "{}", s.scene.name);
        assert_eq!(e2, r.stages[1].epsilon, "{}", s.scene.name);
        assert_eq!(j["stages"][1]["epsilon"].as_f64().unwrap(), e2);
        // The schema carries t, μ, edges, model, torque scale and centre.
        let c0 = &j["contacts"]["contacts"][0];
        assert!(c0["t"].is_array() && c0["mu"] == 0.5);
        assert_eq!(j["contacts"]["cone_edges"], 8);
        assert_eq!(j["contacts"]["model"], "PF");
        assert!(j["contacts"]["torque_scale"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn grasps_are_physically_valid() {
    for (s, r, _) in runs() {
        let name = &s.scene.name;
        let target = Target::new(&s.object, &s.scene.object.pose.matrix()).unwrap();
        let palm = s.scene.palm.matrix();
        let mut placed: Vec<(parry3d_f64::math::Pose, ConvexBody, usize)> = Vec::new();
        for (f, fin) in s.hand.fingers.iter().enumerate() {
            let bodies = finger_bodies(fin);
            for (b, fr) in bodies.iter().zip(fin.frames(&palm, &r.final_joints[f])) {
                let p = pose_of(&fr);
                // No link penetrates the object.
                assert!(
                    b.is_empty() || !target.intersects(b, &p),
                    "{name}: finger {} penetrates the object",
                    fin.name
                );
                placed.push((p, b.clone(), f));
            }
        }
        // No link of one finger penetrates another finger or the palm.
        let mut env = grasplab::collision::Environment::default();
        env.push(pose_of(&palm), ConvexBody::from_geometry(&s.hand.palm));
        for (p, b, f) in &placed {
            let mut others = grasplab::collision::Environment::default();
            for (q, c, g) in &placed {
                if g != f {
                    others.push(*q, c.clone());
                }
            }
            assert!(
                b.is_empty() || !others.intersects(b, p),
                "{name}: finger {f} penetrates another finger"
            );
            assert!(
                b.is_empty() || !env.intersects(b, p),
                "{name}: finger {f} penetrates the palm"
            );
        }
        // Every contact lies on the object surface (object frame).
        for c in &r.contacts {
            let pt = parry3d_f64::math::Vector::new(c.p[0], c.p[1], c.p[2]);
            let proj = target.shape.project_local_point(pt, false);
            assert!(
                (proj.point - pt).length() < 1e-6,
                "{name}: contact {:?} off the surface",
                c.p
            );
            let nl = (c.n[0] * c.n[0] + c.n[1] * c.n[1] + c.n[2] * c.n[2]).sqrt();
            assert!((nl - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn synthesis_is_deterministic() {
    let p = Path::new("scenes/experiments/04_rowdy_sphere.ron");
    let a = LoadedScene::load(p).unwrap();
    let ra = a.run(false).unwrap();
    let rb = a.run(false).unwrap();
    assert_eq!(ra.final_joints, rb.final_joints);
    assert_eq!(ra.contacts, rb.contacts);
    assert_eq!(ra.stages[1].epsilon, rb.stages[1].epsilon);
    let first = runs()
        .iter()
        .find(|(s, ..)| s.path.ends_with("04_rowdy_sphere.ron"))
        .unwrap();
    assert_eq!(first.1.final_joints, ra.final_joints);
}

#[test]
fn committed_scenes_are_the_generator_output() {
    for (name, s) in grasplab::synthesis::experiments::scenes(Path::new(".")).unwrap() {
        let text = std::fs::read_to_string(Path::new("scenes/experiments").join(name)).unwrap();
        assert_eq!(
            text,
            grasplab::synthesis::experiments::to_ron(&s),
            "{name} is stale: run `simrun generate-scenes`"
        );
    }
}

fn write_scene(dir: &Path, name: &str, body: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn unreachable_object_and_missing_closure_are_results_with_exit_1() {
    let dir = std::env::temp_dir().join(format!("grasplab-syn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let root = std::env::current_dir().unwrap();
    let hand = root.join("hands/three_finger.ron");
    let sphere = root.join("objects/sphere.stl");
    // Far away: no finger touches, no palm contact.
    let far = write_scene(
        &dir,
        "far.ron",
        &format!(
            r#"(name: "far", hand: {hand:?}, object: (file: {sphere:?}, pose: (xyz: (0.0, 0.0, 60.0))))"#
        ),
    );
    let s = LoadedScene::load(&far).unwrap();
    let r = s.run(false).unwrap();
    let why = r.failure.clone().unwrap();
    assert!(
        why.contains("no force-closure grasp") && why.contains("no contact candidates"),
        "{why}"
    );
    assert!(!r.stages[0].force_closure && r.stages.len() == 1);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_simrun"))
        .args(["grasp", far.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("finger \"finger2\": no contact candidates")
    );
    // Pinned profiles (a range of zero at an open posture) keep a finger
    // from moving: with finger2 and finger3 pinned, all three are searched,
    // the pinned two find no candidates and stay open, and finger1 — which
    // wraps the sphere with three links — closes the grasp alone.
    let pinned = "[(start: -0.6, end: -0.6, steps: 1), (start: 0.0, end: 0.0, steps: 1), (start: 0.0, end: 0.0, steps: 1)]";
    let scene = |name: &str, pins: &[&str]| {
        let p: Vec<String> = pins.iter().map(|f| format!("{f:?}: {pinned}")).collect();
        write_scene(
            &dir,
            name,
            &format!(
                r#"(name: "one", hand: {hand:?}, object: (file: {sphere:?}, pose: (xyz: (0.0, 0.0, 4.0))),
                   search_order: ["finger1", "finger2", "finger3"], profiles: {{{}}})"#,
                p.join(", ")
            ),
        )
    };
    let s = LoadedScene::load(&scene("one.ron", &["finger2", "finger3"])).unwrap();
    let r = s.run(false).unwrap();
    assert!(r.failure.is_none(), "{:?}", r.failure);
    let f = |n: &str| &r.fingers[s.hand.finger(n).unwrap()];
    assert!(f("finger1").joints.is_some() && f("finger1").candidates > 0);
    for n in ["finger2", "finger3"] {
        assert!(f(n).stage > 0, "{n} was searched");
        assert!(
            f(n).joints.is_none() && f(n).candidates == 0,
            "{n}: {:?}",
            f(n)
        );
    }
    assert_eq!(r.stages[0].fingers_added, vec!["finger1".to_string()]);
    // All three pinned: no finger moves, no force closure (a result, not an error).
    let s = LoadedScene::load(&scene("none.ron", &["finger1", "finger2", "finger3"])).unwrap();
    let r = s.run(false).unwrap();
    assert!(r.failure.is_some() && r.fingers.iter().all(|f| f.joints.is_none()));
    // Bad scenes are errors naming the place.
    let bad = write_scene(
        &dir,
        "bad.ron",
        &format!(
            r#"(name: "b", hand: {hand:?}, object: (file: {sphere:?}), search_order: ["thumb"])"#
        ),
    );
    let e = LoadedScene::load(&bad).err().unwrap().to_string();
    assert!(
        e.contains("bad.ron") && e.contains("search_order[0]") && e.contains("thumb"),
        "{e}"
    );
    let bad = write_scene(
        &dir,
        "bad2.ron",
        &format!(
            r#"(name: "b", hand: {hand:?}, object: (file: {sphere:?}), profiles: {{"finger1": [(start: 0.0, end: 9.0, steps: 8), (start: 0.0, end: 1.0, steps: 8), (start: 0.0, end: 1.0, steps: 8)]}})"#
        ),
    );
    let e = LoadedScene::load(&bad).err().unwrap().to_string();
    assert!(
        e.contains("profiles[\"finger1\"][0]") && e.contains("limits"),
        "{e}"
    );
    let bad = write_scene(
        &dir,
        "bad3.ron",
        r#"(name: "b", hand: "nohand.ron", object: (file: "x.stl"))"#,
    );
    let e = LoadedScene::load(&bad).err().unwrap().to_string();
    assert!(
        e.contains("bad3.ron") && e.contains("hand") && e.contains("nohand.ron"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
