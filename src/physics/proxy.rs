//! The object's physics proxy: convex collision geometry that stands in for
//! a triangle mesh within a reported deviation, because rapier's contacts
//! between a triangle mesh and a link run one GJK per nearby triangle
//! (measured: 65–75 % of a validation's time on the 3,600-triangle sphere)
//! while a ball or a few convex pieces cost one query per pair.
//!
//! Kinds, tried in order ([`Proxy::of`]):
//! - **ball**: a convex mesh whose surface lies in a thin shell about its
//!   bounding-box centre (`R_max` the farthest vertex, `R_min` the nearest
//!   surface point); the ball of radius `(R_max + R_min) / 2` is within
//!   `(R_max − R_min) / 2` of the solid everywhere (the solid contains the
//!   inner ball and lies in the outer one).
//! - **hull**: a convex mesh's hull simplified by farthest-point insertion
//!   (vertices of the mesh, added until every mesh vertex lies within the
//!   bound of the simplified hull `H`). `H` lies inside the solid, and since
//!   the distance to a convex set is a convex function, the largest vertex
//!   distance is the Hausdorff distance between `H` and the solid — exact.
//! - **mesh**: any other mesh (non-convex, open) simplified by
//!   meshoptimizer's edge collapses (a subset of its vertices), the target
//!   error halved until the deviation — measured both ways on samples:
//!   every original vertex's distance to the simplified surface, every
//!   simplified triangle's edge midpoints and centroid to the original — is
//!   within the bound: a sampled value, not a proof. (parry's V-HACD convex
//!   decomposition was tried first and dropped: on the rook and the rabbit
//!   its pieces bridge the crenellations and the ears by 5–8 % of the
//!   object's size at every resolution and concavity tried.)
//! - **exact**: the triangle mesh itself (the `--exact` switch, a mesh that
//!   cannot be simplified within the bound).
//!
//! Lengths in the mesh's units (scene units); the bound is given
//! ([`Proxy::within`]) or `tolerance` × the object's size (the largest side
//! of its axis-aligned bounding box, [`Proxy::of`]); the validation holds it
//! within the squeeze too ([`crate::validate::Protocol::proxy_bound`]).
//! Mass properties are not the proxy's: the object keeps its convex hull's
//! (see [`World::add_trimesh`](super::World::add_trimesh)), whatever stands
//! in for its surface.

use crate::model::kinematics::{translation, IDENTITY};
use crate::model::shape::{ConvexPiece, ConvexShape};
use crate::model::TriMesh;
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMeshFlags;
use serde::Serialize;

/// What stands in for the object's surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ProxyKind {
    /// The triangle mesh itself.
    Exact,
    /// One ball.
    Ball,
    /// One simplified convex hull.
    Hull,
    /// A simplified triangle mesh (non-convex objects).
    Mesh,
}

/// A physics proxy of a mesh (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Proxy {
    /// Its kind.
    pub kind: ProxyKind,
    /// The convex pieces in the mesh's frame (empty for [`ProxyKind::Exact`]).
    #[serde(skip)]
    pub pieces: Vec<ConvexPiece>,
    /// Number of pieces.
    pub piece_count: usize,
    /// Vertices over all pieces or of the simplified mesh (0 for a ball and
    /// for the exact mesh).
    pub vertices: usize,
    /// Triangles of the simplified mesh (0 otherwise).
    pub triangles: usize,
    /// The simplified mesh ([`ProxyKind::Mesh`]).
    #[serde(skip)]
    pub mesh: Option<TriMesh>,
    /// Largest distance between the proxy's surface and the mesh's, in the
    /// mesh's units (0 for the exact mesh): exact for a ball and a hull,
    /// sampled for pieces.
    pub deviation: f64,
    /// The bound it had to meet (tolerance × size), the mesh's units.
    pub bound: f64,
    /// The object's size (largest bounding-box side), the mesh's units.
    pub size: f64,
    /// Why the exact mesh is used, when it is.
    pub reason: Option<String>,
}

fn v(p: [f64; 3]) -> Vector {
    Vector::new(p[0], p[1], p[2])
}

impl Proxy {
    /// The exact mesh, for `reason`.
    pub fn exact(mesh: &TriMesh, tolerance: f64, reason: &str) -> Proxy {
        let size = size_of(mesh);
        Proxy::exact_within(mesh, tolerance * size, reason)
    }

    /// The exact mesh, for `reason`, with `bound` (the mesh's units) as the
    /// bound a proxy would have had to meet.
    pub fn exact_within(mesh: &TriMesh, bound: f64, reason: &str) -> Proxy {
        let size = size_of(mesh);
        Proxy {
            kind: ProxyKind::Exact,
            pieces: Vec::new(),
            piece_count: 0,
            vertices: 0,
            triangles: 0,
            mesh: None,
            deviation: 0.0,
            bound,
            size,
            reason: Some(reason.to_string()),
        }
    }

    /// The proxy of `mesh` within `tolerance` × its size (see the module
    /// documentation for the kinds and how each deviation is known).
    pub fn of(mesh: &TriMesh, tolerance: f64) -> Proxy {
        Proxy::within(mesh, tolerance * size_of(mesh))
    }

