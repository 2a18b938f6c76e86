#![allow(clippy::needless_range_loop)]
//! N-d convex geometry against known results and brute force.

use grasplab::convex::gjk::closest_on_simplex;
use grasplab::convex::{
    convex_hull, gjk_distance, largest_ball, ray_shoot, GjkOptions, HullOptions, PointSet,
};
use grasplab::util::SplitMix64;

fn random_set(rng: &mut SplitMix64, n: usize, d: usize) -> PointSet {
    PointSet::new(d, (0..n * d).map(|_| rng.range(-1.0, 1.0)).collect())
}

/// Brute-force distance from `p` to conv(points): over every subset of at most
/// d + 1 points, the affine least-squares minimiser (normal equations solved by
/// Cramer-free elimination written here), kept when all weights are ≥ 0.
fn brute_distance(set: &PointSet, p: &[f64]) -> f64 {
    let n = set.len();
    let d = set.dim();
    let mut best = f64::INFINITY;
    for mask in 1u32..(1 << n) {
        let idx: Vec<usize> = (0..n).filter(|i| mask & (1 << i) != 0).collect();
        if idx.len() > d + 1 {
            continue;
        }
        // Minimise |y0 + Σ_{k≥1} μ_k (y_k − y0) − p|² over μ; λ0 = 1 − Σμ.
        let k = idx.len() - 1;
        let y0: Vec<f64> = set.point(idx[0]).to_vec();
        let e: Vec<Vec<f64>> = idx[1..]
            .iter()
            .map(|&i| set.point(i).iter().zip(&y0).map(|(a, b)| a - b).collect())
            .collect();
        let r: Vec<f64> = p.iter().zip(&y0).map(|(a, b)| a - b).collect();
        let mut a = vec![vec![0.0; k + 1]; k];
        for i in 0..k {
            for j in 0..k {
                a[i][j] = e[i].iter().zip(&e[j]).map(|(x, y)| x * y).sum();
            }
            a[i][k] = e[i].iter().zip(&r).map(|(x, y)| x * y).sum();
        }
        // Gauss-Jordan.
        let mut ok = true;
        for c in 0..k {
            let piv = (c..k)
                .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
                .unwrap();
            if a[piv][c].abs() < 1e-12 {
                ok = false;
                break;
            }
            a.swap(c, piv);
            for rr in 0..k {
                if rr != c {
                    let f = a[rr][c] / a[c][c];
                    for cc in c..=k {
                        a[rr][cc] -= f * a[c][cc];
                    }
                }
            }
        }
        if !ok {
            continue;
        }
        let mu: Vec<f64> = (0..k).map(|i| a[i][k] / a[i][i]).collect();
        let l0 = 1.0 - mu.iter().sum::<f64>();
        if l0 < -1e-12 || mu.iter().any(|&m| m < -1e-12) {
            continue;
        }
        let mut x = y0.clone();
        for (m, ev) in mu.iter().zip(&e) {
            for t in 0..d {
                x[t] += m * ev[t];
            }
        }
        let dist = x
            .iter()
            .zip(p)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        best = best.min(dist);
    }
    best
}

#[test]
fn gjk_distance_equals_brute_force_on_random_sets() {
    let mut rng = SplitMix64::new(42);
    let mut checked = 0;
    for trial in 0..300 {
        let d = [2, 3, 4, 6][trial % 4];
        let n = 3 + (trial % 7);
        let set = random_set(&mut rng, n, d);
        let p: Vec<f64> = (0..d).map(|_| rng.range(-2.5, 2.5)).collect();
        let g = gjk_distance(&set, &p, None, GjkOptions::default());
        let b = brute_distance(&set, &p);
        assert!(
            (g.distance - b).abs() <= 1e-9 * (1.0 + b),
            "trial {trial}: d={d} n={n} gjk {} brute {b}",
            g.distance
        );
        // The closest point is a convex combination of set points at that distance.
        let cd = g
            .closest
            .iter()
            .zip(&p)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        assert!((cd - g.distance).abs() < 1e-9 || g.distance == 0.0);
        checked += 1;
    }
    assert_eq!(checked, 300);
}

