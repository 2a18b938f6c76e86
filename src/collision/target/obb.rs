//! Oriented boxes for the mesh queries' separating-axis lower bounds.

use parry3d_f64::math::{Pose, Vector};

/// An oriented box in the object frame, for separating-axis lower bounds on
/// the distance from what it contains to BVH nodes and triangles.
pub(super) struct Obb {
    /// Centre.
    pub(super) c: Vector,
    /// Axes.
    pub(super) u: [Vector; 3],
    /// Half extents along the axes.
    pub(super) h: [f64; 3],
    /// Its radius projected on each object axis.
    rw: [f64; 3],
}

impl Obb {
    /// The box of half extents `half` about `c`, its axes those of `rel`'s rotation.
    pub(super) fn new(rel: &Pose, c: Vector, half: Vector) -> Self {
        let u = [
            rel.rotation * Vector::X,
            rel.rotation * Vector::Y,
            rel.rotation * Vector::Z,
        ];
        let h = [half.x, half.y, half.z];
        let rw = [0, 1, 2].map(|k| (0..3).map(|i| h[i] * u[i][k].abs()).sum::<f64>());
        Obb { c, u, h, rw }
    }

    /// The box's extent along unit `n` beyond its centre's projection: with
    /// it, `n·x − (n·c + r)` for anything's least `n·x` is a lower bound on
    /// its gap to the box — returned as `n·c + r`.
    pub(super) fn axis_reach(&self, n: Vector) -> f64 {
        n.dot(self.c)
            + (0..3)
                .map(|i| self.h[i] * n.dot(self.u[i]).abs())
                .sum::<f64>()
    }

    /// A lower bound on the gap to a node's box (the object's and the box's
    /// axes), at least 0 — or, once the bound found so far exceeds `stop`,
    /// that partial bound (> `stop`): a caller that prunes what exceeds its
    /// `stop` prunes the same nodes and orders the others the same (the full
    /// bound is the maximum over the axes, so it exceeds `stop` too).
    pub(super) fn node_gap(&self, node: &parry3d_f64::partitioning::BvhNode, stop: f64) -> f64 {
        let (c, u, h) = (self.c, &self.u, &self.h);
        let (lo, hi) = (node.mins(), node.maxs());
        let m = (lo + hi) * 0.5;
        let e = (hi - lo) * 0.5;
        let d = c - m;
        let mut gap = f64::NEG_INFINITY;
        for k in 0..3 {
            gap = gap.max(d[k].abs() - e[k] - self.rw[k]);
        }
        if gap > stop {
            return gap;
        }
        for i in 0..3 {
            let re = e.x * u[i].x.abs() + e.y * u[i].y.abs() + e.z * u[i].z.abs();
            gap = gap.max(d.dot(u[i]).abs() - h[i] - re);
            if gap > stop {
                return gap;
            }
        }
        gap.max(0.0)
    }

    /// A lower bound on the gap to a triangle (its unit normal `n`, parry's
    /// `Triangle::normal`, and the box's axes); negative when they overlap on
    /// every one of those axes. Once the bound exceeds `stop` it is returned
    /// as found so far (> `stop`, as [`Obb::node_gap`]).
    pub(super) fn triangle_gap(
        &self,
        tri: &parry3d_f64::shape::Triangle,
        n: Option<Vector>,
        stop: f64,
    ) -> f64 {
        let (c, u, h) = (self.c, &self.u, &self.h);
        let mut gap = f64::NEG_INFINITY;
        if let Some(n) = n {
            let r = (0..3).map(|i| h[i] * n.dot(u[i]).abs()).sum::<f64>();
            gap = gap.max((c - tri.a).dot(n).abs() - r);
            if gap > stop {
                return gap;
            }
        }
        for i in 0..3 {
            let (pa, pb, pcv) = (tri.a.dot(u[i]), tri.b.dot(u[i]), tri.c.dot(u[i]));
            let (tlo, thi) = (pa.min(pb).min(pcv), pa.max(pb).max(pcv));
            let cc = c.dot(u[i]);
            gap = gap.max((tlo - (cc + h[i])).max((cc - h[i]) - thi));
            if gap > stop {
                return gap;
            }
        }
        gap
    }
}
