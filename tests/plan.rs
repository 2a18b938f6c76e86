//! `simrun plan` and the automatic planner: grasps re-evaluated by `simrun
//! quality`, no link inside the object, distinct palm poses, determinism for
//! any thread count, the time-budget prefix, the finger-order rule, real
//! hands whose links overlap at their joints (URDF and MJCF), and bad input.

mod common;

use common::{simrun, write};
use grasplab::collision::{ConvexBody, Obstacle, Target};
use grasplab::geom::pose_of;
use grasplab::model::hand::Hand;
use grasplab::model::kinematics::IDENTITY;
use grasplab::model::TriMesh;
use grasplab::synthesis::planner::{self, PlanSettings, Planner};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The first link of finger `f` at joint values `q` (palm at `palm`, object
/// frame) that overlaps the object, if any.
fn link_in_object(
    f: &grasplab::model::hand::Finger,
    palm: &grasplab::model::kinematics::Mat4,
    q: &[f64],
    target: &Target,
) -> Option<usize> {
    f.frames(palm, q)
        .iter()
        .zip(&f.links)
        .position(|(fr, geo)| {
            let b = ConvexBody::from_geometry(geo);
            !b.is_empty() && target.intersects(&b, &pose_of(fr))
        })
}

fn tmp(name: &str) -> PathBuf {
    common::fresh_dir(&format!("plan-{name}"))
}

fn plan(args: &[&str], out: &Path) -> Value {
    // Planning alone (physics in the loop has its own test).
    let mut a = vec!["plan", "--no-validate"];
    a.extend_from_slice(args);
    let o = out.display().to_string();
    a.extend_from_slice(&["--json", &o]);
    let (code, stdout, stderr) = simrun(&a);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

/// `simrun plan ARGS --json DIR/NAME` with physics in the loop unless the
/// arguments say otherwise: the report (exit 0 asserted), stdout, stderr and
/// the file.
fn plan_physics(dir: &Path, name: &str, args: &[&str]) -> (Value, String, String, PathBuf) {
    let out = dir.join(name);
    let o = out.to_str().unwrap().to_string();
    let mut a = vec!["plan"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["--json", &o]);
    let (code, stdout, err) = simrun(&a);
    assert_eq!(code, 0, "{stdout}\n{err}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    (v, stdout, err, out)
}

/// The report without wall times and the thread count.
fn timeless(v: &Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.iter()
                .filter(|(k, _)| !k.contains("time") && *k != "threads" && *k != "first_grasp_s")
                .map(|(k, x)| (k.clone(), timeless(x)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.iter().map(timeless).collect()),
        x => x.clone(),
    }
}

#[test]
fn planned_grasps_are_force_closure_when_reevaluated_ranked_and_distinct() {
    let d = tmp("reeval");
    let r = plan(
        &[
            "--hand",
            "hands/three_finger.ron",
            "--object",
            "objects/rook.stl",
            "--attempts",
            "24",
            "--grasps",
            "6",
            "--threads",
            "2",
        ],
        &d.join("p.json"),
    );
    let grasps = r["grasps"].as_array().unwrap();
    assert!(grasps.len() >= 3, "{r}");
    assert_eq!(r["attempts"], 24);
    let mut last = f64::INFINITY;
    for (i, g) in grasps.iter().enumerate() {
        assert_eq!(g["rank"], i + 1);
        let eps = g["epsilon"].as_f64().unwrap();
        assert!(eps > 0.0 && eps <= last, "ranked by ε: {eps} after {last}");
        last = eps;
        // The contacts are a `simrun quality` request that reproduces the verdict.
        assert!(g["contacts"]["torque_scale"].is_number());
        assert!(g["contacts"]["center"].is_array());
        let f = d.join(format!("c{i}.json"));
        std::fs::write(&f, g["contacts"].to_string()).unwrap();
        let (code, out, err) = simrun(&["quality", f.to_str().unwrap(), "--no-volume"]);
        assert_eq!(code, 0, "{err}");
        let q: Value = serde_json::from_str(&out).unwrap();
        assert_eq!(q["force_closure"], true);
        let e = q["epsilon"].as_f64().unwrap();
        assert!((e - eps).abs() <= 1e-9 * eps.max(1.0), "{e} vs {eps}");
    }
    // Pairwise distinct palm poses, by the report's own thresholds.
    let dmin = r["min_distance"].as_f64().unwrap();
    let amin = r["min_angle_deg"].as_f64().unwrap();
    let pose = |g: &Value| {
        let p = &g["palm_in_object"];
        let v = |k: &str| -> [f64; 3] {
            let a = p[k].as_array().unwrap();
            [0, 1, 2].map(|i| a[i].as_f64().unwrap())
        };
        grasplab::model::shape::Pose {
            xyz: v("xyz"),
            rpy: v("rpy"),
        }
        .matrix()
    };
    for i in 0..grasps.len() {
        for j in 0..i {
            let (a, b) = (pose(&grasps[i]), pose(&grasps[j]));
            let dist = (0..3)
                .map(|k| (a[k][3] - b[k][3]).powi(2))
                .sum::<f64>()
                .sqrt();
            let tr: f64 = (0..3)
                .map(|k| (0..3).map(|m| a[m][k] * b[m][k]).sum::<f64>())
                .sum();
            let ang = ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(
                dist >= dmin || ang >= amin,
                "grasps {i} and {j}: {dist} apart, turned {ang}°"
            );
        }
    }
}

#[test]
fn no_link_of_a_planned_grasp_is_inside_the_object() {
    let hand = Hand::load(Path::new("hands/rowdy.ron"), None).unwrap();
    let object = TriMesh::load(Path::new("objects/sphere.stl"), 1.0).unwrap();
    let settings = PlanSettings {
        attempts: 12,
        grasps: 4,
        ..Default::default()
    };
    let p = planner(&hand, &object, settings);
    let r = p.run(2).unwrap();
    assert!(!r.grasps.is_empty());
    let target = Target::new(&object, &IDENTITY).unwrap();
    for g in &r.grasps {
        let palm = *g.palm;
        let pb = ConvexBody::from_geometry(&hand.palm);
        assert!(!target.intersects(&pb, &pose_of(&palm)), "palm inside");
        for f in &hand.fingers {
            let k = link_in_object(f, &palm, &g.joints[&f.name], &target);
            assert_eq!(
                k, None,
                "rank {:?}: {} link inside the object",
                g.rank, f.name
            );
        }
    }
}

/// An attempt whose open hand has a link inside the object is ended before
/// its search, because the search cannot take that link out: every sweep
/// that would move it starts in interference. Checked here directly: a
/// returned Rowdy × rook grasp's palm is moved in along its approach until a
/// link of the open hand is inside the rook (the palm still clear); both
/// stages run from there, and the link is still inside at the grasp they
/// end in. The planner's own run ends such attempts early (counted in
/// `open_inside_rejected`, with "… inside at the open posture") and none of
/// its attempts is rejected at the grasp.
#[test]
fn a_link_inside_at_the_open_posture_stays_inside_and_ends_the_attempt() {
    let hand = Hand::load(Path::new("hands/rowdy.ron"), None).unwrap();
    let object = TriMesh::load(Path::new("objects/rook.stl"), 1.0).unwrap();
    let settings = PlanSettings {
        attempts: 16,
        grasps: 16,
        ..Default::default()
    };
    let r = planner(&hand, &object, settings).run(2).unwrap();
    assert!(r.open_inside_rejected > 0, "{:?}", r.closing_hits);
    assert_eq!(r.inside_rejected, 0, "{:?}", r.closing_hits);
    let at_open: usize = r
        .closing_hits
        .iter()
        .filter(|(k, _)| k.ends_with("inside at the open posture"))
        .map(|(_, n)| n)
        .sum();
    assert_eq!(at_open, r.open_inside_rejected);
    let target = Target::new(&object, &IDENTITY).unwrap();
    let palm_body = ConvexBody::from_geometry(&hand.palm);
    let open: Vec<Vec<f64>> = hand
        .fingers
        .iter()
        .map(|f| r.open_posture[&f.name].clone())
        .collect();
    let inside_at = |palm: &grasplab::model::kinematics::Mat4, q: &[Vec<f64>]| {
        hand.fingers
            .iter()
            .enumerate()
            .find_map(|(i, f)| link_in_object(f, palm, &q[i], &target).map(|k| (i, k)))
    };
    let mut checked = 0;
    for g in r.grasps.iter().filter(|g| g.pregrasp.is_none()) {
        assert_eq!(inside_at(&g.palm, &open), None);
        // Across the approach (the palm's own x and y axes) by 1 mm steps
        // until a link of the open hand is inside (the palm still clear).
        let mut hit = None;
        'dirs: for (axis, sign) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)] {
            let mut palm = *g.palm;
            for _ in 0..60 {
                for (row, old) in palm.iter_mut().zip(g.palm.iter()).take(3) {
                    row[3] += sign * 0.1 * old[axis];
                }
                if target.intersects(&palm_body, &pose_of(&palm)) {
                    break;
                }
                if let Some(h) = inside_at(&palm, &open) {
                    hit = Some((palm, h));
                    break 'dirs;
                }
            }
        }
        let Some((palm, (f, k))) = hit else { continue };
        let input = grasplab::synthesis::PlanInput {
            hand: &hand,
            object: &object,
            object_pose: IDENTITY,
            palm,
            order: r.order.clone(),
            profiles: r.profiles.clone(),
            spec: grasplab::mechanics::ConeSpec {
                model: grasplab::mechanics::ContactModel::Pf,
                edges: 8,
                q: 2,
            },
            mu: 0.5,
            torque_scale: grasplab::mechanics::TorqueScale::MaxRadius,
            search: planner::scaled_search(r.length_scale),
            volume: false,
            obstacles: Vec::new(),
            clear_closing: true,
        };
        let res = grasplab::synthesis::plan(&input).unwrap();
        let fin = &hand.fingers[f];
        assert_eq!(
            link_in_object(fin, &palm, &res.final_joints[f], &target),
            Some(k),
            "{} link {k}, inside at the open posture, left it in the search",
            fin.name
        );
        checked += 1;
        if checked == 3 {
            break;
        }
    }
    assert!(checked >= 2, "only {checked} palms with a link inside");
}

/// A finger candidate whose own closing (joints straight from the open
/// posture, as the validation closes) would hit the object is passed over
/// for the next one the selection prefers, so more attempts end in a grasp
/// whose closing is clear than when blocked grasps are merely rejected
/// (Rowdy × sphere, 16 attempts; with the CLI's contact model 7 distinct
/// grasps were kept before, 16 now). Every kept grasp's closing is
/// re-checked here at 64 samples.
#[test]
fn finger_candidates_with_a_blocked_closing_are_passed_over() {
    let hand = Hand::load(Path::new("hands/rowdy.ron"), None).unwrap();
    let object = TriMesh::load(Path::new("objects/sphere.stl"), 1.0).unwrap();
    let settings = PlanSettings {
        attempts: 16,
        grasps: 16,
        ..Default::default()
    };
    let r = planner(&hand, &object, settings.clone()).run(2).unwrap();
    assert_eq!(r.closing_rejected, 0, "{:?}", r.closing_hits);
    assert!(r.closing_blocked_candidates > 0, "the filter never acted");
    let target = Target::new(&object, &IDENTITY).unwrap();
    for g in &r.grasps {
        let palm = *g.palm;
        for f in &hand.fingers {
            if !g.fingers_used.contains(&f.name) {
                continue;
            }
            // The closing starts at the grasp's pregrasp where it has one.
            let open = match &g.pregrasp {
                Some(pre) => &pre[&f.name],
                None => &r.open_posture[&f.name],
            };
            let q = &g.joints[&f.name];
            for k in 1..64 {
                let u = k as f64 / 64.0;
                let at: Vec<f64> = open.iter().zip(q).map(|(a, b)| a + u * (b - a)).collect();
                let l = link_in_object(f, &palm, &at, &target);
                assert_eq!(
                    l, None,
                    "rank {:?}: {} link hits the object at {u} of its closing",
                    g.rank, f.name
                );
            }
        }
    }
    // Without the requirement nothing is passed over (the thesis's search);
    // its grasps whose closing is clear are what rejecting alone would keep.
    let off = PlanSettings {
        clear_closing: false,
        ..settings
    };
    let all = planner(&hand, &object, off).run(2).unwrap();
    assert_eq!(all.closing_blocked_candidates, 0);
    let clear = all
        .grasps
        .iter()
        .filter(|g| g.closing_clear == Some(true))
        .count();
    assert!(
        r.grasps.len() > clear,
        "{} kept, {clear} of {} clear without passing over",
        r.grasps.len(),
        all.grasps.len()
    );
}

/// Rowdy's fingers stand out flat beside the palm; where the palm touches
/// the sphere the thumb's open posture is inside it, the thumb cannot move
/// and the attempt used to be rejected ("thumb link 1 inside at the grasp";
/// since 2026-12-22 before its search: "… inside at the open posture").
/// Such a finger now restarts at its opening limits when that posture is
/// clear, and the grasp records it as its `pregrasp`.
#[test]
fn an_open_finger_inside_the_object_restarts_at_its_opening_limits() {
    let hand = Hand::load(Path::new("hands/rowdy.ron"), None).unwrap();
    let object = TriMesh::load(Path::new("objects/sphere.stl"), 1.0).unwrap();
    let settings = PlanSettings {
        attempts: 16,
        grasps: 16,
        ..Default::default()
    };
    let off = PlanSettings {
        open_inside: false,
        ..settings.clone()
    };
    let before = planner(&hand, &object, off).run(2).unwrap();
    let r = planner(&hand, &object, settings).run(2).unwrap();
    assert!(before.open_inside_rejected > 0 && before.opened_inside.is_empty());
    assert!(before.grasps.iter().all(|g| g.pregrasp.is_none()));
    assert!(
        r.open_inside_rejected < before.open_inside_rejected,
        "{} inside, {} without opening",
        r.open_inside_rejected,
        before.open_inside_rejected
    );
    assert!(r.grasps.len() > before.grasps.len());
    let opened: usize = r.opened_inside.values().sum();
    assert!(opened > 0);
    let target = Target::new(&object, &IDENTITY).unwrap();
    let mut with_pregrasp = 0;
    for g in &r.grasps {
        let Some(pre) = &g.pregrasp else { continue };
        with_pregrasp += 1;
        let palm = *g.palm;
        for f in &hand.fingers {
            let q = &pre[&f.name];
            if *q == r.open_posture[&f.name] {
                continue;
            }
            // Each joint at the limit away from its profile's end.
            for ((v, p), l) in q.iter().zip(&f.profiles).zip(f.limits()) {
                assert_eq!(*v, if p.end >= p.start { l.0 } else { l.1 });
            }
            assert_eq!(link_in_object(f, &palm, q, &target), None, "{}", f.name);
        }
    }
    assert!(with_pregrasp > 0);
}

#[test]
fn results_do_not_depend_on_threads_and_a_budget_run_is_a_reproducible_prefix() {
    let d = tmp("threads");
    let args = |t: &'static str| {
        vec![
            "--hand",
            "hands/prototype1.ron",
            "--object",
            "objects/rook.stl",
            "--attempts",
            "16",
            "--threads",
            t,
        ]
    };
    let one = plan(&args("1"), &d.join("1.json"));
    let two = plan(&args("2"), &d.join("2.json"));
    assert_eq!(timeless(&one), timeless(&two));
    assert!(!one["grasps"].as_array().unwrap().is_empty());
    // Stopped by a time budget: the finished prefix, reproduced by --attempts.
    let b = plan(
        &[
            "--hand",
            "hands/prototype1.ron",
            "--object",
            "objects/rook.stl",
            "--attempts",
            "100000",
            "--time-budget",
            "0.5",
        ],
        &d.join("b.json"),
    );
    let done = b["attempts"].as_u64().unwrap();
    assert!(done < 100000 && b["stopped_by_budget"] == true, "{done}");
    let n = done.to_string();
    let again = plan(
        &[
            "--hand",
            "hands/prototype1.ron",
            "--object",
            "objects/rook.stl",
            "--attempts",
            &n,
        ],
        &d.join("again.json"),
    );
    assert_eq!(again["stopped_by_budget"], false);
    let mut bt = timeless(&b);
    let mut at = timeless(&again);
    for v in [&mut bt, &mut at] {
        v.as_object_mut().unwrap().remove("stopped_by_budget");
        v.as_object_mut().unwrap().remove("attempts_requested");
    }
    assert_eq!(bt, at);
}

#[test]
fn finger_order_rule_puts_the_opposing_thumb_first() {
    for (file, first) in [
        ("hands/rowdy.ron", "thumb"),
        ("hands/prototype1.ron", "thumb"),
    ] {
        let h = Hand::load(Path::new(file), None).unwrap();
        let (profiles, replaced) = planner::open_profiles(&h);
        assert!(replaced.is_empty(), "{file}: thesis hands start open");
        let order = planner::auto_order(&h, &profiles, planner::approach_axis(&h));
        assert_eq!(h.fingers[order[0]].name, first, "{file}");
        let mut sorted = order.clone();
        sorted.sort();
        assert_eq!(sorted, (0..h.fingers.len()).collect::<Vec<_>>());
        assert_eq!(planner::approach_axis(&h), [0.0, 0.0, 1.0], "{file}");
    }
    // The robot hand's palm faces +x: found from the fingers, not assumed.
    let h = Hand::load(Path::new("hands/robot16/robot16.xml"), None).unwrap();
    assert_eq!(planner::approach_axis(&h), [1.0, 0.0, 0.0]);
    let (profiles, _) = planner::open_profiles(&h);
    assert_eq!(
        h.fingers[planner::auto_order(&h, &profiles, [1.0, 0.0, 0.0])[0]].name,
        "thumb_base"
    );
    // The order follows the axis the planner uses: the closing directions
    // are projected onto the palm plane of a given `palm_axis` too (before,
    // always onto the inferred one's), and the run reports that order.
    let h = Hand::load(Path::new("hands/three_finger.ron"), None).unwrap();
    let (profiles, _) = planner::open_profiles(&h);
    let object = TriMesh::load(Path::new("objects/sphere.stl"), 1.0).unwrap();
    let names =
        |o: Vec<usize>| -> Vec<String> { o.iter().map(|&i| h.fingers[i].name.clone()).collect() };
    for axis in [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]] {
        let r = Planner::new(&h, &object)
            .settings(PlanSettings {
                attempts: 1,
                palm_axis: Some(axis),
                ..Default::default()
            })
            .run(1)
            .unwrap();
        assert_eq!(
            r.search_order,
            names(planner::auto_order(&h, &profiles, axis))
        );
    }
    assert_ne!(
        planner::auto_order(&h, &profiles, [0.0, 0.0, 1.0]),
        planner::auto_order(&h, &profiles, [1.0, 0.0, 0.0])
    );
}

