//! Link geometry: one description ([`Piece`]s of [`Shape`]s, as written in hand
//! files) and its two derived views — convex collision pieces ([`ConvexPiece`],
//! for CCD and physics) and a closed triangle mesh for rendering.
//!
//! Frames: a piece's `pose` places the shape in its link's frame (for a DH row,
//! the frame *at the end* of the row, so a link of length `a` lies along
//! `−x` from `(−a, 0, 0)` to the origin). Units are the hand's.

use crate::model::kinematics::{pose_xyz_rpy, Mat4};
use crate::model::mesh::{MeshError, TriMesh};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A position and roll–pitch–yaw orientation (`Rot_z(yaw)·Rot_y(pitch)·Rot_x(roll)`),
/// radians. Written `(xyz: (x, y, z), rpy: (r, p, y))`; both default to zero.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Translation.
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (radians).
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub rpy: [f64; 3],
}

impl Pose {
    /// The pose as a 4×4 homogeneous matrix.
    pub fn matrix(&self) -> Mat4 {
        pose_xyz_rpy(self.xyz, self.rpy)
    }

    /// Roll–pitch–yaw of a rotation matrix (the inverse of [`Pose::matrix`]).
    pub fn from_matrix(m: &Mat4) -> Self {
        let pitch = (-m[2][0]).clamp(-1.0, 1.0).asin();
        let (roll, yaw) = if m[2][0].abs() < 1.0 - 1e-12 {
            (m[2][1].atan2(m[2][2]), m[1][0].atan2(m[0][0]))
        } else {
            // Gimbal lock: put everything into yaw.
            (0.0, (-m[0][1]).atan2(m[1][1]))
        };
        let clean = |x: f64| if x.abs() < 1e-12 { 0.0 } else { x };
        Pose {
            xyz: [clean(m[0][3]), clean(m[1][3]), clean(m[2][3])],
            rpy: [clean(roll), clean(pitch), clean(yaw)],
        }
    }

    fn is_identity(&self) -> bool {
        *self == Pose::default()
    }
}

fn is_zero3(v: &[f64; 3]) -> bool {
    *v == [0.0; 3]
}

fn default_segments() -> u32 {
    16
}

/// A shape as written in a hand file (all sizes are full lengths, not halves).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    /// A box of `size` centred at the origin.
    Box {
        /// Edge lengths along x, y, z.
        size: [f64; 3],
    },
    /// A box of outer `size` whose edges and corners are rounded with `radius`;
    /// `segments` per quarter-round in the render mesh. Convex.
    RoundedBox {
        /// Outer edge lengths along x, y, z.
        size: [f64; 3],
        /// Rounding radius (less than half the smallest edge).
        radius: f64,
        /// Render subdivisions per rounded edge.
        #[serde(default = "default_segments")]
        segments: u32,
    },
    /// A sphere centred at the origin.
    Sphere {
        /// Radius.
        radius: f64,
        /// Render segments around (half as many rings).
        #[serde(default = "default_segments")]
        segments: u32,
    },
    /// A cylinder along z centred at the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along z.
        length: f64,
        /// Render segments around.
        #[serde(default = "default_segments")]
        segments: u32,
    },
    /// A capsule along z centred at the origin (`length` between the cap centres).
    Capsule {
        /// Radius.
        radius: f64,
        /// Distance between the two cap centres.
        length: f64,
        /// Render segments around.
        #[serde(default = "default_segments")]
        segments: u32,
    },
    /// A triangle mesh file (STL or OBJ, relative to the hand file). It renders as
    /// itself and collides as its convex hull.
    Mesh {
        /// Path, relative to the hand file's folder.
        file: String,
        /// Uniform scale applied on load.
        #[serde(default = "one")]
        scale: f64,
    },
}

fn one() -> f64 {
    1.0
}

/// A shape placed in its link's frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Piece {
    /// The shape.
    pub shape: Shape,
    /// Where it sits in the link frame.
    #[serde(default, skip_serializing_if = "Pose::is_identity")]
    pub pose: Pose,
}

