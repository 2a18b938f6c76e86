//! The object as a CCD target: a closed, outward-oriented parry triangle mesh
//! with a BVH, placed in the world; distance, intersection, inside-ness and
//! contact-manifold queries against convex bodies (mesh-target distances).
//! A convex mesh (within [`CONVEX_TOLERANCE`](super::hull_walk::CONVEX_TOLERANCE)
//! of its radius) answers distance and overlap queries as a solid: GJK between
//! the piece's core and its hull ([`HullWalk`]), one query per piece instead of
//! a BVH search over its triangles (measured: 2.36× fewer instructions planning
//! Rowdy × the thesis sphere; BENCHMARKS.md). Contact manifolds always come
//! from the triangles.

mod convex;
mod obb;
mod point;
mod winding;

use super::hull_walk::HullWalk;
use super::patches::reduce_patches;
use super::{ConvexBody, Counters, Obstacle, Piece};
use crate::geom::{a3, pose_of, v3, Mat4};
use crate::model::TriMesh;
use convex::Gjk;
use obb::Obb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{
    self, DefaultQueryDispatcher, PersistentQueryDispatcher, QueryDispatcher,
};
use parry3d_f64::shape::{TriMesh as PMesh, TriMeshFlags};

/// The object mesh could not be made a parry triangle mesh (parry's reason).
#[derive(Debug, Clone, thiserror::Error)]
#[error("cannot build the object's collision mesh: {0:?}")]
pub struct TargetError(pub parry3d_f64::shape::TriMeshBuilderError);

/// What [`Target::core_distance`] computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Query {
    /// A separating-axis lower bound (a ball's is exact).
    Rough,
    /// The exact distance when below the limit.
    Exact,
    /// Whether some triangle is closer than the limit: a value below it as
    /// soon as one is found (not the least), else one at or above it.
    Within,
}

/// A piece's last closest triangle `id`, the core's distance `d` to it at
/// the present pose and, for a support-mapped core apart from it, the object-frame unit
/// direction of that distance (core to triangle): along it the core is `d`
/// from that triangle, and every triangle or node the axis puts farther than
/// the best distance so far cannot be nearer.
#[derive(Debug, Clone, Copy)]
struct Seed {
    id: u32,
    d: f64,
    axis: Option<Vector>,
}

/// The object: a closed, outward-oriented triangle mesh with a BVH, placed in the world.
pub struct Target {
    /// parry mesh (object frame), with pseudo-normals for inside tests.
    pub shape: PMesh,
    /// Each triangle's unit normal (parry's `Triangle::normal`, computed
    /// once: the separating-axis bounds ask for it on every visit).
    normals: Vec<Option<Vector>>,
    /// Object pose in the world.
    pub pose: Pose,
    /// World bounding-sphere centre.
    pub center: [f64; 3],
    /// Bounding-sphere radius.
    pub radius: f64,
    /// Query counters.
    pub counters: Counters,
    /// Last closest triangle per piece (keyed by the piece's address): its
    /// distance at the next pose seeds the best-first search's bound.
    hints: std::cell::RefCell<std::collections::HashMap<usize, u32>>,
    /// Per piece, the triangle nearest its centre at the last query (see
    /// [`centre_distance`](Self::centre_distance)).
    centre_hints: std::cell::RefCell<std::collections::HashMap<usize, u32>>,
    /// A convex mesh's hull walk: distance and overlap queries of convex
    /// pieces then run GJK against the solid itself (see [`HullWalk`]).
    convex: Option<HullWalk>,
    /// Per piece, the last inside test of its centre: the point (world), its
    /// distance to the surface and the answer (see [`contains_centre`](Self::contains_centre)).
    inside_memo: std::cell::RefCell<std::collections::HashMap<usize, (Vector, f64, bool)>>,
    /// An open mesh's winding-number hierarchy (its inside test; see
    /// [`contains_centre`](Self::contains_centre)); `None` for a closed
    /// (watertight, consistently oriented) mesh, whose inside and outside are
    /// the two sides of its surface.
    winding: Option<winding::WindingTree>,
}