#[test]
fn a_humanoid_palm_is_approached_from_its_front() {
    // Fingers standing on the palm's top edge that curl over its front (the
    // gymnasium Shadow's layout): at half closure the mean fingertip is
    // higher above the palm's centre than in front of it, so the nearest
    // direction to it is +z, yet it stands farther beyond the front face
    // (-y) than beyond the top one.
    let h = Hand::load(Path::new("tests/fixtures/mjcf/flat_palm.xml"), None).unwrap();
    let (lo, hi) = h.palm.mesh.bbox();
    let mut m = [0.0; 3];
    for f in &h.fingers {
        let q: Vec<f64> = f.profiles.iter().map(|p| 0.5 * (p.start + p.end)).collect();
        let tip = grasplab::model::kinematics::origin(f.frames(&IDENTITY, &q).last().unwrap());
        for k in 0..3 {
            m[k] += (tip[k] - 0.5 * (lo[k] + hi[k])) / h.fingers.len() as f64;
        }
    }
    assert!(m[2] > -m[1] && -m[1] > 0.0, "mean tip offset {m:?}");
    assert!(-m[1] - 0.5 * (hi[1] - lo[1]) > m[2] - 0.5 * (hi[2] - lo[2]));
    assert_eq!(planner::approach_axis(&h), [0.0, -1.0, 0.0]);
    // Approached from the front the hand grasps a 4.8 cm ball; from +z
    // (what the nearest-direction rule gave) it reaches no force closure.
    let ball = TriMesh::load(Path::new("objects/sphere.stl"), 0.006).unwrap();
    let settings = PlanSettings {
        attempts: 8,
        grasps: 4,
        ..Default::default()
    };
    let front = Planner::new(&h, &ball)
        .settings(settings.clone())
        .run(2)
        .unwrap();
    assert!(
        front.force_closure_attempts >= 6,
        "{}",
        front.force_closure_attempts
    );
    assert!(!front.grasps.is_empty());
    let top = Planner::new(&h, &ball)
        .settings(PlanSettings {
            palm_axis: Some([0.0, 0.0, 1.0]),
            ..settings
        })
        .run(2)
        .unwrap();
    assert_eq!(top.force_closure_attempts, 0);
}