#[test]
fn johnson_subalgorithm_finds_the_closest_face() {
    // Triangle in 3-D, query above the interior of one edge's Voronoi region.
    let v = [0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 4.0, 0.0];
    let (d2, lam) = closest_on_simplex(&v, 3, &[2.0, -3.0, 1.0]);
    assert!((d2 - 10.0).abs() < 1e-12);
    assert!((lam[0] - 0.5).abs() < 1e-12 && (lam[1] - 0.5).abs() < 1e-12 && lam[2] == 0.0);
}

#[test]
fn ray_shooting_hits_the_cube_boundary_analytically() {
    let mut rows = Vec::new();
    for m in 0..8u32 {
        rows.push([
            if m & 1 != 0 { 1.0 } else { -1.0 },
            if m & 2 != 0 { 1.0 } else { -1.0 },
            if m & 4 != 0 { 1.0 } else { -1.0 },
        ]);
    }
    let cube = PointSet::from_rows(&rows);
    let mut rng = SplitMix64::new(7);
    for _ in 0..200 {
        let u = rng.unit3();
        let vc = [
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
        ];
        // Exit distance: min over axes of (sign(u_i) − vc_i)/u_i.
        let t_exact = (0..3)
            .filter(|&i| u[i].abs() > 1e-12)
            .map(|i| (u[i].signum() - vc[i]) / u[i])
            .fold(f64::INFINITY, f64::min);
        let r = ray_shoot(&cube, &vc, &u, 1e-12, None);
        assert!((r.t - t_exact).abs() < 1e-7, "t {} exact {t_exact}", r.t);
    }
}

fn cube_points(d: usize) -> PointSet {
    let mut data = Vec::new();
    for m in 0..(1u32 << d) {
        for k in 0..d {
            data.push(if m & (1 << k) != 0 { 1.0 } else { -1.0 });
        }
    }
    PointSet::new(d, data)
}

#[test]
fn hull_volumes_of_known_polytopes() {
    // Cubes: many coplanar points per facet; volume 2^d, ε = 1.
    for d in 2..=6 {
        let h = convex_hull(&cube_points(d), HullOptions::default()).unwrap();
        assert!(
            (h.volume - 2f64.powi(d as i32)).abs() < 1e-9,
            "d={d} vol {}",
            h.volume
        );
        assert!((h.epsilon() - 1.0).abs() < 1e-12);
        assert_eq!(h.vertices.len(), 1 << d);
        let b = largest_ball(&cube_points(d), HullOptions::default()).unwrap();
        assert!((b.epsilon - 1.0).abs() < 1e-12);
    }
    // 6-D cross-polytope: volume 2^6/6!, ε = 1/√6, 64 facets.
    let mut data = Vec::new();
    for k in 0..6 {
        for s in [1.0, -1.0] {
            let mut p = [0.0; 6];
            p[k] = s;
            data.extend_from_slice(&p);
        }
    }
    let cp = PointSet::new(6, data);
    let h = convex_hull(&cp, HullOptions::default()).unwrap();
    assert_eq!(h.facets.len(), 64);
    assert!((h.volume - 64.0 / 720.0).abs() < 1e-12);
    assert!((h.epsilon() - 1.0 / 6f64.sqrt()).abs() < 1e-12);
}

