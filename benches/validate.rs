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
use grasplab::validate::{validate_all, Drive, Protocol, RecycleFrom, Summary, Validator};
use std::path::Path;
use std::time::Instant;

mod common;
use common::median;

/// (hand file, package root, object file, object scale, length unit, profile steps).
type Case<'a> = (&'a str, Option<&'a str>, &'a str, f64, f64, Option<u32>);

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let (reps, attempts, wanted, timed) = if bench {
        (3, 128, 50, 50)
    } else {
        (1, 4, 2, 2)
    };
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
    println!("| hand | object | drive | grasps validated | success rate | ε AUC | timed grasps | 1 thread | 2 threads | speed-up | grasps/s per core | directions default ≠ full | grasps default ≠ exact full (first 5) | with rest decisions: grasps/s per core | directions ≠ full | recycling in the pushes only (before): grasps/s per core (default's speed-up) | grasps ≠ default |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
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
    // `VALIDATE_CASES=peer`: the MuJoCo baseline only.
    let peer_only = only.as_ref().is_some_and(|v| v.iter().any(|x| x == "peer"));
    if bench && peer_only {
        peer(10, reps);
        return;
    }
    // `VALIDATE_CASES=criteria`: which pre-physics criteria predict holding.
    if bench
        && only
            .as_ref()
            .is_some_and(|v| v.iter().any(|x| x == "criteria"))
    {
        criteria();
        return;
    }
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
                    length_unit: Some(unit),
                    ..Default::default()
                })
                .spec(spec)
                .drive(drive);
            let out = validate_all(&v, &grasps, 2);
            // The early decisions (the default's certain failures, and the
            // opt-in rest decisions) against full pushes (same proxy), and
            // the default against the exact mesh run to the end (before
            // issue 23), on the first 5.
            let full = v.clone().protocol(Protocol {
                decide_early: false,
                ..v.protocol.clone()
            });
            let late = validate_all(&full, &grasps, 2);
            let rest = v.clone().protocol(Protocol {
                rest_window: 0.1,
                ..v.protocol.clone()
            });
            let rested = validate_all(&rest, &grasps, 2);
            let count = |a: &[grasplab::validate::GraspOutcome],
                         b: &[grasplab::validate::GraspOutcome]|
             -> usize {
                a.iter()
                    .zip(b)
                    .map(|(a, b)| {
                        a.tests
                            .iter()
                            .zip(&b.tests)
                            .filter(|(x, y)| x.success != y.success)
                            .count()
                    })
                    .sum()
            };
            let rest_differ = count(&rested, &late);
            let rest_n = timed.min(grasps.len());
            let mut tr = Vec::new();
            for _ in 0..reps {
                let t0 = Instant::now();
                let _ = validate_all(&rest, &grasps[..rest_n], 1);
                tr.push(t0.elapsed().as_secs_f64());
            }
            let differ = count(&out, &late);
            let exact = v.clone().protocol(Protocol {
                decide_early: false,
                exact_geometry: true,
                recycle_distance: 0.0,
                ..v.protocol.clone()
            });
            let first = &grasps[..grasps.len().min(5)];
            let ex = validate_all(&exact, first, 2);
            let exact_differ = ex
                .iter()
                .zip(&out)
                .filter(|(a, b)| a.success != b.success)
                .count();
            let timed = if steps.is_some() {
                timed.min(20)
            } else {
                timed
            };
            let few = &grasps[..timed.min(grasps.len())];
            // The baseline of the same process: contact recycling in the
            // pushes only (before session 27; the default recycles from the
            // closing on).
            let pushes_only = v.clone().protocol(Protocol {
                recycle_from: RecycleFrom::Pushes,
                ..v.protocol.clone()
            });
            let (mut t1, mut t2, mut tp) = (Vec::new(), Vec::new(), Vec::new());
            let mut pushes_differ = 0;
            for _ in 0..reps {
                let t0 = Instant::now();
                let u = validate_all(&pushes_only, few, 1);
                tp.push(t0.elapsed().as_secs_f64());
                pushes_differ = u
                    .iter()
                    .zip(&out)
                    .filter(|(a, b)| a.success != b.success)
                    .count();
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
            "| {} | {} | {drive:?} | {} ({} refused) | {:.0} % | {} | {} | {:.2} s | {:.2} s | {:.2}× | {:.2} | {differ} of {} | {exact_differ} of {} | {:.2} | {rest_differ} of {} | {:.2} ({:.2}×) | {pushes_differ} of {} |",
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
            few.len() as f64 / m1,
            6 * out.len(),
            ex.len(),
            rest_n as f64 / median(tr).max(1e-9),
            6 * out.len(),
            few.len() as f64 / median(tp.clone()),
            median(tp) / m1,
            few.len()
        );
        }
    }
    if bench && only.is_none() {
        peer(10, reps);
    }
}

