//! Hand analysis, done once per run before any attempt: the approach axis
//! and aim point of the palm, the automatic finger order, the hand's extent
//! and the decade tolerance scale, and the automatic open posture.

use crate::collision::search::SearchOptions;
use crate::collision::{ConvexBody, Environment, Obstacle, Target};
use crate::geom::{dot, norm, normalize, pose_of};
use crate::model::hand::{Hand, JointProfile};
use crate::model::kinematics::{origin, Mat4, IDENTITY};

/// The palm-frame axis along which the hand grasps: of ±x, ±y, ±z the one
/// along which the mean fingertip frame at half closure (every joint halfway
/// along its profile; fully closed fingers curl back past the palm) stands
/// farthest out beyond the face of the palm's bounding box — the palm's
/// centre to the mean tip, projected on the axis, less the box's half extent
/// along it (0 without palm geometry). The object is grasped where the
/// fingertips are, in front of a palm face: for fingers standing up from a
/// palm (the thesis hands) that is the face they stand on; for fingers that
/// extend along the palm and curl over its front (a humanoid hand: the
/// gymnasium Shadow, whose half-closed tips are 6.5 cm above the palm's
/// centre but only 0.7 cm beyond its top face, and 3.6 cm in front of its
/// 1.7 cm-thick front face) it is the palm's front. Measured on the thesis
/// hands, robot16, Allegro and the Robotiq 2F-85, whose axes the plain
/// nearest-direction rule gave too.
pub fn approach_axis(hand: &Hand) -> [f64; 3] {
    let (lo, hi) = hand.palm.mesh.bbox();
    // The palm box's centre and half extents (none without palm geometry).
    let (c, half) = if hand.palm.mesh.vertices.is_empty() {
        ([0.0; 3], [0.0; 3])
    } else {
        (
            [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0),
            [0, 1, 2].map(|k| (hi[k] - lo[k]) / 2.0),
        )
    };
    let mut m = [0.0; 3];
    for f in &hand.fingers {
        let q: Vec<f64> = f.profiles.iter().map(|p| 0.5 * (p.start + p.end)).collect();
        let tip = origin(f.frames(&IDENTITY, &q).last().unwrap_or(&IDENTITY));
        for k in 0..3 {
            m[k] += tip[k] - c[k];
        }
    }
    let axes: [[f64; 3]; 6] = [
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
    ];
    if norm(m) < 1e-12 {
        return axes[0];
    }
    let n = hand.fingers.len() as f64;
    // How far the mean tip stands beyond the palm's face along `a`.
    let beyond = |a: [f64; 3]| dot(a, m) / n - dot(a.map(f64::abs), half);
    let mut best = axes[0];
    for a in axes {
        if beyond(a) > beyond(best) + 1e-12 {
            best = a;
        }
    }
    best
}

/// The palm's aim point: its centre with the approach component removed
/// (palm frame).
pub(super) fn aim_point(hand: &Hand, axis: [f64; 3]) -> [f64; 3] {
    if hand.palm.mesh.vertices.is_empty() {
        return [0.0; 3];
    }
    let (lo, hi) = hand.palm.mesh.bbox();
    let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
    let along = dot(c, axis);
    [0, 1, 2].map(|k| c[k] - along * axis[k])
}

/// Fingertip closing directions in the palm plane (palm frame).
fn closing_directions(
    hand: &Hand,
    profiles: &[Vec<JointProfile>],
    axis: [f64; 3],
) -> Vec<[f64; 3]> {
    hand.fingers
        .iter()
        .zip(profiles)
        .map(|(f, ps)| {
            let tip = |q: Vec<f64>| origin(f.frames(&IDENTITY, &q).last().unwrap_or(&IDENTITY));
            let a = tip(ps.iter().map(|p| p.start).collect());
            let b = tip(ps.iter().map(|p| p.end).collect());
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let n = dot(d, axis);
            let d = [d[0] - n * axis[0], d[1] - n * axis[1], d[2] - n * axis[2]];
            if norm(d) > 1e-12 {
                normalize(d)
            } else {
                [0.0; 3]
            }
        })
        .collect()
}

