//! Automatic grasp planning — the thesis's own future work (§5.5: choosing the
//! palm placement and the finger order automatically): palm poses are sampled
//! around the object, the finger search order is chosen by a rule, the two
//! stages of Ch. 5 run at each pose, and the force-closure grasps are ranked
//! by ε and made pairwise distinct.
//!
//! **Approaches.** Attempt `k` is sample `k / (rolls · standoffs)` of an
//! area-weighted stream of surface points (triangle by area, point uniform in
//! it; [`SplitMix64`] seeded with the seed), roll `(k / standoffs) % rolls`
//! (`360° · r / rolls` about the approach axis) and standoff `k % standoffs`.
//! The palm's approach axis ([`approach_axis`]) is turned onto the inward
//! normal of the sample's triangle, its aim point (the palm's centre in the
//! plane across that axis) put on the normal line through the sample, backed
//! off beyond the object and moved in along the line until the palm touches
//! (bisection; as the experiment generator does), then backed off by the
//! standoff. Attempt `k` depends on nothing but `k`, the seed and the inputs,
//! so results are the same for any thread count, `attempts = K` bounds the
//! work exactly, and a run stopped by its time budget reports the prefix of
//! attempts it finished — rerunning with that many attempts reproduces it.
//!
//! **Finger order** ([`auto_order`]): each finger's closing direction is its
//! fingertip's travel from the profile start to the profile end, in the palm
//! frame, projected onto the palm plane. First comes the finger most opposed
//! to the mean closing direction of the others (Rowdy's thumb, Prototype1's
//! thumb); then the others by how much they oppose that first finger (most
//! first), ties in hand order.
//!
//! **Distinct grasps**: two grasps are the same when their palm poses are
//! closer than `min_distance` (default a tenth of the object's bounding radius)
//! *and* turned by less than `min_angle_deg` (default 15°) from each other;
//! grasps are taken by decreasing ε (ties: lower attempt index first) and one
//! is kept only when it differs from every grasp kept before it.
//!
//! **Sizes**: tolerances (contact distance, sweep touch distance, touch
//! bisection) scale with the hand by powers of ten: `f = 10^round(log10(E /
//! 30))` for the hand's extent `E` at its open posture, so the thesis hands
//! (E ≈ 20–45 units) keep the defaults and a 0.2 m robot hand uses 1/100 of them.
//!
//! Frames: everything in the object frame (the object at the origin);
//! `palm_in_object` is the palm pose there; contacts with inward normals.

use super::report::ContactSource;
use super::{contacts_json, GraspResult, PlanError, PlanInput, Source};
use crate::collision::search::SearchOptions;
use crate::collision::{ConvexBody, Environment, Obstacle, Target};
use crate::geom::{cross, dot, norm, normalize, pose_of};
use crate::mechanics::{ConeSpec, TorqueScale};
use crate::model::hand::{Hand, JointProfile};
use crate::model::kinematics::{mul, origin, rot_axis, Mat4, IDENTITY};
use crate::model::shape::{LinkGeometry, Pose};
use crate::model::TriMesh;
use crate::util::SplitMix64;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// The planner's settings (the `settings` of a plan file; command-line flags
/// override them). Lengths in the object's units, after scaling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanSettings {
    /// Grasps wanted (ranked, distinct): at most this many are returned.
    pub grasps: usize,
    /// Seed of the surface-sample stream.
    pub seed: u64,
    /// Approaches tried, exactly (attempt indices `0..attempts`).
    pub attempts: usize,
    /// Stop starting attempts after this many seconds (the finished prefix is reported).
    pub time_budget_s: Option<f64>,
    /// Roll angles per sample (evenly spaced about the approach axis).
    pub rolls: usize,
    /// Palm standoffs tried per sample and roll (length units; 0 = touching).
    pub standoffs: Vec<f64>,
    /// Palm positions closer than this are one grasp unless turned by at least
    /// `min_angle_deg` (default: a tenth of the object's bounding radius).
    pub min_distance: Option<f64>,
    /// See `min_distance`.
    pub min_angle_deg: f64,
    /// Keep only grasps whose closing motion (joints interpolated from the
    /// open posture) stays clear of the object and obstacles.
    pub clear_closing: bool,
    /// Run stage 2 (improve ε) after force closure.
    pub improve: bool,
    /// Steps of every joint profile (default: the hand's). The search makes
    /// about `(steps + 1)^(joints − 1)` sweeps per finger, so this is the
    /// main speed/coverage trade-off for hands with many joints per finger.
    pub steps: Option<u32>,
    /// Sample only surface points whose outward normal lies within
    /// `max_deg` of `dir` (object frame): the palm, which approaches along
    /// the inward normal, then comes from the `dir` side, e.g.
    /// `(dir: (0, 0, 1), max_deg: 30)` = from above. Default: everywhere.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub approach_cone: Option<ApproachCone>,
}