/// A convex collision shape in its own frame (the pose lives in [`ConvexPiece`]).
#[derive(Debug, Clone, PartialEq)]
pub enum ConvexShape {
    /// Box with half extents.
    Cuboid {
        /// Half extents along x, y, z.
        half: [f64; 3],
    },
    /// Box with half extents of the inner box, dilated by `radius` (Minkowski sum
    /// with a ball): the outer half extents are `half + radius`.
    RoundCuboid {
        /// Inner half extents.
        half: [f64; 3],
        /// Border radius.
        radius: f64,
    },
    /// Ball.
    Ball {
        /// Radius.
        radius: f64,
    },
    /// Cylinder along z.
    Cylinder {
        /// Half length.
        half_length: f64,
        /// Radius.
        radius: f64,
    },
    /// Capsule along z.
    Capsule {
        /// Half the distance between the cap centres.
        half_length: f64,
        /// Radius.
        radius: f64,
    },
    /// Convex hull of these points (the hull vertices of a mesh).
    Hull {
        /// Points (hull vertices).
        points: Vec<[f64; 3]>,
    },
}

/// A convex collision shape placed in its link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPiece {
    /// Pose in the link frame.
    pub pose: Mat4,
    /// The shape.
    pub shape: ConvexShape,
}

/// A link's geometry compiled into its two views.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkGeometry {
    /// Convex collision pieces (a compound when more than one), link frame.
    pub collision: Vec<ConvexPiece>,
    /// Closed render mesh, link frame (the disjoint union of the pieces' meshes).
    pub mesh: TriMesh,
}

/// Why a shape could not be compiled.
#[derive(Debug, thiserror::Error)]
pub enum ShapeError {
    /// A size is not finite and positive, or a radius too large.
    #[error("{0}")]
    Invalid(String),
    /// A mesh file failed to load.
    #[error(transparent)]
    Mesh(#[from] MeshError),
}

fn check_pos(name: &str, v: f64) -> Result<(), ShapeError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ShapeError::Invalid(format!(
            "{name} must be finite and positive, got {v}"
        )))
    }
}

fn check_segments(s: u32, min: u32) -> Result<(), ShapeError> {
    if (min..=4096).contains(&s) {
        Ok(())
    } else {
        Err(ShapeError::Invalid(format!(
            "segments must be in {min}..=4096, got {s}"
        )))
    }
}

impl Shape {
    /// Compiles the shape (meshes relative to `dir`) into its collision shape and
    /// render mesh, both in the shape's own frame. Mesh files lose degenerate
    /// triangles; the third value holds warnings (dropped triangles, open meshes).
    pub fn compile(&self, dir: &Path) -> Result<(ConvexShape, TriMesh, Vec<String>), ShapeError> {
        Ok(match self {
            Shape::Box { size } => {
                for (k, v) in size.iter().enumerate() {
                    check_pos(&format!("size[{k}]"), *v)?;
                }
                (
                    ConvexShape::Cuboid {
                        half: size.map(|v| v / 2.0),
                    },
                    TriMesh::cuboid(size[0], size[1], size[2]),
                    Vec::new(),
                )
            }
            Shape::RoundedBox {
                size,
                radius,
                segments,
            } => {
                for (k, v) in size.iter().enumerate() {
                    check_pos(&format!("size[{k}]"), *v)?;
                }
                check_pos("radius", *radius)?;
                check_segments(*segments, 1)?;
                let min = size.iter().cloned().fold(f64::INFINITY, f64::min);
                if *radius >= min / 2.0 {
                    return Err(ShapeError::Invalid(format!(
                        "radius {radius} must be less than half the smallest edge ({min})"
                    )));
                }
                (
                    ConvexShape::RoundCuboid {
                        half: size.map(|v| v / 2.0 - radius),
                        radius: *radius,
                    },
                    rounded_box(*size, *radius, *segments),
                    Vec::new(),
                )
            }
            Shape::Sphere { radius, segments } => {
                check_pos("radius", *radius)?;
                check_segments(*segments, 4)?;
                (
                    ConvexShape::Ball { radius: *radius },
                    TriMesh::uv_sphere(*radius, *segments, (*segments / 2).max(3)),
                    Vec::new(),
                )
            }
            Shape::Cylinder {
                radius,
                length,
                segments,
            } => {
                check_pos("radius", *radius)?;
                check_pos("length", *length)?;
                check_segments(*segments, 3)?;
                let (r, h) = (*radius, length / 2.0);
                (
                    ConvexShape::Cylinder {
                        half_length: h,
                        radius: r,
                    },
                    revolve(&[[0.0, -h], [r, -h], [r, h], [0.0, h]], *segments),
                    Vec::new(),
                )
            }
            Shape::Capsule {
                radius,
                length,
                segments,
            } => {
                check_pos("radius", *radius)?;
                check_pos("length", *length)?;
                check_segments(*segments, 4)?;
                let (r, h) = (*radius, length / 2.0);
                let q = (*segments / 4).max(2);
                let mut prof = Vec::new();
                for i in 0..=q {
                    let t = -std::f64::consts::FRAC_PI_2
                        + std::f64::consts::FRAC_PI_2 * i as f64 / q as f64;
                    prof.push([r * t.cos(), -h + r * t.sin()]);
                }
                for i in 0..=q {
                    let t = std::f64::consts::FRAC_PI_2 * i as f64 / q as f64;
                    prof.push([r * t.cos(), h + r * t.sin()]);
                }
                prof[0][0] = 0.0;
                let last = prof.len() - 1;
                prof[last][0] = 0.0;
                (
                    ConvexShape::Capsule {
                        half_length: h,
                        radius: r,
                    },
                    revolve(&prof, *segments),
                    Vec::new(),
                )
            }
            Shape::Mesh { file, scale } => {
                check_pos("scale", *scale)?;
                let path = dir.join(file);
                let mut m = TriMesh::load(&path, *scale)?;
                let dropped = m.drop_degenerate();
                if m.triangles.is_empty() {
                    return Err(MeshError::Empty {
                        file: path.display().to_string(),
                    }
                    .into());
                }
                let mut warn = Vec::new();
                if dropped > 0 {
                    warn.push(format!(
                        "{}: dropped {dropped} degenerate triangles",
                        path.display()
                    ));
                }
                if !m.is_closed() {
                    warn.push(format!(
                        "{}: mesh is not closed (it collides as its convex hull; inside tests on it are unreliable)",
                        path.display()
                    ));
                }
                (
                    ConvexShape::Hull {
                        points: hull_vertices(&m.vertices),
                    },
                    m,
                    warn,
                )
            }
        })
    }
}

