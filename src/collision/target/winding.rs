//! The generalized winding number of a triangle mesh at a point (Jacobson,
//! Kavan and Sorkine-Hornung, "Robust inside-outside segmentation using
//! generalized winding numbers", SIGGRAPH 2013): the signed solid angle the
//! surface subtends at the point over 4π. For a closed, outward-oriented
//! mesh it is 1 inside and 0 outside; for an open one (a scan with a hole, a
//! lone sheet) it varies smoothly between them, and > 0.5 is the usual
//! "inside". parry's inside test (the pseudo-normal at the nearest feature)
//! calls every point behind an open sheet's face inside, however far away;
//! the winding number does not. Written here: parry has no winding number.

use parry3d_f64::math::Vector;
use parry3d_f64::shape::TriMesh;

/// The winding number of `mesh` (outward-oriented triangles: counter-clockwise
/// seen from outside) at `p` (the mesh's frame): Σ Ω_t / 4π over its
/// triangles, each solid angle by Van Oosterom and Strackee's formula
/// (`tan(Ω/2) = a·(b×c) / (|a||b||c| + (a·b)|c| + (b·c)|a| + (c·a)|b|)`, with
/// `a`, `b`, `c` the corners less `p`). A point on the surface gets a value
/// between those of the two sides (0 for a triangle it lies in).
pub(super) fn winding_number(mesh: &TriMesh, p: Vector) -> f64 {
    let vs = mesh.vertices();
    let mut sum = 0.0;
    for t in mesh.indices() {
        sum += solid_angle(
            vs[t[0] as usize] - p,
            vs[t[1] as usize] - p,
            vs[t[2] as usize] - p,
        );
    }
    sum / (4.0 * std::f64::consts::PI)
}

/// The winding number's far-field hierarchy (Barill, Dickson, Schmidt, Levin
/// and Jacobson, "Fast winding numbers for soups and clouds", SIGGRAPH 2018,
/// first order): a binary tree over the triangles, each node with its
/// area-weighted centroid `c`, the radius `r` about it that holds its
/// triangles, and its area vector `A = Σ ½ (b − a) × (c − a)`. Seen from a
/// point `p` with `|c − p| > β r`, a node's solid angle is taken as its
/// dipole's, `A · (c − p) / |c − p|³`; nearer nodes are opened, leaves summed
/// exactly ([`winding_number`]'s formula). The approximation decides "inside"
/// (> ½) only when it is more than [`WindingTree::MARGIN`] from ½; nearer,
/// the exact sum over all triangles decides.
pub(super) struct WindingTree {
    nodes: Vec<Node>,
    /// Triangle ids in tree order (a node's are a contiguous range).
    order: Vec<u32>,
}

struct Node {
    c: Vector,
    r: f64,
    area: Vector,
    /// Range in `order`.
    start: u32,
    end: u32,
    /// Child node ids (none for a leaf).
    children: Option<(u32, u32)>,
}

impl WindingTree {
    /// How far from ½ the approximate winding number must be to decide.
    pub(super) const MARGIN: f64 = 0.05;
    /// A node is far when its centroid is more than `BETA` radii away.
    const BETA: f64 = 3.0;
    /// Most triangles in a leaf.
    const LEAF: usize = 8;

    /// The tree of `mesh`'s triangles.
    pub(super) fn new(mesh: &TriMesh) -> Self {
        let vs = mesh.vertices();
        let ix = mesh.indices();
        let tri = |t: u32| {
            let i = ix[t as usize];
            (vs[i[0] as usize], vs[i[1] as usize], vs[i[2] as usize])
        };
        let centroid: Vec<Vector> = (0..ix.len() as u32)
            .map(|t| {
                let (a, b, c) = tri(t);
                (a + b + c) / 3.0
            })
            .collect();
        let mut tree = WindingTree {
            nodes: Vec::new(),
            order: (0..ix.len() as u32).collect(),
        };
        if !ix.is_empty() {
            tree.build(0, ix.len(), &centroid, &tri);
        }
        tree
    }