/// A cone of approach directions (see [`PlanSettings::approach_cone`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApproachCone {
    /// Axis: the side the palm comes from (object frame; normalised).
    pub dir: [f64; 3],
    /// Half angle, degrees.
    pub max_deg: f64,
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self {
            grasps: 10,
            seed: 0,
            attempts: 64,
            time_budget_s: None,
            rolls: 4,
            standoffs: vec![0.0],
            min_distance: None,
            min_angle_deg: 15.0,
            clear_closing: true,
            improve: true,
            steps: None,
            approach_cone: None,
        }
    }
}

impl PlanSettings {
    /// Checks every value; `Err((field, message))`.
    pub fn check(&self) -> Result<(), (String, String)> {
        let s = self;
        if s.grasps == 0 {
            return Err(("grasps".into(), "must be ≥ 1".into()));
        }
        if s.attempts == 0 || s.attempts > 10_000_000 {
            return Err(("attempts".into(), "must be in 1..=10000000".into()));
        }
        if s.steps
            .is_some_and(|n| n == 0 || n > crate::model::hand::MAX_PROFILE_STEPS)
        {
            return Err(("steps".into(), "must be in 1..=10000".into()));
        }
        if s.rolls == 0 || s.rolls > 360 {
            return Err(("rolls".into(), "must be in 1..=360".into()));
        }
        if s.standoffs.len() > 64 || s.standoffs.iter().any(|v| *v < 0.0) {
            return Err(("standoffs".into(), "at most 64 values, each ≥ 0".into()));
        }
        if let Some(b) = s.time_budget_s {
            if !(b > 0.0) {
                return Err(("time_budget_s".into(), "must be > 0".into()));
            }
        }
        if let Some(d) = s.min_distance {
            if d < 0.0 {
                return Err(("min_distance".into(), "must be ≥ 0".into()));
            }
        }
        if !(s.min_angle_deg >= 0.0) {
            return Err(("min_angle_deg".into(), "must be ≥ 0".into()));
        }
        if let Some(c) = &s.approach_cone {
            if !(norm(c.dir) > 1e-12) {
                return Err(("approach_cone.dir".into(), "must not be zero".into()));
            }
            if !(0.0..=180.0).contains(&c.max_deg) {
                return Err((
                    "approach_cone.max_deg".into(),
                    "must be in [0, 180] degrees".into(),
                ));
            }
        }
        Ok(())
    }
}

/// Where an attempt put the palm.
#[derive(Debug, Clone, PartialEq, Serialize)]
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

/// One planned grasp, as `simrun plan --json` writes it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedGrasp {
    /// 1 = best ε.
    pub rank: usize,
    /// Palm pose in the object frame (`xyz`, `rpy` radians).
    pub palm_in_object: Pose,
    /// Joint values per finger (every finger: unused ones at their open posture).
    pub joints: BTreeMap<String, Vec<f64>>,
    /// Force closure of the contacts (re-evaluated, never assumed).
    pub force_closure: bool,
    /// Largest-ball ε of the contacts (torque scale `contacts.torque_scale`).
    pub epsilon: f64,
    /// The contacts as a `simrun quality` request.
    pub contacts: serde_json::Value,
    /// Which body made each contact.
    pub contact_sources: Vec<ContactSource>,
    /// Fingers whose candidates are in the grasp.
    pub fingers_used: Vec<String>,
    /// Whether the closing path is clear (always true with `clear_closing`).
    pub closing_clear: bool,
    /// Planning time of this attempt, seconds.
    pub time_s: f64,
    /// The approach that produced it.
    pub approach: ApproachReport,
    /// The palm pose exactly (object frame; `palm_in_object` rounds it
    /// through roll-pitch-yaw).
    #[serde(skip)]
    pub palm: Mat4,
    /// The two-stage result of the attempt (contacts, stages, joints).
    #[serde(skip)]
    pub result: GraspResult,
}