/// The vertices of the convex hull of `points` (all points when the set is flat).
pub fn hull_vertices(points: &[[f64; 3]]) -> Vec<[f64; 3]> {
    use crate::convex::{convex_hull, HullOptions, PointSet};
    let set = PointSet::from_rows(points);
    match convex_hull(&set, HullOptions::default()) {
        Ok(h) if h.full_dimensional => h.vertices.iter().map(|&i| points[i]).collect(),
        _ => points.to_vec(),
    }
}

/// The convex hull of a subset of `points`, grown by farthest-point
/// insertion until every point lies within `bound` of it; with the exact
/// largest distance, in the points' units (`None` when the points span no
/// solid). Used for the physics proxy of a convex object and the planner's
/// view of a link's hull. (Written here: parry simplifies no hull to a
/// distance bound.)
pub fn simplified_hull(points: &[[f64; 3]], bound: f64) -> Option<(Vec<[f64; 3]>, f64)> {
    simplified_hull_within(points, bound, usize::MAX)
}

/// [`simplified_hull`] giving up (`None`) once the hull would need more than
/// `max_vertices` vertices.
pub fn simplified_hull_within(
    points: &[[f64; 3]],
    bound: f64,
    max_vertices: usize,
) -> Option<(Vec<[f64; 3]>, f64)> {
    use crate::geom::v3;
    use parry3d_f64::math::Vector;
    use parry3d_f64::query::PointQuery;
    use parry3d_f64::shape::ConvexPolyhedron;
    // Start: the extreme points along the axes and the diagonals.
    let dirs: [[f64; 3]; 14] = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [1.0, 1.0, 1.0],
        [1.0, 1.0, -1.0],
        [1.0, -1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, 1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
        [-1.0, -1.0, -1.0],
    ];
    let mut chosen: Vec<usize> = Vec::new();
    for d in dirs {
        let best = (0..points.len())
            .max_by(|&a, &b| {
                crate::geom::dot(points[a], d)
                    .total_cmp(&crate::geom::dot(points[b], d))
                    .then(b.cmp(&a))
            })
            .unwrap();
        if !chosen.contains(&best) {
            chosen.push(best);
        }
    }
    // Each round adds the farthest point outside (by exact distance);
    // points far inside are dropped from the candidates for good.
    let mut candidates: Vec<usize> = (0..points.len()).collect();
    for _ in 0..points.len() {
        let pts: Vec<Vector> = chosen.iter().map(|&i| v3(points[i])).collect();
        let hull = ConvexPolyhedron::from_convex_hull(&pts)?;
        let mut worst = (0.0, usize::MAX);
        candidates.retain(|&i| {
            let d = hull
                .project_local_point(v3(points[i]), true)
                .point
                .distance(v3(points[i]));
            if d > worst.0 || (d == worst.0 && i < worst.1 && d > 0.0) {
                worst = (d, i);
            }
            d > 0.0
        });
        if worst.0 <= bound {
            let out = hull
                .points()
                .iter()
                .map(|p| [p.x, p.y, p.z])
                .collect::<Vec<_>>();
            return Some((out, worst.0));
        }
        chosen.push(worst.1);
        if chosen.len() > max_vertices {
            return None;
        }
    }
    None
}