impl Target {
    /// Builds the target from a mesh (object frame) and its world pose.
    pub fn new(mesh: &TriMesh, pose: &Mat4) -> Result<Self, TargetError> {
        let verts: Vec<Vector> = mesh.vertices.iter().map(|v| v3(*v)).collect();
        let shape = PMesh::with_flags(verts, mesh.triangles.clone(), TriMeshFlags::ORIENTED)
            .map_err(TargetError)?;
        let (lo, hi) = mesh.bbox();
        let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
        let radius = mesh
            .vertices
            .iter()
            .map(|v| ((v[0] - c[0]).powi(2) + (v[1] - c[1]).powi(2) + (v[2] - c[2]).powi(2)).sqrt())
            .fold(0.0, f64::max);
        let pose = pose_of(pose);
        let normals = (0..shape.num_triangles() as u32)
            .map(|i| shape.triangle(i).normal())
            .collect();
        let convex = HullWalk::of_convex(mesh, radius);
        let winding = (!mesh.is_closed()).then(|| winding::WindingTree::new(&shape));
        Ok(Target {
            convex,
            normals,
            shape,
            center: a3(pose * v3(c)),
            pose,
            radius,
            counters: Counters::default(),
            hints: Default::default(),
            centre_hints: Default::default(),
            inside_memo: Default::default(),
            winding,
        })
    }

    /// Forgets the closest-triangle hints (they only seed a search bound, so
    /// results do not depend on them; cleared between independent runs so a
    /// run's work does not depend on what ran before it either).
    pub fn clear_hints(&self) {
        self.hints.borrow_mut().clear();
        self.centre_hints.borrow_mut().clear();
        self.inside_memo.borrow_mut().clear();
    }

    /// Contacts between a body at `pose` and the object within `prediction`:
    /// `(point, inward normal)` in object coordinates, duplicates merged and each
    /// flat patch reduced to the corners of its convex hull.
    pub fn contacts(
        &self,
        body: &ConvexBody,
        pose: &Pose,
        prediction: f64,
    ) -> Vec<([f64; 3], [f64; 3])> {
        let mut out: Vec<([f64; 3], [f64; 3])> = Vec::new();
        let merge = 1e-6 * self.radius.max(1.0);
        for pc in &body.pieces {
            let p1 = pose * pc.pose;
            let pos12 = p1.inv_mul(&self.pose);
            let mut manifolds: Vec<query::ContactManifold<(), ()>> = Vec::new();
            let mut ws = None;
            Counters::bump(&self.counters.manifold);
            if let Some(cuboid) = pc.shape.as_cuboid() {
                self.cuboid_manifolds(
                    cuboid,
                    pc.shape.as_ref(),
                    &pos12,
                    prediction + pc.margin,
                    &mut manifolds,
                );
            } else if DefaultQueryDispatcher
                .contact_manifolds(
                    &pos12,
                    pc.shape.as_ref(),
                    &self.shape,
                    prediction + pc.margin,
                    &mut manifolds,
                    &mut ws,
                )
                .is_err()
            {
                continue;
            }
            // Piece frame → object frame.
            let to_obj = self.pose.inv_mul(&p1);
            for m in &manifolds {
                for c in &m.points {
                    if c.dist - pc.margin > prediction {
                        continue;
                    }
                    let p = a3(c.local_p2);
                    // The contact normal: the object's face normal when the contact lies
                    // inside a triangle; at an object edge or vertex, the link's outward
                    // surface normal there (a flat palm on the rim of a base pushes along
                    // the palm's normal, not along the wall triangle's).
                    // Both must agree in sign: a face normal pointing back into the link
                    // (a two-sided triangle's back face at zero distance) is replaced.
                    let link_n = self.link_normal(pc, &to_obj, c.local_p2);
                    let n_obj = match (c.fid2.is_face(), link_n) {
                        (true, Some(l)) if (-m.local_n2).dot(l) > 0.0 => -m.local_n2,
                        (true, None) => -m.local_n2,
                        (_, Some(l)) => l,
                        (false, None) => -m.local_n2,
                    };
                    let l = n_obj.length();
                    if !(l > 0.5) {
                        continue;
                    }
                    let n_obj = n_obj / l;
                    // Probe: just behind the contact along −n must be the link's inside.
                    let delta = 2.0 * prediction + 1e-9;
                    let behind = |n: Vector| {
                        let x = to_obj.inverse_transform_point(c.local_p2 - n * delta);
                        match pc.shape.as_cuboid() {
                            // A (rounded) box: the point's distance to the core
                            // box, in closed form (parry projects onto a
                            // rounded shape with GJK).
                            Some(b) => {
                                let h = b.half_extents;
                                let q = x.clamp(-h, h);
                                if pc.margin > 0.0 {
                                    (x - q).length_squared() <= pc.margin * pc.margin
                                } else {
                                    x == q
                                }
                            }
                            None => pc.full.contains_local_point(x),
                        }
                    };
                    let n_obj = if behind(n_obj) {
                        n_obj
                    } else if behind(-n_obj) {
                        -n_obj
                    } else {
                        continue;
                    };
                    let n = a3(n_obj);
                    if out
                        .iter()
                        .any(|(q, _)| (0..3).all(|k| (q[k] - p[k]).abs() <= merge))
                    {
                        continue;
                    }
                    out.push((p, n));
                }
            }
        }
        reduce_patches(out)
    }

