//! `simrun plan`'s planner as a bench binary with medians (BENCHMARKS.md).
//! For each hand × object: `ATTEMPTS` approaches (seed 0, 4 rolls, touching
//! palm, both stages, closing path required clear), every distinct
//! force-closure grasp kept (`grasps = ATTEMPTS`). Measured, medians over `N`
//! repetitions of the same deterministic run, one thread and two threads in
//! the same process: wall time, time to the first kept grasp (in attempt
//! order, one thread), distinct force-closure grasps per second per core (one
//! thread), best ε, and the 2-thread speed-up.
//! `cargo bench --bench plan` measures (N = 3); `cargo test --benches` runs
//! each case once with few attempts. Extra meshes (e.g. public dataset
//! objects that are not shipped) join the robot-hand rows through
//! `GRASPLAB_BENCH_MESHES=path[:scale],…`.

use grasplab::mechanics::{ConeSpec, ContactModel};
use grasplab::model::hand::Hand;
use grasplab::model::TriMesh;
use grasplab::synthesis::planner::{PlanSettings, Planner};
use std::path::Path;

mod common;
use common::median;

struct Case {
    hand: &'static str,
    root: Option<&'static str>,
    steps: Option<u32>,
    object: String,
    scale: f64,
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let (n, attempts) = if bench { (3, 32) } else { (1, 4) };
    let mut cases = Vec::new();
    for hand in [
        "hands/three_finger.ron",
        "hands/rowdy.ron",
        "hands/prototype1.ron",
    ] {
        for o in ["sphere", "rook", "rabbit"] {
            cases.push(Case {
                hand,
                root: None,
                steps: None,
                object: format!("objects/{o}.stl"),
                scale: 1.0,
            });
        }
    }
    let mut robot_meshes: Vec<(String, f64)> = vec![
        ("objects/sphere.stl".into(), 0.009),
        ("objects/rook.stl".into(), 0.01),
        ("objects/rabbit.stl".into(), 0.01),
    ];
    if let Ok(extra) = std::env::var("GRASPLAB_BENCH_MESHES") {
        for item in extra.split(',').filter(|s| !s.is_empty()) {
            let (p, s) = item.split_once(':').unwrap_or((item, "1"));
            robot_meshes.push((p.to_string(), s.parse().expect("scale")));
        }
    }
    for (o, s) in robot_meshes {
        cases.push(Case {
            hand: "hands/robot16/robot16.urdf",
            root: Some("hands/robot16"),
            steps: Some(4),
            object: o,
            scale: s,
        });
    }
    println!("| hand | object | triangles | steps | attempts | FC distinct | first grasp (1 thread) | grasps/s per core | best ε | 1 thread | 2 threads | speed-up | stage 1 only (1 thread) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for c in &cases {
        let hand = Hand::load(Path::new(c.hand), c.root.map(Path::new)).unwrap();
        let object = TriMesh::load(Path::new(&c.object), c.scale).unwrap();
        let pf = ConeSpec {
            model: ContactModel::Pf,
            edges: 8,
            q: 2,
        };
        let p = Planner::new(&hand, &object)
            .object_name(c.object.clone())
            .contact(pf, 0.5)
            .settings(PlanSettings {
                attempts,
                grasps: attempts,
                steps: c.steps,
                ..Default::default()
            });
        let (mut t1, mut t2, mut first) = (Vec::new(), Vec::new(), Vec::new());
        let mut last = None;
        for _ in 0..n {
            let r = p.run(1).unwrap();
            t1.push(r.time_s);
            first.push(r.first_grasp_s.unwrap_or(f64::NAN));
            let r2 = p.run(2).unwrap();
            t2.push(r2.time_s);
            assert_eq!(r.grasps.len(), r2.grasps.len(), "thread-independent");
            last = Some(r);
        }
        let r = last.unwrap();
        let (m1, m2) = (median(t1), median(t2));
        // Stage 1 only (no ε improvement), one thread.
        let mut q = p.settings.clone();
        q.improve = false;
        let s1 = p.clone().settings(q);
        let mut ts = Vec::new();
        let mut rs = None;
        for _ in 0..n {
            let r = s1.run(1).unwrap();
            ts.push(r.time_s);
            rs = Some(r);
        }
        let rs = rs.unwrap();
        let stage1 = format!(
            "{} in {:.2} s: {:.1}/s, best ε {}",
            rs.grasps.len(),
            median(ts.clone()),
            rs.grasps.len() as f64 / median(ts),
            rs.grasps
                .first()
                .and_then(|g| g.epsilon)
                .map(|e| format!("{e:.4}"))
                .unwrap_or_else(|| "–".into())
        );
        println!(
            "| {} | {} | {} | {} | {} | {} | {:.3} s | {:.1} | {} | {:.2} s | {:.2} s | {:.2}× | {} |",
            hand.name,
            Path::new(&c.object)
                .file_stem()
                .unwrap()
                .to_string_lossy(),
            object.triangles.len(),
            c.steps
                .map(|s| s.to_string())
                .unwrap_or_else(|| "hand's".into()),
            r.attempts,
            r.grasps.len(),
            median(first),
            r.grasps.len() as f64 / m1,
            r.grasps
                .first()
                .and_then(|g| g.epsilon)
                .map(|e| format!("{e:.4}"))
                .unwrap_or_else(|| "–".into()),
            m1,
            m2,
            m1 / m2,
            stage1
        );
    }
}