/// Compiles pieces into a link's two views; `dir` resolves mesh files. Returns
/// the geometry and warnings, each starting with the piece index (`[i]: …`).
pub fn compile_pieces(
    pieces: &[Piece],
    dir: &Path,
) -> Result<(LinkGeometry, Vec<String>), (usize, ShapeError)> {
    let mut g = LinkGeometry::default();
    let mut warnings = Vec::new();
    for (i, p) in pieces.iter().enumerate() {
        let (shape, mut mesh, d) = p.shape.compile(dir).map_err(|e| (i, e))?;
        let pose = p.pose.matrix();
        if p.pose.xyz.iter().chain(&p.pose.rpy).any(|v| !v.is_finite()) {
            return Err((i, ShapeError::Invalid("pose is not finite".into())));
        }
        mesh.transform(&pose);
        g.mesh.append(&mesh);
        g.collision.push(ConvexPiece { pose, shape });
        warnings.extend(d.into_iter().map(|w| format!("[{i}]: {w}")));
    }
    Ok((g, warnings))
}

/// A surface of revolution about z: `profile` is a list of `(r, z)` from one
/// pole to the other (points with `r = 0` become single vertices), revolved with
/// `segments` steps. Closed and outward-oriented when the profile runs from
/// bottom (r = 0) to top (r = 0) with the body on its left (counter-clockwise
/// in the r–z half-plane seen from +y… i.e. the usual bottom-to-top outline).
pub fn revolve(profile: &[[f64; 2]], segments: u32) -> TriMesh {
    revolve_with(profile, segments, |_, _, z| z)
}

/// As [`revolve`], with the height of profile point `k` at angle `phi` given by
/// `z(k, phi, z_k)` (used for the rook's crenellations).
pub fn revolve_with(
    profile: &[[f64; 2]],
    segments: u32,
    z: impl Fn(usize, f64, f64) -> f64,
) -> TriMesh {
    let n = segments as usize;
    let mut m = TriMesh::default();
    // Vertex ids per profile point: one for a pole, `n` for a ring.
    let mut ids: Vec<Vec<u32>> = Vec::with_capacity(profile.len());
    for (k, &[r, zk]) in profile.iter().enumerate() {
        if r == 0.0 {
            ids.push(vec![m.vertices.len() as u32; n]);
            m.vertices.push([0.0, 0.0, zk]);
        } else {
            let mut ring = Vec::with_capacity(n);
            for s in 0..n {
                let ph = 2.0 * std::f64::consts::PI * s as f64 / n as f64;
                ring.push(m.vertices.len() as u32);
                m.vertices.push([r * ph.cos(), r * ph.sin(), z(k, ph, zk)]);
            }
            ids.push(ring);
        }
    }
    for k in 0..profile.len() - 1 {
        let (lo, hi) = (&ids[k], &ids[k + 1]);
        for s in 0..n {
            let t = (s + 1) % n;
            let (a, b, c, d) = (lo[s], lo[t], hi[s], hi[t]);
            if a != b {
                m.triangles.push([a, b, d]);
            }
            if c != d {
                m.triangles.push([a, d, c]);
            }
        }
    }
    m
}