    /// parry's contact manifolds of a cuboid core against the mesh
    /// (`DefaultQueryDispatcher::contact_manifolds` with a fresh workspace):
    /// the same triangles in the same order, each given to the same
    /// cuboid–triangle routine with the same poses — except the triangles
    /// that routine's first test (the cuboid's face axes, parry's
    /// `cuboid_support_map_find_local_separating_normal_oneway`) would reject
    /// for a separation above `prediction`, which are skipped here: whole BVH
    /// nodes whose box is that far from the cuboid along one of its axes, then
    /// single triangles. They would give empty manifolds, so the contacts are
    /// the same; the skipping threshold is `prediction` plus a relative
    /// 1e-9 of the object's size (so rounding here cannot skip a triangle
    /// parry would keep). Written by hand because parry's trimesh routine runs
    /// the cuboid–triangle test on every triangle in the cuboid's loosened
    /// axis-aligned box (measured: ≈ 146 triangles per call on Rowdy's
    /// finger links against the thesis sphere, almost all of them rejected).
    /// `pos12`: the mesh's pose in the cuboid's frame.
    fn cuboid_manifolds(
        &self,
        cuboid: &parry3d_f64::shape::Cuboid,
        shape: &dyn parry3d_f64::shape::Shape,
        pos12: &Pose,
        prediction: f64,
        out: &mut Vec<query::ContactManifold<(), ()>>,
    ) {
        use parry3d_f64::bounding_volume::BoundingVolume;
        use parry3d_f64::partitioning::BvhNode;
        // As parry's `contact_manifolds_trimesh_shape` (flipped: the mesh is
        // the second shape): the cuboid's pose in the mesh frame, its box
        // there loosened by `prediction` and by a tenth of its size (at most
        // 0.1), the BVH's leaves overlapping it.
        let pos21 = pos12.inverse();
        let mut aabb = shape.compute_aabb(&pos21).loosened(prediction);
        let extra = (aabb.maxs - aabb.mins).map(|e| (e / 10.0).min(0.1));
        aabb.mins -= extra;
        aabb.maxs += extra;
        let query = BvhNode::leaf(aabb, 0);
        let back = pos21.inverse();
        let obb = Obb::new(&pos21, pos21.translation, cuboid.half_extents);
        let limit = prediction + 1e-9 * (self.radius + prediction.abs());
        let separated = |n: &BvhNode| {
            let (lo, hi) = (n.mins(), n.maxs());
            let m = (lo + hi) * 0.5;
            let e = (hi - lo) * 0.5;
            let d = obb.c - m;
            (0..3).any(|i| {
                let u = obb.u[i];
                let re = e.x * u.x.abs() + e.y * u.y.abs() + e.z * u.z.abs();
                d.dot(u).abs() - obb.h[i] - re > limit
            })
        };
        let n_tri = self.shape.num_triangles() as u32;
        for id in self
            .shape
            .bvh()
            .leaves(|n| n.intersects(&query) && !separated(n))
        {
            if id >= n_tri {
                continue;
            }
            let tri = self.shape.triangle(id);
            // The box's own axes only (no triangle normal): parry's first test.
            if obb.triangle_gap(&tri, None, limit) > limit {
                continue;
            }
            let mut m = query::ContactManifold::with_data(0, id, ());
            let _ = DefaultQueryDispatcher
                .contact_manifold_convex_convex(&back, shape, &tri, None, None, prediction, &mut m);
            out.push(m);
        }
    }