#[test]
fn tolerances_scale_by_decades_with_the_hand() {
    assert_eq!(planner::length_scale(24.5), 1.0);
    assert_eq!(planner::length_scale(45.0), 1.0);
    assert_eq!(planner::length_scale(0.25), 0.01);
    let h = Hand::load(Path::new("hands/robot16/robot16.xml"), None).unwrap();
    let (p, _) = planner::open_profiles(&h);
    let e = planner::hand_extent(&h, &p);
    assert!(e > 0.15 && e < 0.4, "{e}");
    assert_eq!(planner::length_scale(e), 0.01);
}

/// The planner over `hand` and `object` (PF, μ 0.5, 8 edges, MaxRadius).
fn planner<'a>(hand: &'a Hand, object: &'a TriMesh, settings: PlanSettings) -> Planner<'a> {
    let pf = grasplab::mechanics::ConeSpec {
        model: grasplab::mechanics::ContactModel::Pf,
        edges: 8,
        q: 2,
    };
    Planner::new(hand, object)
        .object_name("test object")
        .contact(pf, 0.5)
        .settings(settings)
}

fn robot16_planner<'a>(hand: &'a Hand, object: &'a TriMesh) -> Planner<'a> {
    let settings = PlanSettings {
        attempts: 4,
        grasps: 2,
        steps: Some(2),
        ..Default::default()
    };
    planner(hand, object, settings)
}