/// A closed rounded box of outer `size`: a cube lattice whose vertices are
/// pushed onto the rounded surface (`clamp(p, inner) + r·unit(p − clamp(p, inner))`).
pub fn rounded_box(size: [f64; 3], r: f64, segments: u32) -> TriMesh {
    use std::collections::HashMap;
    let half = size.map(|v| v / 2.0);
    // Lattice coordinates per axis: rounded part, flat part, rounded part.
    let axis = |h: f64| -> Vec<f64> {
        let s = segments as usize;
        let mut c: Vec<f64> = (0..=s)
            .map(|i| {
                let t = std::f64::consts::FRAC_PI_2 * (1.0 - i as f64 / s as f64);
                -(h - r) - r * t.sin()
            })
            .collect();
        for i in (0..=s).rev() {
            let t = std::f64::consts::FRAC_PI_2 * (1.0 - i as f64 / s as f64);
            c.push((h - r) + r * t.sin());
        }
        c
    };
    let coords = [axis(half[0]), axis(half[1]), axis(half[2])];
    let n = coords[0].len() - 1;
    let mut m = TriMesh::default();
    let mut index: HashMap<[usize; 3], u32> = HashMap::new();
    let mut vid = |m: &mut TriMesh, l: [usize; 3]| -> u32 {
        *index.entry(l).or_insert_with(|| {
            let p = [0, 1, 2].map(|k| coords[k][l[k]]);
            let inner = [0, 1, 2].map(|k| p[k].clamp(-(half[k] - r), half[k] - r));
            let d = [0, 1, 2].map(|k| p[k] - inner[k]);
            let len = crate::geom::norm(d);
            m.vertices
                .push([0, 1, 2].map(|k| inner[k] + if len > 0.0 { r * d[k] / len } else { 0.0 }));
            m.vertices.len() as u32 - 1
        })
    };
    // Each face: fixed axis `f` at lattice index 0 or n; (u, v) the other two axes
    // ordered so that u × v points outward.
    for (f, u, v) in [(0, 1, 2), (1, 2, 0), (2, 0, 1)] {
        for side in [0, n] {
            for i in 0..n {
                for j in 0..n {
                    let at = |a: usize, b: usize| {
                        let mut l = [0; 3];
                        l[f] = side;
                        l[u] = a;
                        l[v] = b;
                        l
                    };
                    let q = [
                        vid(&mut m, at(i, j)),
                        vid(&mut m, at(i + 1, j)),
                        vid(&mut m, at(i + 1, j + 1)),
                        vid(&mut m, at(i, j + 1)),
                    ];
                    if side == n {
                        m.triangles.push([q[0], q[1], q[2]]);
                        m.triangles.push([q[0], q[2], q[3]]);
                    } else {
                        m.triangles.push([q[0], q[2], q[1]]);
                        m.triangles.push([q[0], q[3], q[2]]);
                    }
                }
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounded_box_is_closed_convex_and_sized() {
        let m = rounded_box([5.0, 1.2, 1.0], 0.3, 3);
        assert!(m.is_closed(), "rounded box not closed");
        assert_eq!(m.degenerate_count(), 0);
        let (lo, hi) = m.bbox();
        for k in 0..3 {
            assert!((hi[k] - lo[k] - [5.0, 1.2, 1.0][k]).abs() < 1e-12);
        }
        // Volume of a rounded box: inner box + faces·r + edges·πr²/4 + sphere.
        let (a, b, c, r) = (4.4, 0.6, 0.4, 0.3);
        let exact = a * b * c
            + 2.0 * r * (a * b + b * c + a * c)
            + std::f64::consts::PI * r * r * (a + b + c)
            + 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let v = m.signed_volume();
        assert!(v < exact && v > 0.97 * exact, "{v} vs {exact}");
    }

    #[test]
    fn revolved_shapes_are_closed() {
        for s in [
            Shape::Cylinder {
                radius: 1.0,
                length: 2.0,
                segments: 12,
            },
            Shape::Capsule {
                radius: 0.5,
                length: 3.0,
                segments: 16,
            },
        ] {
            let (_, m, _) = s.compile(Path::new(".")).unwrap();
            assert!(m.is_closed() && m.degenerate_count() == 0 && m.signed_volume() > 0.0);
        }
    }

    #[test]
    fn pose_round_trips_through_matrix() {
        let p = Pose {
            xyz: [1.0, -2.0, 0.5],
            rpy: [0.3, -1.1, 2.5],
        };
        let q = Pose::from_matrix(&p.matrix());
        for k in 0..3 {
            assert!((p.xyz[k] - q.xyz[k]).abs() < 1e-12 && (p.rpy[k] - q.rpy[k]).abs() < 1e-12);
        }
    }
}
