//! A convex object's distance and overlap queries as a solid: GJK between a
//! piece's core and the object's hull ([`HullWalk`]), the mesh as fallback.

use super::{Query, Target};
use crate::collision::hull_walk::HullWalk;
use crate::collision::Piece;
use parry3d_f64::math::{Pose, Vector};

/// What a GJK query against a convex object's hull is for
/// ([`Target::convex_core_distance`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Gjk {
    /// The distance (exact within GJK's tolerance), or a lower bound above
    /// `max` once it is beyond.
    Distance,
    /// Whether the distance is below `max`: the query stops once either
    /// bound decides it.
    Within,
}

impl Target {
    /// The distance from the core of piece `pc` (world pose `p`) to the
    /// convex object's solid (0 when they overlap, or the core lies inside):
    /// GJK on the core's support map and the hull walk. `None` when the core
    /// has no support map or GJK does not converge (the caller then asks the
    /// mesh). Beyond `max` the answer is a lower bound above `max` (GJK stops
    /// once a separating axis shows the gap exceeds it: what a caller that
    /// only asks whether the distance is below `max` needs).
    pub(super) fn convex_core_distance(
        &self,
        hull: &HullWalk,
        pc: &Piece,
        p: &Pose,
        max: f64,
        mode: Gjk,
    ) -> Option<f64> {
        use crate::collision::gjk::End;
        use parry3d_f64::shape::{Ball, SupportMap, TypedShape};
        // The hull in the core's frame.
        let pos12 = p.inv_mul(&self.pose);
        // A ball's distance is its centre's less its radius (GJK on a point
        // converges in a few steps, on a sphere it only approaches).
        let point = Ball::new(0.0);
        let (core, less): (&dyn SupportMap, f64) = match pc.shape.as_typed_shape() {
            TypedShape::Ball(b) => (&point, b.radius),
            _ => (pc.core_map()?, 0.0),
        };
        // The first support pair is taken toward each other (the core toward
        // the hull's origin, the hull toward the core): the pair nearest
        // the answer, where parry starts from the opposite direction — the
        // farthest pair, one iteration or more away (measured: 4–5 % fewer
        // instructions planning on the thesis sphere).
        let dir = pos12.translation;
        let dir = if dir.length_squared() > 1e-30 {
            dir.normalize()
        } else {
            Vector::X
        };
        let mut simplex = crate::collision::gjk::start(&pos12, core, hull, dir);
        // GJK keeps an upper bound on the distance (the simplex's distance to
        // the origin) and a lower one (the gap along the search direction
        // between the two supports: a separating axis). It stops once the
        // lower bound exceeds `max`, and for an overlap query once the upper
        // one is below it — each 1e-6 (relative) clear of `max`, so that its
        // own tolerance (≈ 5e-8) cannot change a verdict there (a bisection
        // probes exactly at `max`).
        let stop_above = (max + less) * (1.0 + 1e-6);
        let stop_below = match mode {
            Gjk::Within => (max + less) * (1.0 - 1e-6),
            Gjk::Distance => f64::NEG_INFINITY,
        };
        match crate::collision::gjk::run(&pos12, core, hull, &mut simplex, stop_above, stop_below) {
            End::Overlap | End::Within(_) => Some(0.0),
            // Beyond `max`: this gap is the answer (above `max`).
            End::Beyond(gap) => Some((gap - less).max(0.0)),
            // A converged answer: the separating-axis gap along the line
            // between the closest points (a true lower bound, as conservative
            // advancement needs, within GJK's tolerance of the distance).
            End::Closest { a, b } => {
                let n = b - a;
                let l = n.length();
                if !(l > 0.0) {
                    return Some(0.0);
                }
                let n = n / l;
                let gap =
                    hull.support_point(&pos12, -n).dot(n) - core.local_support_point(n).dot(n);
                Some((gap.min(l) - less).max(0.0))
            }
            // No answer in 100 iterations: the mesh decides.
            End::Failed => None,
        }
    }

    /// [`convex_core_distance`](Self::convex_core_distance), else the mesh's
    /// exact distance (0 when the piece's centre is inside the mesh); beyond
    /// `max`, possibly a lower bound above it.
    pub(super) fn solid_core_distance(
        &self,
        hull: &HullWalk,
        pc: &Piece,
        p: &Pose,
        max: f64,
        mode: Gjk,
    ) -> f64 {
        if let Some(d) = self.convex_core_distance(hull, pc, p, max, mode) {
            return d;
        }
        use parry3d_f64::query::PointQuery;
        if self.shape.contains_point(&self.pose, p.translation) {
            return 0.0;
        }
        self.core_distance(pc, p, f64::MAX, Query::Exact)
    }
}