#[test]
fn robot_hand_links_overlapping_at_their_joints_plan_with_the_parent_child_rule() {
    let object = TriMesh::load(Path::new("objects/sphere.stl"), 0.009).unwrap();
    for file in ["hands/robot16/robot16.urdf", "hands/robot16/robot16.xml"] {
        let root = Path::new("hands/robot16");
        let hand = Hand::load(Path::new(file), Some(root)).unwrap();
        // Its knuckles reach 3 mm into the palm, as real hands' links do.
        assert!(hand.fingers.iter().all(|f| f.palm_rows == 1), "{file}");
        let r = robot16_planner(&hand, &object).run(2).unwrap();
        assert!(!r.grasps.is_empty(), "{file}: {r:?}");
        assert_eq!(r.length_scale, 0.01);
        // Without the rule every finger overlaps the palm at the start.
        let mut strict = hand.clone();
        for f in &mut strict.fingers {
            f.palm_rows = 0;
        }
        let r = robot16_planner(&strict, &object).run(2).unwrap();
        assert!(r.grasps.is_empty(), "{file}");
        assert_eq!(r.force_closure_attempts, 0);
    }
}

#[test]
fn mjcf_and_urdf_of_one_hand_agree_and_mjcf_features_map() {
    let root = Path::new("hands/robot16");
    let u = Hand::load(&root.join("robot16.urdf"), Some(root)).unwrap();
    let m = Hand::load(&root.join("robot16.xml"), None).unwrap();
    assert_eq!(u.fingers.len(), 4);
    assert_eq!(m.fingers.len(), 4);
    // MJCF: the wrist above the palm is held and reported, the distal joints
    // follow the middle ones (<equality joint>): 16 − 3 = 13 variables.
    assert!(m
        .warnings
        .iter()
        .any(|w| w.contains("wrist") && w.contains("held at 0")));
    assert_eq!(m.dof(), 13);
    assert_eq!(u.dof(), 16);
    for (fu, fm) in u.fingers.iter().zip(&m.fingers) {
        assert_eq!(fu.name, fm.name);
        let qm: Vec<f64> = (0..fm.dof()).map(|k| 0.1 + 0.2 * k as f64).collect();
        // URDF: the distal value equals the middle one where MJCF couples them.
        let mut qu = qm.clone();
        if fu.dof() > fm.dof() {
            qu.push(*qm.last().unwrap());
        }
        let tu = fu.frames(&IDENTITY, &qu);
        let tm = fm.frames(&IDENTITY, &qm);
        let (a, b) = (tu.last().unwrap(), tm.last().unwrap());
        for k in 0..3 {
            assert!(
                (a[k][3] - b[k][3]).abs() < 1e-12,
                "{}: tip {a:?} vs {b:?}",
                fu.name
            );
        }
        // The fingertip pad (a jointless body in MJCF) belongs to the distal link.
        assert!(!fm.links.last().unwrap().collision.is_empty());
        // Rated efforts: URDF `<limit effort="0.7">` on every joint; MJCF
        // `<position forcerange="-0.7 0.7">` on every actuated joint.
        for j in &fu.chain.joints {
            assert_eq!(j.effort, Some(0.7), "{}", fu.name);
        }
        for j in fm.chain.joints.iter().filter(|j| j.actuated()) {
            assert_eq!(j.effort, Some(0.7), "{}", fm.name);
        }
    }
}

#[test]
fn coupled_fingers_close_along_their_coupling_and_plan_as_the_urdf_twin() {
    // robot16.xml couples each finger's distal joint to its middle one
    // (<equality joint polycoef="0 1 0 0 0">); robot16.urdf is the same hand
    // with the distal joints free. Before the coupled sweep, the MJCF hand's
    // CCD sweeps turned the distal links rigidly with the middle joint, every
    // contact they found put the curling tip inside the object, and every
    // grasp was the thumb against the palm (ε 0.015, 0 of 30 held).
    let root = Path::new("hands/robot16");
    let object = TriMesh::load(Path::new("objects/sphere.stl"), 0.009).unwrap();
    let settings = PlanSettings {
        attempts: 8,
        grasps: 3,
        steps: Some(4),
        ..Default::default()
    };
    let mut best = Vec::new();
    for file in ["robot16.urdf", "robot16.xml"] {
        let hand = Hand::load(&root.join(file), Some(root)).unwrap();
        let r = planner(&hand, &object, settings.clone()).run(2).unwrap();
        assert!(r.grasps.len() >= 2, "{file}: {} grasps", r.grasps.len());
        for g in &r.grasps {
            // Every finger takes part, the coupled ones included.
            assert_eq!(g.fingers_used.len(), 4, "{file}: {:?}", g.fingers_used);
            assert_eq!(g.force_closure, Some(true), "{file}");
        }
        // The grasps hold in physics (the default protocol).
        let v = grasplab::validate::Validator::new(&hand, &object);
        let out = grasplab::validate::validate_all(&v, &r.grasps, 2);
        let held = out.iter().filter(|o| o.success).count();
        assert_eq!(
            held,
            r.grasps.len(),
            "{file}: {held} of {} held",
            r.grasps.len()
        );
        best.push(r.grasps[0].epsilon.unwrap());
    }
    // As good as the URDF's: ε within 15 % (measured: 0.256 vs 0.267 on 64 attempts).
    assert!(
        best[1] > 0.85 * best[0],
        "ε MJCF {} vs URDF {}",
        best[1],
        best[0]
    );
}

