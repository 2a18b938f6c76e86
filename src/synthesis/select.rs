//! The selection rules of the two stages, as functions of wrench sets alone
//! (so they can be tested against independent implementations):
//!
//! * [`stage1`] (Alg. 5.1): among the candidate groups of the finger being
//!   searched, those with a support point beyond every hyperplane of
//!   `T = conv(W ∪ O)` through the origin (the region R of eq. 5.3); of them,
//!   the one with the most wrenches whose union with W is force closure
//!   (verified exactly); else the group with the most wrenches. While T is not
//!   full-dimensional there is no region yet: a group that closes the grasp,
//!   else the one that raises the rank of W ∪ O the most (ties: more wrenches).
//! * [`stage2`] (Alg. 5.2): the groups with a support point beyond the facet
//!   of W nearest the origin, then beyond the next nearest, … while any
//!   remain; of the last survivors, the one with the most wrenches.
//!
//! Ties go to the lower index (deterministic). Wrenches are 6-D, as in
//! [`crate::mechanics`].

use super::{PlanError, StageReport};
use crate::convex::{convex_hull, nearest_facets, HullOptions, PointSet};
use crate::mechanics::quality::force_closure_points;
use crate::mechanics::{ForceClosure, WrenchSet};

/// All wrenches of `sets` as one 6-D point set.
pub fn points(sets: &[WrenchSet]) -> PointSet {
    PointSet::new(
        6,
        sets.iter()
            .flat_map(|s| s.wrenches.iter().flat_map(|w| w.iter().copied()))
            .collect(),
    )
}

/// The number of wrenches of `sets`.
pub fn wrench_count(sets: &[WrenchSet]) -> usize {
    sets.iter().map(|s| s.wrenches.len()).sum()
}

/// Of the groups `ids`, the one with the most wrenches; ties to the first (deterministic).
pub fn most_wrenches(
    ids: impl IntoIterator<Item = usize>,
    gsets: &[Vec<WrenchSet>],
) -> Option<usize> {
    let mut best: Option<(usize, usize)> = None;
    for i in ids {
        let w = wrench_count(&gsets[i]);
        if best.is_none_or(|(_, bw)| w > bw) {
            best = Some((i, w));
        }
    }
    best.map(|b| b.0)
}

/// The ray-shooting force-closure test, counting unconverged answers in the
/// stage's report (an unconverged test never claims force closure).
pub fn fc_counted(pts: &PointSet, report: &mut StageReport) -> ForceClosure {
    let fc = force_closure_points(pts);
    if !fc.converged {
        report.unconverged += 1;
    }
    fc
}

/// The planes through the origin of `T = conv(W ∪ O)` (outward unit
/// normals) when the origin is a vertex of T — the facets of the cone that
/// `W` spans — found by a hull one dimension down: with `h` the unit vector
/// to the point of conv(W) nearest the origin (GJK; `h·w > 0` for every
/// wrench), the wrenches scaled onto the plane `h·x = 1` and written in a
/// basis of it (a Householder reflection) have a 5-D hull whose facets are
/// the cone's, one for one (a facet `a·y = b` there is the plane
/// `(B a − b h)·x = 0` through O). Its hull has only those facets, where T's
/// has every outer facet of conv(W) too (3,700 facets of which 1,650 pass
/// through O on a Rowdy × rook grasp). `None` when the origin is within
/// 1e-6 of W's scale of conv(W) (it is then no clear vertex of T: the caller
/// builds T itself); `Some(None)` when W does not span the space (T is not
/// full-dimensional).
fn cone_planes(w: &PointSet) -> Result<Option<Option<Vec<[f64; 6]>>>, PlanError> {
    use crate::convex::{gjk_distance, GjkOptions};
    let scale = w.scale().max(f64::MIN_POSITIVE);
    let g = gjk_distance(w, &[0.0; 6], None, GjkOptions::default());
    if !g.converged || !(g.distance > 1e-6 * scale) {
        return Ok(None);
    }
    let h: [f64; 6] = std::array::from_fn(|k| g.closest[k] / g.distance);
    let hw: Vec<f64> = (0..w.len())
        .map(|i| (0..6).map(|k| h[k] * w.point(i)[k]).sum())
        .collect();
    if hw.iter().any(|&v| !(v > 1e-9 * scale)) {
        return Ok(None);
    }
    // Householder reflection taking h to ∓e_m: its other five columns are
    // an orthonormal basis B of h⊥.
    let m = (0..6)
        .max_by(|&a, &b| h[a].abs().total_cmp(&h[b].abs()))
        .unwrap_or(0);
    let mut v = h;
    v[m] = h[m] + if h[m] >= 0.0 { 1.0 } else { -1.0 };
    let vv: f64 = v.iter().map(|x| x * x).sum();
    let reflect = |x: &[f64; 6]| -> [f64; 6] {
        let c = 2.0 * (0..6).map(|k| v[k] * x[k]).sum::<f64>() / vv;
        std::array::from_fn(|k| x[k] - c * v[k])
    };
    let mut ys = Vec::with_capacity(w.len() * 5);
    for (i, &s) in hw.iter().enumerate() {
        let x: [f64; 6] = std::array::from_fn(|k| w.point(i)[k] / s);
        let r = reflect(&x);
        ys.extend((0..6).filter(|&k| k != m).map(|k| r[k]));
    }
    let hull = convex_hull(&PointSet::new(5, ys), HullOptions::default())
        .map_err(|source| PlanError::Hull { of: "T", source })?;
    if !hull.full_dimensional {
        return Ok(Some(None));
    }
    let mut planes = Vec::with_capacity(hull.facets.len());
    for f in &hull.facets {
        // B a: the 5-D normal put back in 6-D (B's columns are H's columns
        // other than m; H is symmetric, so B a = H [a with 0 at m]).
        let mut a6 = [0.0; 6];
        let mut j = 0;
        for (k, slot) in a6.iter_mut().enumerate() {
            if k != m {
                *slot = f.normal[j];
                j += 1;
            }
        }
        let ba = reflect(&a6);
        let n: [f64; 6] = std::array::from_fn(|k| ba[k] - f.offset * h[k]);
        let l = n.iter().map(|x| x * x).sum::<f64>().sqrt();
        if l > 0.0 {
            planes.push(n.map(|x| x / l));
        }
    }
    Ok(Some(Some(planes)))
}

