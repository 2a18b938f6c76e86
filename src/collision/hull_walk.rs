//! A convex object's solid as a GJK support map that walks its hull's
//! vertex graph (hill climbing from a precomputed start) instead of scanning
//! every vertex, for distance and overlap queries of convex pieces against a
//! convex object (the thesis sphere, blocks, convex dataset meshes).
//!
//! Why by hand: parry's `ConvexPolyhedron` answers a support query by
//! scanning all its points (1,802 on the thesis sphere, every GJK iteration),
//! and its triangle-mesh queries visit the BVH per triangle; a support query
//! on a convex polytope's edge graph only climbs: a linear function's local
//! maximum over a convex polytope's vertices is the global one, so the walk
//! ends at a true support point, a few steps from a good start.
//!
//! Frames and units: the object's frame and length unit, as the mesh.

use crate::model::TriMesh;
use parry3d_f64::math::Vector;
use parry3d_f64::shape::SupportMap;

/// Vertices within this fraction of the object's bounding radius in front of
/// a triangle's plane still count as convex (an STL's `f32` coordinates
/// round a sphere's vertices by ≈ 6e-8 of its radius).
pub const CONVEX_TOLERANCE: f64 = 1e-6;

/// The convex hull of a convex mesh's vertices with its edge graph, walked
/// by [`SupportMap::local_support_point`].
pub struct HullWalk {
    /// Hull vertices (object frame).
    points: Vec<Vector>,
    /// `neighbours[start[i]..start[i + 1]]` are vertex `i`'s hull neighbours.
    start: Vec<u32>,
    neighbours: Vec<u32>,
    /// The support vertex of each cube-map cell's central direction
    /// ([`CELLS`]² cells on each of the 6 faces): a walk starts from the
    /// cell of its direction, so it is a few steps long whatever came
    /// before (and the answer depends on the direction alone).
    seeds: Vec<u32>,
}

/// Cube-map cells per face edge for the walks' starting vertices.
pub(super) const CELLS: usize = 12;

/// The cube-map cell of direction `d` (any length, not zero): the face of
/// its largest coordinate and its sign, then the other two coordinates'
/// ratios to it in `CELLS` bins each.
pub(super) fn cell(d: Vector) -> usize {
    let a = [d.x.abs(), d.y.abs(), d.z.abs()];
    let k = if a[0] >= a[1] && a[0] >= a[2] {
        0
    } else if a[1] >= a[2] {
        1
    } else {
        2
    };
    let m = a[k].max(f64::MIN_POSITIVE);
    let face = 2 * k + usize::from(d[k] < 0.0);
    let bin = |x: f64| (((x / m + 1.0) * 0.5 * CELLS as f64) as usize).min(CELLS - 1);
    (face * CELLS + bin(d[(k + 1) % 3])) * CELLS + bin(d[(k + 2) % 3])
}

/// The central direction of cube-map cell `c` (inverse of [`cell`]).
fn cell_direction(c: usize) -> Vector {
    let (face, rest) = (c / (CELLS * CELLS), c % (CELLS * CELLS));
    let (bu, bv) = (rest / CELLS, rest % CELLS);
    let centre = |b: usize| (b as f64 + 0.5) / CELLS as f64 * 2.0 - 1.0;
    let (k, sign) = (face / 2, if face % 2 == 0 { 1.0 } else { -1.0 });
    let mut d = Vector::ZERO;
    d[k] = sign;
    d[(k + 1) % 3] = centre(bu);
    d[(k + 2) % 3] = centre(bv);
    d
}

