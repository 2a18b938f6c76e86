//! Convex collision bodies: a link's convex pieces as parry shapes (core +
//! margin) in the link frame, with a bounding sphere. Built from the model's
//! [`LinkGeometry`] (the same description physics and rendering use).

use super::hull_support::{CellSupport, CELL_SUPPORT_FROM};
use crate::geom::{pose_of, v3};
use crate::model::shape::{ConvexShape, LinkGeometry};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::shape::SharedShape;
use std::collections::HashMap;
use std::sync::Arc;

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
    /// A hull core's support queries answered from its direction cell's
    /// candidates (parry's scan bit for bit; hulls of at least
    /// [`CELL_SUPPORT_FROM`] vertices, shared by every body built from the
    /// same hull).
    pub support: Option<Arc<CellSupport>>,
}

impl Piece {
    /// The core's support map for GJK: the hull's cells where it has them,
    /// else parry's (`None` for shapes without one).
    pub fn core_map(&self) -> Option<&dyn parry3d_f64::shape::SupportMap> {
        match &self.support {
            Some(s) => Some(s.as_ref()),
            None => self.shape.as_support_map(),
        }
    }
}

/// A process-wide cache of what is derived from a hull, keyed by its points'
/// bits (the planner builds its bodies for every attempt).
type PointMemo<T> = std::sync::Mutex<Option<HashMap<Vec<u64>, T>>>;

/// `memo`'s value for the hull of `points`, made by `make` (outside the lock)
/// the first time.
fn memoized<T: Clone>(
    memo: &PointMemo<T>,
    points: impl Iterator<Item = [f64; 3]>,
    make: impl FnOnce() -> T,
) -> T {
    let key: Vec<u64> = points.flat_map(|p| p.map(f64::to_bits)).collect();
    if let Some(hit) = memo
        .lock()
        .unwrap()
        .get_or_insert_with(HashMap::new)
        .get(&key)
    {
        return hit.clone();
    }
    let out = make();
    memo.lock()
        .unwrap()
        .get_or_insert_with(HashMap::new)
        .insert(key, out.clone());
    out
}

/// The cell support of a hull core, one per distinct hull for the process:
/// a hull's cells, built as they are queried, serve every body built from it.
fn cell_support(shape: &SharedShape) -> Option<Arc<CellSupport>> {
    let hull = shape.as_convex_polyhedron()?;
    let points = hull.points();
    if points.len() < CELL_SUPPORT_FROM {
        return None;
    }
    static MEMO: PointMemo<Arc<CellSupport>> = std::sync::Mutex::new(None);
    Some(memoized(
        &MEMO,
        points.iter().map(|p| [p.x, p.y, p.z]),
        || Arc::new(CellSupport::new(points)),
    ))
}

/// Spheres covering a shape's core: along the longest axis of a cuboid, a
/// segment, a cylinder or a hull's local box, one bounding sphere otherwise.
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
    // A box of half extents `h` centred at `c`: spheres along its longest axis.
    let box_cover = |h: [f64; 3], c: [f64; 3]| -> Vec<([f64; 3], f64)> {
        let a = (0..3).max_by(|&i, &j| h[i].total_cmp(&h[j])).unwrap();
        let cross = (0..3)
            .filter(|&i| i != a)
            .map(|i| h[i] * h[i])
            .sum::<f64>()
            .sqrt();
        along(a, h[a], cross)
            .into_iter()
            .map(|(o, r)| ([o[0] + c[0], o[1] + c[1], o[2] + c[2]], r))
            .collect()
    };
    match shape.as_typed_shape() {
        TypedShape::Cuboid(c) => box_cover(
            [c.half_extents.x, c.half_extents.y, c.half_extents.z],
            [0.0; 3],
        ),
        TypedShape::Segment(sg) => {
            let half = (sg.b - sg.a).length() / 2.0;
            // Segments are built along z, centred.
            along(2, half, half.max(1e-9) / 4.0)
        }
        TypedShape::Ball(b) => vec![([0.0; 3], b.radius)],
        // parry's cylinders stand along y: spheres along the axis, each
        // covering a slab of the disc's radius (one bounding sphere let a
        // long link's queries test every triangle within its half diagonal).
        TypedShape::Cylinder(cy) => along(1, cy.half_height, cy.radius),
        TypedShape::ConvexPolyhedron(_) => {
            // A hull: its local bounding box covered as a cuboid's, offset
            // to its centre (one bounding sphere pruned little for a long
            // link: the LEAP's fingers tested every triangle within it;
            // measured 1.18× faster planning there).
            let bb = shape.compute_local_aabb();
            let c = (bb.mins + bb.maxs) / 2.0;
            let h = [0, 1, 2].map(|k| (bb.maxs[k] - bb.mins[k]) / 2.0);
            box_cover(h, [c.x, c.y, c.z])
        }
        _ => {
            let bb = shape.compute_local_aabb();
            let c = (bb.mins + bb.maxs) / 2.0;
            vec![([c.x, c.y, c.z], (bb.maxs - c).length())]
        }
    }
}

