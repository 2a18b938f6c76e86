#![allow(clippy::needless_range_loop)]
//! The selection rules of Alg. 5.1 and 5.2 against independent
//! implementations, on seeded random wrench sets built so that a "most
//! wrenches" rule fails: the group with the most wrenches is a decoy that can
//! never help.
//!
//! Stage 1: the planes of T = conv(W ∪ O) through the origin are found by
//! brute force (every 5 wrenches of W with the origin, cofactor normals,
//! kept when all of W lies on one side); a group reaches the region R when it
//! has a point beyond every such plane; force closure of W ∪ group is decided
//! by an LP. Expected: the reaching group with the most wrenches that closes
//! the grasp, and exactly as many exact FC verifications as reaching groups
//! tried in that order.
//!
//! Stage 2: the facet of conv(W) nearest the origin is found by brute force
//! (every 6 wrenches, kept when all of W lies on one side); the chosen group
//! must reach beyond it, the decoy (inside W) must not be chosen, and with
//! every group inside W there is no choice.

use grasplab::convex::PointSet;
use grasplab::mechanics::{ContactFrame, WrenchSet};
use grasplab::synthesis::select::{self, most_wrenches, wrench_count};
use grasplab::synthesis::StageReport;
use grasplab::util::SplitMix64;

mod common;
use common::{cofactor_normal, lp_closure_margin};

