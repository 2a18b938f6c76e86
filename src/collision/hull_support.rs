//! parry's support query on a link hull (`ConvexPolyhedron`: a scan of every
//! vertex, up to 400 for a mesh link, in every GJK iteration) answered from a
//! few candidates per direction cell, with the scan's answer bit for bit.
//!
//! Why by hand: parry has no sub-linear support query for its hulls, and a
//! walk over the hull's edge graph ([`super::hull_walk`]) can stop at a
//! different vertex than the scan when several tie to rounding (a face
//! square to the direction), which changes the planner's answers in their
//! last bits. Here every direction falls in one cell of a cube map (the
//! walk's cells); a cell's candidates are the hull vertices that no support
//! vertex of the cell's corners or centre beats, by a margin far above
//! rounding, over the whole cell. A vertex left out is strictly below a
//! candidate for every direction of its cell — its rounded dot product too —
//! so the first maximum among the candidates, scanned in index order, is
//! the first maximum of the whole scan: parry's vertex. Cells are built
//! when first queried.
//!
//! Frames and units: the hull's own (the piece's core frame).

use super::hull_walk::{cell, CELLS};
use parry3d_f64::math::Vector;
use parry3d_f64::shape::SupportMap;
use std::sync::OnceLock;

/// Hulls with fewer vertices are scanned as parry does (the cells would not
/// pay).
pub const CELL_SUPPORT_FROM: usize = 24;

/// A hull's vertices (parry's order) with the candidates of each cube-map
/// cell ([`CELLS`]² per face).
pub struct CellSupport {
    points: Vec<Vector>,
    /// Largest vertex norm (the rounding scale).
    scale: f64,
    cells: Vec<OnceLock<Box<[u32]>>>,
}

impl std::fmt::Debug for CellSupport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CellSupport({} points)", self.points.len())
    }
}

/// The first vertex of greatest dot product with `dir` among `ids` (in
/// their order): parry's `point_cloud_support_point_id` over a subset.
fn first_max(points: &[Vector], ids: impl Iterator<Item = usize>, dir: Vector) -> usize {
    let mut ids = ids;
    let mut best = ids.next().unwrap_or(0);
    let mut best_dot = points[best].dot(dir);
    for i in ids {
        let d = points[i].dot(dir);
        if d > best_dot {
            best_dot = d;
            best = i;
        }
    }
    best
}

/// The four unit corner directions of cube-map cell `c`, its bins widened by
/// `1e-9` (a direction on a bin's edge may round into either neighbour), and
/// its unit central direction.
fn corners(c: usize) -> ([Vector; 4], Vector) {
    let (face, rest) = (c / (CELLS * CELLS), c % (CELLS * CELLS));
    let (bu, bv) = (rest / CELLS, rest % CELLS);
    let edge = |b: usize| b as f64 / CELLS as f64 * 2.0 - 1.0;
    let (k, sign) = (face / 2, if face % 2 == 0 { 1.0 } else { -1.0 });
    let dir = |u: f64, v: f64| {
        let mut d = Vector::ZERO;
        d[k] = sign;
        d[(k + 1) % 3] = u;
        d[(k + 2) % 3] = v;
        d.normalize()
    };
    let w = 1e-9;
    let (u0, u1) = (edge(bu) - w, edge(bu + 1) + w);
    let (v0, v1) = (edge(bv) - w, edge(bv + 1) + w);
    (
        [dir(u0, v0), dir(u1, v0), dir(u0, v1), dir(u1, v1)],
        dir(0.5 * (u0 + u1), 0.5 * (v0 + v1)),
    )
}

impl CellSupport {
    /// The support map of a hull with vertices `points` (parry's order).
    pub fn new(points: &[Vector]) -> Self {
        let scale = points.iter().fold(0.0f64, |m, p| m.max(p.length()));
        CellSupport {
            points: points.to_vec(),
            scale,
            cells: (0..6 * CELLS * CELLS).map(|_| OnceLock::new()).collect(),
        }
    }

    /// The candidates of cell `c`, ascending.
    fn candidates(&self, c: usize) -> &[u32] {
        self.cells[c].get_or_init(|| self.build(c))
    }