/// What a planning run found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    /// Hand name.
    pub hand: String,
    /// Object name (file).
    pub object: String,
    /// Seed.
    pub seed: u64,
    /// Threads used (results do not depend on it).
    pub threads: usize,
    /// Attempts finished (a prefix `0..attempts`; fewer than asked when the
    /// time budget stopped the run).
    pub attempts: usize,
    /// Attempts asked for.
    pub attempts_requested: usize,
    /// Whether the time budget stopped the run.
    pub stopped_by_budget: bool,
    /// Wall time, seconds.
    pub time_s: f64,
    /// Finished attempts that reached force closure (before distinctness).
    pub force_closure_attempts: usize,
    /// Attempts whose palm could not be placed (line missed the object or
    /// the palm met an obstacle first).
    pub unplaced_attempts: usize,
    /// Force-closure attempts dropped because their closing path collides.
    pub closing_rejected: usize,
    /// Force-closure attempts dropped because a link — often of a finger the
    /// grasp does not use, left at its open posture — is inside the object
    /// or an obstacle at the grasp.
    pub inside_rejected: usize,
    /// Where those closing paths collide first (`"FINGER link L with WHAT"`)
    /// and which links were inside (`"FINGER link L inside at the grasp"`) → count.
    pub closing_hits: BTreeMap<String, usize>,
    /// Seconds from the start to the end of the first attempt (in index
    /// order) that gave a kept-quality grasp; null when none did.
    pub first_grasp_s: Option<f64>,
    /// Finger search order used (names).
    pub search_order: Vec<String>,
    /// The open posture used per finger (profile starts), and which fingers'
    /// hand-file starts were replaced because they overlapped the hand.
    pub open_posture: BTreeMap<String, Vec<f64>>,
    /// Fingers whose start posture was replaced by the automatic open posture.
    pub open_posture_replaced: Vec<String>,
    /// Tolerance scale `f` (see the module docs).
    pub length_scale: f64,
    /// The distinctness thresholds used.
    pub min_distance: f64,
    /// See `min_distance`.
    pub min_angle_deg: f64,
    /// Warnings (object size against hand size, open meshes, …).
    pub warnings: Vec<String>,
    /// Ranked, distinct grasps.
    pub grasps: Vec<PlannedGrasp>,
    /// The search order as finger indices.
    #[serde(skip)]
    pub order: Vec<usize>,
    /// The joint profiles searched (open posture as their starts; `steps` applied).
    #[serde(skip)]
    pub profiles: Vec<Vec<JointProfile>>,
}

/// Everything the planner needs besides the settings.
pub struct Planner<'a> {
    /// The hand.
    pub hand: &'a Hand,
    /// The object (object frame).
    pub object: &'a TriMesh,
    /// Object name for the report.
    pub object_name: String,
    /// Cone linearisation.
    pub spec: ConeSpec,
    /// Friction coefficient.
    pub mu: f64,
    /// Torque scale.
    pub torque_scale: TorqueScale,
    /// Obstacles in the object frame (e.g. a floor): no link may touch them.
    pub obstacles: Vec<(Mat4, LinkGeometry)>,
    /// Settings.
    pub settings: PlanSettings,
}

