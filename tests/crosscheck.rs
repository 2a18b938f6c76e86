#![allow(clippy::needless_range_loop)]
//! Seeded random grasps, every contact model: the incremental ε equals the
//! full-hull ε, and ray-shooting force closure equals the hull's and an LP's.
//! Small sets are also checked against a brute-force ε over all 6-point planes.

use grasplab::convex::{convex_hull, HullOptions, PointSet};
use grasplab::mechanics::samples::sphere_grasp;
use grasplab::mechanics::{
    evaluate, ConeSpec, Contact, ContactModel, QualityOptions, TorqueScale, WrenchSpace,
};
use grasplab::util::SplitMix64;

mod common;
use common::{cofactor_normal, lp_closure_margin};

fn random_case(model: ContactModel, seed: u64) -> (Vec<Contact>, ConeSpec) {
    let mut rng = SplitMix64::new(seed ^ 0xC0FFEE);
    let (n, edges) = match model {
        ContactModel::Fpc => (7 + (rng.next_u64() % 6) as usize, 3),
        ContactModel::SfcE => (
            2 + (rng.next_u64() % 3) as usize,
            4 + (rng.next_u64() % 3) as usize,
        ),
        _ => (
            2 + (rng.next_u64() % 4) as usize,
            4 + (rng.next_u64() % 5) as usize,
        ),
    };
    let mu = rng.range(0.2, 1.0);
    let gamma = rng.range(0.05, 0.3);
    let tilt = rng.range(0.0, 0.8);
    let cs = sphere_grasp(seed, n, rng.range(0.5, 3.0), tilt, mu, gamma);
    (cs, ConeSpec { model, edges, q: 2 })
}

fn run_model(model: ContactModel, cases: u64) {
    let (mut fc, mut ambiguous, mut lp_checked) = (0, 0, 0);
    for seed in 0..cases {
        let (cs, spec) = random_case(model, seed);
        let ws = WrenchSpace::new(&cs, spec, [0.0; 3], TorqueScale::MaxRadius, None).unwrap();
        let q = evaluate(
            &ws,
            QualityOptions {
                volume: false,
                ..Default::default()
            },
        )
        .unwrap();
        let pts = ws.points();
        let hull = convex_hull(&pts, HullOptions::default()).unwrap();
        let hull_eps = hull.epsilon();
        let scale = pts.scale();
        // Incremental ε = full-hull ε (to 1e-9 relative).
        assert!(
            (q.ball.epsilon - hull_eps).abs() <= 1e-9 * hull_eps.max(1e-12 * scale) + 1e-12 * scale,
            "{model} seed {seed}: incremental {} vs hull {hull_eps}",
            q.ball.epsilon
        );
        // Ray-shooting FC = hull FC, away from the boundary (|ε| ≲ tolerance).
        let margin = hull.min_offset().unwrap_or(0.0).abs();
        if hull.full_dimensional && margin < 1e-7 * scale {
            ambiguous += 1;
            continue;
        }
        let hull_fc = hull.full_dimensional && hull_eps > 0.0;
        assert_eq!(
            q.force_closure, hull_fc,
            "{model} seed {seed}: ray {} hull {hull_fc}",
            q.force_closure
        );
        if seed % 4 == 0 {
            let lp = lp_closure_margin(&pts);
            let lp_fc = q.rank == 6 && lp > 1e-9;
            assert_eq!(lp_fc, hull_fc, "{model} seed {seed}: LP margin {lp}");
            lp_checked += 1;
        }
        fc += hull_fc as usize;
    }
    eprintln!("{model}: {cases} grasps, {fc} force closure, {ambiguous} on the boundary, {lp_checked} LP-checked");
    assert!(ambiguous * 50 < cases as usize, "too many boundary cases");
    assert!(
        fc * 10 > cases as usize && fc * 10 < 9 * cases as usize,
        "{model}: {fc} FC of {cases}: test set not mixed"
    );
}

#[test]
fn crosscheck_fpc() {
    run_model(ContactModel::Fpc, 1000);
}
#[test]
fn crosscheck_pf() {
    run_model(ContactModel::Pf, 1000);
}
#[test]
fn crosscheck_sfcl() {
    run_model(ContactModel::SfcL, 1000);
}
#[test]
fn crosscheck_sfce() {
    run_model(ContactModel::SfcE, 1000);
}

/// Brute-force ε: min signed offset over all supporting planes through 6 points.
fn brute_epsilon(w: &PointSet) -> f64 {
    let n = w.len();
    let mut best = f64::INFINITY;
    let mut idx = [0usize; 6];
    fn rec(w: &PointSet, start: usize, depth: usize, idx: &mut [usize; 6], best: &mut f64) {
        let n = w.len();
        if depth == 6 {
            let p0 = w.point(idx[0]);
            let mut rows = [[0.0; 6]; 5];
            for r in 0..5 {
                for c in 0..6 {
                    rows[r][c] = w.point(idx[r + 1])[c] - p0[c];
                }
            }
            let nn = cofactor_normal(&rows);
            let l = nn.iter().map(|x| x * x).sum::<f64>().sqrt();
            if l < 1e-9 {
                return;
            }
            let nn: Vec<f64> = nn.iter().map(|x| x / l).collect();
            let off: f64 = nn.iter().zip(p0).map(|(a, b)| a * b).sum();
            let side = |s: f64| {
                (0..n).all(|i| {
                    s * (nn.iter().zip(w.point(i)).map(|(a, b)| a * b).sum::<f64>() - off) <= 1e-9
                })
            };
            if side(1.0) {
                *best = best.min(off);
            } else if side(-1.0) {
                *best = best.min(-off);
            }
            return;
        }
        for i in start..n {
            idx[depth] = i;
            rec(w, i + 1, depth + 1, idx, best);
        }
    }
    if n >= 7 {
        rec(w, 0, 0, &mut idx, &mut best);
    }
    if best.is_finite() {
        best.max(0.0)
    } else {
        0.0
    }
}

#[test]
fn epsilon_equals_brute_force_on_small_sets() {
    let mut nonzero = 0;
    for seed in 0..150u64 {
        let (cs, spec) = if seed % 2 == 0 {
            (
                sphere_grasp(seed, 7 + seed as usize % 4, 1.0, 0.7, 0.0, 0.0),
                ConeSpec {
                    model: ContactModel::Fpc,
                    edges: 3,
                    q: 2,
                },
            )
        } else {
            (sphere_grasp(seed, 3, 1.0, 0.5, 0.6, 0.0), ConeSpec::pf(4))
        };
        let ws = WrenchSpace::new(&cs, spec, [0.0; 3], TorqueScale::None, None).unwrap();
        let q = evaluate(&ws, QualityOptions::default()).unwrap();
        let b = brute_epsilon(&ws.points());
        assert!(
            (q.ball.epsilon - b).abs() < 1e-8,
            "seed {seed}: incremental {} brute {b}",
            q.ball.epsilon
        );
        nonzero += (b > 0.0) as usize;
    }
    assert!(nonzero > 20, "only {nonzero} force-closure sets");
}
