//! Approach sampling and palm placement: area-weighted surface samples (in
//! an optional cone of directions), the palm turned onto a sample's inward
//! normal and moved in along it until it touches ([`touching_offset`], the
//! one palm-placing bisection of grasplab: the experiment generator uses it
//! too).

use super::settings::ApproachCone;
use crate::collision::{ConvexBody, Environment, Obstacle, Target};
use crate::geom::{cross, dot, norm, normalize, pose_of};
use crate::model::kinematics::{mul, rot_axis, Mat4, IDENTITY};
use crate::model::TriMesh;
use crate::util::SplitMix64;
use serde::{Deserialize, Serialize};

/// Where an attempt put the palm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApproachReport {
    /// Attempt index.
    pub attempt: usize,
    /// Surface sample (object frame).
    pub point: [f64; 3],
    /// Outward normal of the sample's triangle.
    pub normal: [f64; 3],
    /// Roll about the approach axis, degrees.
    pub roll_deg: f64,
    /// Palm standoff beyond touching (length units).
    pub standoff: f64,
}

/// The rotation taking unit `a` onto unit `b` (the shortest one; a half turn
/// about an axis across `a` when they are opposite).
fn rotation_between(a: [f64; 3], b: [f64; 3]) -> Mat4 {
    let c = dot(a, b);
    if c > 1.0 - 1e-15 {
        return IDENTITY;
    }
    if c < -1.0 + 1e-12 {
        let t = if a[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        return rot_axis(normalize(cross(a, t)), std::f64::consts::PI);
    }
    let v = cross(a, b);
    rot_axis(normalize(v), norm(v).atan2(c))
}

/// Area-weighted surface samples: `(point, outward unit normal)`; with a
/// cone, only triangles whose outward normal lies in it (weight 0 else).
pub(super) fn surface_samples(
    mesh: &TriMesh,
    seed: u64,
    count: usize,
    cone: Option<&ApproachCone>,
) -> Vec<([f64; 3], [f64; 3])> {
    let mut cdf = Vec::with_capacity(mesh.triangles.len());
    let mut total = 0.0;
    let inside = |i: usize| match cone {
        None => true,
        Some(c) => {
            let n = mesh.area_normal(i);
            let (a, b) = (norm(n), norm(c.dir));
            a > 0.0
                && (dot(n, c.dir) / (a * b))
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees()
                    <= c.max_deg
        }
    };
    for i in 0..mesh.triangles.len() {
        if inside(i) {
            total += mesh.double_area(i);
        }
        cdf.push(total);
    }
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::with_capacity(count);
    if !(total > 0.0) {
        return out;
    }
    while out.len() < count {
        let u = rng.next_f64() * total;
        let i = cdf.partition_point(|&c| c <= u).min(cdf.len() - 1);
        let (r1, r2) = (rng.next_f64(), rng.next_f64());
        let s = r1.sqrt();
        let [a, b, c] = mesh.triangles[i].map(|k| mesh.vertices[k as usize]);
        let p = [0, 1, 2].map(|k| (1.0 - s) * a[k] + s * (1.0 - r2) * b[k] + s * r2 * c[k]);
        let n = mesh.area_normal(i);
        if norm(n) > 0.0 && inside(i) {
            out.push((p, normalize(n)));
        }
    }
    out
}

/// The smallest offset along a line at which a body no longer touches:
/// starting at `from` (where `hits(from)` must be false), step down by `step`
/// until `hits` turns true (but not below `floor`), then bisect the boundary
/// to `tol`. Returns the free side of the boundary, or None when `hits(from)`
/// is true or nothing is hit above `floor`.
///
/// Tests it can prove free are skipped: `clear(s)` is a lower bound on the
/// body's distance to what it can hit at offset `s` (a free one; 0 when
/// unknown), and the line moves every point of the body by exactly the change
/// of offset, so the steps less than that below `s` cannot hit (nor get
/// wholly inside without crossing a surface). The same steps are taken, so
/// the result does not depend on `clear`.
pub fn touching_offset(
    from: f64,
    step: f64,
    floor: f64,
    tol: f64,
    hits: impl Fn(f64) -> bool,
    clear: impl Fn(f64) -> f64,
) -> Option<f64> {
    let mut hi = from;
    if hits(hi) {
        return None;
    }
    // Offsets above `free_below` are proven free; a clearance is asked for
    // again only while the last one saved at least two tests.
    let mut c = clear(hi);
    let mut free_below = hi - c;
    let mut s = hi;
    let mut lo = None;
    while s > floor {
        s -= step;
        if s > free_below {
            hi = s;
            continue;
        }
        if hits(s) {
            lo = Some(s);
            break;
        }
        hi = s;
        if c >= 2.0 * step {
            c = clear(s);
            free_below = s - c;
        }
    }
    let mut lo = lo?;
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if hits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(hi)
}

/// What palm placement needs of a run (object frame; lengths in object units).
pub(super) struct Placement<'a> {
    /// The object.
    pub target: &'a Target,
    /// Obstacles (e.g. a floor).
    pub obstacles: &'a Environment,
    /// The palm's convex body.
    pub palm: &'a ConvexBody,
    /// The palm-frame approach axis.
    pub axis: [f64; 3],
    /// The palm-frame aim point.
    pub aim: [f64; 3],
    /// Start this far out along the normal (object radius + hand extent).
    pub reach: f64,
    /// The decade tolerance scale.
    pub f: f64,
}

impl Placement<'_> {
    /// The palm pose of an approach: aim point on the normal line, moved in
    /// from `reach` beyond the sample until the palm touches the object, then
    /// backed off by the standoff. None when the line misses the object or
    /// the palm meets an obstacle.
    pub fn palm(&self, a: &ApproachReport) -> Option<Mat4> {
        let (axis, aim, reach, f) = (self.axis, self.aim, self.reach, self.f);
        let inward = a.normal.map(|v| -v);
        let r = mul(
            &rot_axis(inward, a.roll_deg.to_radians()),
            &rotation_between(axis, inward),
        );
        let ra = [0, 1, 2].map(|i| r[i][0] * aim[0] + r[i][1] * aim[1] + r[i][2] * aim[2]);
        let at = |s: f64| {
            let mut m = r;
            for i in 0..3 {
                m[i][3] = a.point[i] + a.normal[i] * s - ra[i];
            }
            m
        };
        let hit = |s: f64| self.target.intersects(self.palm, &pose_of(&at(s)));
        // The palm moves along the unit normal: its distance bounds how far.
        let clear = |s: f64| {
            self.target
                .distance(self.palm, &pose_of(&at(s)), 4.0 * reach + f)
        };
        let step = (reach / 64.0).max(1e-6 * f);
        let hi = touching_offset(
            2.0 * reach + 1.0 * f,
            step,
            -2.0 * reach,
            1e-9 * f,
            hit,
            clear,
        )?;
        let m = at(hi + a.standoff);
        if !self.obstacles.is_empty() && self.obstacles.intersects(self.palm, &pose_of(&m)) {
            return None;
        }
        Some(m)
    }
}