/// The automatic finger search order (module docs: the finger most opposed to
/// the others first, then by opposition to it), the closing directions taken
/// in the plane normal to `axis`, the palm-frame approach axis the planner
/// uses (given, or [`approach_axis`]).
pub fn auto_order(hand: &Hand, profiles: &[Vec<JointProfile>], axis: [f64; 3]) -> Vec<usize> {
    let n = hand.fingers.len();
    if n <= 1 {
        return (0..n).collect();
    }
    let d = closing_directions(hand, profiles, axis);
    let opposition = |f: usize| {
        let mut m = [0.0; 3];
        for (g, dg) in d.iter().enumerate() {
            if g != f {
                for k in 0..3 {
                    m[k] += dg[k];
                }
            }
        }
        if norm(m) < 1e-12 {
            0.0
        } else {
            dot(d[f], normalize(m))
        }
    };
    let mut first = 0;
    let mut best = f64::INFINITY;
    for f in 0..n {
        let o = opposition(f);
        if o < best - 1e-9 {
            best = o;
            first = f;
        }
    }
    let mut rest: Vec<usize> = (0..n).filter(|&f| f != first).collect();
    // Stable sort: ties keep hand order. Cosines rounded so that fingers
    // symmetric up to rounding tie.
    rest.sort_by(|&a, &b| {
        let ca = (dot(d[a], d[first]) * 1e9).round();
        let cb = (dot(d[b], d[first]) * 1e9).round();
        ca.total_cmp(&cb)
    });
    let mut order = vec![first];
    order.extend(rest);
    order
}

/// The hand's extent: the diagonal of the bounding box of the palm mesh and
/// every link frame origin at posture `profiles` starts.
pub fn hand_extent(hand: &Hand, profiles: &[Vec<JointProfile>]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut add = |p: [f64; 3]| {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    };
    for v in &hand.palm.mesh.vertices {
        add(*v);
    }
    for (f, ps) in hand.fingers.iter().zip(profiles) {
        let q: Vec<f64> = ps.iter().map(|p| p.start).collect();
        for fr in f.frames(&IDENTITY, &q) {
            add(origin(&fr));
        }
        // The tip link's far end: its geometry's vertices.
        if let (Some(last), Some(fr)) = (f.links.last(), f.frames(&IDENTITY, &q).last()) {
            for v in &last.mesh.vertices {
                add([0, 1, 2]
                    .map(|r| fr[r][0] * v[0] + fr[r][1] * v[1] + fr[r][2] * v[2] + fr[r][3]));
            }
        }
    }
    if !lo[0].is_finite() {
        return 0.0;
    }
    norm([hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]])
}

/// The decade tolerance scale for a hand of extent `e` (module docs).
pub fn length_scale(e: f64) -> f64 {
    if !(e > 0.0 && e.is_finite()) {
        return 1.0;
    }
    10f64.powi((e / 30.0).log10().round() as i32)
}

/// The search options scaled by `f`.
pub fn scaled_search(f: f64) -> SearchOptions {
    let mut o = SearchOptions::default();
    o.contact_distance *= f;
    o.follower_gap *= f;
    o.sweep.touch *= f;
    o
}

/// The open posture: the hand's profiles, with each finger whose start
/// posture overlaps the palm or another finger's start posture (rows attached
/// to the palm excepted; fingers of one coupled mechanism — a leader and the
/// fingers that follow it — are not tested against each other) restarted at
/// its opening limits (each joint at the limit away from its profile's end).
/// Returns the profiles and the fingers changed.
pub fn open_profiles(hand: &Hand) -> (Vec<Vec<JointProfile>>, Vec<usize>) {
    let mut profiles: Vec<Vec<JointProfile>> =
        hand.fingers.iter().map(|f| f.profiles.clone()).collect();
    let starts = StartCheck::new(hand);
    let mut changed = Vec::new();
    for f in 0..hand.fingers.len() {
        if !starts.overlaps(&profiles, f) {
            continue;
        }
        open_at_limits(hand, &mut profiles[f], f);
        changed.push(f);
    }
    (profiles, changed)
}

/// Finger `f`'s profiles restarted at its opening limits: each joint at the
/// limit away from its profile's end; a joint whose profile does not move
/// (start = end) stays where it is (before, it went to its lower limit and
/// then swept its whole range).
fn open_at_limits(hand: &Hand, profiles: &mut [JointProfile], f: usize) {
    for (p, l) in profiles.iter_mut().zip(hand.fingers[f].limits()) {
        if p.end > p.start {
            p.start = l.0;
        } else if p.end < p.start {
            p.start = l.1;
        }
    }
}

/// The hand's collision bodies for testing start postures against each
/// other (palm frame) and against the object.
pub(super) struct StartCheck<'a> {
    hand: &'a Hand,
    bodies: Vec<Vec<ConvexBody>>,
    palm: ConvexBody,
    /// The finger each finger follows (cross-finger couplings).
    leader: Vec<Option<usize>>,
}

impl<'a> StartCheck<'a> {
    pub(super) fn new(hand: &'a Hand) -> Self {
        StartCheck {
            hand,
            bodies: hand
                .fingers
                .iter()
                .map(crate::collision::search::finger_bodies)
                .collect(),
            palm: ConvexBody::from_geometry(&hand.palm),
            leader: crate::synthesis::followers(hand).1,
        }
    }