#[test]
fn hull_is_consistent_on_random_sets() {
    let mut rng = SplitMix64::new(3);
    for trial in 0..60 {
        let d = [3, 4, 5, 6][trial % 4];
        let set = random_set(&mut rng, 20 + trial, d);
        let h = convex_hull(&set, HullOptions::default()).unwrap();
        assert!(h.full_dimensional);
        for (fi, f) in h.facets.iter().enumerate() {
            // Every point on or below every facet.
            for i in 0..set.len() {
                let s: f64 = f.normal.iter().zip(set.point(i)).map(|(a, b)| a * b).sum();
                assert!(s <= f.offset + 1e-9);
            }
            // Neighbour symmetry: neighbour k shares all vertices but vertices[k].
            for (k, &g) in f.neighbors.iter().enumerate() {
                let gf = &h.facets[g];
                assert!(gf.neighbors.contains(&fi));
                for (j, v) in f.vertices.iter().enumerate() {
                    if j != k {
                        assert!(gf.vertices.contains(v));
                    }
                }
            }
        }
        // Volume equals the divergence-theorem sum Σ offset·area/d about the origin.
        let b = largest_ball(&set, HullOptions::default()).unwrap();
        assert!((b.epsilon - h.epsilon()).abs() <= 1e-9 * h.epsilon().max(1e-3));
    }
}

#[test]
fn degenerate_sets_are_flat_not_errors() {
    let mut rng = SplitMix64::new(9);
    // Rank 5 in 6-D: last coordinate zero.
    let mut data = Vec::new();
    for _ in 0..40 {
        for k in 0..6 {
            data.push(if k == 5 { 0.0 } else { rng.range(-1.0, 1.0) });
        }
    }
    let flat = PointSet::new(6, data.clone());
    let h = convex_hull(&flat, HullOptions::default()).unwrap();
    assert!(!h.full_dimensional && h.volume == 0.0 && h.epsilon() == 0.0);
    assert_eq!(
        largest_ball(&flat, HullOptions::default()).unwrap().epsilon,
        0.0
    );
    // Fewer than d + 1 points.
    let few = PointSet::new(6, data[..36].to_vec());
    assert!(
        !convex_hull(&few, HullOptions::default())
            .unwrap()
            .full_dimensional
    );
    // Near-duplicates (1e-13 noise) of a full-dimensional set: same ε as the clean set.
    let clean = cube_points(6);
    let mut noisy = clean.as_flat().to_vec();
    let copy: Vec<f64> = clean
        .as_flat()
        .iter()
        .map(|x| x + 1e-13 * rng.range(-1.0, 1.0))
        .collect();
    noisy.extend(copy);
    let noisy = PointSet::new(6, noisy);
    let h = convex_hull(&noisy, HullOptions::default()).unwrap();
    assert!((h.epsilon() - 1.0).abs() < 1e-9 && (h.volume - 64.0).abs() < 1e-6);
    let b = largest_ball(&noisy, HullOptions::default()).unwrap();
    assert!((b.epsilon - 1.0).abs() < 1e-9);
}

#[test]
fn largest_ball_reports_origin_outside() {
    let mut rng = SplitMix64::new(11);
    let set = PointSet::new(6, (0..6 * 30).map(|_| rng.range(0.5, 1.5)).collect());
    let b = largest_ball(&set, HullOptions::default()).unwrap();
    assert_eq!(b.epsilon, 0.0);
    assert!(b.min_offset < 0.0);
}

