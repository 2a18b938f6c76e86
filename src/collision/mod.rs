//! Continuous collision detection of finger sweeps (thesis §4.5) and the
//! recursive CCD search (Alg. 4.3).
//!
//! * [`ConvexBody`] — a link's convex collision pieces as parry shapes, in the
//!   link frame; [`Target`] — the object, a BVH triangle mesh placed in the world
//!   (closed and outward-oriented, so inside-ness is decidable); [`Environment`]
//!   — obstacles (palm, placed fingers) as convex bodies in the world.
//! * [`sweep`] — the CCDTest: bodies rotated about one joint axis, a conservative
//!   advancement specialised to rotation, finished by bisection on intersection
//!   tests (see the function doc). parry's `cast_shapes_nonlinear` is not used:
//!   it missed or reported late contacts on ≈0.5 % of wide sweeps and is
//!   10–100× slower (`shared/guide/dependency-facts.md`).
//! * [`search`] — `findContactPoints` over every joint of a finger.
//!
//! Frames: world unless stated; contacts are reported in object coordinates
//! with INWARD normals (into the object), the convention of `mechanics`.

pub mod search;

use crate::model::kinematics::Mat4;
use crate::model::shape::{ConvexShape, LinkGeometry};
use crate::model::TriMesh;
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query::{self, DefaultQueryDispatcher, PersistentQueryDispatcher};
use parry3d_f64::shape::{SharedShape, TriMesh as PMesh, TriMeshFlags};
use std::cell::Cell;

/// A row-major 4×4 rigid transform as a parry pose.
pub fn pose_of(m: &Mat4) -> Pose {
    use parry3d_f64::glamx::{DMat3, DQuat, DVec3};
    let r = DMat3::from_cols(
        DVec3::new(m[0][0], m[1][0], m[2][0]),
        DVec3::new(m[0][1], m[1][1], m[2][1]),
        DVec3::new(m[0][2], m[1][2], m[2][2]),
    );
    Pose::from_parts(
        Vector::new(m[0][3], m[1][3], m[2][3]),
        DQuat::from_mat3(&r).normalize(),
    )
}