const MJCF_HEAD: &str =
    r#"<mujoco model="t"><worldbody><body name="palm"><geom type="box" size="0.01 0.05 0.05"/>"#;

#[test]
fn unsupported_mjcf_is_a_clear_error_naming_the_element() {
    let d = tmp("mjcf");
    let cases = [
        (
            "plane.xml",
            r#"<body name="f1"><joint name="j1" axis="0 1 0" range="0 1"/><geom name="floor" type="plane" size="1 1 1"/></body><body name="f2"><joint name="j2" axis="0 1 0" range="0 1"/><geom type="sphere" size="0.01"/></body>"#,
            "geom \"floor\" (line 1)",
        ),
        (
            "ball.xml",
            r#"<body name="f1"><joint name="knuckle" type="ball"/><geom type="sphere" size="0.01"/></body><body name="f2"><joint name="j2" axis="0 1 0" range="0 1"/><geom type="sphere" size="0.01"/></body>"#,
            "joint \"knuckle\"",
        ),
        (
            "slide.xml",
            r#"<body name="f1"><joint name="rail" type="slide" axis="1 0 0" limited="false"/><geom type="sphere" size="0.01"/></body><body name="f2"><joint name="j2" axis="0 1 0" range="0 1"/><geom type="sphere" size="0.01"/></body>"#,
            "joint \"rail\"",
        ),
    ];
    for (name, fingers, place) in cases {
        let f = write(
            &d,
            name,
            &format!("{MJCF_HEAD}{fingers}</body></worldbody></mujoco>"),
        );
        let (code, _, err) = simrun(&["hand", &f]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(&f) && err.contains(place), "{name}: {err}");
    }
}

#[test]
fn bad_plan_input_is_refused_with_exit_2_naming_the_input() {
    let d = tmp("bad");
    let out = d.join("o.json");
    let o = out.to_str().unwrap();
    let empty = write(&d, "empty.stl", "solid e\nendsolid e\n");
    let nofingers = write(
        &d,
        "nofingers.ron",
        "(name: \"x\", palm: [(shape: Box(size: (1.0, 1.0, 1.0)))], fingers: [])",
    );
    let missing_pkg = write(
        &d,
        "pkg.urdf",
        r#"<robot name="r"><link name="palm"><visual><geometry><mesh filename="package://nowhere/palm.stl"/></geometry></visual></link>
<link name="f"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
<joint name="j" type="revolute"><parent link="palm"/><child link="f"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    );
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "--hand",
                "hands/rowdy.ron",
                "--object",
                "objects/rook.stl",
                "--grasps",
                "0",
            ],
            "settings.grasps",
        ),
        (
            vec!["--hand", "hands/rowdy.ron", "--object", &empty],
            "zero triangles",
        ),
        (
            vec!["--hand", &nofingers, "--object", "objects/rook.stl"],
            "finger",
        ),
        (
            vec!["--hand", &missing_pkg, "--object", "objects/rook.stl"],
            "palm.stl",
        ),
        (
            vec![
                "--hand",
                "hands/rowdy.ron",
                "--object",
                "objects/rook.stl",
                "--threads",
                "0",
            ],
            "--threads",
        ),
        (vec!["--hand", "hands/rowdy.ron"], "--object"),
    ];
    for (args, needle) in cases {
        let mut a = vec!["plan"];
        a.extend(args.iter().copied());
        a.extend(["--json", o]);
        let (code, _, err) = simrun(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(!out.exists(), "nothing written on refused input");
    }
}