    fn build(
        &mut self,
        start: usize,
        end: usize,
        centroid: &[Vector],
        tri: &impl Fn(u32) -> (Vector, Vector, Vector),
    ) -> u32 {
        let ids = &self.order[start..end];
        let (mut area, mut weighted, mut total) = (Vector::ZERO, Vector::ZERO, 0.0);
        for &t in ids {
            let (a, b, c) = tri(t);
            let n = 0.5 * (b - a).cross(c - a);
            area += n;
            let w = n.length();
            weighted += w * centroid[t as usize];
            total += w;
        }
        // Degenerate (zero-area) triangles only: their corners' mean.
        let c = if total > 0.0 {
            weighted / total
        } else {
            ids.iter().map(|&t| centroid[t as usize]).sum::<Vector>() / ids.len() as f64
        };
        let mut r: f64 = 0.0;
        for &t in ids {
            let (a, b, cc) = tri(t);
            r = r
                .max((a - c).length())
                .max((b - c).length())
                .max((cc - c).length());
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            c,
            r,
            area,
            start: start as u32,
            end: end as u32,
            children: None,
        });
        if end - start > Self::LEAF {
            // Median split along the centroids' longest extent (ties by id:
            // the same tree on every run).
            let (mut lo, mut hi) = (
                Vector::splat(f64::INFINITY),
                Vector::splat(f64::NEG_INFINITY),
            );
            for &t in &self.order[start..end] {
                lo = lo.min(centroid[t as usize]);
                hi = hi.max(centroid[t as usize]);
            }
            let e = hi - lo;
            let k = if e.x >= e.y && e.x >= e.z {
                0
            } else if e.y >= e.z {
                1
            } else {
                2
            };
            let mid = (start + end) / 2;
            self.order[start..end].sort_by(|&a, &b| {
                centroid[a as usize][k]
                    .total_cmp(&centroid[b as usize][k])
                    .then(a.cmp(&b))
            });
            let left = self.build(start, mid, centroid, tri);
            let right = self.build(mid, end, centroid, tri);
            self.nodes[id as usize].children = Some((left, right));
        }
        id
    }

    /// The approximate winding number of `mesh` (the mesh the tree was built
    /// from) at `p`.
    pub(super) fn approximate(&self, mesh: &TriMesh, p: Vector) -> f64 {
        let vs = mesh.vertices();
        let ix = mesh.indices();
        let mut sum = 0.0;
        // The nodes still to visit: at most one pending sibling per level of
        // a median-split tree (depth ≤ log2 of the triangle count), so a
        // fixed stack holds any mesh — no allocation per inside test.
        let mut stack = [0u32; 64];
        let mut len = usize::from(!self.nodes.is_empty());
        while len > 0 {
            len -= 1;
            let n = &self.nodes[stack[len] as usize];
            let d = n.c - p;
            let dist = d.length();
            if dist > Self::BETA * n.r {
                sum += n.area.dot(d) / (dist * dist * dist);
                continue;
            }
            match n.children {
                Some((l, r)) => {
                    stack[len] = r;
                    stack[len + 1] = l;
                    len += 2;
                }
                None => {
                    for &t in &self.order[n.start as usize..n.end as usize] {
                        let i = ix[t as usize];
                        sum += solid_angle(
                            vs[i[0] as usize] - p,
                            vs[i[1] as usize] - p,
                            vs[i[2] as usize] - p,
                        );
                    }
                }
            }
        }
        sum / (4.0 * std::f64::consts::PI)
    }

    /// Whether the winding number of `mesh` at `p` exceeds ½: the
    /// approximation's answer when it is more than [`Self::MARGIN`] from ½,
    /// else the exact sum's.
    pub(super) fn inside(&self, mesh: &TriMesh, p: Vector) -> bool {
        let w = self.approximate(mesh, p);
        if (w - 0.5).abs() > Self::MARGIN {
            return w > 0.5;
        }
        winding_number(mesh, p) > 0.5
    }
}

