//! Queries of the world: contact forces between bodies, overlaps and
//! penetration depths (world length units, forces in mass·length/s²).

use super::{BodyKind, World};
use rapier3d_f64::prelude::*;

impl World {
    /// The normal contact force (length·mass/s² units) between bodies `a` and
    /// `b` in the last step: the solver's accumulated normal impulses of the
    /// step ÷ dt (checked against m·g for a resting box in the tests).
    pub fn contact_force(&self, a: usize, b: usize) -> f64 {
        let mut sum = 0.0;
        for &ca in &self.bodies[a].colliders {
            for &cb in &self.bodies[b].colliders {
                if let Some(p) = self.world.narrow_phase.contact_pair(ca, cb) {
                    sum += p.total_impulse_magnitude();
                }
            }
        }
        sum / self.settings.dt
    }

    /// Pairs of bodies whose colliders overlap deeper than `tol` now (static or
    /// kinematic pairs and pairs whose collision groups never meet aside):
    /// `(a, b, depth)`. Run before simulating.
    pub fn overlaps(&self, tol: f64) -> Vec<(usize, usize, f64)> {
        let mut aabbs = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            for &c in &b.colliders {
                aabbs.push((i, c, self.world.colliders[c].compute_aabb()));
            }
        }
        let mut out: Vec<(usize, usize, f64)> = Vec::new();
        // Sweep and prune along x: only boxes whose x ranges overlap are compared.
        aabbs.sort_by(|a, b| a.2.mins.x.total_cmp(&b.2.mins.x));
        for x in 0..aabbs.len() {
            for y in x + 1..aabbs.len() {
                let (i, ci, ai) = &aabbs[x];
                let (j, cj, aj) = &aabbs[y];
                if aj.mins.x > ai.maxs.x {
                    break;
                }
                let (i, j, ci, cj) = if i < j {
                    (i, j, ci, cj)
                } else {
                    (j, i, cj, ci)
                };
                let (gi, gj) = (
                    self.world.colliders[*ci].collision_groups(),
                    self.world.colliders[*cj].collision_groups(),
                );
                // Pairs that never collide (an actuated hand's own links)
                // cannot overlap in the simulation's sense.
                if i == j
                    || (self.bodies[*i].kind != BodyKind::Dynamic
                        && self.bodies[*j].kind != BodyKind::Dynamic)
                    || !gi.test(gj)
                    || !ai.intersects(aj)
                {
                    continue;
                }
                let depth = self.pair_depth(*ci, *cj);
                if depth > tol && !out.iter().any(|o| o.0 == *i && o.1 == *j) {
                    out.push((*i, *j, depth));
                }
            }
        }
        // Report in body order, whatever the sweep order was.
        out.sort_by_key(|o| (o.0, o.1));
        out
    }

    /// The deepest penetration (≥ 0) between any collider of body `a` and any
    /// of body `b` at their current poses (whatever their kinds).
    pub fn depth_between(&self, a: usize, b: usize) -> f64 {
        let mut d: f64 = 0.0;
        for &ca in &self.bodies[a].colliders {
            for &cb in &self.bodies[b].colliders {
                d = d.max(self.pair_depth(ca, cb));
            }
        }
        d
    }

    /// Penetration depth (≥ 0) of two colliders at their current poses; 0
    /// when apart or touching. Pairs without a contact query (e.g. round
    /// shapes) that intersect count as an overlap of unknown (infinite) depth.
    fn pair_depth(&self, ci: ColliderHandle, cj: ColliderHandle) -> f64 {
        let (c1, c2) = (&self.world.colliders[ci], &self.world.colliders[cj]);
        let (p1, p2) = (c1.position(), c2.position());
        match parry3d_f64::query::contact(p1, c1.shape(), p2, c2.shape(), 0.0) {
            Ok(Some(c)) => (-c.dist).max(0.0),
            Ok(None) => 0.0,
            Err(_) => match parry3d_f64::query::intersection_test(p1, c1.shape(), p2, c2.shape()) {
                Ok(r) if r.intersecting => f64::INFINITY,
                _ => 0.0,
            },
        }
    }

    /// The deepest penetration (≥ 0, length units) of any collider of the
    /// bodies `ids` into any static body, and that static body — rapier
    /// computes no contacts between kinematic and static bodies, so a
    /// kinematic hand passing through the floor would otherwise go unseen.
    pub fn static_penetration(&self, ids: &[usize]) -> (f64, Option<usize>) {
        let mut best = (0.0, None);
        let statics: Vec<(usize, ColliderHandle, _)> = self
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.kind == BodyKind::Static && b.removed.is_none())
            .flat_map(|(i, b)| b.colliders.iter().map(move |&c| (i, c)))
            .map(|(i, c)| (i, c, self.world.colliders[c].compute_aabb()))
            .collect();
        for &id in ids {
            if self.bodies[id].removed.is_some() {
                continue;
            }
            for &ch in &self.bodies[id].colliders {
                let a = self.world.colliders[ch].compute_aabb();
                for (si, sc, sa) in &statics {
                    let (si, sc) = (*si, *sc);
                    if !a.intersects(sa) {
                        continue;
                    }
                    let d = self.pair_depth(ch, sc);
                    if d > best.0 {
                        best = (d, Some(si));
                    }
                }
            }
        }
        best
    }

    /// The normal contact force (world, length·mass/s²) that the bodies
    /// `others` exerted on body `id` in the last step: each contact pair's
    /// normal impulses along its normal ÷ dt, signed so that it pushes `id`
    /// away from the others (a box resting on the floor feels +z·m·g).
    pub fn contact_force_on(&self, id: usize, others: &[usize]) -> [f64; 3] {
        let mut sum = [0.0; 3];
        for &ca in &self.bodies[id].colliders {
            for &o in others {
                if o == id {
                    continue;
                }
                for &cb in &self.bodies[o].colliders {
                    if let Some(p) = self.world.narrow_phase.contact_pair(ca, cb) {
                        // rapier's manifold normal points from collider1 to
                        // collider2; the impulse pushes collider2 along it.
                        let i = p.total_impulse();
                        let s = if p.collider1 == ca { -1.0 } else { 1.0 };
                        sum[0] += s * i.x;
                        sum[1] += s * i.y;
                        sum[2] += s * i.z;
                    }
                }
            }
        }
        sum.map(|v| v / self.settings.dt)
    }
}