#[test]
fn a_plan_file_gives_the_same_grasps_as_the_flags() {
    let d = tmp("file");
    let f = write(
        &d,
        "p.ron",
        &format!(
            "(hand: \"{}/hands/rowdy.ron\", object: \"{}/objects/rook.stl\", settings: (attempts: 8, grasps: 3))",
            env!("CARGO_MANIFEST_DIR"),
            env!("CARGO_MANIFEST_DIR")
        ),
    );
    let a = plan(&[&f], &d.join("a.json"));
    let b = plan(
        &[
            "--hand",
            "hands/rowdy.ron",
            "--object",
            "objects/rook.stl",
            "--attempts",
            "8",
            "--grasps",
            "3",
        ],
        &d.join("b.json"),
    );
    let strip = |v: &Value| {
        let mut v = timeless(v);
        v.as_object_mut().unwrap().remove("object");
        v
    };
    assert_eq!(strip(&a), strip(&b));
    // A typo in a plan file names the file and the field.
    let bad = write(
        &d,
        "bad.ron",
        "(hand: \"h.ron\", object: \"o.stl\", setings: ())",
    );
    let (code, _, err) = simrun(&["plan", &bad, "--json", d.join("c.json").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("bad.ron") && err.contains("setings"), "{err}");
}

#[test]
fn frames_show_each_grasp_twice_and_a_contact_sheet() {
    let d = tmp("frames");
    let fr = d.join("frames");
    let r = plan(
        &[
            "--hand",
            "hands/three_finger.ron",
            "--object",
            "objects/sphere.stl",
            "--attempts",
            "6",
            "--grasps",
            "3",
            "--size",
            "160x120",
            "--frames",
            fr.to_str().unwrap(),
        ],
        &d.join("p.json"),
    );
    let n = r["grasps"].as_array().unwrap().len();
    assert!(n >= 2);
    for k in 1..=n {
        for v in 0..2 {
            let img = image::open(fr.join(format!("grasp_{k:03}_view_{v}.png"))).unwrap();
            assert_eq!((img.width(), img.height()), (160, 120));
        }
    }
    let sheet = image::open(fr.join("contact_sheet.png")).unwrap();
    assert_eq!(sheet.width(), 80 * n.min(4) as u32);
    // The captioned sheet: each returned grasp with its rank, ε and score.
    let svg = std::fs::read_to_string(fr.join("contact_sheet.svg")).unwrap();
    assert_eq!(svg.matches("<image").count(), n);
    for g in r["grasps"].as_array().unwrap() {
        let (rank, eps) = (g["rank"].as_u64().unwrap(), g["epsilon"].as_f64().unwrap());
        assert!(
            svg.contains(&format!("rank {rank} · ε {eps:.3}")),
            "rank {rank}"
        );
        // Planned alone (--no-validate): no score to show, and it says so.
        assert!(g.get("robustness").is_none());
    }
    assert_eq!(svg.matches("not validated (--no-validate)").count(), n);
    // With physics in the loop every returned grasp shows its score.
    let fv = d.join("frames_validated");
    let p2 = d.join("p2.json");
    let mut a = vec![
        "plan",
        "--hand",
        "hands/three_finger.ron",
        "--object",
        "objects/sphere.stl",
    ];
    a.extend(["--attempts", "6", "--grasps", "3", "--size", "160x120"]);
    a.extend([
        "--json",
        p2.to_str().unwrap(),
        "--frames",
        fv.to_str().unwrap(),
    ]);
    common::simrun_ok(&a);
    let r2: Value = serde_json::from_str(&std::fs::read_to_string(&p2).unwrap()).unwrap();
    let svg = std::fs::read_to_string(fv.join("contact_sheet.svg")).unwrap();
    for g in r2["grasps"].as_array().unwrap() {
        let rob = g["robustness"].as_f64().unwrap();
        assert!(svg.contains(&format!("robustness {rob:.3} · held")), "{g}");
    }
}

#[test]
fn open_dataset_meshes_are_planned_on_with_a_warning_and_units_are_checked() {
    // A sphere with holes (every 9th triangle dropped), as scans come.
    let d = tmp("open");
    let mut m = TriMesh::load(Path::new("objects/sphere.stl"), 1.0).unwrap();
    m.triangles = m
        .triangles
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 9 != 4)
        .map(|(_, t)| *t)
        .collect();
    assert!(!m.is_closed() && m.open_edge_count() > 0);
    let f = d.join("holes.stl");
    m.write_stl(&f).unwrap();
    let out = d.join("p.json");
    let (code, _, err) = simrun(&[
        "plan",
        "--no-validate",
        "--hand",
        "hands/three_finger.ron",
        "--object",
        f.to_str().unwrap(),
        "--attempts",
        "8",
        "--json",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("not closed") && err.contains("open edges"),
        "{err}"
    );
    // An object 100× too small for the hand (cm hand, a mesh in metres).
    let (_, _, err) = simrun(&[
        "plan",
        "--no-validate",
        "--hand",
        "hands/three_finger.ron",
        "--object",
        "objects/sphere.stl",
        "--scale",
        "0.01",
        "--attempts",
        "2",
        "--json",
        out.to_str().unwrap(),
    ]);
    assert!(
        err.contains("objects/sphere.stl")
            && err.contains("1/306 of the hand's span")
            && err.contains("implausible for the hand"),
        "{err}"
    );
}

#[test]
fn an_approach_cone_keeps_every_palm_on_its_side_and_an_empty_cone_is_an_error() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let hand = Hand::load(&root.join("hands/rowdy.ron"), None).unwrap();
    let sphere = TriMesh::load(&root.join("objects/sphere.stl"), 1.0).unwrap();
    let cone = planner::ApproachCone {
        dir: [0.0, 0.0, 2.0],
        max_deg: 20.0,
    };
    let settings = PlanSettings {
        attempts: 16,
        grasps: 4,
        approach_cone: Some(cone),
        ..Default::default()
    };
    let axis = planner::approach_axis(&hand);
    let r = planner(&hand, &sphere, settings.clone()).run(2).unwrap();
    assert!(!r.grasps.is_empty(), "{:?}", r.warnings);
    for g in &r.grasps {
        let n = g.approach.as_ref().unwrap().normal;
        let deg = n[2].clamp(-1.0, 1.0).acos().to_degrees();
        assert!(deg <= 20.0 + 1e-9, "sample normal {n:?} is {deg}° from +z");
        // The palm's approach axis (object frame) points down, within the cone.
        let m = *g.palm;
        let d: Vec<f64> = (0..3)
            .map(|k| (0..3).map(|j| m[k][j] * axis[j]).sum())
            .collect();
        let down = (-d[2] / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()).acos();
        assert!(down.to_degrees() <= 20.0 + 1e-6, "{}", down.to_degrees());
    }
    // Without the cone the same seed samples the whole surface.
    let all = planner(
        &hand,
        &sphere,
        PlanSettings {
            approach_cone: None,
            ..settings.clone()
        },
    )
    .run(2)
    .unwrap();
    assert!(all
        .grasps
        .iter()
        .any(|g| g.approach.as_ref().unwrap().normal[2].acos().to_degrees() > 20.0));
    // A cone no face of a box points into: a clear error, not a panic.
    let block = TriMesh::load(&root.join("objects/block.stl"), 1.0).unwrap();
    let none = PlanSettings {
        approach_cone: Some(planner::ApproachCone {
            dir: [1.0, 1.0, 1.0],
            max_deg: 5.0,
        }),
        ..settings
    };
    let e = planner(&hand, &block, none).run(1).unwrap_err().to_string();
    assert!(
        e.contains("no triangle") && e.contains("approach cone"),
        "{e}"
    );
}