/// Alg. 5.1's choice among the groups `gsets` given the grasp's wrench sets
/// `sets` (module doc); counts hulls, FC tests and support queries in `report`.
pub fn stage1(
    sets: &[WrenchSet],
    gsets: &[Vec<WrenchSet>],
    report: &mut StageReport,
) -> Result<Option<usize>, PlanError> {
    let chosen = if sets.is_empty() {
        most_wrenches(0..gsets.len(), gsets)
    } else {
        // T = conv(W ∪ O) and its facets through the origin: those of the
        // cone W spans when the origin is a clear vertex of T, else from T.
        let wset = points(sets);
        let mut pts = wset.as_flat().to_vec();
        pts.extend_from_slice(&[0.0; 6]);
        let tset = PointSet::new(6, pts);
        report.hull_evaluations += 1;
        let scale = tset.scale().max(f64::MIN_POSITIVE);
        let tol = 1e-9 * scale;
        let through_origin = match cone_planes(&wset)? {
            Some(cone) => cone,
            None => {
                let hull = convex_hull(&tset, HullOptions::default())
                    .map_err(|source| PlanError::Hull { of: "T", source })?;
                hull.full_dimensional.then(|| {
                    hull.facets
                        .iter()
                        .filter(|f| f.offset.abs() <= tol)
                        .map(|f| std::array::from_fn(|k| f.normal[k]))
                        .collect()
                })
            }
        };
        if let Some(planes) = through_origin {
            // Groups with a support point beyond every plane through O (eq. 5.3 by support mapping).
            let mut reach: Vec<usize> = Vec::new();
            for (i, g) in gsets.iter().enumerate() {
                let ok = planes.iter().all(|nrm: &[f64; 6]| {
                    g.iter().any(|s| {
                        report.support_queries += 1;
                        s.support(nrm).1 > tol
                    })
                });
                if ok {
                    reach.push(i);
                }
            }
            // Most wrenches first; the support test is necessary, so verify FC exactly.
            reach.sort_by_key(|&i| std::cmp::Reverse(wrench_count(&gsets[i])));
            let mut pick = None;
            for &i in &reach {
                let mut all = sets.to_vec();
                all.extend(gsets[i].iter().cloned());
                report.quality_evaluations += 1;
                if fc_counted(&points(&all), report).force_closure {
                    pick = Some(i);
                    break;
                }
            }
            pick.or_else(|| most_wrenches(0..gsets.len(), gsets))
        } else {
            // No region R yet: prefer the group that raises the rank of W ∪ O the most.
            let mut best: Option<(usize, usize, usize)> = None;
            for (i, g) in gsets.iter().enumerate() {
                let mut all = sets.to_vec();
                all.extend(g.iter().cloned());
                let mut p = points(&all).as_flat().to_vec();
                p.extend_from_slice(&[0.0; 6]);
                report.quality_evaluations += 1;
                let fc = fc_counted(&PointSet::new(6, p[..p.len() - 6].to_vec()), report);
                if fc.force_closure {
                    best = Some((i, usize::MAX, 0));
                    break;
                }
                let rank = crate::convex::rank(&p, 6, 1e-10);
                let w = wrench_count(g);
                if best.is_none_or(|(_, br, bw)| (rank, w) > (br, bw)) {
                    best = Some((i, rank, w));
                }
            }
            best.map(|b| b.0)
        }
    };
    Ok(chosen)
}

