//! Obstacles as convex bodies at world poses (the palm, placed fingers, floors).

use super::{ConvexBody, Counters, Obstacle};
use parry3d_f64::math::Pose;
use parry3d_f64::query;

/// The owner tag of the palm's bodies in an [`Environment`] (links attached to
/// the palm skip them: see [`crate::model::hand::Finger::palm_rows`]).
pub const PALM: usize = usize::MAX;

/// Obstacles: convex bodies at world poses (the palm, fingers already placed).
#[derive(Default)]
pub struct Environment {
    /// Bodies and their world poses.
    pub bodies: Vec<(Pose, ConvexBody)>,
    /// Who owns each body (e.g. a finger index), for [`Environment::remove_owned`].
    pub owners: Vec<Option<usize>>,
    /// Query counters.
    pub counters: Counters,
}

impl Environment {
    /// Adds a body at a world pose (empty bodies are skipped).
    pub fn push(&mut self, pose: Pose, body: ConvexBody) {
        self.push_owned(pose, body, None);
    }

    /// Adds a body owned by `owner`.
    pub fn push_owned(&mut self, pose: Pose, body: ConvexBody, owner: Option<usize>) {
        if !body.is_empty() {
            self.bodies.push((pose, body));
            self.owners.push(owner);
        }
    }

    /// A copy without the bodies owned by `owner` (shapes are shared).
    pub fn without(&self, owner: usize) -> Environment {
        let mut e = Environment::default();
        for ((p, b), o) in self.bodies.iter().zip(&self.owners) {
            if *o != Some(owner) {
                e.push_owned(*p, b.clone(), *o);
            }
        }
        e
    }

    /// A copy without the bodies whose owner `drop` picks (shapes are shared).
    pub fn without_owners(&self, drop: impl Fn(usize) -> bool) -> Environment {
        let mut e = Environment::default();
        for ((p, b), o) in self.bodies.iter().zip(&self.owners) {
            if !o.is_some_and(&drop) {
                e.push_owned(*p, b.clone(), *o);
            }
        }
        e
    }

    /// Removes every body owned by `owner`.
    pub fn remove_owned(&mut self, owner: usize) {
        let keep: Vec<bool> = self.owners.iter().map(|o| *o != Some(owner)).collect();
        let mut k = keep.iter();
        self.bodies.retain(|_| *k.next().unwrap());
        self.owners.retain(|o| *o != Some(owner));
    }
}

