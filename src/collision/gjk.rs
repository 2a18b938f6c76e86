//! parry 0.31's GJK loop (`query::gjk::closest_points` with exact
//! distances), written out step for step so that a query can stop as soon as
//! its answer is known — parry's loop has no parameter for that: a distance
//! query against many candidates (the object's triangles, the pieces of a
//! hand) needs a candidate's distance only while it can still be the least,
//! and an overlap query needs only which side of a threshold it lies on.
//! Where neither stop is taken the loop ends where parry's does, with the same
//! simplex: callers that turn its closest points into a distance the way
//! parry does get parry's number bit for bit.
//!
//! Frames: `pos12` places shape 2 in shape 1's frame, as in parry; the
//! closest points are in shape 1's frame; lengths in the shapes' units.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::gjk::{self, CsoPoint, VoronoiSimplex};
use parry3d_f64::shape::SupportMap;

/// How a [`run`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum End {
    /// The shapes overlap (or touch within GJK's tolerance): distance 0.
    Overlap,
    /// Converged: the closest points of the final simplex (`a` on shape 1,
    /// `b` on shape 2, both in shape 1's frame) — parry's `ClosestPoints`.
    Closest {
        /// On shape 1.
        a: Vector,
        /// On shape 2.
        b: Vector,
    },
    /// A separating axis put the gap at this value, above `stop_above`: the
    /// distance is at least this.
    Beyond(f64),
    /// Two points of the shapes this close, below `stop_below`: the distance
    /// is at most this.
    Within(f64),
    /// No answer in 100 iterations (parry's `NoIntersection(X)`; a support
    /// point that is not finite ends here too, where parry panics).
    Failed,
}

/// The starting simplex: the support pair along unit `dir`.
pub(super) fn start<G1, G2>(pos12: &Pose, g1: &G1, g2: &G2, dir: Vector) -> VoronoiSimplex
where
    G1: ?Sized + SupportMap,
    G2: ?Sized + SupportMap,
{
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CsoPoint::from_shapes(pos12, g1, g2, dir));
    simplex
}

/// The sum of the simplex's support points weighted by the projection's
/// coordinates (of the previous simplex when `prev`): parry's `result`.
fn closest(simplex: &VoronoiSimplex, prev: bool) -> End {
    let (mut a, mut b) = (Vector::ZERO, Vector::ZERO);
    let dim = if prev {
        simplex.prev_dimension()
    } else {
        simplex.dimension()
    };
    for i in 0..=dim {
        let (c, pt) = if prev {
            (simplex.prev_proj_coord(i), simplex.prev_point(i))
        } else {
            (simplex.proj_coord(i), simplex.point(i))
        };
        a += pt.orig1 * c;
        b += pt.orig2 * c;
    }
    End::Closest { a, b }
}

/// GJK from `simplex` (see [`start`]): parry's loop, and two stops — once
/// the lower bound (a support gap along the search direction) exceeds
/// `stop_above`, [`End::Beyond`]; once the upper bound (the simplex's
/// distance to the origin) falls below `stop_below`, [`End::Within`]. With
/// `stop_above = ∞` and `stop_below = −∞` it is parry's `closest_points`.
#[inline]
pub(super) fn run<G1, G2>(
    pos12: &Pose,
    g1: &G1,
    g2: &G2,
    simplex: &mut VoronoiSimplex,
    stop_above: f64,
    stop_below: f64,
) -> End
where
    G1: ?Sized + SupportMap,
    G2: ?Sized + SupportMap,
{
    let eps_tol = gjk::eps_tol();
    let eps_rel = eps_tol.sqrt();
    let mut proj = simplex.project_origin_and_reduce();
    if proj.try_normalize().is_none() {
        return End::Overlap;
    }
    let mut max_bound = f64::MAX;
    let mut best_min = -f64::MAX;
    let mut support_scale: f64 = 0.0;
    let mut perturbs = 0usize;
    let mut niter = 0;
    loop {
        let old_max = max_bound;
        let (mut dir, dist) = (-proj).normalize_and_length();
        if dist > eps_tol {
            max_bound = dist;
        } else {
            return End::Overlap;
        }
        if max_bound < stop_below {
            return End::Within(max_bound);
        }
        if max_bound >= old_max {
            if best_min > 0.0 || best_min >= -eps_rel * support_scale {
                return closest(simplex, true);
            } else if perturbs < 6 {
                // parry's `perturbed_dir`: out of a numerical ambiguity.
                perturbs += 1;
                let sign = if ((perturbs - 1) / 3).is_multiple_of(2) {
                    1.0
                } else {
                    -1.0
                };
                let mut d = dir;
                d[(perturbs - 1) % 3] += sign * 1e-2;
                dir = d.try_normalize().unwrap_or(dir);
            } else {
                return End::Overlap;
            }
        }
        let cso = CsoPoint::from_shapes(pos12, g1, g2, dir);
        let min_bound = -dir.dot(cso.point);
        if !min_bound.is_finite() {
            return End::Failed;
        }
        best_min = best_min.max(min_bound);
        support_scale = support_scale.max(cso.point.length());
        if min_bound > stop_above {
            return End::Beyond(min_bound);
        }
        if max_bound - min_bound <= eps_rel * max_bound {
            return closest(simplex, false);
        }
        if !simplex.add_point(cso) {
            if best_min > 0.0 || best_min >= -eps_rel * support_scale {
                return closest(simplex, false);
            } else if perturbs < 6 {
                continue;
            } else {
                return End::Overlap;
            }
        }
        proj = simplex.project_origin_and_reduce();
        if simplex.dimension() == 3 {
            return if min_bound >= eps_tol {
                closest(simplex, true)
            } else {
                End::Overlap
            };
        }
        niter += 1;
        if niter == 100 {
            return End::Failed;
        }
    }
}