/// Alg. 5.2's choice among the groups `gsets` given the (force-closure) grasp's
/// wrench sets `sets` (module doc); `None` when no group reaches beyond the
/// facet of W nearest the origin.
pub fn stage2(
    sets: &[WrenchSet],
    gsets: &[Vec<WrenchSet>],
    report: &mut StageReport,
) -> Result<Option<usize>, PlanError> {
    let wset = points(sets);
    let tol = 1e-9 * wset.scale().max(f64::MIN_POSITIVE);
    report.hull_evaluations += 1;
    let facets = nearest_facets(&wset, 64, HullOptions::default())
        .map_err(|source| PlanError::Hull { of: "W", source })?;
    // Keep the groups with a support point beyond H_e1, then H_e2, … while any remain.
    let mut alive: Vec<usize> = (0..gsets.len()).collect();
    let mut levels = 0;
    for (nrm, off) in &facets {
        let nrm: [f64; 6] = nrm[..6].try_into().unwrap();
        let survivors: Vec<usize> = alive
            .iter()
            .copied()
            .filter(|&i| {
                gsets[i].iter().any(|s| {
                    report.support_queries += 1;
                    s.support(&nrm).1 > off + tol
                })
            })
            .collect();
        if survivors.is_empty() {
            break;
        }
        alive = survivors;
        levels += 1;
    }
    if levels == 0 {
        return Ok(None);
    }
    Ok(most_wrenches(alive.iter().copied(), gsets))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::SplitMix64;

    /// The distinct planes (unit normals, one per direction within 1e-9).
    fn distinct(planes: impl IntoIterator<Item = [f64; 6]>) -> Vec<[f64; 6]> {
        let mut out: Vec<[f64; 6]> = Vec::new();
        for p in planes {
            if !out
                .iter()
                .any(|q| (0..6).map(|k| p[k] * q[k]).sum::<f64>() > 1.0 - 1e-9)
            {
                out.push(p);
            }
        }
        out
    }

    /// The cone's planes are T's facet planes through the origin, as T's
    /// own 6-D hull finds them (each direction once): seeded wrench sets in
    /// an open half-space (the origin a vertex of T), 5 to 40 wrenches, some
    /// spanning less than 6-D; and `None` when the origin is inside conv(W).
    #[test]
    fn cone_planes_are_the_facets_of_t_through_the_origin() {
        let mut rng = SplitMix64::new(22);
        let mut compared = 0;
        for case in 0..60 {
            let n = 5 + case % 36;
            let a: [f64; 6] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
            let la = a.iter().map(|x| x * x).sum::<f64>().sqrt();
            let a = a.map(|x| x / la);
            // Every fifth case in a 5-D subspace (T not full-dimensional).
            let flat = case % 5 == 4;
            let mut pts = Vec::new();
            for _ in 0..n {
                let mut q: [f64; 6] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
                if flat {
                    q[5] = 0.0;
                }
                let qa: f64 = (0..6).map(|k| q[k] * a[k]).sum();
                let h = rng.range(0.1, 1.0);
                for k in 0..6 {
                    let mut v = q[k] - qa * a[k] + h * a[k];
                    if flat && k == 5 {
                        v = 0.0;
                    }
                    pts.push(v);
                }
            }
            let w = PointSet::new(6, pts.clone());
            let Some(cone) = cone_planes(&w).unwrap() else {
                // Only a flat W may have its nearest point this close.
                assert!(flat, "case {case}: no clear vertex");
                continue;
            };
            pts.extend_from_slice(&[0.0; 6]);
            let t = PointSet::new(6, pts);
            let hull = convex_hull(&t, HullOptions::default()).unwrap();
            let tol = 1e-9 * t.scale();
            match cone {
                None => assert!(!hull.full_dimensional, "case {case}"),
                Some(planes) => {
                    assert!(hull.full_dimensional, "case {case}");
                    let ours = distinct(planes);
                    let theirs = distinct(
                        hull.facets
                            .iter()
                            .filter(|f| f.offset.abs() <= tol)
                            .map(|f| std::array::from_fn(|k| f.normal[k])),
                    );
                    assert_eq!(ours.len(), theirs.len(), "case {case}");
                    for p in &theirs {
                        assert!(
                            ours.iter()
                                .any(|q| (0..6).map(|k| p[k] * q[k]).sum::<f64>() > 1.0 - 1e-9),
                            "case {case}: a plane of T through O is missing"
                        );
                    }
                    compared += 1;
                }
            }
        }
        assert!(compared >= 40, "{compared}");
        // The origin inside conv(W): no vertex, no cone.
        let mut pts = Vec::new();
        for k in 0..6 {
            for s in [1.0, -1.0] {
                let mut p = [0.0; 6];
                p[k] = s;
                pts.extend_from_slice(&p);
            }
        }
        assert!(cone_planes(&PointSet::new(6, pts)).unwrap().is_none());
    }
}
