//! Point queries of the object mesh from a link piece's centre: its distance
//! to the surface and whether it lies inside, each a best-first search seeded
//! by the piece's last nearest triangle (parry's answers bit for bit), and an
//! open mesh's inside by its winding number.

use super::Target;
use crate::collision::{Counters, Piece};
use parry3d_f64::math::Vector;

/// What [`Target::nearest_to_centre`] found.
enum Nearest {
    /// The search stopped at a triangle its `stop` held for.
    Stopped,
    /// The nearest triangle, its local distance, the projection and the
    /// projection's feature.
    Found(
        u32,
        f64,
        parry3d_f64::query::PointProjection,
        parry3d_f64::shape::TrianglePointLocation,
    ),
    /// No triangle (a point that is not finite).
    Nothing,
}

impl Target {
    /// The distance from world point `c` (piece `pc`'s centre) to the mesh
    /// surface when `far` holds for it, else `None`: parry's
    /// `TriMesh::project_point` (unsolid) and the length of the world offset
    /// to its projection, bit for bit — the same per-triangle projection, box
    /// costs and traversal — with the search's bound seeded by the piece's
    /// last nearest triangle. The least distance and, among equal ones, the
    /// first in traversal order are what parry finds: every triangle nearer
    /// than the seed (which its box bound cannot exceed) is still visited in
    /// parry's order; only farther subtrees are skipped. `far` must be
    /// monotone (true at `d` ⇒ true above `d`): a triangle (the seed, or one
    /// found on the way) whose distance fails it shows the least fails it
    /// too, and the search stops there.
    pub(super) fn centre_distance(
        &self,
        pc: &Piece,
        c: Vector,
        far: impl Fn(f64) -> bool,
    ) -> Option<f64> {
        let key = pc as *const Piece as usize;
        let pl = self.pose.inverse_transform_point(c);
        // The world distance of a triangle's projection (what parry's caller
        // measures); the search ranks by the local one, as parry's does. The
        // two differ by rounding only (a rigid motion), far less than `slack`,
        // so a triangle whose local distance plus `slack` fails `far` shows
        // that the least world distance fails it too.
        let world = |q: Vector| (self.pose * q - c).length();
        let slack = 1e-12 * (1.0 + c.length() + pl.length());
        match self.nearest_to_centre(key, pl, false, |local| !far(local + slack)) {
            Nearest::Stopped => None,
            Nearest::Found(_, _, proj, _) => {
                let d = world(proj.point);
                far(d).then_some(d)
            }
            // Not finite (parry then projects the point onto itself).
            Nearest::Nothing => far(0.0).then_some(0.0),
        }
    }

    /// parry's nearest-triangle search for the object-frame point `pl` (the
    /// centre of the piece keyed `key`): its per-triangle projection (with
    /// `solid`), box costs and traversal, the bound seeded with the piece's
    /// last nearest triangle, which the triangle found becomes. The least
    /// distance and, among equal ones, the first in traversal order are
    /// parry's: every triangle nearer than the seed is still visited in
    /// parry's order; only farther subtrees are skipped. A triangle whose
    /// local distance `stop` holds for ends the search there (the seed, often).
    fn nearest_to_centre(
        &self,
        key: usize,
        pl: Vector,
        solid: bool,
        stop: impl Fn(f64) -> bool,
    ) -> Nearest {
        use parry3d_f64::query::{PointQuery as _, PointQueryWithLocation};
        let stopped = std::cell::Cell::new(None::<u32>);
        let leaf = |id: u32, _best: f64| {
            if stopped.get().is_some() {
                return None;
            }
            let (proj, loc) = self
                .shape
                .triangle(id)
                .project_local_point_and_get_location(pl, solid);
            let local = (proj.point - pl).length();
            if stop(local) {
                stopped.set(Some(id));
            }
            Some((local, (proj, loc)))
        };
        let seed = self.centre_hints.borrow().get(&key).copied();
        let seeded = seed.and_then(|id| leaf(id, f64::MAX));
        if stopped.get().is_some() {
            return Nearest::Stopped;
        }
        let bound = match seeded {
            Some((d, _)) => d * (1.0 + 1e-12) + 1e-300,
            None => f64::MAX,
        };
        let found = self.shape.bvh().find_best(
            bound,
            |node: &parry3d_f64::partitioning::BvhNode, _best| {
                if stopped.get().is_some() {
                    return f64::MAX;
                }
                node.aabb().distance_to_local_point(pl, true)
            },
            leaf,
        );
        if let Some(id) = stopped.get() {
            self.centre_hints.borrow_mut().insert(key, id);
            return Nearest::Stopped;
        }
        match found {
            Some((id, (d, (proj, loc)))) => {
                self.centre_hints.borrow_mut().insert(key, id);
                Nearest::Found(id, d, proj, loc)
            }
            None => Nearest::Nothing,
        }
    }