/// The signed solid angle of the triangle with corners `a`, `b`, `c` (less
/// the point), by Van Oosterom and Strackee's formula.
fn solid_angle(a: Vector, b: Vector, c: Vector) -> f64 {
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let num = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * num.atan2(den)
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::shape::TriMeshFlags;

    /// The unit cube [−½, ½]³ as 12 outward triangles, less those `drop` picks.
    fn cube(drop: impl Fn(usize) -> bool) -> TriMesh {
        let v: Vec<Vector> = (0..8)
            .map(|i| {
                Vector::new(
                    if i & 1 == 0 { -0.5 } else { 0.5 },
                    if i & 2 == 0 { -0.5 } else { 0.5 },
                    if i & 4 == 0 { -0.5 } else { 0.5 },
                )
            })
            .collect();
        let faces: [[u32; 3]; 12] = [
            [0, 2, 1],
            [1, 2, 3], // z = −½
            [4, 5, 6],
            [5, 7, 6], // z = +½
            [0, 1, 4],
            [1, 5, 4], // y = −½
            [2, 6, 3],
            [3, 6, 7], // y = +½
            [0, 4, 2],
            [2, 4, 6], // x = −½
            [1, 3, 5],
            [3, 7, 5], // x = +½
        ];
        let kept: Vec<[u32; 3]> = faces
            .iter()
            .enumerate()
            .filter(|(i, _)| !drop(*i))
            .map(|(_, f)| *f)
            .collect();
        TriMesh::with_flags(v, kept, TriMeshFlags::ORIENTED).unwrap()
    }

    #[test]
    fn closed_cube_is_one_inside_and_zero_outside() {
        let m = cube(|_| false);
        for p in [
            Vector::ZERO,
            Vector::new(0.4, -0.3, 0.45),
            Vector::new(-0.49, 0.49, -0.49),
        ] {
            assert!((winding_number(&m, p) - 1.0).abs() < 1e-12, "{p:?}");
        }
        for p in [
            Vector::new(0.6, 0.0, 0.0),
            Vector::new(3.0, -2.0, 1.0),
            Vector::new(0.0, 0.0, -0.51),
        ] {
            assert!(winding_number(&m, p).abs() < 1e-12, "{p:?}");
        }
    }

    /// Known values: from the centre of a cube each face subtends 4π/6, so
    /// the open box (its top removed) winds 5/6 there; at the centre of the
    /// missing face's plane a hair outside, the open box winds about ½ less
    /// the hair's share; a square seen from distance d on its axis subtends
    /// 4·asin(s²/(s² + 4d²)) for side s.
    #[test]
    fn open_box_and_sheet_take_the_solid_angles_they_subtend() {
        let open = cube(|i| i == 2 || i == 3);
        assert!((winding_number(&open, Vector::ZERO) - 5.0 / 6.0).abs() < 1e-12);
        // Just below the opening (inside the box) and just above it (outside).
        assert!(winding_number(&open, Vector::new(0.0, 0.0, 0.45)) > 0.5);
        assert!(winding_number(&open, Vector::new(0.0, 0.0, 0.55)) < 0.5);
        // The bottom face alone, seen from 2 below it (its back side: the
        // face's outward normal is −z, so a point below is in front: −).
        let sheet = cube(|i| i > 1);
        let d = 2.0 - 0.5;
        let omega = 4.0 * (1.0f64 / (1.0 + 4.0 * d * d)).asin();
        let w = winding_number(&sheet, Vector::new(0.0, 0.0, -2.0));
        assert!(
            (w + omega / (4.0 * std::f64::consts::PI)).abs() < 1e-12,
            "{w}"
        );
        // Behind it (above the face, its inside) the same angle with a + sign.
        let w = winding_number(&sheet, Vector::new(0.0, 0.0, 1.0));
        assert!(
            (w - omega / (4.0 * std::f64::consts::PI)).abs() < 1e-12,
            "{w}"
        );
    }

    /// The hierarchy against the exact sum on the rook with its base cut
    /// away (an open scan's shape, 6,480 triangles) at 3,000 points in and
    /// around it: within the margin everywhere (so its decisions are the
    /// exact ones), and the decisions are those of the exact winding number.
    #[test]
    fn the_hierarchy_decides_as_the_exact_sum_on_an_open_rook() {
        let mesh =
            crate::model::TriMesh::load(std::path::Path::new("objects/rook.stl"), 1.0).unwrap();
        let mut open = mesh.clone();
        open.triangles.retain(|t| {
            t.iter()
                .map(|&i| mesh.vertices[i as usize][2])
                .fold(f64::NEG_INFINITY, f64::max)
                > -5.2
        });
        assert!(open.triangles.len() < mesh.triangles.len() && !open.is_closed());
        let verts: Vec<Vector> = open
            .vertices
            .iter()
            .map(|v| Vector::new(v[0], v[1], v[2]))
            .collect();
        let pm =
            TriMesh::with_flags(verts, open.triangles.clone(), TriMeshFlags::ORIENTED).unwrap();
        let tree = WindingTree::new(&pm);
        let mut rng = crate::util::SplitMix64::new(3);
        let mut u = || rng.next_u64() as f64 / u64::MAX as f64;
        let (mut worst, mut inside, mut near) = (0.0f64, 0, 0);
        for _ in 0..3000 {
            let p = Vector::new(8.0 * u() - 4.0, 8.0 * u() - 4.0, 14.0 * u() - 7.0);
            let (a, e) = (tree.approximate(&pm, p), winding_number(&pm, p));
            worst = worst.max((a - e).abs());
            assert_eq!(tree.inside(&pm, p), e > 0.5, "{p:?}: {a} against {e}");
            inside += (e > 0.5) as usize;
            near += ((e - 0.5).abs() < 0.3) as usize;
        }
        assert!(worst < WindingTree::MARGIN, "worst error {worst}");
        // Both sides and the open base's in-between values were sampled.
        assert!(inside > 300 && near > 20, "{inside} inside, {near} near ½");
    }
}