    /// Distance from the core of piece `pc` (world pose `p`) to the mesh,
    /// depending on `mode` (see [`Query`]); always some value ≥ `max` when the
    /// core is farther than `max`. Best-first over the BVH, nodes pruned by
    /// separating axes against the core's (local) box and its sphere cover.
    fn core_distance(&self, pc: &Piece, p: &Pose, max: f64, mode: Query) -> f64 {
        self.core_distance_seeded(pc, p, max, mode, None, None)
    }

    /// [`core_distance`](Self::core_distance) with the seed (the piece's last closest triangle and the
    /// core's distance to it now) already computed. A rough query given
    /// `rough_stop = (margin, near)` is wanted only when its value `v` has
    /// `v − margin > near`: it stops at the first triangle whose bound is
    /// not (the least is not either), returning a value that is not.
    fn core_distance_seeded(
        &self,
        pc: &Piece,
        p: &Pose,
        max: f64,
        mode: Query,
        known_seed: Option<Seed>,
        rough_stop: Option<(f64, f64)>,
    ) -> f64 {
        use parry3d_f64::shape::TypedShape;
        let rel = self.pose.inv_mul(p);
        let shape = pc.shape.as_ref();
        // Within (and a rough query with a stop): set once a triangle that
        // decides the answer is found (closer than `max`; not far), which prunes
        // the rest of the traversal.
        let found = std::cell::Cell::new(false);
        // Separating-axis lower bounds against an oriented box (node boxes and
        // triangles against the box's and the object's axes): a box core's own,
        // other cores' local box, with their sphere cover too; a ball has only
        // its cover (its exact distance is a point query).
        let (obb, cover) = match pc.shape.as_typed_shape() {
            TypedShape::Cuboid(cub) => (
                Some(Obb::new(&rel, rel.translation, cub.half_extents)),
                None,
            ),
            ts => {
                let cover: Vec<(Vector, f64)> =
                    pc.cover.iter().map(|(c, r)| (rel * v3(*c), *r)).collect();
                let obb = (!matches!(ts, TypedShape::Ball(_))).then(|| {
                    let local = shape.compute_local_aabb();
                    Obb::new(&rel, rel * local.center(), local.half_extents())
                });
                (obb, Some(cover))
            }
        };
        let ball = obb.is_none();
        let exact = mode != Query::Rough || ball;
        let key = pc as *const Piece as usize;
        let seed = if exact {
            known_seed.or_else(|| self.seed(key, &rel, pc.shape.as_ref(), pc.core_map()))
        } else {
            None
        };
        // The seed's direction as one more separating axis of exact (and
        // within) queries: a node or triangle it puts beyond the best so far
        // by more than rounding (1e-9 of it and 1e-12 of the object's size:
        // parry's distance of a pruned triangle, that of two points of the
        // shapes, is then above the best) is pruned — the same least
        // distance, bit for bit, and unpruned ones are ordered as before.
        // The core's reach along it: its support (a round core's box
        // reaches farther than the core).
        let core_map = if ball { None } else { pc.core_map() };
        let axis = match (&obb, seed.and_then(|s| s.axis), core_map) {
            (Some(_), Some(n), Some(map)) => {
                let local = rel.rotation.inverse() * n;
                Some((n, n.dot(rel * map.local_support_point(local))))
            }
            (Some(o), Some(n), None) => Some((n, o.axis_reach(n))),
            _ => None,
        };
        let slack = 1e-12 * self.radius;
        let beyond = |g: f64, best: f64| g > best * (1.0 + 1e-9) + slack;
        let cuboid = shape.as_cuboid();
        let aabb_cost = |node: &parry3d_f64::partitioning::BvhNode, best: f64| {
            if found.get() {
                return f64::MAX;
            }
            if let Some((n, reach)) = axis {
                let (lo, hi) = (node.mins(), node.maxs());
                let (m, e) = ((lo + hi) * 0.5, (hi - lo) * 0.5);
                let g = n.dot(m) - (e.x * n.x.abs() + e.y * n.y.abs() + e.z * n.z.abs()) - reach;
                if beyond(g, best) {
                    return g;
                }
            }
            let mut gap = f64::NEG_INFINITY;
            if let Some(cover) = &cover {
                let (lo, hi) = (node.mins(), node.maxs());
                gap = f64::MAX;
                for (c, r) in cover {
                    gap = gap.min((c.max(lo).min(hi) - *c).length() - r);
                }
            }
            // A node the cover already puts beyond the best is pruned
            // whatever the box adds.
            match &obb {
                Some(_) if gap > best => gap,
                Some(o) => gap.max(o.node_gap(node, best)),
                None => gap.max(0.0),
            }
        };
        // A ball's leaves are exact, so its rough query is an exact one (seeded too).
        let rough = mode == Query::Rough && !ball;
        let leaf_cost = |id: u32, best: f64| -> Option<f64> {
            let tri = self.shape.triangle(id);
            if let Some((n, reach)) = axis {
                let g = n.dot(tri.a).min(n.dot(tri.b)).min(n.dot(tri.c)) - reach;
                if beyond(g, best) {
                    return None;
                }
            }
            // The box's separating-axis bound and the cover's distance to the
            // triangle first (far cheaper than GJK on a curved core): the
            // box's first, which alone prunes most triangles (the cover's
            // spheres contain the box), then a point query per sphere. The
            // gap is the larger of the two either way, so the order changes
            // no answer, only the work.
            let mut gap = f64::NEG_INFINITY;
            if let Some(o) = &obb {
                gap = o.triangle_gap(&tri, self.normals[id as usize], best);
                if gap >= best {
                    return None;
                }
            }
            if let Some(cover) = &cover {
                use parry3d_f64::query::PointQuery;
                let mut c_gap = f64::MAX;
                for (c, r) in cover {
                    let q = tri.project_local_point(*c, false).point;
                    c_gap = c_gap.min((q - *c).length() - r);
                }
                gap = gap.max(c_gap);
            }
            if gap >= best {
                return None;
            }
            if rough {
                let v = gap.max(0.0);
                if rough_stop.is_some_and(|(margin, near)| !(v - margin > near)) {
                    found.set(true);
                }
                return Some(v);
            }
            // parry's distance (a ball's by projection; other cores by GJK,
            // here parry's loop stopped once a separating axis shows the
            // triangle beyond the best so far — by more than 1e-9 of it, so
            // that a near tie, where parry's value could still win by a few
            // ulps, runs to the end: the same answers, bit for bit, in
            // fewer iterations: Rowdy × rook −7.8 % instructions).
            let above = best * (1.0 + 1e-9);
            let pos12 = || rel.inv_mul(&Pose::IDENTITY);
            let d = match (cuboid, core_map) {
                // A box core's support map called directly (the same
                // function parry reaches through `dyn SupportMap`).
                (Some(c), _) => super::gjk::distance(&pos12(), c, &tri, above),
                (None, Some(core)) => super::gjk::distance(&pos12(), core, &tri, above),
                (None, None) => query::distance(&rel, shape, &Pose::IDENTITY, &tri)
                    .ok()
                    .map(|d| d.distance),
            };
            if mode == Query::Within && d.is_some_and(|d| d < max) {
                found.set(true);
            }
            d
        };
        let mode = match mode {
            Query::Rough if ball => Query::Exact,
            m => m,
        };
        self.best_first(pc, max, mode, seed, aabb_cost, leaf_cost)
    }

