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
        // T = conv(W ∪ O) and its facets through the origin.
        let mut pts = points(sets).as_flat().to_vec();
        pts.extend_from_slice(&[0.0; 6]);
        let tset = PointSet::new(6, pts);
        report.hull_evaluations += 1;
        let hull = convex_hull(&tset, HullOptions::default())
            .map_err(|source| PlanError::Hull { of: "T", source })?;
        if !hull.full_dimensional {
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
        } else {
            let scale = tset.scale().max(f64::MIN_POSITIVE);
            let tol = 1e-9 * scale;
            let planes: Vec<&crate::convex::Facet> = hull
                .facets
                .iter()
                .filter(|f| f.offset.abs() <= tol)
                .collect();
            // Groups with a support point beyond every plane through O (eq. 5.3 by support mapping).
            let mut reach: Vec<usize> = Vec::new();
            for (i, g) in gsets.iter().enumerate() {
                let ok = planes.iter().all(|h| {
                    let nrm: [f64; 6] = h.normal[..6].try_into().unwrap();
                    g.iter().any(|s| {
                        report.support_queries += 1;
                        s.support(&nrm).1 > tol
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