impl Obstacle for Environment {
    fn distance(&self, body: &ConvexBody, pose: &Pose, cutoff: f64) -> f64 {
        let c = body.world_center(pose);
        // Obstacles nearest first by their bounding-sphere gap: once that gap
        // is beyond the cutoff or the best distance found, no later obstacle
        // can lower the minimum (each one's distance is at least its gap), so
        // the result is that of visiting them all.
        let mut near: Vec<(f64, usize)> = self
            .bodies
            .iter()
            .enumerate()
            .map(|(i, (ep, eb))| {
                (
                    (c - eb.world_center(ep)).length() - body.radius - eb.radius,
                    i,
                )
            })
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best = f64::INFINITY;
        for (lb, i) in near {
            if lb > cutoff || lb >= best {
                best = best.min(lb);
                break;
            }
            let (ep, eb) = &self.bodies[i];
            for a in &body.pieces {
                let pa = pose * a.pose;
                for b in &eb.pieces {
                    let pb = ep * b.pose;
                    // The pieces' own spheres: a pair that cannot beat the best is
                    // skipped, and one beyond the cutoff counts with its spheres'
                    // gap (a lower bound above the cutoff, all a caller needs).
                    let gap = (pa.translation - pb.translation).length() - a.bound - b.bound;
                    if gap >= best {
                        continue;
                    }
                    if gap > cutoff {
                        best = gap;
                        continue;
                    }
                    Counters::bump(&self.counters.distance);
                    // What a pair's cores must exceed to be left at a lower
                    // bound (beyond both the cutoff and the best).
                    let limit = cutoff.min(best) + a.margin + b.margin;
                    let limit = limit + 1e-9 * (limit.abs() + a.bound + b.bound);
                    // Two boxes: the boxes' face axes first (the first tests of
                    // parry's box–box distance); a separation beyond both the
                    // cutoff and the best is this pair's value (a lower bound
                    // that changes neither the least distance nor a cutoff
                    // verdict), without the nine edge axes and closest points.
                    if let (Some(c1), Some(c2)) = (a.shape.as_cuboid(), b.shape.as_cuboid()) {
                        use parry3d_f64::query::sat::cuboid_cuboid_find_local_separating_normal_oneway as faces;
                        let pos12 = pa.inv_mul(&pb);
                        let mut sep = faces(c1, c2, &pos12).0;
                        if sep <= limit {
                            sep = sep.max(faces(c2, c1, &pos12.inverse()).0);
                        }
                        if sep > limit {
                            best = best.min(sep - a.margin - b.margin);
                            continue;
                        }
                    }
                    // A link hull (a mesh link's, up to 400 vertices, each
                    // support query a scan): parry's distance, stopped once
                    // a separating axis puts the pair beyond both the cutoff
                    // and the best — the same value where it does not stop
                    // (`gjk::distance`, bit for bit), and where it does a
                    // lower bound above them, as the boxes' faces give.
                    if let Some((m1, m2)) = hull_pair(a, b) {
                        match super::gjk::distance(&pa.inv_mul(&pb), m1, m2, limit) {
                            Some(d) => best = best.min(d - a.margin - b.margin),
                            None => best = best.min(limit - a.margin - b.margin),
                        }
                        continue;
                    }
                    if let Ok(d) = query::distance(&pa, a.shape.as_ref(), &pb, b.shape.as_ref()) {
                        best = best.min(d.distance - a.margin - b.margin);
                    }
                }
            }
        }
        best.max(0.0)
    }

    fn intersects(&self, body: &ConvexBody, pose: &Pose) -> bool {
        let c = body.world_center(pose);
        for (ep, eb) in &self.bodies {
            if (c - eb.world_center(ep)).length() > body.radius + eb.radius {
                continue;
            }
            for a in &body.pieces {
                for b in &eb.pieces {
                    let (pa, pb) = (pose * a.pose, ep * b.pose);
                    if (pa.translation - pb.translation).length() > a.bound + b.bound {
                        continue;
                    }
                    Counters::bump(&self.counters.intersection);
                    let hit = if let (Some((m1, m2)), true) =
                        (hull_pair(a, b), a.margin + b.margin > 0.0)
                    {
                        // Beyond the margins: clear (parry's value otherwise).
                        super::gjk::distance(&pa.inv_mul(&pb), m1, m2, a.margin + b.margin)
                            .is_some_and(|d| d < a.margin + b.margin)
                    } else if a.margin + b.margin > 0.0 {
                        query::distance(&pa, a.shape.as_ref(), &pb, b.shape.as_ref())
                            .map(|r| r.distance < a.margin + b.margin)
                            .unwrap_or(false)
                    } else {
                        query::intersection_test(&pa, a.shape.as_ref(), &pb, b.shape.as_ref())
                            .map(|r| r.intersecting)
                            .unwrap_or(false)
                    };
                    if hit {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Convex obstacles: a body inside one is at distance 0, so a body clear
    /// of every surface is outside them all.
    fn engulfs(&self, _body: &ConvexBody, _pose: &Pose) -> bool {
        false
    }

    fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }
}

/// The two pieces' support maps when at least one is a hull (parry's
/// `ConvexPolyhedron`) and neither a ball — the pairs parry's `distance`
/// answers with its support-map GJK, as [`super::gjk::distance`] does.
fn hull_pair<'a>(
    a: &'a super::Piece,
    b: &'a super::Piece,
) -> Option<(
    &'a dyn parry3d_f64::shape::SupportMap,
    &'a dyn parry3d_f64::shape::SupportMap,
)> {
    let hull = |p: &super::Piece| p.shape.as_convex_polyhedron().is_some();
    let ball = |p: &super::Piece| p.shape.as_ball().is_some();
    if !(hull(a) || hull(b)) || ball(a) || ball(b) {
        return None;
    }
    Some((a.core_map()?, b.core_map()?))
}