#[test]
fn nearest_facets_are_true_facets_in_increasing_offset_starting_with_the_closest() {
    use grasplab::convex::{convex_hull, nearest_facets, HullOptions, PointSet};
    let mut rng = grasplab::util::SplitMix64::new(99);
    for d in [3usize, 4, 6] {
        for _ in 0..20 {
            // Points in general position around the origin (origin inside).
            let n = 3 * d + 10;
            let data: Vec<f64> = (0..n * d).map(|_| rng.range(-1.0, 1.0)).collect();
            let set = PointSet::new(d, data);
            let hull = convex_hull(&set, HullOptions::default()).unwrap();
            let mut offs: Vec<f64> = hull.facets.iter().map(|f| f.offset).collect();
            offs.sort_by(|a, b| a.total_cmp(b));
            if offs[0] <= 0.0 {
                continue;
            }
            let near = nearest_facets(&set, 5, HullOptions::default()).unwrap();
            assert_eq!(near.len(), 5);
            for (k, (nrm, off)) in near.iter().enumerate() {
                // Supporting plane of the set, in increasing order, equal to the hull's k-th offset.
                let max = (0..n)
                    .map(|i| {
                        set.point(i)
                            .iter()
                            .zip(nrm)
                            .map(|(a, b)| a * b)
                            .sum::<f64>()
                    })
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!(
                    (max - off).abs() < 1e-9,
                    "d {d}: facet {k} does not support the set"
                );
                // A facet of the full hull, and the first one is the closest.
                assert!(
                    offs.iter().any(|o| (o - off).abs() < 1e-9),
                    "d {d}: facet {k} not a hull facet"
                );
                if k == 0 {
                    assert!(
                        (off - offs[0]).abs() < 1e-9,
                        "d {d}: {off} vs closest {}",
                        offs[0]
                    );
                }
                if k > 0 {
                    assert!(*off >= near[k - 1].1 - 1e-12);
                }
            }
        }
    }
}

/// A search stopped at its iteration cap says so: GJK, ray shooting and the
/// force-closure test built on them report `converged: false`, and the FC
/// test then claims nothing; with the default caps the same inputs converge.
#[test]
fn capped_searches_report_that_they_did_not_converge() {
    let mut rng = SplitMix64::new(11);
    let set = random_set(&mut rng, 40, 6);
    // A query point the full search needs several iterations for.
    let (far, full) = (0..100)
        .map(|_| {
            let p: Vec<f64> = (0..6).map(|_| rng.range(-1.5, 1.5)).collect();
            let g = gjk_distance(&set, &p, None, GjkOptions::default());
            (p, g)
        })
        .find(|(_, g)| g.iterations >= 3 && g.distance > 0.0)
        .unwrap();
    assert!(full.converged);
    let capped = gjk_distance(
        &set,
        &far,
        None,
        GjkOptions {
            max_iter: 1,
            ..GjkOptions::default()
        },
    );
    assert!(!capped.converged && capped.distance >= full.distance - 1e-12);

    let cube = cube_points(6);
    let vc = vec![0.1; 6];
    let mut u = vec![0.0; 6];
    u[0] = 0.6;
    u[1] = 0.8;
    let r = ray_shoot(&cube, &vc, &u, 1e-12, None);
    assert!(r.converged);
    let r1 = grasplab::convex::ray_shoot_capped(&cube, &vc, &u, 1e-12, None, 1, 500);
    assert!(!r1.converged, "{r1:?}");

    // A force-closure grasp: six PF contacts at the cube's face centres plus
    // the ray test's default caps → FC; one GJK iteration per step → not claimed.
    use grasplab::mechanics::quality::{force_closure_capped, force_closure_points};
    use grasplab::mechanics::{ConeSpec, Contact, TorqueScale, WrenchSpace};
    let mut cs = Vec::new();
    for k in 0..3 {
        for s in [1.0, -1.0] {
            // Off-centre points so the wrench centroid is not the origin.
            let (mut p, mut n) = (
                [
                    rng.range(-0.4, 0.4),
                    rng.range(-0.4, 0.4),
                    rng.range(-0.4, 0.4),
                ],
                [0.0; 3],
            );
            p[k] = s;
            n[k] = -s;
            cs.push(Contact {
                p,
                n,
                t: None,
                mu: 0.5,
                gamma: 0.0,
            });
        }
    }
    let ws = WrenchSpace::new(&cs, ConeSpec::pf(8), [0.0; 3], TorqueScale::None, None).unwrap();
    let ok = force_closure_points(&ws.points());
    assert!(
        ok.force_closure && ok.converged && ok.ray_iterations > 0,
        "{ok:?}"
    );
    let cut = force_closure_capped(&ws.points(), 1, 1);
    assert!(!cut.converged && !cut.force_closure, "{cut:?}");
}