/// parry's first direction for a distance: −pos12.translation, normalised
/// when longer than `f64::EPSILON`, else +x.
fn first_dir(pos12: &Pose) -> Vector {
    let dir = -pos12.translation;
    if dir.length_squared() > f64::EPSILON * f64::EPSILON {
        dir.normalize()
    } else {
        Vector::X
    }
}

/// parry's distance between two support-mapped shapes
/// (`distance_support_map_support_map`: GJK from `−pos12.translation`, the
/// closest points' distance; 0 on overlap or no convergence), or `None` once
/// a separating axis shows it exceeds `above` (then it does, and parry's
/// value, the distance of two points of the shapes, is at least as large).
pub(super) fn distance<G1, G2>(pos12: &Pose, g1: &G1, g2: &G2, above: f64) -> Option<f64>
where
    G1: ?Sized + SupportMap,
    G2: ?Sized + SupportMap,
{
    let mut simplex = start(pos12, g1, g2, first_dir(pos12));
    match run(pos12, g1, g2, &mut simplex, above, f64::NEG_INFINITY) {
        End::Overlap | End::Failed | End::Within(_) => Some(0.0),
        End::Closest { a, b } => Some((a - b).length()),
        End::Beyond(_) => None,
    }
}

/// [`distance`] without a stop (parry's value, bit for bit) and, when the
/// shapes are apart, the unit direction from shape 1's closest point to
/// shape 2's (shape 1's frame): the axis along which they are that far
/// apart, which bounds the gap to anything beyond it.
pub(super) fn distance_and_axis<G1, G2>(pos12: &Pose, g1: &G1, g2: &G2) -> (f64, Option<Vector>)
where
    G1: ?Sized + SupportMap,
    G2: ?Sized + SupportMap,
{
    let mut simplex = start(pos12, g1, g2, first_dir(pos12));
    match run(
        pos12,
        g1,
        g2,
        &mut simplex,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ) {
        End::Closest { a, b } => {
            let d = (a - b).length();
            (d, (d > 0.0).then(|| (b - a) / d).filter(|n| n.is_finite()))
        }
        _ => (0.0, None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::SplitMix64;
    use parry3d_f64::math::Rotation;
    use parry3d_f64::shape::{Cuboid, Segment, Shape, Triangle};

    /// Without a stop, [`distance`] is parry's `query::distance` bit for bit
    /// (box and segment cores against triangles, 2,000 seeded poses, many
    /// touching or overlapping); with one, it gives up only on a triangle
    /// whose parry distance exceeds the stop, and otherwise still gives
    /// parry's value.
    #[test]
    fn distance_is_parrys_and_stops_only_beyond() {
        let mut rng = SplitMix64::new(7);
        let cores: [Box<dyn Shape>; 2] = [
            Box::new(Cuboid::new(Vector::new(0.5, 0.2, 0.1))),
            Box::new(Segment::new(
                Vector::new(0.0, 0.0, -0.4),
                Vector::new(0.0, 0.0, 0.4),
            )),
        ];
        let (mut stopped, mut overlaps) = (0, 0);
        for i in 0..2000 {
            let core = cores[i % 2].as_ref();
            let map = core.as_support_map().unwrap();
            let mut v = || {
                Vector::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                )
            };
            let tri = Triangle::new(v(), v(), v());
            let axis = v();
            let rel = Pose::from_parts(v() * 0.8, Rotation::from_scaled_axis(axis * 1.5));
            let parry = parry3d_f64::query::distance(&rel, core, &Pose::IDENTITY, &tri)
                .unwrap()
                .distance;
            let pos12 = rel.inv_mul(&Pose::IDENTITY);
            let ours = distance(&pos12, map, &tri, f64::INFINITY);
            assert_eq!(ours.map(f64::to_bits), Some(parry.to_bits()), "pose {i}");
            overlaps += usize::from(parry == 0.0);
            let above = rng.range(0.0, 0.6);
            match distance(&pos12, map, &tri, above) {
                None => {
                    assert!(parry > above, "pose {i}: stopped at {above} but {parry}");
                    stopped += 1;
                }
                Some(d) => assert_eq!(d.to_bits(), parry.to_bits(), "pose {i}"),
            }
        }
        assert!(
            stopped > 200 && overlaps > 100,
            "{stopped} stopped, {overlaps} overlaps"
        );
    }
}