    /// Whether world point `c` (piece `pc`'s centre) lies inside the mesh:
    /// an open mesh's winding number there exceeds ½ ([`winding`](super::winding));
    /// a closed mesh's answer is parry's `TriMesh::contains_point`, bit for bit — its nearest
    /// triangle by the same search as [`centre_distance`](Self::centre_distance)
    /// (seeded with the piece's last nearest triangle, so only subtrees
    /// farther than it are skipped), then parry's pseudo-normal test at the
    /// projection's feature. parry searches from an unbounded start (6 % of
    /// Rowdy × rook's planning went to it). On a closed mesh the answer for a
    /// point within half the last tested point's distance to the surface is
    /// that point's (the segment between them stays off the surface, and
    /// both stay far from it compared with rounding): the bisections of the
    /// sweeps test points a hair apart.
    pub(super) fn contains_centre(&self, pc: &Piece, c: Vector) -> bool {
        if let Some(tree) = &self.winding {
            // An open mesh has no inside of its own: parry's pseudo-normal
            // test calls every point behind a face inside, however far behind
            // it (under a scan's open base, 2 units behind a lone sheet).
            // Inside is where the surface winds more than half around the
            // point (measured: +5 % instructions planning Rowdy × the open
            // rook against asking only where the pseudo-normal test says
            // inside, the same plans on six open cases).
            Counters::bump(&self.counters.winding);
            let pl = self.pose.inverse_transform_point(c);
            return tree.inside(&self.shape, pl);
        }
        self.contains_centre_by_pseudo_normal(pc, c)
    }

    /// [`contains_centre`](Self::contains_centre)'s answer for a closed
    /// mesh (the only kind it is asked for): parry's (see there).
    fn contains_centre_by_pseudo_normal(&self, pc: &Piece, c: Vector) -> bool {
        use parry3d_f64::shape::TrianglePointLocation;
        let Some(pn) = self.shape.pseudo_normals_if_oriented() else {
            use parry3d_f64::query::PointQuery;
            return self.shape.contains_point(&self.pose, c);
        };
        let key = pc as *const Piece as usize;
        if let Some(&(p0, d0, inside)) = self.inside_memo.borrow().get(&key) {
            if (c - p0).length() <= 0.5 * d0 {
                return inside;
            }
        }
        let pl = self.pose.inverse_transform_point(c);
        let Nearest::Found(id, d, proj, loc) = self.nearest_to_centre(key, pl, true, |_| false)
        else {
            // Not finite: parry's own answer.
            use parry3d_f64::query::PointQuery;
            return self.shape.contains_point(&self.pose, c);
        };
        let pseudo = match loc {
            TrianglePointLocation::OnFace(..) | TrianglePointLocation::OnSolid => {
                Some(self.shape.triangle(id).scaled_normal())
            }
            TrianglePointLocation::OnEdge(i, _) => pn
                .edges_pseudo_normal
                .get(id as usize)
                .map(|e| e[i as usize]),
            TrianglePointLocation::OnVertex(i) => {
                let idx = self.shape.indices()[id as usize];
                pn.vertices_pseudo_normal
                    .get(idx[i as usize] as usize)
                    .copied()
            }
        };
        let inside = match pseudo {
            Some(n) => (pl - proj.point).dot(n) <= 0.0,
            None => proj.is_inside,
        };
        self.inside_memo.borrow_mut().insert(key, (c, d, inside));
        inside
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::ConvexBody;
    use crate::model::TriMesh;
    use crate::util::SplitMix64;

    /// The seeded centre distance is parry's point projection distance bit
    /// for bit, and the seeded inside test parry's `contains_point`: 3 pieces wandering around the thesis rook (placed off the
    /// origin and turned), 600 steps each, hints carried from step to step
    /// and sometimes cleared.
    #[test]
    fn centre_distance_is_parrys_projection() {
        let mesh = TriMesh::load(std::path::Path::new("objects/rook.stl"), 1.0).unwrap();
        let mut pose = crate::model::kinematics::rot_axis([0.3, 0.4, 0.866], 0.7);
        pose[0][3] = 1.5;
        pose[2][3] = -0.5;
        let target = Target::new(&mesh, &pose).unwrap();
        // Three pieces (only their addresses key the hints): a hand's links.
        let hand =
            crate::model::hand::Hand::load(std::path::Path::new("hands/rowdy.ron"), None).unwrap();
        let pieces: Vec<Piece> = hand.fingers[0].links[..3]
            .iter()
            .map(|g| ConvexBody::from_geometry(g).pieces[0].clone())
            .collect();
        let mut rng = SplitMix64::new(5);
        let mut at: Vec<Vector> = (0..3)
            .map(|_| {
                Vector::new(
                    rng.range(-4.0, 4.0),
                    rng.range(-4.0, 4.0),
                    rng.range(-7.0, 7.0),
                )
            })
            .collect();
        use parry3d_f64::query::PointQuery;
        let mut insides = 0;
        for step in 0..600 {
            if step % 97 == 0 {
                target.clear_hints();
            }
            for (pc, c) in pieces.iter().zip(at.iter_mut()) {
                *c += Vector::new(
                    rng.range(-0.3, 0.3),
                    rng.range(-0.3, 0.3),
                    rng.range(-0.3, 0.3),
                );
                let parry =
                    (target.shape.project_point(&target.pose, *c, false).point - *c).length();
                let ours = target.centre_distance(pc, *c, |_| true).unwrap();
                assert_eq!(
                    ours.to_bits(),
                    parry.to_bits(),
                    "step {step}: {ours} against {parry}"
                );
                // The inside test likewise (the walk passes through the rook).
                let inside = target.contains_centre(pc, *c);
                assert_eq!(
                    inside,
                    target.shape.contains_point(&target.pose, *c),
                    "step {step}: inside"
                );
                insides += usize::from(inside);
                // With a threshold: the distance exactly when beyond it.
                let t = rng.range(0.0, 3.0);
                let cut = target.centre_distance(pc, *c, |d| d > t);
                assert_eq!(
                    cut,
                    (parry > t).then_some(parry),
                    "step {step}, threshold {t}"
                );
            }
        }
        assert!(insides > 20, "{insides} of 1,800 points inside");
    }
}
