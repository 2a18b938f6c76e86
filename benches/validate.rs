//! `simrun validate` as a bench binary (BENCHMARKS.md): for each thesis hand
//! × object, the best `N` distinct force-closure grasps `simrun plan` finds
//! (128 attempts, seed 0), validated with the default protocol at
//! `length_unit` 100 (centimetres), with the kinematic and with the actuated
//! drive (default effort 1 N·m; robot16's rated 0.7 N·m); the same for the 16-DOF
//! metre-scale robot hand on the sphere (its best 20, 3 timed). Reported: success rate and ROC AUC
//! of ε as a predictor of success over all of them (one run, 2 threads), and
//! the speed on the first `T` of them: median wall time with 1 and with 2
//! threads (3 repetitions each, the outcomes asserted equal to the full
//! run's), grasps per second per core (1 thread).
//! `cargo bench --bench validate` measures (`VALIDATE_CASES=rowdy/rook,robot16`
//! picks cases); `cargo test --benches` runs a tiny case once.

use grasplab::mechanics::{ConeSpec, ContactModel};
use grasplab::model::hand::Hand;
use grasplab::model::TriMesh;
use grasplab::synthesis::planner::{PlanSettings, Planner};
use grasplab::validate::{validate_all, Drive, Protocol, Summary, Validator};
use std::path::Path;
use std::time::Instant;

mod common;
use common::median;

/// (hand file, package root, object file, object scale, length unit, profile steps).
type Case<'a> = (&'a str, Option<&'a str>, &'a str, f64, f64, Option<u32>);

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let (reps, attempts, wanted, timed) = if bench { (3, 128, 50, 5) } else { (1, 4, 2, 2) };
    let mut cases: Vec<Case> = Vec::new();
    for h in [
        "hands/three_finger.ron",
        "hands/rowdy.ron",
        "hands/prototype1.ron",
    ] {
        for o in [
            "objects/sphere.stl",
            "objects/rook.stl",
            "objects/rabbit.stl",
        ] {
            cases.push((h, None, o, 1.0, 100.0, None));
        }
        if !bench {
            break;
        }
    }
    if bench {
        cases.push((
            "hands/robot16/robot16.urdf",
            Some("hands/robot16"),
            "objects/sphere.stl",
            0.009,
            1.0,
            Some(4),
        ));
    }
    println!("| hand | object | drive | grasps validated | success rate | ε AUC | timed grasps | 1 thread | 2 threads | speed-up | grasps/s per core |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let spec = ConeSpec {
        model: ContactModel::Pf,
        edges: 8,
        q: 2,
    };
    // `VALIDATE_CASES=three_finger/sphere,robot16`: only cases whose
    // "hand file/object file" contains one of the parts.
    let only: Option<Vec<String>> = std::env::var("VALIDATE_CASES")
        .ok()
        .map(|v| v.split(',').map(|x| x.trim().to_string()).collect());
    for (h, root, o, scale, unit, steps) in cases {
        let key = format!(
            "{}/{}",
            Path::new(h).file_stem().unwrap().to_string_lossy(),
            Path::new(o).file_stem().unwrap().to_string_lossy()
        );
        if only
            .as_ref()
            .is_some_and(|v| !v.iter().any(|x| key.contains(x.as_str())))
        {
            continue;
        }
        let hand = Hand::load(Path::new(h), root.map(Path::new)).unwrap();
        let object = TriMesh::load(Path::new(o), scale).unwrap();
        let plan = Planner::new(&hand, &object)
            .object_name(o)
            .contact(spec, 0.5)
            .settings(PlanSettings {
                attempts,
                // robot16 (21 link bodies, ≈ 9 s per grasp): 20 grasps.
                grasps: if steps.is_some() {
                    wanted.min(20)
                } else {
                    wanted
                },
                steps,
                ..Default::default()
            })
            .run(2)
            .unwrap();
        let grasps = plan.grasps;
        for drive in [Drive::Kinematic, Drive::Actuated] {
            let v = Validator::new(&hand, &object)
                .protocol(Protocol {
                    length_unit: unit,
                    ..Default::default()
                })
                .spec(spec)
                .drive(drive);
            let out = validate_all(&v, &grasps, 2);
            let timed = if steps.is_some() { timed.min(3) } else { timed };
            let few = &grasps[..timed.min(grasps.len())];
            let (mut t1, mut t2) = (Vec::new(), Vec::new());
            for _ in 0..reps {
                let t0 = Instant::now();
                let a = validate_all(&v, few, 1);
                t1.push(t0.elapsed().as_secs_f64());
                let t0 = Instant::now();
                let b = validate_all(&v, few, 2);
                t2.push(t0.elapsed().as_secs_f64());
                assert_eq!(a, b, "thread-independent");
                assert_eq!(a[..], out[..few.len()], "the same as in the full run");
            }
            let sum = Summary::of(&out);
            let (m1, m2) = (median(t1), median(t2));
            println!(
            "| {} | {} | {drive:?} | {} ({} refused) | {:.0} % | {} | {} | {:.2} s | {:.2} s | {:.2}× | {:.2} |",
            hand.name,
            Path::new(o).file_stem().unwrap().to_string_lossy(),
            out.len(),
            out.len() - sum.validated,
            100.0 * sum.success_rate.unwrap_or(0.0),
            sum.epsilon_auc
                .map(|a| format!("{a:.3}"))
                .unwrap_or_else(|| "–".into()),
            few.len(),
            m1,
            m2,
            m1 / m2,
            few.len() as f64 / m1
        );
        }
    }
}
