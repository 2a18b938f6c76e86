//! What a moving body can hit ([`Obstacle`]) and the query counters every
//! obstacle keeps.

use super::ConvexBody;
use parry3d_f64::math::Pose;
use std::cell::Cell;

/// Counters of geometric queries (interior mutability so shared references can count).
#[derive(Debug, Default)]
pub struct Counters {
    /// Distance queries.
    pub distance: Cell<u64>,
    /// Intersection (and inside) tests.
    pub intersection: Cell<u64>,
    /// Contact-manifold queries.
    pub manifold: Cell<u64>,
    /// Winding-number evaluations (an open mesh's inside tests).
    pub winding: Cell<u64>,
}

impl Counters {
    pub(crate) fn bump(c: &Cell<u64>) {
        c.set(c.get() + 1);
    }
}

/// Something a moving body can hit: answers distance and intersection queries
/// for a body at a world pose.
pub trait Obstacle {
    /// A lower bound on the distance (0 when touching or overlapping). It is exact
    /// near contact; farther away (beyond `cutoff`, or for a mesh beyond 0.5 % of
    /// its radius) it may be any conservative bound, which is all conservative
    /// advancement needs.
    fn distance(&self, body: &ConvexBody, pose: &Pose, cutoff: f64) -> f64;
    /// Whether the body overlaps the obstacle (including lying wholly inside it).
    fn intersects(&self, body: &ConvexBody, pose: &Pose) -> bool;
    /// [`intersects`](Self::intersects) for a body that [`distance`](Self::distance)
    /// found clear of every surface of the obstacle (a positive distance): then
    /// only lying wholly inside it is left to test. The default runs the full test.
    fn engulfs(&self, body: &ConvexBody, pose: &Pose) -> bool {
        self.intersects(body, pose)
    }
    /// Whether there is nothing to hit.
    fn is_empty(&self) -> bool;
}