/// One peer case: planned on `plan_hand`, validated by simrun on
/// `sim_hand` and by MuJoCo on the MJCF `mjcf` (its couplings dropped when
/// `drop_eq`: the URDF twin's distal joints are free).
struct PeerCase<'a> {
    name: &'a str,
    plan_hand: &'a str,
    mjcf: &'a str,
    drop_eq: bool,
    object: &'a str,
    scale: f64,
    /// The object is not convex: MuJoCo also runs it as a CoACD convex
    /// decomposition (its mesh geom alone is the mesh's convex hull,
    /// another object).
    nonconvex: bool,
}

/// The peer baseline (BENCHMARKS.md): the same grasps, hand, mesh and
/// protocol through `simrun validate` (1 thread; the default fast path, and
/// `exact_geometry` without early decisions = before issue 23) and through
/// MuJoCo (`benches/py/mujoco_validate.py`, `GRASPLAB_BENCH_PYTHON` or
/// target/benchvenv/bin/python with `mujoco` installed) with and without
/// the early decisions. Prints the speed table and the verdict agreement.
fn peer(grasps_wanted: usize, reps: usize) {
    let python = std::env::var("GRASPLAB_BENCH_PYTHON")
        .unwrap_or_else(|_| "target/benchvenv/bin/python".into());
    // Whether `python` can run `import {modules}`.
    let imports = |modules: &str| {
        std::process::Command::new(&python)
            .args(["-c", &format!("import {modules}")])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    };
    if !imports("mujoco, numpy") {
        println!(
            "grasplab: SKIPPED the MuJoCo baseline: {python} cannot import mujoco and numpy \
             (python3 -m venv target/benchvenv && target/benchvenv/bin/pip install mujoco numpy coacd)"
        );
        return;
    }
    // The non-convex case's MuJoCo rows on the same object need CoACD.
    let coacd = imports("coacd");
    if !coacd {
        println!(
            "grasplab: SKIPPED MuJoCo on the non-convex mesh's convex decomposition: {python} \
             cannot import coacd ({python} -m pip install coacd)"
        );
    }
    pinched(&python);
    let cases = [
        PeerCase {
            name: "robot16 URDF grasps, sphere 7.2 cm",
            plan_hand: "hands/robot16/robot16.urdf",
            mjcf: "hands/robot16/robot16.xml",
            drop_eq: true,
            object: "objects/sphere.stl",
            scale: 0.009,
            nonconvex: false,
        },
        PeerCase {
            name: "robot16 URDF grasps, rook 8.4 cm (non-convex)",
            plan_hand: "hands/robot16/robot16.urdf",
            mjcf: "hands/robot16/robot16.xml",
            drop_eq: true,
            object: "objects/rook.stl",
            scale: 0.008,
            nonconvex: true,
        },
        PeerCase {
            name: "robot16 MJCF grasps (coupled), sphere 7.2 cm",
            plan_hand: "hands/robot16/robot16.xml",
            mjcf: "hands/robot16/robot16.xml",
            drop_eq: false,
            object: "objects/sphere.stl",
            scale: 0.009,
            nonconvex: false,
        },
        // The MJCF hand on the non-convex mesh: both engines collide the
        // same capsules (the URDF twin's links are cylinders, which URDF
        // has instead of capsules).
        PeerCase {
            name: "robot16 MJCF grasps (coupled), rook 8.4 cm (non-convex)",
            plan_hand: "hands/robot16/robot16.xml",
            mjcf: "hands/robot16/robot16.xml",
            drop_eq: false,
            object: "objects/rook.stl",
            scale: 0.008,
            nonconvex: true,
        },
    ];
    println!();
    println!("| case | engine | setting | grasps | held | wall, 1 core | s per grasp | grasps/s per core |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut agreement = Vec::new();
    for c in &cases {
        let hand = Hand::load(Path::new(c.plan_hand), Some(Path::new("hands/robot16"))).unwrap();
        let object = TriMesh::load(Path::new(c.object), c.scale).unwrap();
        let plan = Planner::new(&hand, &object)
            .object_name(c.object)
            .settings(PlanSettings {
                attempts: 64,
                grasps: grasps_wanted,
                steps: Some(4),
                ..Default::default()
            })
            .run(2)
            .unwrap();
        let grasps = plan.grasps;
        let n = grasps.len();
        // The kinematic drive named (a URDF/MJCF hand's own is the actuated).
        let fast = Validator::new(&hand, &object).drive(Drive::Kinematic);
        let exact = Validator::new(&hand, &object)
            .drive(Drive::Kinematic)
            .protocol(Protocol {
                exact_geometry: true,
                decide_early: false,
                recycle_distance: 0.0,
                ..Default::default()
            });
        let row = |engine: &str, setting: &str, held: usize, t: f64, count: usize| {
            println!(
                "| {} | {engine} | {setting} | {count} | {held} | {t:.3} s | {:.4} | {:.2} |",
                c.name,
                t / count as f64,
                count as f64 / t
            );
        };
        // `reps` timed runs on one thread: the outcomes and the median wall time.
        let timed = |v: &Validator| {
            let mut ts = Vec::new();
            let mut out = Vec::new();
            for _ in 0..reps {
                let t0 = Instant::now();
                out = validate_all(v, &grasps, 1);
                ts.push(t0.elapsed().as_secs_f64());
            }
            (out, median(ts))
        };
        // simrun, default.
        let (out_fast, t) = timed(&fast);
        let held = |o: &[grasplab::validate::GraspOutcome]| o.iter().filter(|g| g.success).count();
        row(
            "simrun",
            "default (proxy, failures stop)",
            held(&out_fast),
            t,
            n,
        );
        let rest = Validator::new(&hand, &object)
            .drive(Drive::Kinematic)
            .protocol(Protocol {
                rest_window: 0.1,
                ..Default::default()
            });
        let (out_rest, t) = timed(&rest);
        row(
            "simrun",
            "proxy, failures stop, rest decisions",
            held(&out_rest),
            t,
            n,
        );
        // simrun, the actuated drive (effort-limited servos, as MuJoCo's
        // fingers are position servos), default protocol.
        let act = Validator::new(&hand, &object).drive(Drive::Actuated);
        let (out_act, t) = timed(&act);
        row(
            "simrun",
            "actuated drive, default (proxy, failures stop)",
            held(&out_act),
            t,
            n,
        );
        // simrun, exact and full (the verdicts of before; timed on 3).
        let out_exact = validate_all(&exact, &grasps, 2);
        let few = &grasps[..n.min(3)];
        let t0 = Instant::now();
        let _ = validate_all(&exact, few, 1);
        row(
            "simrun",
            "exact mesh, full pushes, no recycling",
            held(&out_exact),
            t0.elapsed().as_secs_f64(),
            few.len(),
        );
        // MuJoCo: the job file. `geometry`: "hull" (one mesh geom, which
        // MuJoCo collides as its convex hull) or "coacd" (a CoACD convex
        // decomposition, as datasets give MuJoCo non-convex objects; its
        // departure from the mesh is printed; benches/py/mujoco_validate.py).
        let p = Protocol::default();
        let js = common::peer_job::grasp_jobs(&hand, &fast, &grasps);
        // `actuated`: the actuated drive's targets and servos instead of the
        // stiff servos that stand in for the kinematic drive.
        let js_act = common::peer_job::grasp_jobs(&hand, &act, &grasps);
        let servos = common::peer_job::servos_json(&hand, &act);
        let mj = |early: bool,
                  rest: bool,
                  geometry: &str,
                  actuated: bool|
         -> (Vec<bool>, f64, serde_json::Value) {
            let mut job = serde_json::json!({
                "model": std::fs::canonicalize(c.mjcf).unwrap(),
                "drop_equalities": c.drop_eq,
                "mesh": std::fs::canonicalize(c.object).unwrap(),
                "scale": c.scale,
                "object_geometry": geometry,
                "protocol": common::peer_job::protocol_json(&p, early, rest),
                "grasps": if actuated { &js_act } else { &js },
            });
            if actuated {
                job["servos"] = servos.clone();
            }
            let file =
                std::env::temp_dir().join(format!("grasplab-mj-{}.json", std::process::id()));
            std::fs::write(&file, job.to_string()).unwrap();
            let mut ts = Vec::new();
            let mut verdicts = Vec::new();
            let mut settings = serde_json::Value::Null;
            for _ in 0..reps {
                let o = std::process::Command::new(&python)
                    .arg("benches/py/mujoco_validate.py")
                    .arg(&file)
                    .output()
                    .unwrap();
                assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
                let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
                ts.push(v["time_s"].as_f64().unwrap());
                verdicts = v["grasps"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|g| g["success"].as_bool().unwrap())
                    .collect();
                settings = v["settings"].clone();
            }
            (verdicts, median(ts), settings)
        };
        let count = |v: &[bool]| v.iter().filter(|&&x| x).count();
        let (mj_full, t_full, _) = mj(false, false, "hull", false);
        let (mj_early, t_early, _) = mj(true, false, "hull", false);
        let (mj_rest, t_rest, _) = mj(true, true, "hull", false);
        let hull = if c.nonconvex {
            ", the mesh's convex hull"
        } else {
            ""
        };
        row(
            "MuJoCo",
            &format!("full pushes{hull}"),
            count(&mj_full),
            t_full,
            n,
        );
        row(
            "MuJoCo",
            &format!("failures stop{hull}"),
            count(&mj_early),
            t_early,
            n,
        );
        row(
            "MuJoCo",
            &format!("failures stop, rest decisions{hull}"),
            count(&mj_rest),
            t_rest,
            n,
        );
        let mut v = vec![
            (
                "simrun default",
                out_fast.iter().map(|g| g.success).collect(),
            ),
            (
                "simrun exact full",
                out_exact.iter().map(|g| g.success).collect(),
            ),
            (
                "simrun rest decisions",
                out_rest.iter().map(|g| g.success).collect(),
            ),
            (
                "simrun actuated",
                out_act.iter().map(|g| g.success).collect(),
            ),
            ("MuJoCo full", mj_full),
            ("MuJoCo failures stop", mj_early),
            ("MuJoCo rest decisions", mj_rest),
        ];
        // MuJoCo's object is the mesh's own surface (CoACD parts) where it
        // is not convex and CoACD is installed.
        let decomposed = c.nonconvex && coacd;
        if decomposed {
            // The same object in MuJoCo: the mesh's own surface.
            let (full, t_full, g) = mj(false, false, "coacd", false);
            let (early, t_early, _) = mj(true, false, "coacd", false);
            let mm = |k: &str| g[k].as_f64().unwrap_or(f64::NAN) * 1e3;
            println!(
                "| {} | MuJoCo's object | {} CoACD parts (threshold {}): outside the mesh by ≤ {:.3} mm (p99 {:.3} mm), mesh uncovered by ≤ {:.3} mm | | | | | |",
                c.name,
                g["pieces"],
                g["threshold"],
                mm("outside_max"),
                mm("outside_p99"),
                mm("uncovered_max")
            );
            row(
                "MuJoCo",
                "full pushes, CoACD parts",
                count(&full),
                t_full,
                n,
            );
            row(
                "MuJoCo",
                "failures stop, CoACD parts",
                count(&early),
                t_early,
                n,
            );
            v.push(("MuJoCo CoACD full", full));
            v.push(("MuJoCo CoACD failures stop", early));
        }
        // MuJoCo with the actuated drive's servos, on the same object.
        let (same, on) = if decomposed {
            ("coacd", ", CoACD parts")
        } else {
            ("hull", "")
        };
        let (full, t_full, _) = mj(false, false, same, true);
        row(
            "MuJoCo",
            &format!("full pushes, the actuated drive's servos{on}"),
            count(&full),
            t_full,
            n,
        );
        v.push(("MuJoCo actuated", full));
        agreement.push((c.name, v));
    }
    println!();
    println!(
        "| case | pair | both hold | both fail | only the first holds | only the second holds |"
    );
    println!("|---|---|---|---|---|---|");
    for (name, v) in &agreement {
        let get = |k: &str| v.iter().find(|(n, _)| *n == k).map(|(_, x)| x);
        for (a, b) in [
            ("simrun actuated", "MuJoCo full"),
            ("simrun default", "MuJoCo full"),
            ("simrun exact full", "MuJoCo full"),
            ("simrun default", "simrun exact full"),
            ("MuJoCo failures stop", "MuJoCo full"),
            ("simrun rest decisions", "simrun default"),
            ("MuJoCo rest decisions", "MuJoCo full"),
            ("simrun actuated", "MuJoCo CoACD full"),
            ("simrun default", "MuJoCo CoACD full"),
            ("simrun exact full", "MuJoCo CoACD full"),
            ("MuJoCo CoACD failures stop", "MuJoCo CoACD full"),
            ("MuJoCo full", "MuJoCo CoACD full"),
            ("simrun actuated", "MuJoCo actuated"),
            ("simrun default", "MuJoCo actuated"),
        ] {
            let (Some(x), Some(y)) = (get(a), get(b)) else {
                continue;
            };
            let k = |p: bool, q: bool| {
                x.iter()
                    .zip(y.iter())
                    .filter(|(s, t)| **s == p && **t == q)
                    .count()
            };
            println!(
                "| {name} | {a} vs {b} | {} | {} | {} | {} |",
                k(true, true),
                k(false, false),
                k(true, false),
                k(false, true)
            );
        }
    }
}

/// The known-answer case (`physics::known::PinchedBall`) in rapier and in
/// MuJoCo under several contact settings (`benches/py/mujoco_pinched_ball.py`):
/// the ball's creep while held (F ≤ 2μN: the answer is 0) and its
/// acceleration while sliding (the answer is (F − 2μN)/m).
fn pinched(python: &str) {
    use grasplab::physics::known::PinchedBall;
    let base = PinchedBall::default();
    let limit = 2.0 * base.mu * base.normal_force;
    let pushes = [(0.5, 1.0), (0.9, 1.0), (2.0, 0.4)];
    println!();
    println!("| engine, setting | F / 2μN | push time | displacement | acceleration | answer |");
    println!("|---|---|---|---|---|---|");
    for (frac, t) in pushes {
        let r = PinchedBall {
            push: frac * limit,
            duration: t,
            ..base
        }
        .run()
        .unwrap();
        println!(
            "| rapier (simrun validate's: 120 Hz, 4 iterations) | {frac} | {t} s | {:.2e} m | {:.3} m/s² | {:.3} m/s² |",
            r.displacement, r.acceleration, r.expected_acceleration
        );
    }
    let job = serde_json::json!({
        "case": base,
        "pushes": pushes.iter().map(|(f, t)| [f * limit, *t]).collect::<Vec<_>>(),
    });
    let file = std::env::temp_dir().join(format!("grasplab-pb-{}.json", std::process::id()));
    std::fs::write(&file, job.to_string()).unwrap();
    let o = std::process::Command::new(python)
        .arg("benches/py/mujoco_pinched_ball.py")
        .arg(&file)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for r in v["rows"].as_array().unwrap() {
        println!(
            "| MuJoCo {}, {} | {} | {} s | {:.2e} m | {:.3} m/s² | {:.3} m/s² |",
            v["mujoco"].as_str().unwrap(),
            r["setting"].as_str().unwrap(),
            r["push"].as_f64().unwrap() / limit,
            r["duration"],
            r["displacement"].as_f64().unwrap(),
            r["acceleration"].as_f64().unwrap(),
            r["expected_acceleration"].as_f64().unwrap()
        );
    }
}

/// The grasp-force LP: for a unit force on the object at `c` along each of
/// ±x, ±y, ±z (the validation's pushes), the smallest bound `t` on every
/// contact's normal force such that contact forces in the linearised friction
/// cones (8 edges, μ) balance it, force and torque about `c`. Returns
/// `1 / max t` over the six directions (0 when some direction cannot be
/// resisted): the load resisted per unit of the largest normal force needed.
/// minilp (a dev-dependency, as in the tests' independent LP check).
fn bounded_force(ps: &[[f64; 3]], ns: &[[f64; 3]], mu: f64, c: [f64; 3]) -> f64 {
    use minilp::{ComparisonOp, OptimizationDirection, Problem};
    let g = grasplab::geom::cross;
    let mut worst: f64 = 0.0;
    for d in grasplab::validate::DIRECTIONS {
        let mut pb = Problem::new(OptimizationDirection::Minimize);
        let t = pb.add_var(1.0, (0.0, f64::INFINITY));
        let mut rows: Vec<Vec<(minilp::Variable, f64)>> = vec![Vec::new(); 6];
        for (p, n) in ps.iter().zip(ns) {
            // A tangent basis of the contact.
            let a = if n[0].abs() < 0.9 {
                [1.0, 0.0, 0.0]
            } else {
                [0.0, 1.0, 0.0]
            };
            let t1 = grasplab::geom::normalize(g(*n, a));
            let t2 = g(*n, t1);
            let r = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
            let mut lams = Vec::new();
            for k in 0..8 {
                let th = k as f64 * std::f64::consts::TAU / 8.0;
                let (s, co) = th.sin_cos();
                let e = [0, 1, 2].map(|i| n[i] + mu * (co * t1[i] + s * t2[i]));
                let tau = g(r, e);
                let l = pb.add_var(0.0, (0.0, f64::INFINITY));
                for i in 0..3 {
                    rows[i].push((l, e[i]));
                    rows[3 + i].push((l, tau[i]));
                }
                lams.push((l, 1.0));
            }
            // The contact's normal force (each edge carries a unit normal part) ≤ t.
            lams.push((t, -1.0));
            pb.add_constraint(&lams[..], ComparisonOp::Le, 0.0);
        }
        for (i, row) in rows.iter().enumerate() {
            let rhs = if i < 3 { -d[i] } else { 0.0 };
            pb.add_constraint(&row[..], ComparisonOp::Eq, rhs);
        }
        match pb.solve() {
            Ok(s) => worst = worst.max(s.objective()),
            Err(_) => return 0.0,
        }
    }
    if worst > 0.0 {
        1.0 / worst
    } else {
        0.0
    }
}

/// The criteria a planner can compute before (or, the last two, during the
/// closing of) physics, per grasp: name and value (higher = predicted to hold).
fn criteria_of(
    g: &grasplab::synthesis::Grasp,
    o: &grasplab::validate::GraspOutcome,
    size: f64,
    centroid: [f64; 3],
    mu: f64,
) -> Vec<(&'static str, f64)> {
    let cs = g.contacts["contacts"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let mu = cs.first().and_then(|c| c["mu"].as_f64()).unwrap_or(mu);
    let v = |c: &serde_json::Value, k: &str| -> [f64; 3] {
        let a = c[k].as_array().unwrap();
        [0, 1, 2].map(|i| a[i].as_f64().unwrap())
    };
    let ps: Vec<[f64; 3]> = cs.iter().map(|c| v(c, "p")).collect();
    let ns: Vec<[f64; 3]> = cs.iter().map(|c| v(c, "n")).collect();
    let mut spread: f64 = 0.0;
    for a in &ps {
        for b in &ps {
            spread = spread.max(grasplab::geom::norm([0, 1, 2].map(|k| a[k] - b[k])));
        }
    }
    let sum = ns
        .iter()
        .fold([0.0; 3], |s, n| [s[0] + n[0], s[1] + n[1], s[2] + n[2]]);
    let k = ns.len().max(1) as f64;
    let fingers_touching = o
        .contacts
        .iter()
        .filter(|(n, _)| n != "palm")
        .map(|(n, _)| n.split('/').next().unwrap_or("").to_string())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    vec![
        ("ε (planned contacts)", g.epsilon.unwrap_or(0.0)),
        (
            "grasp-force LP: load ÷ largest normal force",
            bounded_force(&ps, &ns, mu, centroid),
        ),
        ("planned contacts", cs.len() as f64),
        ("fingers used", g.fingers_used.len() as f64),
        (
            "palm among the contacts",
            f64::from(u8::from(g.contact_sources.iter().any(|s| s.body == "palm"))),
        ),
        ("contact spread ÷ object size", spread / size),
        (
            "normal opposition 1 − |Σn|/k",
            1.0 - grasplab::geom::norm(sum) / k,
        ),
        (
            "hand bodies touching after the closing",
            o.contacts.len() as f64,
        ),
        (
            "fingers touching after the closing",
            fingers_touching as f64,
        ),
    ]
}

/// ROC AUC of each criterion against the default protocol's verdicts
/// (kinematic drive) over the best 50 planned grasps per case.
fn criteria() {
    // The LP on a known case: a unit ball pinched at ±x with μ 0.5. Along x
    // one contact pushes 1; along y or z the two frictions share it, 2μN = 1,
    // N = 1 (the 8-edge pyramid turned by up to 22.5° reaches 0.92–1).
    let r = bounded_force(
        &[[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
        &[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        0.5,
        [0.0; 3],
    );
    assert!((0.9..=1.0 + 1e-9).contains(&r), "pinched ball: {r}");
    // One contact resists nothing in the other directions.
    assert_eq!(
        bounded_force(&[[1.0, 0.0, 0.0]], &[[-1.0, 0.0, 0.0]], 0.5, [0.0; 3]),
        0.0
    );
    let cases: Vec<Case> = vec![
        (
            "hands/three_finger.ron",
            None,
            "objects/sphere.stl",
            1.0,
            100.0,
            None,
        ),
        (
            "hands/three_finger.ron",
            None,
            "objects/rook.stl",
            1.0,
            100.0,
            None,
        ),
        (
            "hands/rowdy.ron",
            None,
            "objects/sphere.stl",
            1.0,
            100.0,
            None,
        ),
        (
            "hands/rowdy.ron",
            None,
            "objects/rook.stl",
            1.0,
            100.0,
            None,
        ),
        (
            "hands/rowdy.ron",
            None,
            "objects/rabbit.stl",
            1.0,
            100.0,
            None,
        ),
        (
            "hands/prototype1.ron",
            None,
            "objects/sphere.stl",
            1.0,
            100.0,
            None,
        ),
        (
            "hands/prototype1.ron",
            None,
            "objects/rook.stl",
            1.0,
            100.0,
            None,
        ),
        (
            "hands/prototype1.ron",
            None,
            "objects/rabbit.stl",
            1.0,
            100.0,
            None,
        ),
        (
            "hands/robot16/robot16.urdf",
            Some("hands/robot16"),
            "objects/rook.stl",
            0.008,
            1.0,
            Some(4),
        ),
        (
            "hands/robot16/robot16.xml",
            None,
            "objects/rook.stl",
            0.008,
            1.0,
            Some(4),
        ),
    ];
    let mut names: Vec<&str> = Vec::new();
    let mut pooled: Vec<Vec<(f64, bool)>> = Vec::new();
    let mut rows = Vec::new();
    let mut total = (0, 0);
    for (h, root, o, scale, unit, steps) in cases {
        let hand = Hand::load(Path::new(h), root.map(Path::new)).unwrap();
        let object = TriMesh::load(Path::new(o), scale).unwrap();
        let plan = Planner::new(&hand, &object)
            .object_name(o)
            .settings(PlanSettings {
                attempts: 128,
                grasps: 50,
                steps,
                ..Default::default()
            })
            .run(2)
            .unwrap();
        let v = Validator::new(&hand, &object)
            .drive(Drive::Kinematic)
            .protocol(Protocol {
                length_unit: Some(unit),
                ..Default::default()
            });
        let out = validate_all(&v, &plan.grasps, 2);
        let (lo, hi) = object.bbox();
        let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        let mut per: Vec<Vec<(f64, bool)>> = Vec::new();
        for (g, oc) in plan.grasps.iter().zip(&out) {
            if oc.error.is_some() {
                continue;
            }
            for (i, (n, x)) in criteria_of(g, oc, size, object.centroid(), 0.5)
                .into_iter()
                .enumerate()
            {
                if names.len() <= i {
                    names.push(n);
                    pooled.push(Vec::new());
                }
                if per.len() <= i {
                    per.push(Vec::new());
                }
                per[i].push((x, oc.success));
                pooled[i].push((x, oc.success));
            }
        }
        let held = out.iter().filter(|x| x.success).count();
        total.0 += out.len();
        total.1 += held;
        let key = format!(
            "{} × {}",
            Path::new(h).file_name().unwrap().to_string_lossy(),
            Path::new(o).file_stem().unwrap().to_string_lossy()
        );
        rows.push((key, out.len(), held, per));
    }
    let f = |a: Option<f64>| a.map_or("–".to_string(), |x| format!("{x:.2}"));
    print!("| case | grasps | held |");
    for n in &names {
        print!(" {n} |");
    }
    println!();
    println!("|---|---|---|{}", "---|".repeat(names.len()));
    for (key, n, held, per) in &rows {
        print!("| {key} | {n} | {held} |");
        for p in per {
            print!(" {} |", f(grasplab::validate::auc(p)));
        }
        println!();
    }
    print!("| all | {} | {} |", total.0, total.1);
    for p in &pooled {
        print!(" **{}** |", f(grasplab::validate::auc(p)));
    }
    println!();
}