/// A parry pose as a row-major 4×4 transform.
pub fn mat_of(p: &Pose) -> Mat4 {
    let c = |v: Vector| [v.x, v.y, v.z];
    let x = c(p.rotation * Vector::X);
    let y = c(p.rotation * Vector::Y);
    let z = c(p.rotation * Vector::Z);
    let t = c(p.translation);
    [
        [x[0], y[0], z[0], t[0]],
        [x[1], y[1], z[1], t[1]],
        [x[2], y[2], z[2], t[2]],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn v3(a: [f64; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

fn a3(v: Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// One convex piece: a core shape dilated by `margin` (a rounded box is a cuboid
/// core with its border radius as margin, a capsule a segment with its radius).
/// Queries run on the polyhedral core and subtract the margin: parry's GJK on
/// round shapes against triangle meshes measured ≈100× slower than on the core.
#[derive(Clone)]
pub struct Piece {
    /// Pose in the body frame.
    pub pose: Pose,
    /// Core shape.
    pub shape: SharedShape,
    /// Dilation radius (0 for plain shapes).
    pub margin: f64,
    /// The whole (dilated) shape, for intersection tests.
    pub full: SharedShape,
    /// Radius of a sphere about the piece's origin containing it.
    pub bound: f64,
    /// Spheres `(centre, radius)` in the piece frame covering the core, for
    /// pruning BVH nodes in mesh distance queries (tighter than the rotated
    /// core's axis-aligned box, which is what parry prunes with).
    pub cover: Vec<([f64; 3], f64)>,
}

/// Spheres covering a shape's core: along the longest axis of a cuboid or a
/// segment, one bounding sphere otherwise.
fn sphere_cover(shape: &SharedShape) -> Vec<([f64; 3], f64)> {
    use parry3d_f64::shape::TypedShape;
    let along = |axis: usize, half_len: f64, cross: f64| -> Vec<([f64; 3], f64)> {
        let k = ((half_len / cross.max(1e-9)).ceil() as usize).clamp(1, 16);
        let step = half_len / k as f64;
        let rho = (step * step + cross * cross).sqrt();
        (0..k)
            .map(|i| {
                let mut c = [0.0; 3];
                c[axis] = -half_len + step * (2 * i + 1) as f64;
                (c, rho)
            })
            .collect()
    };
    match shape.as_typed_shape() {
        TypedShape::Cuboid(c) => {
            let h = [c.half_extents.x, c.half_extents.y, c.half_extents.z];
            let a = (0..3).max_by(|&i, &j| h[i].total_cmp(&h[j])).unwrap();
            let cross = (0..3)
                .filter(|&i| i != a)
                .map(|i| h[i] * h[i])
                .sum::<f64>()
                .sqrt();
            along(a, h[a], cross)
        }
        TypedShape::Segment(sg) => {
            let half = (sg.b - sg.a).length() / 2.0;
            // Segments are built along z, centred.
            along(2, half, half.max(1e-9) / 4.0)
        }
        TypedShape::Ball(b) => vec![([0.0; 3], b.radius)],
        _ => {
            let bb = shape.compute_local_aabb();
            let c = (bb.mins + bb.maxs) / 2.0;
            vec![([c.x, c.y, c.z], (bb.maxs - c).length())]
        }
    }
}

/// A link's convex collision pieces in the link frame, with a bounding sphere.
#[derive(Clone)]
pub struct ConvexBody {
    /// Pieces in the body frame.
    pub pieces: Vec<Piece>,
    /// Bounding-sphere centre (body frame).
    pub center: [f64; 3],
    /// Bounding-sphere radius.
    pub radius: f64,
}

impl std::fmt::Debug for ConvexBody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "ConvexBody({} pieces, r {})",
            self.pieces.len(),
            self.radius
        )
    }
}

impl ConvexBody {
    /// The collision view of a link's geometry (parry shapes; cylinders are turned
    /// from parry's y axis to our z axis).
    pub fn from_geometry(g: &LinkGeometry) -> Self {
        let mut pieces = Vec::new();
        for p in &g.collision {
            let pose = pose_of(&p.pose);
            let (shape, pose, margin) = match &p.shape {
                ConvexShape::Cuboid { half } => {
                    (SharedShape::cuboid(half[0], half[1], half[2]), pose, 0.0)
                }
                ConvexShape::RoundCuboid { half, radius } => (
                    SharedShape::cuboid(half[0], half[1], half[2]),
                    pose,
                    *radius,
                ),
                ConvexShape::Ball { radius } => (SharedShape::ball(*radius), pose, 0.0),
                ConvexShape::Capsule {
                    half_length,
                    radius,
                } => (
                    SharedShape::segment(
                        Vector::new(0.0, 0.0, -half_length),
                        Vector::new(0.0, 0.0, *half_length),
                    ),
                    pose,
                    *radius,
                ),
                ConvexShape::Cylinder {
                    half_length,
                    radius,
                } => (
                    SharedShape::cylinder(*half_length, *radius),
                    pose * Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2),
                    0.0,
                ),
                ConvexShape::Hull { points } => {
                    let pts: Vec<Vector> = points.iter().map(|p| v3(*p)).collect();
                    match SharedShape::convex_hull(&pts) {
                        Some(s) => (s, pose, 0.0),
                        None => continue,
                    }
                }
            };
            let full = if margin > 0.0 {
                match &p.shape {
                    ConvexShape::RoundCuboid { half, radius } => {
                        SharedShape::round_cuboid(half[0], half[1], half[2], *radius)
                    }
                    ConvexShape::Capsule {
                        half_length,
                        radius,
                    } => SharedShape::capsule_z(*half_length, *radius),
                    _ => shape.clone(),
                }
            } else {
                shape.clone()
            };
            let bb = shape.compute_local_aabb();
            let bound = bb.mins.length().max(bb.maxs.length()) + margin;
            let cover = sphere_cover(&shape);
            pieces.push(Piece {
                pose,
                shape,
                margin,
                full,
                bound,
                cover,
            });
        }
        // Bounding sphere: centre of the pieces' AABB union, radius to its corners.
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in &pieces {
            let bb = p.shape.compute_aabb(&p.pose);
            for k in 0..3 {
                lo[k] = lo[k].min(bb.mins[k] - p.margin);
                hi[k] = hi[k].max(bb.maxs[k] + p.margin);
            }
        }
        let (center, radius) = if pieces.is_empty() {
            ([0.0; 3], 0.0)
        } else {
            let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
            let r = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2))
                .sqrt()
                / 2.0;
            (c, r)
        };
        ConvexBody {
            pieces,
            center,
            radius,
        }
    }

    /// Whether the body has no collision pieces.
    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty()
    }

    fn world_center(&self, pose: &Pose) -> Vector {
        pose * v3(self.center)
    }
}