impl HullWalk {
    /// The walk over `mesh`'s hull when the mesh is convex: closed, and no
    /// vertex more than [`CONVEX_TOLERANCE`] × `radius` in front of any
    /// triangle's plane (outward normals) — then the mesh's solid and the
    /// hull of its vertices differ by at most that, the hull containing the
    /// solid. `None` for any other mesh (and for an open or flat one).
    pub fn of_convex(mesh: &TriMesh, radius: f64) -> Option<HullWalk> {
        if !mesh.is_closed() || mesh.vertices.len() < 4 {
            return None;
        }
        let v: Vec<Vector> = mesh
            .vertices
            .iter()
            .map(|p| Vector::new(p[0], p[1], p[2]))
            .collect();
        let tol = CONVEX_TOLERANCE * radius;
        // Each triangle's plane and outward unit normal (degenerate ones skipped).
        let planes: Vec<(Vector, Vector)> = mesh
            .triangles
            .iter()
            .filter_map(|t| {
                let (a, b, c) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
                let n = (b - a).cross(c - a);
                let l = n.length();
                (l > 0.0).then(|| (a, n / l))
            })
            .collect();
        // A quick rejection on a sample of the vertices (a non-convex mesh
        // usually fails here, before any hull is built) ...
        let stride = (v.len() / 64).max(1);
        for (a, n) in &planes {
            if v.iter().step_by(stride).any(|p| (*p - *a).dot(*n) > tol) {
                return None;
            }
        }
        // ... then every vertex, through the hull: the farthest vertex in
        // front of a plane is the hull's support point along its normal, which
        // the walk finds in a few steps (no scan of every vertex per triangle).
        let walk = Self::hull_of(&v)?;
        for (a, n) in &planes {
            if (walk.local_support_point(*n) - *a).dot(*n) > tol {
                return None;
            }
        }
        Some(walk)
    }

    /// The walk over the convex hull of points `v` (`None` when flat).
    fn hull_of(v: &[Vector]) -> Option<HullWalk> {
        let (points, tris) = parry3d_f64::transformation::try_convex_hull(v).ok()?;
        if points.len() < 4 {
            return None;
        }
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
        for t in &tris {
            for k in 0..3 {
                let (i, j) = (t[k], t[(k + 1) % 3]);
                if !adj[i as usize].contains(&j) {
                    adj[i as usize].push(j);
                }
                if !adj[j as usize].contains(&i) {
                    adj[j as usize].push(i);
                }
            }
        }
        let mut start = Vec::with_capacity(points.len() + 1);
        let mut neighbours = Vec::new();
        start.push(0);
        for a in &adj {
            neighbours.extend_from_slice(a);
            start.push(neighbours.len() as u32);
        }
        let mut walk = HullWalk {
            points,
            start,
            neighbours,
            seeds: Vec::new(),
        };
        walk.seeds = (0..6 * CELLS * CELLS)
            .map(|c| walk.scan_index(cell_direction(c)) as u32)
            .collect();
        Some(walk)
    }

    /// Number of hull vertices.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the hull has no vertices (never, once built).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The support vertex in direction `dir` by scanning every vertex (the
    /// reference the walk is tested against).
    pub fn scan_support(&self, dir: Vector) -> Vector {
        self.points[self.scan_index(dir)]
    }

    /// The index of [`scan_support`](Self::scan_support)'s vertex.
    fn scan_index(&self, dir: Vector) -> usize {
        let mut best = 0;
        for (i, p) in self.points.iter().enumerate() {
            if p.dot(dir) > self.points[best].dot(dir) {
                best = i;
            }
        }
        best
    }
}

impl SupportMap for HullWalk {
    fn local_support_point(&self, dir: Vector) -> Vector {
        if !(dir.x.is_finite() && dir.y.is_finite() && dir.z.is_finite())
            || dir.length_squared() == 0.0
        {
            return self.points[0];
        }
        let mut i = self.seeds[cell(dir)] as usize;
        let mut best = self.points[i].dot(dir);
        loop {
            let mut next = i;
            for &j in &self.neighbours[self.start[i] as usize..self.start[i + 1] as usize] {
                let d = self.points[j as usize].dot(dir);
                if d > best {
                    best = d;
                    next = j as usize;
                }
            }
            if next == i {
                break;
            }
            i = next;
        }
        self.points[i]
    }
}