    /// Whether finger `f` at its profile starts overlaps the palm (rows
    /// attached to it excepted) or another finger at its starts (fingers of
    /// one coupled mechanism excepted).
    fn overlaps(&self, profiles: &[Vec<JointProfile>], f: usize) -> bool {
        let hand = self.hand;
        let root = |f: usize| self.leader[f].unwrap_or(f);
        let mut palm_env = Environment::default();
        palm_env.push(pose_of(&IDENTITY), self.palm.clone());
        let mut others = Environment::default();
        for (g, fin) in hand.fingers.iter().enumerate() {
            if g == f || root(g) == root(f) {
                continue;
            }
            let q: Vec<f64> = profiles[g].iter().map(|p| p.start).collect();
            for (b, fr) in self.bodies[g].iter().zip(fin.frames(&IDENTITY, &q)) {
                others.push(pose_of(&fr), b.clone());
            }
        }
        let fin = &hand.fingers[f];
        let q: Vec<f64> = profiles[f].iter().map(|p| p.start).collect();
        fin.frames(&IDENTITY, &q)
            .iter()
            .zip(&self.bodies[f])
            .enumerate()
            .any(|(k, (fr, b))| {
                let p = pose_of(fr);
                !b.is_empty()
                    && ((k >= fin.palm_rows && palm_env.intersects(b, &p))
                        || others.intersects(b, &p))
            })
    }

    /// The first link of finger `f` at joint values `q` (palm at `palm`)
    /// for which `hits` holds, links without geometry skipped.
    pub(super) fn first_link(
        &self,
        f: usize,
        palm: &Mat4,
        q: &[f64],
        hits: impl Fn(&ConvexBody, &parry3d_f64::math::Pose) -> bool,
    ) -> Option<usize> {
        self.hand.fingers[f]
            .frames(palm, q)
            .iter()
            .zip(&self.bodies[f])
            .position(|(fr, b)| !b.is_empty() && hits(b, &pose_of(fr)))
    }

    /// Whether a link of finger `f` at its profile starts overlaps the
    /// object (`target`, object frame) with the palm at `palm`.
    fn inside(
        &self,
        profiles: &[Vec<JointProfile>],
        f: usize,
        palm: &Mat4,
        target: &Target,
    ) -> bool {
        let q: Vec<f64> = profiles[f].iter().map(|p| p.start).collect();
        self.first_link(f, palm, &q, |b, p| target.intersects(b, p))
            .is_some()
    }

    /// One attempt's open posture: each finger (not one that follows
    /// another) whose start posture at the placed `palm` overlaps the object
    /// — it could not move, and left there it is inside the object at the
    /// grasp — restarted at its opening limits where that posture is clear
    /// of the object, the palm and the other fingers. Returns the fingers
    /// changed; the grasp then closes from this posture (`pregrasp`).
    pub(super) fn open_clear_of(
        &self,
        profiles: &mut [Vec<JointProfile>],
        palm: &Mat4,
        target: &Target,
    ) -> Vec<usize> {
        let mut changed = Vec::new();
        for f in 0..self.hand.fingers.len() {
            if self.leader[f].is_some() || !self.inside(profiles, f, palm, target) {
                continue;
            }
            let before = profiles[f].clone();
            open_at_limits(self.hand, &mut profiles[f], f);
            if profiles[f] == before
                || self.inside(profiles, f, palm, target)
                || self.overlaps(profiles, f)
            {
                profiles[f] = before;
                continue;
            }
            changed.push(f);
        }
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Restarting at the opening limits moves each joint to the limit away
    /// from its profile's end, and leaves a joint whose profile does not
    /// move where it is.
    #[test]
    fn opening_limits_leave_a_joint_that_does_not_move() {
        let hand = Hand::load(std::path::Path::new("hands/three_finger.ron"), None).unwrap();
        let lims = hand.fingers[0].limits();
        assert!(lims.len() >= 2);
        let mut p = hand.fingers[0].profiles.clone();
        let mid = 0.5 * (lims[0].0 + lims[0].1);
        p[0] = JointProfile {
            start: mid,
            end: mid,
            steps: 4,
        };
        p[1] = JointProfile {
            start: lims[1].1,
            end: lims[1].0,
            steps: 4,
        };
        open_at_limits(&hand, &mut p, 0);
        assert_eq!(p[0].start, mid, "a still joint stays");
        assert_eq!(
            p[1].start, lims[1].1,
            "closing downwards: opens at the upper limit"
        );
    }
}