fn set_of(points: Vec<[f64; 6]>) -> WrenchSet {
    WrenchSet {
        frame: ContactFrame::new([0.0, 0.0, 1.0], None).unwrap(),
        normal_wrench: points[0],
        wrenches: points,
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn unit6(rng: &mut SplitMix64) -> [f64; 6] {
    let mut a = [0.0; 6];
    for x in &mut a {
        *x = rng.normal();
    }
    let l = dot(&a, &a).sqrt();
    a.map(|x| x / l)
}

fn all_points(sets: &[WrenchSet]) -> Vec<[f64; 6]> {
    sets.iter()
        .flat_map(|s| s.wrenches.iter().copied())
        .collect()
}

/// Planes through the origin supporting conv(W ∪ O), normals oriented so
/// that W lies on `n·x ≤ 0` (brute force over 5-subsets of W).
fn planes_through_origin(w: &[[f64; 6]]) -> Vec<[f64; 6]> {
    let n = w.len();
    let scale = w
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let tol = 1e-9 * scale;
    let mut out: Vec<[f64; 6]> = Vec::new();
    let mut idx = [0usize; 5];
    fn rec(
        w: &[[f64; 6]],
        start: usize,
        depth: usize,
        idx: &mut [usize; 5],
        tol: f64,
        out: &mut Vec<[f64; 6]>,
    ) {
        if depth == 5 {
            let rows: [[f64; 6]; 5] = std::array::from_fn(|r| w[idx[r]]);
            let nn = cofactor_normal(&rows);
            let l = dot(&nn, &nn).sqrt();
            if l < 1e-12 {
                return;
            }
            let nn = nn.map(|x| x / l);
            for s in [1.0, -1.0] {
                if w.iter().all(|p| s * dot(&nn, p) <= tol) {
                    let o = nn.map(|x| s * x);
                    if !out.iter().any(|q| dot(q, &o) > 1.0 - 1e-9) {
                        out.push(o);
                    }
                }
            }
            return;
        }
        for i in start..w.len() {
            idx[depth] = i;
            rec(w, i + 1, depth + 1, idx, tol, out);
        }
    }
    if n >= 5 {
        rec(w, 0, 0, &mut idx, tol, &mut out);
    }
    out
}

fn closes(w: &[[f64; 6]], g: &[[f64; 6]]) -> bool {
    let mut flat: Vec<f64> = w.iter().flatten().copied().collect();
    flat.extend(g.iter().flatten());
    let pts = PointSet::new(6, flat);
    grasplab::convex::rank(pts.as_flat(), 6, 1e-10) == 6 && lp_closure_margin(&pts) > 1e-9
}

#[test]
fn stage_one_picks_the_largest_group_that_reaches_the_region_and_closes() {
    let mut rng = SplitMix64::new(2010);
    let (mut cases, mut decoy_beaten) = (0, 0);
    for _ in 0..40 {
        // W: 14 wrenches in the open half-space a·x > 0.2 (not force closure).
        let a = unit6(&mut rng);
        let half = |rng: &mut SplitMix64, lo: f64| {
            let q: [f64; 6] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
            let qa = dot(&q, &a);
            let h = rng.range(lo, 1.0);
            std::array::from_fn(|k| q[k] - qa * a[k] + h * a[k])
        };
        let sets: Vec<WrenchSet> = (0..2)
            .map(|_| set_of((0..7).map(|_| half(&mut rng, 0.2)).collect()))
            .collect();
        let w = all_points(&sets);
        // Groups: a decoy with the most wrenches made of positive combinations
        // of W (on W's side of every plane through O: it never reaches R);
        // two random groups; one aimed at −mean(W) (usually closes).
        let mean: [f64; 6] =
            std::array::from_fn(|k| w.iter().map(|p| p[k]).sum::<f64>() / w.len() as f64);
        let decoy: Vec<[f64; 6]> = (0..24)
            .map(|_| {
                let (i, j) = (
                    (rng.next_u64() % 14) as usize,
                    (rng.next_u64() % 14) as usize,
                );
                let (s, t) = (rng.range(0.1, 2.0), rng.range(0.1, 2.0));
                std::array::from_fn(|k| s * w[i][k] + t * w[j][k])
            })
            .collect();
        let aimed: Vec<[f64; 6]> = (0..5)
            .map(|_| std::array::from_fn(|k| -3.0 * mean[k] + rng.range(-0.6, 0.6)))
            .collect();
        let random = |rng: &mut SplitMix64, n: usize| -> Vec<[f64; 6]> {
            (0..n)
                .map(|_| std::array::from_fn(|_| rng.range(-1.5, 1.5)))
                .collect()
        };
        let groups_pts = [decoy, random(&mut rng, 8), aimed, random(&mut rng, 6)];
        let gsets: Vec<Vec<WrenchSet>> =
            groups_pts.iter().map(|g| vec![set_of(g.clone())]).collect();

        // The independent answer.
        let planes = planes_through_origin(&w);
        assert!(!planes.is_empty());
        let scale = w
            .iter()
            .flat_map(|p| p.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let reaches = |g: &[[f64; 6]]| {
            planes
                .iter()
                .all(|n| g.iter().any(|p| dot(n, p) > 1e-9 * scale))
        };
        assert!(!reaches(&groups_pts[0]), "the decoy lies in cone(W)");
        let mut reach: Vec<usize> = (0..gsets.len())
            .filter(|&i| reaches(&groups_pts[i]))
            .collect();
        reach.sort_by_key(|&i| std::cmp::Reverse(wrench_count(&gsets[i])));
        let closing = reach.iter().position(|&i| closes(&w, &groups_pts[i]));
        let expected = match closing {
            Some(k) => Some(reach[k]),
            None => most_wrenches(0..gsets.len(), &gsets),
        };
        let verifications = closing.map(|k| k + 1).unwrap_or(reach.len()) as u64;

        let mut report = StageReport::default();
        let got = select::stage1(&sets, &gsets, &mut report).unwrap();
        assert_eq!(got, expected, "planes {}, reach {reach:?}", planes.len());
        assert_eq!(
            report.quality_evaluations, verifications,
            "FC verifications of the reaching groups only"
        );
        assert_eq!(report.hull_evaluations, 1);
        cases += 1;
        if closing.is_some() {
            // The decoy has the most wrenches: "most wrenches" would pick it.
            assert_eq!(most_wrenches(0..gsets.len(), &gsets), Some(0));
            assert_ne!(got, Some(0));
            decoy_beaten += 1;
        }
    }
    assert_eq!(cases, 40);
    assert!(
        decoy_beaten >= 20,
        "only {decoy_beaten} cases had a closing group"
    );
}

/// The facet of conv(W) nearest the origin by brute force over 6-subsets:
/// (outward unit normal, offset).
fn nearest_facet(w: &[[f64; 6]]) -> ([f64; 6], f64) {
    let n = w.len();
    let mut best = ([0.0; 6], f64::INFINITY);
    let mut idx = [0usize; 6];
    fn rec(
        w: &[[f64; 6]],
        start: usize,
        depth: usize,
        idx: &mut [usize; 6],
        best: &mut ([f64; 6], f64),
    ) {
        if depth == 6 {
            let p0 = w[idx[0]];
            let rows: [[f64; 6]; 5] =
                std::array::from_fn(|r| std::array::from_fn(|c| w[idx[r + 1]][c] - p0[c]));
            let nn = cofactor_normal(&rows);
            let l = dot(&nn, &nn).sqrt();
            if l < 1e-12 {
                return;
            }
            let nn = nn.map(|x| x / l);
            let off = dot(&nn, &p0);
            for s in [1.0, -1.0] {
                if w.iter().all(|p| s * (dot(&nn, p) - off) <= 1e-9) && s * off < best.1 {
                    *best = (nn.map(|x| s * x), s * off);
                }
            }
            return;
        }
        for i in start..w.len() {
            idx[depth] = i;
            rec(w, i + 1, depth + 1, idx, best);
        }
    }
    if n >= 7 {
        rec(w, 0, 0, &mut idx, &mut best);
    }
    best
}

#[test]
fn stage_two_needs_a_point_beyond_the_nearest_facet_of_w() {
    let mut rng = SplitMix64::new(52);
    let mut chosen_small = 0;
    for _ in 0..40 {
        // W: 14 wrenches around the origin (kept when force closure).
        let w: Vec<[f64; 6]> = (0..14)
            .map(|_| unit6(&mut rng).map(|x| x * rng.range(0.8, 1.2)))
            .collect();
        if !closes(&w, &[]) {
            continue;
        }
        let sets = vec![set_of(w.clone())];
        let (n1, off1) = nearest_facet(&w);
        assert!(off1 > 0.0 && off1.is_finite());
        // Decoy: the most wrenches, all inside W (shrunk convex combinations).
        let inside = |rng: &mut SplitMix64| -> [f64; 6] {
            let (i, j) = (
                (rng.next_u64() % 14) as usize,
                (rng.next_u64() % 14) as usize,
            );
            let t = rng.next_f64();
            std::array::from_fn(|k| 0.5 * (t * w[i][k] + (1.0 - t) * w[j][k]))
        };
        let decoy: Vec<[f64; 6]> = (0..20).map(|_| inside(&mut rng)).collect();
        // A small group with one point just beyond the nearest facet.
        let mut beyond: Vec<[f64; 6]> = (0..3).map(|_| inside(&mut rng)).collect();
        beyond.push(n1.map(|x| x * (off1 + 0.2)));
        let gsets = vec![vec![set_of(decoy.clone())], vec![set_of(beyond)]];
        let mut report = StageReport::default();
        let got = select::stage2(&sets, &gsets, &mut report).unwrap();
        assert_eq!(
            got,
            Some(1),
            "the group beyond the nearest facet, not the decoy"
        );
        chosen_small += 1;
        // Every group inside W: nothing to add.
        let only_inside = vec![vec![set_of(decoy)]];
        assert_eq!(
            select::stage2(&sets, &only_inside, &mut StageReport::default()).unwrap(),
            None
        );
    }
    assert!(chosen_small >= 20, "only {chosen_small} force-closure sets");
}