    /// The least leaf cost over the mesh's BVH below `max` (else `max`), the
    /// bound seeded with the piece's last closest triangle when exact (its
    /// distance now: `known_seed`, or computed); the closest triangle found
    /// becomes the piece's next hint. The least cost does not depend on the
    /// seed, only the work does.
    #[allow(clippy::too_many_arguments)]
    fn best_first(
        &self,
        pc: &Piece,
        max: f64,
        mode: Query,
        seed: Option<Seed>,
        aabb_cost: impl Fn(&parry3d_f64::partitioning::BvhNode, f64) -> f64,
        leaf_cost: impl Fn(u32, f64) -> Option<f64>,
    ) -> f64 {
        let exact = mode != Query::Rough;
        let key = pc as *const Piece as usize;
        let (seed, seed_d) = match (exact, seed) {
            (true, Some(s)) => (Some(s.id), s.d),
            _ => (None, f64::MAX),
        };
        if mode == Query::Within && seed_d < max {
            return seed_d;
        }
        let bound = if seed_d < max {
            seed_d * (1.0 + 1e-12) + 1e-15
        } else {
            max
        };
        match self.shape.bvh().find_best(bound, aabb_cost, leaf_cost) {
            Some((id, d)) => {
                if exact {
                    self.hints.borrow_mut().insert(key, id);
                }
                d.min(seed_d)
            }
            None => {
                if seed.is_some() && seed_d < max {
                    seed_d
                } else {
                    max
                }
            }
        }
    }