    /// The proxy of `mesh` within `bound` (the mesh's units; see the module
    /// documentation for the kinds and how each deviation is known).
    pub fn within(mesh: &TriMesh, bound: f64) -> Proxy {
        let size = size_of(mesh);
        if mesh.vertices.len() < 4 || !(bound > 0.0) {
            return Proxy::exact_within(mesh, bound, "too few vertices or no size");
        }
        let Some(surface) = parry_mesh(mesh) else {
            return Proxy::exact_within(mesh, bound, "parry refused the mesh");
        };
        let done = |kind, pieces: Vec<ConvexPiece>, deviation| {
            let vertices = pieces
                .iter()
                .map(|p| match &p.shape {
                    ConvexShape::Hull { points } => points.len(),
                    _ => 0,
                })
                .sum();
            Proxy {
                kind,
                piece_count: pieces.len(),
                pieces,
                vertices,
                triangles: 0,
                mesh: None,
                deviation,
                bound,
                size,
                reason: None,
            }
        };
        if mesh.is_closed() && mesh.is_convex() {
            let (lo, hi) = mesh.bbox();
            let c = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
            let r_max = mesh
                .vertices
                .iter()
                .map(|p| crate::geom::norm(crate::geom::sub(*p, c)))
                .fold(0.0, f64::max);
            let r_min = surface
                .project_local_point(v(c), false)
                .point
                .distance(v(c));
            if r_max - r_min <= 2.0 * bound {
                let piece = ConvexPiece {
                    shape: ConvexShape::Ball {
                        radius: 0.5 * (r_max + r_min),
                    },
                    pose: translation(c[0], c[1], c[2]),
                };
                return done(ProxyKind::Ball, vec![piece], 0.5 * (r_max - r_min));
            }
            if let Some((points, dev)) = crate::model::shape::simplified_hull(&mesh.vertices, bound)
            {
                let piece = ConvexPiece {
                    shape: ConvexShape::Hull { points },
                    pose: IDENTITY,
                };
                return done(ProxyKind::Hull, vec![piece], dev);
            }
            return Proxy::exact_within(mesh, bound, "the hull could not be simplified");
        }
        let mut target = bound;
        let mut last = f64::INFINITY;
        for _ in 0..4 {
            let Some(simple) = simplified_mesh(mesh, target) else {
                break;
            };
            let dev = surface_deviation(mesh, &surface, &simple);
            if dev <= bound {
                return Proxy {
                    kind: ProxyKind::Mesh,
                    pieces: Vec::new(),
                    piece_count: 1,
                    vertices: simple.vertices.len(),
                    triangles: simple.triangles.len(),
                    mesh: Some(simple),
                    deviation: dev,
                    bound,
                    size,
                    reason: None,
                };
            }
            last = dev;
            target *= 0.5;
        }
        Proxy::exact_within(
            mesh,
            bound,
            &format!("the simplified mesh deviates {last:.4} (> bound {bound:.4}) from the mesh"),
        )
    }
}

/// The largest side of the mesh's bounding box.
pub fn size_of(mesh: &TriMesh) -> f64 {
    let (lo, hi) = mesh.bbox();
    (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max)
}

fn parry_mesh(mesh: &TriMesh) -> Option<parry3d_f64::shape::TriMesh> {
    parry3d_f64::shape::TriMesh::with_flags(
        mesh.vertices.iter().map(|p| v(*p)).collect(),
        mesh.triangles.clone(),
        TriMeshFlags::FIX_INTERNAL_EDGES | TriMeshFlags::ORIENTED,
    )
    .ok()
}

/// The mesh simplified by meshoptimizer's edge collapses (every vertex of
/// the result is a vertex of `mesh`) to about `error` (absolute, the mesh's
/// units); `None` when it cannot be simplified.
fn simplified_mesh(mesh: &TriMesh, error: f64) -> Option<TriMesh> {
    let idx: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let pos: Vec<[f32; 3]> = mesh.vertices.iter().map(|p| p.map(|x| x as f32)).collect();
    let out = meshopt::simplify_decoder(
        &idx,
        &pos,
        0,
        error as f32,
        meshopt::SimplifyOptions::ErrorAbsolute | meshopt::SimplifyOptions::LockBorder,
        None,
    );
    if out.is_empty() || out.len() >= idx.len() {
        return None;
    }
    // Keep only the vertices used, in first-use order.
    let mut map = vec![u32::MAX; mesh.vertices.len()];
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for t in out.chunks(3) {
        let mut tri = [0u32; 3];
        for k in 0..3 {
            let i = t[k] as usize;
            if map[i] == u32::MAX {
                map[i] = vertices.len() as u32;
                vertices.push(mesh.vertices[i]);
            }
            tri[k] = map[i];
        }
        triangles.push(tri);
    }
    Some(TriMesh {
        vertices,
        triangles,
    })
}

/// The sampled two-way deviation between two surfaces: every vertex of
/// each to the other surface, and the edge midpoints and centroids of the
/// simplified mesh's triangles to the original (the simplified mesh's
/// vertices are the original's).
fn surface_deviation(
    mesh: &TriMesh,
    surface: &parry3d_f64::shape::TriMesh,
    simple: &TriMesh,
) -> f64 {
    let Some(s2) = parry_mesh(simple) else {
        return f64::INFINITY;
    };
    let mut dev: f64 = 0.0;
    for p in &mesh.vertices {
        dev = dev.max(s2.distance_to_local_point(v(*p), false));
    }
    for t in &simple.triangles {
        let [a, b, c] = t.map(|i| v(simple.vertices[i as usize]));
        for q in [
            (a + b) * 0.5,
            (b + c) * 0.5,
            (c + a) * 0.5,
            (a + b + c) / 3.0,
        ] {
            dev = dev.max(surface.distance_to_local_point(q, false));
        }
    }
    dev
}