/// The palm-frame axis along which the hand grasps: of ±x, ±y, ±z the one
/// closest to the direction from the palm's centre to the mean fingertip
/// frame at half closure (every joint halfway along its profile; fully closed
/// fingers curl back past the palm).
pub fn approach_axis(hand: &Hand) -> [f64; 3] {
    let (lo, hi) = hand.palm.mesh.bbox();
    let c = if hand.palm.mesh.vertices.is_empty() {
        [0.0; 3]
    } else {
        [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0)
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
    let mut best = axes[0];
    for a in axes {
        if dot(a, m) > dot(best, m) + 1e-12 {
            best = a;
        }
    }
    best
}

/// The palm's aim point: its centre with the approach component removed
/// (palm frame).
fn aim_point(hand: &Hand, axis: [f64; 3]) -> [f64; 3] {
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
/// the others first, then by opposition to it).
pub fn auto_order(hand: &Hand, profiles: &[Vec<JointProfile>]) -> Vec<usize> {
    let n = hand.fingers.len();
    if n <= 1 {
        return (0..n).collect();
    }
    let axis = approach_axis(hand);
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
    o.sweep.touch *= f;
    o
}

/// The open posture: the hand's profiles, with each finger whose start
/// posture overlaps the palm or another finger's start posture (rows attached
/// to the palm excepted) restarted at its opening limits (each joint at the
/// limit away from its profile's end). Returns the profiles and the fingers changed.
pub fn open_profiles(hand: &Hand) -> (Vec<Vec<JointProfile>>, Vec<usize>) {
    let mut profiles: Vec<Vec<JointProfile>> =
        hand.fingers.iter().map(|f| f.profiles.clone()).collect();
    let bodies: Vec<Vec<ConvexBody>> = hand
        .fingers
        .iter()
        .map(crate::collision::search::finger_bodies)
        .collect();
    let palm = ConvexBody::from_geometry(&hand.palm);
    let overlaps = |profiles: &[Vec<JointProfile>], f: usize| -> bool {
        let mut palm_env = Environment::default();
        palm_env.push(pose_of(&IDENTITY), palm.clone());
        let mut others = Environment::default();
        for (g, fin) in hand.fingers.iter().enumerate() {
            if g == f {
                continue;
            }
            let q: Vec<f64> = profiles[g].iter().map(|p| p.start).collect();
            for (b, fr) in bodies[g].iter().zip(fin.frames(&IDENTITY, &q)) {
                others.push(pose_of(&fr), b.clone());
            }
        }
        let fin = &hand.fingers[f];
        let q: Vec<f64> = profiles[f].iter().map(|p| p.start).collect();
        fin.frames(&IDENTITY, &q)
            .iter()
            .zip(&bodies[f])
            .enumerate()
            .any(|(k, (fr, b))| {
                let p = pose_of(fr);
                !b.is_empty()
                    && ((k >= fin.palm_rows && palm_env.intersects(b, &p))
                        || others.intersects(b, &p))
            })
    };
    let mut changed = Vec::new();
    for f in 0..hand.fingers.len() {
        if !overlaps(&profiles, f) {
            continue;
        }
        for (p, l) in profiles[f].iter_mut().zip(hand.fingers[f].limits()) {
            p.start = if p.end >= p.start { l.0 } else { l.1 };
        }
        changed.push(f);
    }
    (profiles, changed)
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
fn surface_samples(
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

/// The rotation angle between two poses' orientations, degrees.
fn angle_between(a: &Mat4, b: &Mat4) -> f64 {
    let mut tr = 0.0;
    for i in 0..3 {
        for k in 0..3 {
            tr += a[k][i] * b[k][i];
        }
    }
    ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos().to_degrees()
}

struct Attempt {
    /// A link (of a used or an unused finger) inside the object or an
    /// obstacle at the final posture: `"FINGER link L"`.
    inside: Option<String>,
    palm: Option<Mat4>,
    result: Option<GraspResult>,
    time_s: f64,
    done_at_s: f64,
    approach: ApproachReport,
}

impl Planner<'_> {
    /// Plans: tries the approaches on `threads` threads and returns the
    /// ranked, distinct force-closure grasps (see the module docs).
    pub fn run(&self, threads: usize) -> Result<PlanReport, PlanError> {
        let t0 = Instant::now();
        let set = &self.settings;
        let hand = self.hand;
        let (mut profiles, replaced) = open_profiles(hand);
        if let Some(n) = set.steps {
            for p in profiles.iter_mut().flatten() {
                p.steps = n;
            }
        }
        let order = auto_order(hand, &profiles);
        let extent = hand_extent(hand, &profiles);
        let f = length_scale(extent);
        let search = scaled_search(f);
        let axis = approach_axis(hand);
        let aim = aim_point(hand, axis);
        let (lo, hi) = self.object.bbox();
        let centre = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
        let radius = self
            .object
            .vertices
            .iter()
            .map(|v| norm([v[0] - centre[0], v[1] - centre[1], v[2] - centre[2]]))
            .fold(0.0, f64::max);
        let mut warnings = Vec::new();
        if extent > 0.0 && (2.0 * radius > 10.0 * extent || 2.0 * radius < 0.05 * extent) {
            warnings.push(format!(
                "the object ({:.4} across) is far {} than the hand ({:.4} across): check --scale and the units",
                2.0 * radius,
                if 2.0 * radius > extent { "larger" } else { "smaller" },
                extent
            ));
        }
        if !self.object.is_closed() {
            warnings.push(format!(
                "{}: the mesh is not closed ({} open edges): planned on as is — contacts and penetration are tested on its triangles, but a link wholly inside it near a hole may go unseen",
                self.object_name,
                self.object.open_edge_count()
            ));
        }
        let min_distance = set.min_distance.unwrap_or(0.1 * radius);
        let rolls = set.rolls.max(1);
        let standoffs = if set.standoffs.is_empty() {
            vec![0.0]
        } else {
            set.standoffs.clone()
        };
        let per_sample = rolls * standoffs.len();
        let samples = surface_samples(
            self.object,
            set.seed,
            set.attempts.div_ceil(per_sample),
            set.approach_cone.as_ref(),
        );
        if samples.is_empty() {
            return Err(PlanError::NoSurface(match set.approach_cone {
                Some(c) => format!(
                    "no triangle of {} faces within {}° of the approach cone's direction {:?}",
                    self.object_name, c.max_deg, c.dir
                ),
                None => format!("{}: the mesh has no triangle with area", self.object_name),
            }));
        }
        let palm_body = ConvexBody::from_geometry(&hand.palm);
        let threads = threads.max(1);
        let next = AtomicUsize::new(0);
        let results: Mutex<Vec<(usize, Attempt)>> = Mutex::new(Vec::new());
        let first_error: Mutex<Option<PlanError>> = Mutex::new(None);
        let budget = set.time_budget_s;
        let stopped = std::sync::atomic::AtomicBool::new(false);
        std::thread::scope(|scope| {
            for _ in 0..threads {
                scope.spawn(|| {
                    let target = match Target::new(self.object, &IDENTITY) {
                        Ok(t) => t,
                        Err(e) => {
                            first_error.lock().unwrap().get_or_insert(e.into());
                            return;
                        }
                    };
                    let mut obstacles = Environment::default();
                    for (pose, g) in &self.obstacles {
                        obstacles.push(pose_of(pose), ConvexBody::from_geometry(g));
                    }
                    loop {
                        if let Some(b) = budget {
                            if t0.elapsed().as_secs_f64() >= b {
                                stopped.store(true, Ordering::Relaxed);
                                break;
                            }
                        }
                        if first_error.lock().unwrap().is_some() {
                            break;
                        }
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= set.attempts {
                            break;
                        }
                        let (point, normal) = samples[k / per_sample];
                        let roll_deg =
                            360.0 * ((k / standoffs.len()) % rolls) as f64 / rolls as f64;
                        let standoff = standoffs[k % standoffs.len()];
                        let approach = ApproachReport {
                            attempt: k,
                            point,
                            normal,
                            roll_deg,
                            standoff,
                        };
                        let ta = Instant::now();
                        target.clear_hints();
                        let palm = self.place_palm(
                            &target,
                            &obstacles,
                            &palm_body,
                            axis,
                            aim,
                            &approach,
                            radius + extent,
                            f,
                        );
                        let result = match palm {
                            None => None,
                            Some(palm) => {
                                let input = PlanInput {
                                    hand,
                                    object: self.object,
                                    object_pose: IDENTITY,
                                    palm,
                                    order: order.clone(),
                                    profiles: profiles.clone(),
                                    spec: self.spec,
                                    mu: self.mu,
                                    torque_scale: self.torque_scale,
                                    search,
                                    volume: false,
                                    obstacles: self.obstacles.clone(),
                                };
                                match plan_on_stages(&input, &target, set.improve) {
                                    Ok(r) => Some(r),
                                    Err(e) => {
                                        first_error.lock().unwrap().get_or_insert(e);
                                        break;
                                    }
                                }
                            }
                        };
                        let inside = match (&result, palm) {
                            (Some(r), Some(palm)) => {
                                self.link_inside(&target, &obstacles, &palm, &r.final_joints)
                            }
                            _ => None,
                        };
                        let attempt = Attempt {
                            inside,
                            palm,
                            result,
                            time_s: ta.elapsed().as_secs_f64(),
                            done_at_s: t0.elapsed().as_secs_f64(),
                            approach,
                        };
                        results.lock().unwrap().push((k, attempt));
                    }
                });
            }
        });
        if let Some(e) = first_error.into_inner().unwrap() {
            return Err(e);
        }
        let mut results = results.into_inner().unwrap();
        results.sort_by_key(|(k, _)| *k);
        // The finished prefix.
        let mut done = 0;
        for (k, _) in &results {
            if *k != done {
                break;
            }
            done += 1;
        }
        results.truncate(done);
        let mut fc: Vec<(f64, usize, &Attempt)> = Vec::new();
        let (mut unplaced, mut closing_rejected, mut inside_rejected) = (0, 0, 0);
        let mut closing_hits = BTreeMap::new();
        let mut first_grasp_s = None;
        for (k, a) in &results {
            let Some(r) = &a.result else {
                unplaced += 1;
                continue;
            };
            let Some(last) = r.stages.last() else {
                continue;
            };
            if !(r.failure.is_none() && last.force_closure) {
                continue;
            }
            if let Some(l) = &a.inside {
                inside_rejected += 1;
                *closing_hits
                    .entry(format!("{l} inside at the grasp"))
                    .or_insert(0) += 1;
                continue;
            }
            if let (true, Some(h)) = (set.clear_closing, &r.closing_hit) {
                closing_rejected += 1;
                *closing_hits
                    .entry(format!("{} link {} with {}", h.finger, h.link, h.with))
                    .or_insert(0) += 1;
                continue;
            }
            if first_grasp_s.is_none() {
                first_grasp_s = Some(a.done_at_s);
            }
            fc.push((last.epsilon, *k, a));
        }
        let force_closure_attempts = fc.len() + closing_rejected + inside_rejected;
        fc.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let mut kept: Vec<(&Attempt, f64)> = Vec::new();
        for (eps, _, a) in &fc {
            if kept.len() >= set.grasps {
                break;
            }
            let p = a.palm.expect("planned attempts have a palm");
            let same = kept.iter().any(|(b, _)| {
                let q = b.palm.expect("kept attempts have a palm");
                let d = norm([0, 1, 2].map(|i| p[i][3] - q[i][3]));
                d < min_distance && angle_between(&p, &q) < set.min_angle_deg
            });
            if !same {
                kept.push((a, *eps));
            }
        }
        let grasps = kept
            .iter()
            .enumerate()
            .map(|(i, (a, eps))| self.grasp_report(i + 1, a, *eps))
            .collect();
        Ok(PlanReport {
            hand: hand.name.clone(),
            object: self.object_name.clone(),
            seed: set.seed,
            threads,
            attempts: done,
            attempts_requested: set.attempts,
            stopped_by_budget: stopped.load(Ordering::Relaxed) && done < set.attempts,
            time_s: t0.elapsed().as_secs_f64(),
            force_closure_attempts,
            unplaced_attempts: unplaced,
            closing_rejected,
            inside_rejected,
            closing_hits,
            first_grasp_s,
            search_order: order
                .iter()
                .map(|&i| hand.fingers[i].name.clone())
                .collect(),
            open_posture: hand
                .fingers
                .iter()
                .zip(&profiles)
                .map(|(fi, ps)| (fi.name.clone(), ps.iter().map(|p| p.start).collect()))
                .collect(),
            open_posture_replaced: replaced
                .iter()
                .map(|&i| hand.fingers[i].name.clone())
                .collect(),
            length_scale: f,
            min_distance,
            min_angle_deg: set.min_angle_deg,
            warnings,
            grasps,
            order,
            profiles,
        })
    }

    /// The palm pose of an approach: aim point on the normal line, moved in
    /// from `reach` beyond the sample until the palm touches the object, then
    /// backed off by the standoff. None when the line misses the object or
    /// the palm meets an obstacle.
    #[allow(clippy::too_many_arguments)]
    fn place_palm(
        &self,
        target: &Target,
        obstacles: &Environment,
        palm: &ConvexBody,
        axis: [f64; 3],
        aim: [f64; 3],
        a: &ApproachReport,
        reach: f64,
        f: f64,
    ) -> Option<Mat4> {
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
        let hit = |s: f64| target.intersects(palm, &pose_of(&at(s)));
        let mut hi = 2.0 * reach + 1.0 * f;
        if hit(hi) {
            return None;
        }
        let step = (reach / 64.0).max(1e-6 * f);
        let mut s = hi;
        let mut lo = None;
        while s > -2.0 * reach {
            s -= step;
            if hit(s) {
                lo = Some(s);
                break;
            }
            hi = s;
        }
        let mut lo = lo?;
        while hi - lo > 1e-9 * f {
            let mid = 0.5 * (lo + hi);
            if hit(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let m = at(hi + a.standoff);
        if !obstacles.is_empty() && obstacles.intersects(palm, &pose_of(&m)) {
            return None;
        }
        Some(m)
    }

    /// The first link of the hand at `joints` that is inside the object or an
    /// obstacle (the search checks the fingers it uses; the others stand at
    /// their open posture unchecked).
    fn link_inside(
        &self,
        target: &Target,
        obstacles: &Environment,
        palm: &Mat4,
        joints: &[Vec<f64>],
    ) -> Option<String> {
        for (f, fin) in self.hand.fingers.iter().enumerate() {
            for (k, (fr, l)) in fin
                .frames(palm, &joints[f])
                .iter()
                .zip(&fin.links)
                .enumerate()
            {
                let b = ConvexBody::from_geometry(l);
                if b.is_empty() {
                    continue;
                }
                let p = pose_of(fr);
                if target.intersects(&b, &p)
                    || (!obstacles.is_empty() && obstacles.intersects(&b, &p))
                {
                    return Some(format!("{} link {k}", fin.name));
                }
            }
        }
        None
    }

    fn grasp_report(&self, rank: usize, a: &Attempt, eps: f64) -> PlannedGrasp {
        let r = a.result.as_ref().expect("kept attempts have a result");
        let hand = self.hand;
        let palm = a.palm.expect("kept attempts have a palm");
        PlannedGrasp {
            rank,
            palm_in_object: Pose::from_matrix(&palm),
            joints: hand
                .fingers
                .iter()
                .zip(&r.final_joints)
                .map(|(f, q)| (f.name.clone(), q.clone()))
                .collect(),
            force_closure: r.stages.last().map(|s| s.force_closure).unwrap_or(false),
            epsilon: eps,
            contacts: contacts_json(&r.contacts, self.spec, self.mu, r.torque_scale),
            contact_sources: r
                .contacts
                .iter()
                .map(|c| match c.source {
                    Source::Palm => ContactSource {
                        body: "palm".into(),
                        link: None,
                    },
                    Source::Finger(f, l) => ContactSource {
                        body: hand.fingers[f].name.clone(),
                        link: Some(l),
                    },
                })
                .collect(),
            fingers_used: r
                .fingers
                .iter()
                .zip(&hand.fingers)
                .filter(|(o, _)| o.joints.is_some())
                .map(|(_, f)| f.name.clone())
                .collect(),
            closing_clear: r.closing_hit.is_none(),
            time_s: a.time_s,
            approach: a.approach.clone(),
            palm,
            result: r.clone(),
        }
    }
}

/// Both stages, or stage 1 only when `improve` is false.
fn plan_on_stages(
    input: &PlanInput,
    target: &Target,
    improve: bool,
) -> Result<GraspResult, PlanError> {
    super::run_stages(input, target, improve)
}

fn one() -> f64 {
    1.0
}

/// A plan file (RON): `simrun plan PLAN.ron` (flags override its values);
/// batches and scenes use the same fields. Paths relative to the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    /// Hand: `.ron` hand file or `.urdf`.
    pub hand: String,
    /// Object mesh: STL or OBJ.
    pub object: String,
    /// Uniform scale applied to the object on load.
    #[serde(default = "one")]
    pub scale: f64,
    /// Folder that URDF `package://` paths resolve against (then `ROS_PACKAGE_PATH`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub package_root: Option<String>,
    /// Contact model (default: the hand's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<super::scene::ContactSpec>,
    /// Torque scaling (default `MaxRadius`).
    #[serde(default)]
    pub torque_scale: super::scene::TorqueScaleSpec,
    /// A floor (object-frame z of its top face) no link may reach below.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<f64>,
    /// Planner settings.
    #[serde(default)]
    pub settings: PlanSettings,
}

/// A plan with its hand and object loaded and every value checked.
pub struct LoadedPlan {
    /// The hand.
    pub hand: Hand,
    /// The object (scaled).
    pub object: TriMesh,
    /// Object file as given.
    pub object_name: String,
    /// Cone linearisation and μ.
    pub spec: ConeSpec,
    /// μ.
    pub mu: f64,
    /// Torque scale.
    pub torque_scale: TorqueScale,
    /// Floor height, if any.
    pub floor: Option<f64>,
    /// Settings.
    pub settings: PlanSettings,
    /// Load warnings.
    pub warnings: Vec<String>,
}

impl LoadedPlan {
    /// Loads a plan file; errors name the file and the field.
    pub fn load(path: &std::path::Path) -> Result<Self, crate::error::LoadError> {
        let plan: PlanFile = crate::error::read_ron(path)?;
        let dir = path.parent().unwrap_or(std::path::Path::new("."));
        LoadedPlan::from_file(&plan, &path.display().to_string(), dir)
    }

    /// Checks and loads `plan` (`file` names it in errors; paths relative to `dir`).
    pub fn from_file(
        plan: &PlanFile,
        file: &str,
        dir: &std::path::Path,
    ) -> Result<Self, crate::error::LoadError> {
        use crate::error::LoadError;
        let err = |place: &str, m: String| LoadError::new(file, place, m);
        if let Some(place) = crate::finite::first_non_finite(plan) {
            return Err(err(&place, "value is not finite (NaN or infinite)".into()));
        }
        plan.settings
            .check()
            .map_err(|(f, m)| err(&format!("settings.{f}"), m))?;
        if !(plan.scale > 0.0) {
            return Err(err("scale", "must be finite and positive".into()));
        }
        let root = plan.package_root.as_ref().map(|r| dir.join(r));
        let hand = Hand::load(&dir.join(&plan.hand), root.as_deref())
            .map_err(|e| err("hand", e.to_string()))?;
        if hand.fingers.is_empty() {
            return Err(err("hand", "the hand has no fingers".into()));
        }
        let object = TriMesh::load(&dir.join(&plan.object), plan.scale)
            .map_err(|e| err("object", e.to_string()))?;
        if object.triangles.is_empty() {
            return Err(err(
                "object",
                format!("{}: the mesh has no triangles", plan.object),
            ));
        }
        let (spec, mu) =
            super::scene::cone_spec(&hand, plan.contact.as_ref()).map_err(|(p, m)| err(&p, m))?;
        let torque_scale = match plan.torque_scale {
            super::scene::TorqueScaleSpec::MaxRadius => TorqueScale::MaxRadius,
            super::scene::TorqueScaleSpec::None => TorqueScale::None,
            super::scene::TorqueScaleSpec::Value(v) if v > 0.0 => TorqueScale::Value(v),
            super::scene::TorqueScaleSpec::Value(_) => {
                return Err(err("torque_scale", "must be positive".into()))
            }
        };
        let warnings = hand.warnings.clone();
        Ok(LoadedPlan {
            hand,
            object,
            object_name: plan.object.clone(),
            spec,
            mu,
            torque_scale,
            floor: plan.floor,
            settings: plan.settings.clone(),
            warnings,
        })
    }

    /// The planner over this plan.
    pub fn planner(&self) -> Planner<'_> {
        Planner {
            hand: &self.hand,
            object: &self.object,
            object_name: self.object_name.clone(),
            spec: self.spec,
            mu: self.mu,
            torque_scale: self.torque_scale,
            obstacles: self
                .floor
                .map(super::scene::floor_obstacle)
                .into_iter()
                .collect(),
            settings: self.settings.clone(),
        }
    }
}