    /// Whether a piece without margin (world pose `p`) overlaps a triangle:
    /// parry's intersection test of the shape against the mesh (the same
    /// per-triangle test on the triangles whose boxes meet the shape's box),
    /// with the triangles and nodes that the shape's local box, oriented,
    /// separates by more than a hair skipped untested (a flat palm's box
    /// meets far more of the mesh than its slab does).
    fn solid_intersects(&self, pc: &Piece, p: &Pose) -> bool {
        use parry3d_f64::bounding_volume::BoundingVolume;
        let shape = pc.full.as_ref();
        // As parry poses the shape in the mesh frame.
        let rel = p.inv_mul(&self.pose).inverse();
        let aabb = shape.compute_aabb(&rel);
        let local = shape.compute_local_aabb();
        let obb = Obb::new(&rel, rel * local.center(), local.half_extents());
        let hair = 1e-9 * self.radius;
        let aabb_cost = |node: &parry3d_f64::partitioning::BvhNode, _best: f64| {
            if !node.aabb().intersects(&aabb) || obb.node_gap(node, hair) > hair {
                f64::MAX
            } else {
                0.0
            }
        };
        let leaf_cost = |id: u32, _best: f64| -> Option<f64> {
            let tri = self.shape.triangle(id);
            if obb.triangle_gap(&tri, self.normals[id as usize], hair) > hair {
                return None;
            }
            DefaultQueryDispatcher
                .intersection_test(&rel, &tri, shape)
                .ok()
                .filter(|r| r.intersecting)
                .map(|_| 0.0)
        };
        self.shape
            .bvh()
            .find_best(1.0, aabb_cost, leaf_cost)
            .is_some()
    }

    /// [`seed`](Self::seed) for a piece at world pose `p`.
    fn near_seed(&self, pc: &Piece, p: &Pose) -> Option<Seed> {
        self.seed(
            pc as *const Piece as usize,
            &self.pose.inv_mul(p),
            pc.shape.as_ref(),
            pc.core_map(),
        )
    }

    /// The last closest triangle of the piece keyed `key` and the core's
    /// distance to it at the piece's object-frame pose `rel`.
    fn seed(
        &self,
        key: usize,
        rel: &Pose,
        shape: &dyn parry3d_f64::shape::Shape,
        core_map: Option<&dyn parry3d_f64::shape::SupportMap>,
    ) -> Option<Seed> {
        let id = self.hints.borrow().get(&key).copied()?;
        let tri = self.shape.triangle(id);
        let pos12 = rel.inv_mul(&Pose::IDENTITY);
        // parry's value (`gjk::distance` is, for a support-mapped core — a
        // box through parry's own map, a hull through its direction cells,
        // which give parry's vertices) and its axis; a ball's by parry.
        let (d, axis) = match (shape.as_cuboid(), shape.as_ball(), core_map) {
            (Some(cub), _, _) => super::gjk::distance_and_axis(&pos12, cub, &tri),
            (None, None, Some(map)) => super::gjk::distance_and_axis(&pos12, map, &tri),
            _ => (
                query::distance(rel, shape, &Pose::IDENTITY, &tri)
                    .map(|d| d.distance)
                    .unwrap_or(f64::MAX),
                None,
            ),
        };
        Some(Seed {
            id,
            d,
            axis: axis.map(|n| rel.rotation * n),
        })
    }

    /// The outward normal (object frame) of piece `pc` at the object-frame point
    /// `p_obj` on its surface; `to_obj` maps the piece frame to the object frame.
    fn link_normal(&self, pc: &Piece, to_obj: &Pose, p_obj: Vector) -> Option<Vector> {
        let local = to_obj.inverse_transform_point(p_obj);
        let n_local = if pc.margin > 0.0 {
            let q = pc.shape.project_local_point(local, false).point;
            let d = local - q;
            (d.length() > 1e-9).then(|| d / d.length())?
        } else {
            let (proj, feature) = pc.shape.project_local_point_and_get_feature(local);
            pc.shape.feature_normal_at_point(0, feature, proj.point)?
        };
        Some(to_obj.rotation * n_local)
    }