    /// Cell `c`'s candidates: the vertices that none of the supports of its
    /// corners and centre beats at all four corners by more than 1e-9 of the
    /// hull's size. A linear function positive at the corners is positive on
    /// the cone they span (every direction of the cell), by at least its
    /// least corner value times the direction's length; 1e-9 is far above
    /// the rounding of a dot product (≈ 1e-16 of the size), so the vertex's
    /// rounded dot product stays below the dominator's too.
    fn build(&self, c: usize) -> Box<[u32]> {
        let (cs, centre) = corners(c);
        let all = 0..self.points.len();
        let mut doms: Vec<usize> = cs
            .iter()
            .chain(std::iter::once(&centre))
            .map(|d| first_max(&self.points, all.clone(), *d))
            .collect();
        doms.sort_unstable();
        doms.dedup();
        let tol = 1e-9 * self.scale;
        let beaten = |v: Vector| {
            doms.iter().any(|&w| {
                let w = self.points[w];
                cs.iter().all(|d| w.dot(*d) - v.dot(*d) > tol)
            })
        };
        self.points
            .iter()
            .enumerate()
            .filter(|(_, v)| !beaten(**v))
            .map(|(i, _)| i as u32)
            .collect()
    }
}

impl SupportMap for CellSupport {
    fn local_support_point(&self, dir: Vector) -> Vector {
        if !(dir.x.is_finite() && dir.y.is_finite() && dir.z.is_finite())
            || dir.length_squared() == 0.0
        {
            return self.points[first_max(&self.points, 0..self.points.len(), dir)];
        }
        let ids = self.candidates(cell(dir));
        self.points[first_max(&self.points, ids.iter().map(|&i| i as usize), dir)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::SplitMix64;
    use parry3d_f64::shape::ConvexPolyhedron;

    /// The cells' answer is parry's scan bit for bit: hulls of random points,
    /// of points on a sphere, and of a box's grid (faces of many coplanar
    /// vertices: ties), queried along random directions, the axes, the
    /// cells' edges and the hulls' face normals; and the cells keep few
    /// candidates.
    #[test]
    fn cell_support_is_parrys_scan() {
        let mut rng = SplitMix64::new(11);
        let mut clouds: Vec<Vec<Vector>> = Vec::new();
        clouds.push(
            (0..300)
                .map(|_| {
                    Vector::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-0.3, 0.3),
                        rng.range(-2.0, 2.0),
                    )
                })
                .collect(),
        );
        clouds.push(
            (0..400)
                .map(|_| {
                    let v = Vector::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    );
                    v.normalize() * 0.02 + Vector::new(0.01, 0.0, 0.0)
                })
                .collect(),
        );
        let mut grid = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                for k in 0..6 {
                    let on = |n: i32| n == 0 || n == 5;
                    if on(i) || on(j) || on(k) {
                        grid.push(Vector::new(
                            i as f64 * 0.2 - 0.5,
                            j as f64 * 0.1,
                            k as f64 * 0.3,
                        ));
                    }
                }
            }
        }
        clouds.push(grid);
        for (n, cloud) in clouds.iter().enumerate() {
            let hull = ConvexPolyhedron::from_convex_hull(cloud).unwrap();
            let fast = CellSupport::new(hull.points());
            let mut dirs: Vec<Vector> = (0..4000)
                .map(|_| {
                    Vector::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    )
                })
                .collect();
            for k in 0..3 {
                for s in [1.0, -1.0] {
                    let mut d = Vector::ZERO;
                    d[k] = s;
                    dirs.push(d);
                    for b in 0..=CELLS {
                        let e = b as f64 / CELLS as f64 * 2.0 - 1.0;
                        let mut d = d;
                        d[(k + 1) % 3] = e;
                        dirs.push(d);
                        d[(k + 2) % 3] = -e;
                        dirs.push(d * 3.7);
                    }
                }
            }
            dirs.extend(hull.faces().iter().map(|f| f.normal));
            dirs.push(Vector::ZERO);
            for d in &dirs {
                assert_eq!(
                    fast.local_support_point(*d),
                    hull.local_support_point(*d),
                    "cloud {n}, direction {d:?}"
                );
            }
            let used: Vec<usize> = fast
                .cells
                .iter()
                .filter_map(|c| c.get().map(|c| c.len()))
                .collect();
            let mean = used.iter().sum::<usize>() as f64 / used.len() as f64;
            assert!(
                mean < 0.25 * hull.points().len() as f64,
                "cloud {n}: {mean} candidates per cell of {}",
                hull.points().len()
            );
        }
    }
}