/// Hulls with more vertices than this are simplified for the planner.
pub const HULL_SIMPLIFY_ABOVE: usize = 400;

/// Largest deviation of a simplified hull, as a fraction of the diagonal of
/// the hull's bounding box.
pub const HULL_TOLERANCE: f64 = 0.005;

/// The planner's view of a link hull: a hull of more than
/// [`HULL_SIMPLIFY_ABOVE`] vertices (a raw link mesh: the LEAP's largest have
/// 500 and 627, the Robotiq 2F-85's base 865) is replaced by a simplified hull
/// `H` of its vertices within [`HULL_TOLERANCE`] of the hull's size, dilated
/// by the exact largest distance `δ` of the hull's vertices from `H` (the
/// returned margin) — so the piece contains the link's hull and lies within
/// `δ` outside it: the search never lets the real link into the object and
/// finds its contacts up to `δ` early. Every GJK support query scans a hull's
/// vertices (parry's `ConvexPolyhedron`), so the query cost falls with the
/// vertex count; a dilated piece, though, takes distance queries where a
/// plain one takes intersection tests, which is why smaller hulls are kept as
/// they are (margin 0; measured with the limit at 64: the LEAP planned 4.1×
/// faster but the Robotiq, whose finger hulls have 136–212 vertices, 1.4×
/// slower; at 400 both are faster). Physics and rendering keep the link's own
/// hull.
pub fn planner_hull(points: &[[f64; 3]]) -> (Vec<[f64; 3]>, f64) {
    if points.len() <= HULL_SIMPLIFY_ABOVE {
        return (points.to_vec(), 0.0);
    }
    // Computed once per distinct hull (the planner builds its bodies for
    // every attempt; a 627-vertex hull takes ≈ 60 ms to simplify).
    static MEMO: PointMemo<(Vec<[f64; 3]>, f64)> = std::sync::Mutex::new(None);
    memoized(&MEMO, points.iter().copied(), || {
        let (lo, hi) = points.iter().fold(
            ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
            |(lo, hi), p| {
                (
                    [0, 1, 2].map(|k| lo[k].min(p[k])),
                    [0, 1, 2].map(|k| hi[k].max(p[k])),
                )
            },
        );
        let size = crate::geom::norm(crate::geom::sub(hi, lo));
        // Worth its margin only when it halves the vertex count (queries on a
        // dilated piece take distance tests where a plain one takes
        // intersection tests: the gymnasium Shadow's four 226-vertex hulls,
        // simplified to 147, planned 8 % slower), so the search gives up there.
        crate::model::shape::simplified_hull_within(points, HULL_TOLERANCE * size, points.len() / 2)
            .unwrap_or_else(|| (points.to_vec(), 0.0))
    })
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
            // A simplified hull's dilated shape (see [`planner_hull`]).
            let mut rounded: Option<SharedShape> = None;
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
                    let (points, margin) = planner_hull(points);
                    let pts: Vec<Vector> = points.iter().map(|p| v3(*p)).collect();
                    match SharedShape::convex_hull(&pts) {
                        Some(s) => {
                            if margin > 0.0 {
                                rounded = SharedShape::round_convex_hull(&pts, margin);
                            }
                            (s, pose, margin)
                        }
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
                    _ => rounded.take().unwrap_or_else(|| shape.clone()),
                }
            } else {
                shape.clone()
            };
            let bb = shape.compute_local_aabb();
            let bound = bb.mins.length().max(bb.maxs.length()) + margin;
            let cover = sphere_cover(&shape);
            let support = cell_support(&shape);
            pieces.push(Piece {
                pose,
                shape,
                margin,
                full,
                bound,
                cover,
                support,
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

    pub(crate) fn world_center(&self, pose: &Pose) -> Vector {
        pose * v3(self.center)
    }
}