    /// Whether the object is convex, so that distance and overlap queries
    /// run GJK against its solid ([`HullWalk`]) instead of its triangles.
    pub fn is_convex(&self) -> bool {
        self.convex.is_some()
    }

    fn lower_bound(&self, body: &ConvexBody, pose: &Pose) -> f64 {
        let c = body.world_center(pose);
        let d = (c - v3(self.center)).length();
        d - body.radius - self.radius
    }
}

impl Obstacle for Target {
    fn distance(&self, body: &ConvexBody, pose: &Pose, cutoff: f64) -> f64 {
        let lb = self.lower_bound(body, pose);
        if lb > cutoff {
            return lb;
        }
        let mut best = f64::INFINITY;
        if let Some(hull) = &self.convex {
            // A convex object: the exact distance to its solid, per piece —
            // up to the cutoff, or to the nearest piece found so far (a
            // farther piece's lower bound above both changes neither the
            // least distance nor what a caller comparing with the cutoff
            // decides).
            for pc in &body.pieces {
                Counters::bump(&self.counters.distance);
                let max = cutoff.min(best) + pc.margin;
                let d = self.solid_core_distance(hull, pc, &(pose * pc.pose), max, Gjk::Distance);
                best = best.min(d - pc.margin);
            }
            return best.max(0.0);
        }
        for pc in &body.pieces {
            Counters::bump(&self.counters.distance);
            let p = pose * pc.pose;
            // Cheap lower bound first: the distance from the piece's centre to the
            // surface less the piece's bounding radius (a point query is ~100× cheaper
            // than a shape query against the mesh).
            // Only a distance that passes the test is used, so the search
            // may stop at the first triangle that fails it (the seed, often).
            let far = |d: f64| d - pc.bound > cutoff.min(pc.bound);
            if let Some(d) = self.centre_distance(pc, p.translation, far) {
                best = best.min(d - pc.bound);
                continue;
            }
            let limit = (cutoff + pc.margin).max(pc.margin + 1e-12) + 1e-9;
            let near = 0.005 * self.radius;
            // The piece's last closest triangle already within `near`: the exact
            // distance is too, so the rough bound below would not be taken — skip it.
            if let Some(seed) = self.near_seed(pc, &p) {
                if seed.d - pc.margin <= near {
                    let d =
                        self.core_distance_seeded(pc, &p, limit, Query::Exact, Some(seed), None);
                    best = best.min(d - pc.margin);
                    continue;
                }
            }
            // A separating-axis lower bound is enough while the piece is not close;
            // exact GJK distances only near contact.
            let rough = self.core_distance_seeded(
                pc,
                &p,
                limit,
                Query::Rough,
                None,
                Some((pc.margin, near)),
            ) - pc.margin;
            if rough > near {
                best = best.min(rough);
                continue;
            }
            best = best.min(self.core_distance(pc, &p, limit, Query::Exact) - pc.margin);
        }
        best.max(0.0)
    }

    fn intersects(&self, body: &ConvexBody, pose: &Pose) -> bool {
        if self.lower_bound(body, pose) > 0.0 {
            return false;
        }
        if let Some(hull) = &self.convex {
            // A convex object's solid: a piece overlaps it (or lies inside)
            // when its core comes within its margin.
            return body.pieces.iter().any(|pc| {
                Counters::bump(&self.counters.intersection);
                let d =
                    self.solid_core_distance(hull, pc, &(pose * pc.pose), pc.margin, Gjk::Within);
                if pc.margin > 0.0 {
                    d < pc.margin
                } else {
                    d <= 0.0
                }
            });
        }
        for pc in &body.pieces {
            let p = pose * pc.pose;
            Counters::bump(&self.counters.intersection);
            let hit = if pc.margin > 0.0 {
                self.core_distance(pc, &p, pc.margin, Query::Within) < pc.margin
            } else {
                self.solid_intersects(pc, &p)
            };
            if hit {
                return true;
            }
            // Wholly inside: the piece's centre lies inside the closed mesh.
            if self.contains_centre(pc, p.translation) {
                return true;
            }
        }
        false
    }