/// Counters of geometric queries (interior mutability so shared references can count).
#[derive(Debug, Default)]
pub struct Counters {
    /// Distance queries.
    pub distance: Cell<u64>,
    /// Intersection (and inside) tests.
    pub intersection: Cell<u64>,
    /// Contact-manifold queries.
    pub manifold: Cell<u64>,
}

impl Counters {
    fn bump(c: &Cell<u64>) {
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
    /// Whether there is nothing to hit.
    fn is_empty(&self) -> bool;
}

/// The object: a closed, outward-oriented triangle mesh with a BVH, placed in the world.
pub struct Target {
    /// parry mesh (object frame), with pseudo-normals for inside tests.
    pub shape: PMesh,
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
}

impl Target {
    /// Builds the target from a mesh (object frame) and its world pose.
    pub fn new(mesh: &TriMesh, pose: &Mat4) -> Result<Self, String> {
        let verts: Vec<Vector> = mesh.vertices.iter().map(|v| v3(*v)).collect();
        let shape = PMesh::with_flags(verts, mesh.triangles.clone(), TriMeshFlags::ORIENTED)
            .map_err(|e| format!("cannot build the object's collision mesh: {e:?}"))?;
        let (lo, hi) = mesh.bbox();
        let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
        let radius = mesh
            .vertices
            .iter()
            .map(|v| ((v[0] - c[0]).powi(2) + (v[1] - c[1]).powi(2) + (v[2] - c[2]).powi(2)).sqrt())
            .fold(0.0, f64::max);
        let pose = pose_of(pose);
        Ok(Target {
            shape,
            center: a3(pose * v3(c)),
            pose,
            radius,
            counters: Counters::default(),
            hints: Default::default(),
        })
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
            if DefaultQueryDispatcher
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
                        pc.full.contains_local_point(
                            to_obj.inverse_transform_point(c.local_p2 - n * delta),
                        )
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

    /// Distance from the core of piece `pc` (world pose `p`) to the mesh, exact
    /// when below `max` (otherwise some value ≥ `max`): best-first over the BVH,
    /// nodes pruned by the piece's sphere cover.
    fn core_distance(&self, pc: &Piece, p: &Pose, max: f64, exact: bool) -> f64 {
        use parry3d_f64::shape::TypedShape;
        let rel = self.pose.inv_mul(p);
        let shape = pc.shape.as_ref();
        // An oriented box core gets separating-axis lower bounds (node boxes and
        // triangles against the box's and the world's axes); other cores the
        // sphere cover.
        if let TypedShape::Cuboid(cub) = pc.shape.as_typed_shape() {
            let c = rel.translation;
            let u = [
                rel.rotation * Vector::X,
                rel.rotation * Vector::Y,
                rel.rotation * Vector::Z,
            ];
            let h = [cub.half_extents.x, cub.half_extents.y, cub.half_extents.z];
            // OBB radius projected on each world axis.
            let rw = [0, 1, 2].map(|k| (0..3).map(|i| h[i] * u[i][k].abs()).sum::<f64>());
            let aabb_cost = |node: &parry3d_f64::partitioning::BvhNode, _best: f64| {
                let (lo, hi) = (node.mins(), node.maxs());
                let m = (lo + hi) * 0.5;
                let e = (hi - lo) * 0.5;
                let d = c - m;
                let mut gap = f64::NEG_INFINITY;
                for k in 0..3 {
                    gap = gap.max(d[k].abs() - e[k] - rw[k]);
                }
                for i in 0..3 {
                    let re = e.x * u[i].x.abs() + e.y * u[i].y.abs() + e.z * u[i].z.abs();
                    gap = gap.max(d.dot(u[i]).abs() - h[i] - re);
                }
                gap.max(0.0)
            };
            let leaf_cost = |id: u32, best: f64| -> Option<f64> {
                let tri = self.shape.triangle(id);
                // Triangle normal and the box axes first.
                let mut gap = f64::NEG_INFINITY;
                if let Some(n) = tri.normal() {
                    let r = (0..3).map(|i| h[i] * n.dot(u[i]).abs()).sum::<f64>();
                    gap = gap.max((c - tri.a).dot(n).abs() - r);
                }
                for i in 0..3 {
                    let (pa, pb, pcv) = (tri.a.dot(u[i]), tri.b.dot(u[i]), tri.c.dot(u[i]));
                    let (tlo, thi) = (pa.min(pb).min(pcv), pa.max(pb).max(pcv));
                    let cc = c.dot(u[i]);
                    gap = gap.max((tlo - (cc + h[i])).max((cc - h[i]) - thi));
                }
                if gap >= best {
                    return None;
                }
                if !exact {
                    return Some(gap.max(0.0));
                }
                query::distance(&rel, shape, &Pose::IDENTITY, &tri)
                    .ok()
                    .map(|d| d.distance)
            };
            // Seed the bound with the last closest triangle of this piece.
            let key = pc as *const Piece as usize;
            let hint = if exact {
                self.hints.borrow().get(&key).copied()
            } else {
                None
            };
            let (seed, seed_d) = match hint {
                Some(id) => {
                    let d = query::distance(&rel, shape, &Pose::IDENTITY, &self.shape.triangle(id))
                        .map(|d| d.distance)
                        .unwrap_or(f64::MAX);
                    (Some(id), d)
                }
                None => (None, f64::MAX),
            };
            let bound = if seed_d < max {
                seed_d * (1.0 + 1e-12) + 1e-15
            } else {
                max
            };
            return match self.shape.bvh().find_best(bound, aabb_cost, leaf_cost) {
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
            };
        }
        let cover: Vec<(Vector, f64)> = pc.cover.iter().map(|(c, r)| (rel * v3(*c), *r)).collect();
        let aabb_cost = |node: &parry3d_f64::partitioning::BvhNode, _best: f64| {
            let (lo, hi) = (node.mins(), node.maxs());
            let mut best = f64::MAX;
            for (c, r) in &cover {
                let d = (c.max(lo).min(hi) - *c).length() - r;
                best = best.min(d);
            }
            best.max(0.0)
        };
        let leaf_cost = |id: u32, _best: f64| -> Option<f64> {
            let tri = self.shape.triangle(id);
            query::distance(&rel, shape, &Pose::IDENTITY, &tri)
                .ok()
                .map(|d| d.distance)
        };
        match self.shape.bvh().find_best(max, aabb_cost, leaf_cost) {
            Some((_, d)) => d,
            None => max,
        }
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
        for pc in &body.pieces {
            Counters::bump(&self.counters.distance);
            let p = pose * pc.pose;
            // Cheap lower bound first: the distance from the piece's centre to the
            // surface less the piece's bounding radius (a point query is ~100× cheaper
            // than a shape query against the mesh).
            use parry3d_f64::query::PointQuery;
            let proj = self.shape.project_point(&self.pose, p.translation, false);
            let lb = (proj.point - p.translation).length() - pc.bound;
            if lb > cutoff.min(pc.bound) {
                best = best.min(lb);
                continue;
            }
            let limit = (cutoff + pc.margin).max(pc.margin + 1e-12) + 1e-9;
            // A separating-axis lower bound is enough while the piece is not close;
            // exact GJK distances only near contact.
            let rough = self.core_distance(pc, &p, limit, false) - pc.margin;
            if rough > 0.005 * self.radius {
                best = best.min(rough);
                continue;
            }
            best = best.min(self.core_distance(pc, &p, limit, true) - pc.margin);
        }
        best.max(0.0)
    }

    fn intersects(&self, body: &ConvexBody, pose: &Pose) -> bool {
        if self.lower_bound(body, pose) > 0.0 {
            return false;
        }
        for pc in &body.pieces {
            let p = pose * pc.pose;
            Counters::bump(&self.counters.intersection);
            let hit = if pc.margin > 0.0 {
                self.core_distance(pc, &p, pc.margin, true) < pc.margin
            } else {
                query::intersection_test(&p, pc.full.as_ref(), &self.pose, &self.shape)
                    .map(|r| r.intersecting)
                    .unwrap_or(false)
            };
            if hit {
                return true;
            }
            // Wholly inside: the piece's centre lies inside the closed mesh.
            use parry3d_f64::query::PointQuery;
            if self.shape.contains_point(&self.pose, p.translation) {
                return true;
            }
        }
        false
    }

    fn is_empty(&self) -> bool {
        false
    }
}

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
        let mut best = f64::INFINITY;
        let c = body.world_center(pose);
        for (ep, eb) in &self.bodies {
            let lb = (c - eb.world_center(ep)).length() - body.radius - eb.radius;
            if lb > cutoff {
                best = best.min(lb);
                continue;
            }
            for a in &body.pieces {
                for b in &eb.pieces {
                    Counters::bump(&self.counters.distance);
                    if let Ok(d) = query::distance(
                        &(pose * a.pose),
                        a.shape.as_ref(),
                        &(ep * b.pose),
                        b.shape.as_ref(),
                    ) {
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
                    Counters::bump(&self.counters.intersection);
                    let (pa, pb) = (pose * a.pose, ep * b.pose);
                    let hit = if a.margin + b.margin > 0.0 {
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

    fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }
}

/// Most corners kept of one flat contact patch.
pub const MAX_PATCH_CORNERS: usize = 8;

/// Merges flat patches: contacts sharing one normal (within 1e-6) are replaced by
/// the corners of their convex hull in the contact plane (interior points of a
/// flat patch add no wrench outside the hull of the corners' wrenches), at most
/// [`MAX_PATCH_CORNERS`] of them.
fn reduce_patches(cs: Vec<([f64; 3], [f64; 3])>) -> Vec<([f64; 3], [f64; 3])> {
    let mut out: Vec<([f64; 3], [f64; 3])> = Vec::new();
    let mut used = vec![false; cs.len()];
    for i in 0..cs.len() {
        if used[i] {
            continue;
        }
        let n = cs[i].1;
        let group: Vec<usize> = (i..cs.len())
            .filter(|&j| !used[j] && (0..3).all(|k| (cs[j].1[k] - n[k]).abs() < 1e-6))
            .collect();
        for &j in &group {
            used[j] = true;
        }
        if group.len() <= 3 {
            out.extend(group.iter().map(|&j| cs[j]));
            continue;
        }
        // Plane basis.
        let a = if n[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let u = normalize(cross(n, a));
        let v = cross(n, u);
        let mut pts: Vec<(f64, f64, usize)> = group
            .iter()
            .map(|&j| {
                let p = cs[j].0;
                (dot(p, u), dot(p, v), j)
            })
            .collect();
        pts.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        // Andrew's monotone chain.
        let turn = |o: &(f64, f64, usize), a: &(f64, f64, usize), b: &(f64, f64, usize)| {
            (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
        };
        let mut hull: Vec<(f64, f64, usize)> = Vec::new();
        for p in pts.iter().chain(pts.iter().rev().skip(1)) {
            while hull.len() >= 2 && turn(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 1e-12
            {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
        // At most MAX_PATCH_CORNERS corners, evenly spaced along the hull (an inner
        // approximation of a round patch: ε is then a lower bound).
        if hull.len() > MAX_PATCH_CORNERS {
            let n = hull.len();
            hull = (0..MAX_PATCH_CORNERS)
                .map(|k| hull[k * n / MAX_PATCH_CORNERS])
                .collect();
        }
        let mut idx: Vec<usize> = hull.iter().map(|h| h.2).collect();
        idx.sort_unstable();
        idx.dedup();
        out.extend(idx.iter().map(|&j| cs[j]));
    }
    out
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    a.map(|x| x / l)
}

/// The three outcomes of a CCD test (thesis §4.5.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepFlag {
    /// Some body overlaps (or lies inside) the obstacle at the start.
    InterferenceAtStart,
    /// No contact over the whole sweep.
    CollisionFree,
    /// First contact at `t`.
    TocFound,
}

/// Result of a sweep: the flag and the time of contact `t ∈ [0, 1]` (1 when free).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepResult {
    /// Outcome.
    pub flag: SweepFlag,
    /// Time of contact (fraction of the sweep); the last separated time found.
    pub t: f64,
    /// Conservative-advancement iterations.
    pub iterations: u32,
}

/// Sweep tolerances.
#[derive(Debug, Clone, Copy)]
pub struct SweepOptions {
    /// Smallest advancement step (fraction of the sweep); below it the sweep steps
    /// by this much and tests intersection, then bisects.
    pub min_step: f64,
    /// Bisection precision in `t` (1e-6: the tests ask for agreement to 1e-5).
    pub t_tol: f64,
    /// Distance at which the bodies count as touching (length units).
    pub touch: f64,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            min_step: 2.5e-4,
            t_tol: 1e-6,
            touch: 1e-7,
        }
    }
}

/// A one-joint motion: a rotation about a world axis through `point` along unit
/// `axis` (revolute), or a translation along `axis` (prismatic, `slide`).
#[derive(Debug, Clone, Copy)]
pub struct Hinge {
    /// A point on the axis (world).
    pub point: [f64; 3],
    /// Unit axis direction (world).
    pub axis: [f64; 3],
    /// Translation along the axis instead of rotation about it.
    pub slide: bool,
}

impl Hinge {
    /// The rigid motion for joint displacement `amount` (radians, or length when sliding).
    pub fn motion(&self, amount: f64) -> Pose {
        if self.slide {
            return Pose::from_translation(v3(self.axis) * amount);
        }
        let c = v3(self.point);
        let r = Rotation::from_axis_angle(v3(self.axis), amount);
        Pose::from_translation(c) * Pose::from_rotation(r) * Pose::from_translation(-c)
    }

    /// Largest speed of any point of a body (bounding sphere) at `pose` per unit
    /// displacement: its greatest distance from the axis (1 when sliding).
    fn reach(&self, body: &ConvexBody, pose: &Pose) -> f64 {
        if self.slide {
            return 1.0;
        }
        let c = body.world_center(pose) - v3(self.point);
        let a = v3(self.axis);
        (c - a * c.dot(a)).length() + body.radius
    }
}

/// CCDTest (thesis §4.5.1): `bodies` (each at its world pose at the start)
/// rotate together by `angle` radians about `hinge`; the first contact with `obstacle`.
///
/// Conservative advancement specialised to rotation: a point at distance `r`
/// from the axis moves at most `r·|angle|` per unit `t`, so with the current
/// distance `d_i` of body `i` the step `min_i d_i / (r_i·|angle|)` cannot pass
/// through a contact. When that step falls below `min_step` the sweep steps by
/// `min_step` and tests intersection; the first intersecting step is bisected to
/// `t_tol`. A contact missed this way would have to enter and leave within one
/// `min_step` (a graze shallower than `r·|angle|·min_step`).
pub fn sweep(
    bodies: &[(&ConvexBody, Pose)],
    hinge: &Hinge,
    angle: f64,
    obstacle: &dyn Obstacle,
    opts: &SweepOptions,
) -> SweepResult {
    let bodies: Vec<&(&ConvexBody, Pose)> = bodies.iter().filter(|(b, _)| !b.is_empty()).collect();
    if obstacle.is_empty() || bodies.is_empty() {
        return SweepResult {
            flag: SweepFlag::CollisionFree,
            t: 1.0,
            iterations: 0,
        };
    }
    let at = |t: f64| -> Vec<Pose> {
        let m = hinge.motion(angle * t);
        bodies.iter().map(|(_, p)| m * p).collect()
    };
    let hit = |poses: &[Pose]| {
        bodies
            .iter()
            .zip(poses)
            .any(|((b, _), p)| obstacle.intersects(b, p))
    };
    if hit(&at(0.0)) {
        return SweepResult {
            flag: SweepFlag::InterferenceAtStart,
            t: 0.0,
            iterations: 0,
        };
    }
    let rates: Vec<f64> = bodies
        .iter()
        .map(|(b, p)| hinge.reach(b, p) * angle.abs())
        .collect();
    let mut t = 0.0;
    let mut it = 0;
    loop {
        it += 1;
        let poses = at(t);
        // Step each body could take safely; a far body's bound is cut off at the remaining sweep.
        let mut step = f64::INFINITY;
        let mut touching = false;
        for (((b, _), p), r) in bodies.iter().zip(&poses).zip(&rates) {
            let cutoff = r * (1.0 - t);
            let d = obstacle.distance(b, p, cutoff);
            if d <= opts.touch {
                touching = true;
            }
            if *r > 0.0 {
                step = step.min(d / r);
            }
        }
        if touching {
            return SweepResult {
                flag: SweepFlag::TocFound,
                t,
                iterations: it,
            };
        }
        if t + step >= 1.0 {
            return SweepResult {
                flag: SweepFlag::CollisionFree,
                t: 1.0,
                iterations: it,
            };
        }
        if step >= opts.min_step {
            t += step;
            continue;
        }
        let next = (t + opts.min_step).min(1.0);
        if hit(&at(next)) {
            let (mut lo, mut hi) = (t, next);
            while hi - lo > opts.t_tol {
                let mid = 0.5 * (lo + hi);
                if hit(&at(mid)) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return SweepResult {
                flag: SweepFlag::TocFound,
                t: lo,
                iterations: it,
            };
        }
        if next >= 1.0 {
            return SweepResult {
                flag: SweepFlag::CollisionFree,
                t: 1.0,
                iterations: it,
            };
        }
        t = next;
        if it > 100_000 {
            return SweepResult {
                flag: SweepFlag::CollisionFree,
                t: 1.0,
                iterations: it,
            };
        }
    }
}