#[test]
fn physics_in_the_loop_returns_only_grasps_that_hold_ranked_by_robustness() {
    // The Three Finger hand on the rook: most of its planned force-closure
    // grasps fail the disturbance test (27 % held, BENCHMARKS.md); with
    // physics in the loop (the default) only those that hold come back, best
    // robustness first.
    let d = tmp("physics");
    let run = |threads: &str, extra: &[&str], name: &str| {
        let mut a = vec![
            "--hand",
            "hands/three_finger.ron",
            "--object",
            "objects/rook.stl",
            "--attempts",
            "32",
            "--grasps",
            "3",
            "--threads",
            threads,
        ];
        a.extend_from_slice(extra);
        plan_physics(&d, name, &a)
    };
    let (r, stdout, err, file) = run("2", &[], "p.json");
    assert!(stdout.contains("physics (kinematic drive)"), "{stdout}");
    // The centimetre hand's unit, inferred from its size and said so.
    assert!(err.contains("length_unit 100"), "{err}");
    let c = &r["validation"];
    assert_eq!(c["drive"], "kinematic");
    assert_eq!(c["protocol"]["length_unit"], 100.0);
    let n = |k: &str| c[k].as_u64().unwrap();
    let grasps = r["grasps"].as_array().unwrap();
    assert_eq!(n("returned") as usize, grasps.len());
    assert!(!grasps.is_empty() && grasps.len() <= 3);
    assert!(n("candidates") >= n("validated") && n("validated") >= n("held"));
    assert!(n("held") >= n("returned"));
    let dropped: u64 = c["dropped"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(dropped, n("validated") - n("held"), "{c}");
    assert!(dropped > 0, "some rook candidates fail: {c}");
    // Ranked by robustness (in (0, 1]), ranks renumbered; ε kept.
    let scores: Vec<f64> = grasps
        .iter()
        .map(|g| g["robustness"].as_f64().unwrap())
        .collect();
    assert!(scores.iter().all(|s| *s > 0.0 && *s <= 1.0), "{scores:?}");
    assert!(scores.windows(2).all(|w| w[0] >= w[1]), "{scores:?}");
    for (i, g) in grasps.iter().enumerate() {
        assert_eq!(g["rank"], i as u64 + 1);
        assert!(g["epsilon"].as_f64().unwrap() > 0.0);
    }
    // `simrun validate` with the same protocol agrees: every one holds.
    let proto = write(&d, "cm.ron", "(length_unit: 100.0)");
    let vout = d.join("v.json");
    let (code, _, verr) = simrun(&[
        "validate",
        "--hand",
        "hands/three_finger.ron",
        "--object",
        "objects/rook.stl",
        "--grasps",
        file.to_str().unwrap(),
        "--protocol",
        &proto,
        "--json",
        vout.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{verr}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&vout).unwrap()).unwrap();
    assert_eq!(v["success_rate"], 1.0, "{}", v["grasps"]);
    // The same result on one thread.
    let (one, _, _, _) = run("1", &[], "p1.json");
    assert_eq!(timeless(&one), timeless(&r));
    // Only verdicts are kept: each candidate stops at its first failed
    // direction unless the protocol asks for every direction — the same plan.
    assert_eq!(c["protocol"]["stop_at_failure"], true, "{c}");
    let every = write(
        &d,
        "every.ron",
        "(length_unit: 100.0, stop_at_failure: false)",
    );
    let (all, _, _, _) = run("2", &["--validate", &every], "every.json");
    assert_eq!(all["validation"]["protocol"]["stop_at_failure"], false);
    let unprotocolled = |v: &Value| {
        let mut v = timeless(v);
        v["validation"]["protocol"]["stop_at_failure"] = Value::Null;
        v
    };
    assert_eq!(unprotocolled(&all), unprotocolled(&r));
    // Planning alone: no validation, ε order, no scores.
    let (alone, stdout, _, _) = run("2", &["--no-validate"], "alone.json");
    assert!(!stdout.contains("physics"), "{stdout}");
    assert_eq!(alone["validation"], Value::Null);
    assert!(alone["grasps"][0].get("robustness").is_none());
}

#[test]
fn a_robot_hand_is_validated_on_its_servos_by_default_and_its_plans_revalidate() {
    use grasplab::validate::Drive;
    // The default drive is the hand's own: the thesis's hand files name no
    // actuators (kinematic, as the thesis drives them); a URDF or MJCF file
    // that rates or servos its joints is a robot on motors (actuated).
    let load = |f: &str| Hand::load(Path::new(f), None).unwrap();
    let mut rowdy = load("hands/rowdy.ron");
    assert_eq!(Drive::of_hand(&rowdy), Drive::Kinematic);
    rowdy.fingers[1].chain.joints[2].effort = Some(0.5);
    assert_eq!(Drive::of_hand(&rowdy), Drive::Actuated, "one rated joint");
    for f in ["hands/robot16/robot16.urdf", "hands/robot16/robot16.xml"] {
        assert_eq!(Drive::of_hand(&load(f)), Drive::Actuated, "{f}");
    }
    // What it changes (measured 2026-12-22, 64 attempts): robot16 URDF × the
    // 10 cm rook — rigid kinematic fingers held 1 of 31 candidates (the rook
    // turns out of them), its servos, which follow the object, 15 of 20.
    let d = tmp("auto-drive");
    let model = [
        "--hand",
        "hands/robot16/robot16.urdf",
        "--object",
        "objects/rook.stl",
        "--scale",
        "0.01",
    ];
    let run = |extra: &[&str], name: &str| {
        let mut a = model.to_vec();
        a.extend_from_slice(&[
            "--steps",
            "4",
            "--attempts",
            "64",
            "--grasps",
            "8",
            "--threads",
            "2",
        ]);
        a.extend_from_slice(extra);
        plan_physics(&d, name, &a)
    };
    let (auto, stdout, err, file) = run(&[], "auto.json");
    assert!(stdout.contains("physics (actuated drive)"), "{stdout}");
    assert!(err.contains("the actuated drive, the hand's own"), "{err}");
    let c = &auto["validation"];
    assert_eq!(
        (c["drive"].as_str(), c["drive_choice"].as_str()),
        (Some("actuated"), Some("auto"))
    );
    let held = auto["grasps"].as_array().unwrap().len();
    assert!(held >= 5, "{held} holding grasps: {c}");
    let (kin, _, _, _) = run(&["--drive", "kinematic"], "kinematic.json");
    assert_eq!(kin["validation"]["drive_choice"], "kinematic");
    let rigid = kin["grasps"].as_array().unwrap().len();
    assert!(
        rigid < held,
        "kinematic {rigid} vs actuated {held} holding grasps"
    );
    // `simrun validate` on the plan file, both with their defaults: every
    // returned grasp holds again.
    let vout = d.join("v.json");
    let mut a = vec!["validate"];
    a.extend_from_slice(&model);
    a.extend_from_slice(&[
        "--grasps",
        file.to_str().unwrap(),
        "--json",
        vout.to_str().unwrap(),
    ]);
    let (code, _, verr) = simrun(&a);
    assert_eq!(code, 0, "{verr}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&vout).unwrap()).unwrap();
    assert_eq!(
        (v["drive"].as_str(), v["drive_choice"].as_str()),
        (Some("actuated"), Some("auto"))
    );
    assert_eq!(v["success_rate"], 1.0, "{}", v["grasps"]);
}

/// The plan file re-validates to the planner's own verdicts, grasp by
/// grasp: physics in the loop validates the palm as written (`{xyz, rpy}`
/// rebuilt), not the planner's matrix, which differs in the last bit. With
/// the planner's matrix, 2 of Rowdy's 21 rook grasps that held in the loop
/// failed the −z push when the file was validated.
#[test]
fn a_plan_file_revalidates_to_the_planners_verdicts() {
    let d = tmp("revalidate");
    let out = d.join("p.json");
    let args = ["--hand", "hands/rowdy.ron", "--object", "objects/rook.stl"];
    let mut a = vec!["plan"];
    a.extend_from_slice(&args);
    a.extend_from_slice(&[
        "--attempts",
        "64",
        "--grasps",
        "64",
        "--json",
        out.to_str().unwrap(),
    ]);
    let (code, stdout, err) = simrun(&a);
    assert_eq!(code, 0, "{stdout}\n{err}");
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let n = r["grasps"].as_array().unwrap().len();
    assert!(n >= 15, "{n} grasps held");
    let vout = d.join("v.json");
    let mut v = vec!["validate"];
    v.extend_from_slice(&args);
    v.extend_from_slice(&[
        "--grasps",
        out.to_str().unwrap(),
        "--json",
        vout.to_str().unwrap(),
    ]);
    let (code, _, verr) = simrun(&v);
    assert_eq!(code, 0, "{verr}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&vout).unwrap()).unwrap();
    let failed: Vec<usize> = v["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .filter(|(_, g)| g["success"] != true)
        .map(|(i, _)| i + 1)
        .collect();
    assert!(
        failed.is_empty(),
        "ranks {failed:?} of {n} fail when the file is validated"
    );
}

#[test]
fn a_given_palm_axis_is_the_approach_axis() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let hand = Hand::load(&root.join("hands/rowdy.ron"), None).unwrap();
    let sphere = TriMesh::load(&root.join("objects/sphere.stl"), 1.0).unwrap();
    let settings = PlanSettings {
        attempts: 8,
        grasps: 4,
        ..Default::default()
    };
    // Naming the inferred axis (scaled: it need not be unit) changes nothing.
    let axis = planner::approach_axis(&hand);
    let given = PlanSettings {
        palm_axis: Some(axis.map(|v| 3.0 * v)),
        ..settings.clone()
    };
    let a = planner(&hand, &sphere, settings.clone()).run(2).unwrap();
    let b = planner(&hand, &sphere, given).run(2).unwrap();
    assert!(!a.grasps.is_empty());
    assert_eq!(
        a.grasps
            .iter()
            .map(|g| (*g.palm, g.joints.clone()))
            .collect::<Vec<_>>(),
        b.grasps
            .iter()
            .map(|g| (*g.palm, g.joints.clone()))
            .collect::<Vec<_>>()
    );
    // Rowdy approached along its palm's +x (an edge of the palm, not its
    // normal) never closes on the sphere: the given axis is the one used.
    let side = PlanSettings {
        palm_axis: Some([1.0, 0.0, 0.0]),
        ..settings.clone()
    };
    assert_ne!(axis, [1.0, 0.0, 0.0]);
    let c = planner(&hand, &sphere, side).run(2).unwrap();
    assert!(c.grasps.is_empty(), "{} grasps", c.grasps.len());
    let zero = PlanSettings {
        palm_axis: Some([0.0; 3]),
        ..settings
    };
    assert!(zero.check().unwrap_err().to_string().contains("palm_axis"));
}

/// A two-jaw parallel gripper in metres: the right jaw's slide mimics the
/// left's (a cross-finger coupling), each jaw a 1 × 2 × 4 cm box, 10 cm apart
/// when open.
const PARALLEL_GRIPPER: &str = r#"<robot name="parallel">
  <link name="base"><collision><origin xyz="0 0 0.005"/><geometry><box size="0.12 0.03 0.01"/></geometry></collision></link>
  <link name="left"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.02 0.04"/></geometry></collision></link>
  <link name="right"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.02 0.04"/></geometry></collision></link>
  <joint name="left_slide" type="prismatic">
    <parent link="base"/><child link="left"/><origin xyz="-0.05 0 0.01"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.045" effort="20" velocity="1"/>
  </joint>
  <joint name="right_slide" type="prismatic">
    <parent link="base"/><child link="right"/><origin xyz="0.05 0 0.01" rpy="0 0 3.141592653589793"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.045" effort="20" velocity="1"/>
    <mimic joint="left_slide"/>
  </joint>
</robot>
"#;

#[test]
fn a_parallel_gripper_closes_both_jaws_through_its_coupling_and_its_grasps_hold() {
    let d = tmp("parallel");
    let hand = write(&d, "parallel.urdf", PARALLEL_GRIPPER);
    let out = d.join("plan.json");
    // Physics in the loop (the default protocol at the hand's metres).
    let o = out.display().to_string();
    let (code, stdout, stderr) = simrun(&[
        "plan",
        "--hand",
        &hand,
        "--object",
        "objects/sphere.stl",
        "--scale",
        "0.005",
        "--grasps",
        "3",
        "--attempts",
        "32",
        "--json",
        &o,
    ]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let grasps = v["grasps"].as_array().unwrap();
    assert!(grasps.len() >= 3, "{} grasps: {stderr}", grasps.len());
    assert_eq!(v["validation"]["returned"], grasps.len());
    for g in grasps {
        // The follower jaw is where the coupling puts it, and both jaws touch.
        let (l, r) = (&g["joints"]["left"][0], &g["joints"]["right"][0]);
        assert_eq!(l, r, "{g}");
        let fingers: Vec<&str> = g["fingers_used"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap())
            .collect();
        assert!(
            fingers.contains(&"left") && fingers.contains(&"right"),
            "{fingers:?}"
        );
        assert_eq!(g["force_closure"], true);
    }
    // The same grasps pass `simrun validate` on their own.
    let vj = d.join("validate.json").display().to_string();
    let (code, stdout, stderr) = simrun(&[
        "validate",
        "--hand",
        &hand,
        "--object",
        "objects/sphere.stl",
        "--scale",
        "0.005",
        "--grasps",
        &o,
        "--json",
        &vj,
    ]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&vj).unwrap()).unwrap();
    assert_eq!(r["success_rate"], 1.0, "{r}");
}

/// `--max-attempts`: when fewer grasps than wanted hold, the plan runs again
/// with 4 × the attempts (reusing the earlier round's attempts and
/// outcomes), and the file is exactly what `--attempts` at the last round's
/// count gives (times aside), with the rounds recorded.
#[test]
fn a_short_run_plans_again_with_more_attempts_and_matches_that_count() {
    let d = tmp("max_attempts");
    let args = [
        "plan",
        "--hand",
        "hands/three_finger.ron",
        "--object",
        "objects/sphere.stl",
        "--grasps",
        "12",
    ];
    let run = |extra: &[&str], name: &str| -> Value {
        let out = d.join(name);
        let mut a = args.to_vec();
        a.extend_from_slice(extra);
        a.extend_from_slice(&["--json", out.to_str().unwrap()]);
        let (code, stdout, err) = simrun(&a);
        assert_eq!(code, 0, "{stdout}\n{err}");
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
    };
    // 4 attempts hold at most 4 grasps: 12 wanted, so a second round of 16.
    let rounds = run(&["--attempts", "4", "--max-attempts", "100"], "r.json");
    let once = run(&["--attempts", "16"], "o.json");
    assert_eq!(rounds["validation"]["rounds"], serde_json::json!([4, 16]));
    assert_eq!(rounds["attempts"], 16);
    assert_eq!(timeless(&rounds["grasps"]), timeless(&once["grasps"]));
    assert!(rounds["grasps"].as_array().unwrap().len() > 4);
    // The second round takes the first round's 4 attempts and outcomes
    // from it (AttemptCache, OutcomeCache): the whole report is that of the
    // one round — counts, rejections, validation tallies — but its rounds.
    let unrounded = |v: &Value| {
        let mut v = timeless(v);
        v["validation"]["rounds"] = Value::Null;
        v
    };
    assert_eq!(unrounded(&rounds), unrounded(&once));
    // Without it, one round.
    let short = run(&["--attempts", "4"], "s.json");
    assert_eq!(short["validation"]["rounds"], serde_json::json!([4]));
    assert!(short["grasps"].as_array().unwrap().len() <= 4);
}