    /// A body clear of the mesh's surface intersects the closed mesh only
    /// when it lies wholly inside: the inside test of [`intersects`](Obstacle::intersects)
    /// alone (a piece's centre inside the mesh).
    fn engulfs(&self, body: &ConvexBody, pose: &Pose) -> bool {
        if self.lower_bound(body, pose) > 0.0 {
            return false;
        }
        // A convex object's distance is to its solid (0 inside it): a body
        // found clear of it is outside.
        if self.convex.is_some() {
            return false;
        }
        body.pieces.iter().any(|pc| {
            Counters::bump(&self.counters.intersection);
            self.contains_centre(pc, (pose * pc.pose).translation)
        })
    }

    fn is_empty(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::SplitMix64;

    /// The exact core distance (seeded by the last closest triangle, pruned
    /// by its axis) is the least of parry's per-triangle distances (to
    /// rounding): box links (Rowdy, centimetres) and capsule links (robot16's
    /// MJCF, metres) wandering just outside the rook's surface, where many
    /// triangles are nearly as close, hints carried from step to step.
    #[test]
    fn exact_core_distance_is_the_least_of_parrys() {
        use parry3d_f64::math::Rotation;
        let cases = [
            ("hands/rowdy.ron", 1.0),
            ("hands/robot16/robot16.xml", 0.01),
        ];
        for (k, (hand, scale)) in cases.iter().enumerate() {
            let mesh = TriMesh::load(std::path::Path::new("objects/rook.stl"), *scale).unwrap();
            let target = Target::new(&mesh, &crate::model::kinematics::IDENTITY).unwrap();
            let hand = crate::model::hand::Hand::load(std::path::Path::new(hand), None).unwrap();
            let pieces: Vec<Piece> = hand.fingers[0]
                .links
                .iter()
                .flat_map(|g| ConvexBody::from_geometry(g).pieces)
                .collect();
            assert!(!pieces.is_empty());
            let mut rng = SplitMix64::new(11 + k as u64);
            let (mut axes, mut ties) = (0, 0);
            for walk in 0..60 {
                let pc = &pieces[walk % pieces.len()];
                // Start over a random triangle, a little outside, turned at random.
                let t = (rng.next_u64() % mesh.triangles.len() as u64) as usize;
                let tri = target.shape.triangle(t as u32);
                let n = tri.normal().unwrap_or(Vector::Z);
                let mut at = tri.center() + n * (pc.bound * rng.range(1.0, 1.3));
                let mut rot = Rotation::from_scaled_axis(Vector::new(
                    rng.range(-3.0, 3.0),
                    rng.range(-3.0, 3.0),
                    rng.range(-3.0, 3.0),
                ));
                target.clear_hints();
                for _ in 0..30 {
                    let p = Pose::from_parts(at, rot);
                    let rel = target.pose.inv_mul(&p);
                    let brute = (0..target.shape.indices().len() as u32)
                        .map(|i| {
                            query::distance(
                                &rel,
                                pc.shape.as_ref(),
                                &Pose::IDENTITY,
                                &target.shape.triangle(i),
                            )
                            .unwrap()
                            .distance
                        })
                        .fold(f64::INFINITY, f64::min);
                    let max = 10.0 * pc.bound;
                    axes += usize::from(
                        target
                            .seed(
                                pc as *const Piece as usize,
                                &rel,
                                pc.shape.as_ref(),
                                pc.core_map(),
                            )
                            .is_some_and(|s| s.axis.is_some()),
                    );
                    let ours = target.core_distance(pc, &p, max, Query::Exact);
                    if brute < max {
                        // parry's per-triangle values tie to the last ulps
                        // where several triangles are as near (the least of
                        // them, found by another route, may differ there).
                        assert!(
                            (ours - brute).abs() <= 1e-12 * (pc.bound + brute),
                            "walk {walk}: {ours} against {brute}"
                        );
                        ties += usize::from(brute < 0.05 * pc.bound);
                    } else {
                        assert!(
                            ours >= max,
                            "walk {walk}: {ours} below {max} (parry {brute})"
                        );
                    }
                    // Drift toward the surface and turn a little.
                    at -= n * (pc.bound * rng.range(0.0, 0.02));
                    at += Vector::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    ) * (0.01 * pc.bound);
                    rot = Rotation::from_scaled_axis(Vector::new(
                        rng.range(-0.02, 0.02),
                        rng.range(-0.02, 0.02),
                        rng.range(-0.02, 0.02),
                    )) * rot;
                }
            }
            assert!(
                axes > 1000 && ties > 50,
                "{hand:?}: {axes} seeds with an axis, {ties} near the surface"
            );
        }
    }
}
