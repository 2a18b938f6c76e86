//! The task actions of a scene file ([`Action`], [`Motion`]) and what the
//! controller keeps of them: stored grasps ([`StoredGrasp`], the squeezed closing
//! posture) and finished carries ([`Carry`]). Units follow the scene (length
//! units, seconds, radians unless a field says degrees).

use crate::model::shape::Pose;
use serde::{Deserialize, Serialize};

fn d_clearance() -> f64 {
    5.0
}
fn d_speed() -> f64 {
    40.0
}
fn d_slow() -> f64 {
    4.0
}
fn d_turn() -> f64 {
    90.0
}
fn d_close() -> f64 {
    0.6
}
fn d_squeeze() -> f64 {
    0.05
}
fn d_settle() -> f64 {
    0.25
}
fn d_gap() -> f64 {
    0.05
}
fn d_accel() -> f64 {
    200.0
}

/// Motion settings of pick-and-place actions (all have documented defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    /// Palm height (world z) at which everything is carried; required by
    /// pick-and-place.
    #[serde(default)]
    pub safe_z: Option<f64>,
    /// Distance above the grasp (or place) pose where the slow descent starts (default 5).
    #[serde(default = "d_clearance")]
    pub clearance: f64,
    /// Palm speed of free moves, length units / s (default 40).
    #[serde(default = "d_speed")]
    pub speed: f64,
    /// Palm speed of the final descents (default 4).
    #[serde(default = "d_slow")]
    pub slow_speed: f64,
    /// Palm turn rate, degrees / s (default 90).
    #[serde(default = "d_turn")]
    pub turn_speed_deg: f64,
    /// Time to close or open the fingers, s (default 0.6).
    #[serde(default = "d_close")]
    pub close_time: f64,
    /// Extra closing past the planned joint values, as fingertip travel in
    /// length units (default 0.05).
    #[serde(default = "d_squeeze")]
    pub squeeze: f64,
    /// Pause after closing and after opening, s (default 0.25).
    #[serde(default = "d_settle")]
    pub settle: f64,
    /// Height above the place pose at which the fingers open (default 0.05).
    #[serde(default = "d_gap")]
    pub release_gap: f64,
    /// Peak palm acceleration, length units / s² (default 200 ≈ 0.2 g): a move
    /// of length d lasts at least √(6d / max_accel) (the smoothstep's peak).
    #[serde(default = "d_accel")]
    pub max_accel: f64,
    /// Place by the body's measured pose in the hand (default false: by the
    /// replayed grasp transform, so in-hand slip shows in the placement).
    #[serde(default)]
    pub place_feedback: bool,
    /// Derive each synthesized grasp's squeeze from the grip force it needs
    /// (replaces `squeeze` for those grasps; see [`GripRule`]).
    #[serde(default)]
    pub grip: Option<GripRule>,
}

fn d_safety() -> f64 {
    1.0
}

/// The squeeze derived from the normal force a grasp needs. By the meaning of
/// ε (Ferrari–Canny, L1: contact normal forces summing to 1 resist every
/// object wrench of norm ε, torques about the object origin divided by the
/// torque scale), the worst-case load — the body's weight plus its inertia
/// at the motion's peak acceleration, `m (|g| + max_accel)`, with the torque
/// of that force acting at the body's centroid — needs a total normal force
/// `F = safety · |w| / ε`. The kinematic hand makes normal force by pushing
/// its links past the contact: the total grip grows about linearly with the
/// squeeze, `F ≈ stiffness · m · squeeze`, so `squeeze = F / (stiffness · m)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripRule {
    /// Multiple of the needed force (default 1).
    #[serde(default = "d_safety")]
    pub safety: f64,
    /// Total normal force per unit squeeze per unit body mass, 1/s²: a
    /// property of the simulated contacts, measured with the grip readout
    /// (README: the tower).
    pub stiffness: f64,
}

impl Default for Motion {
    fn default() -> Self {
        Motion {
            safe_z: None,
            clearance: d_clearance(),
            speed: d_speed(),
            slow_speed: d_slow(),
            turn_speed_deg: d_turn(),
            close_time: d_close(),
            squeeze: d_squeeze(),
            settle: d_settle(),
            release_gap: d_gap(),
            max_accel: d_accel(),
            place_feedback: false,
            grip: None,
        }
    }
}

/// The contact model of a synthesis (as in grasp scenes).
pub use crate::synthesis::scene::ContactSpec;

/// One task action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Action {
    /// Runs the grasp planner (issue 4's two stages) for the scene's hand and
    /// the body `object`, with the palm at `palm` in the object's frame; the
    /// grasp (palm relative to the object, joint values) is stored as `name`.
    /// Without `palm`, the automatic planner (`simrun plan`: sampled palm
    /// placements, automatic finger order and open posture, ranked distinct
    /// grasps) runs with the `planner` settings and the best-ranked grasp
    /// (that passes `from_above_deg`) is stored. Runs before the simulation
    /// starts (it depends only on the models).
    Synthesize {
        /// Name of the stored grasp.
        name: String,
        /// Body planned on (its shape; its pose is ignored).
        object: String,
        /// Palm pose in the object frame (absent: chosen by the automatic planner).
        #[serde(default)]
        palm: Option<Pose>,
        /// Settings of the automatic planner (only without `palm`; default:
        /// the planner's defaults).
        #[serde(default)]
        planner: Option<Box<crate::synthesis::planner::PlanSettings>>,
        /// Automatic planner only: keep the grasps whose palm approaches from
        /// above — its approach axis within this angle, degrees, of world −z
        /// with the object at its start pose (the vertical descent of
        /// `Approach`/`PickPlace` then meets the object head on).
        #[serde(default)]
        from_above_deg: Option<f64>,
        /// Finger search order (default: the hand's; the automatic planner
        /// chooses its own and refuses one given).
        #[serde(default)]
        search_order: Vec<String>,
        /// Contact model (default: the hand's).
        #[serde(default)]
        contact: Option<ContactSpec>,
        /// A floor (object-frame z) that no link may reach below.
        #[serde(default)]
        floor: Option<f64>,
        /// Bodies the grasp must keep clear of, where they stand relative to
        /// the object at the start (e.g. the pedestal it rests on).
        #[serde(default)]
        avoid: Vec<String>,
        /// Joint-profile overrides per finger name (one per actuated joint, as
        /// in grasp scenes); their starts are the pre-shape the hand opens to.
        #[serde(default)]
        profiles: std::collections::BTreeMap<String, Vec<crate::model::hand::JointProfile>>,
    },
    /// Moves the palm to a world pose.
    Move {
        /// Palm pose (world).
        to: Pose,
        /// Duration, s (default: from the motion speeds).
        #[serde(default)]
        duration: Option<f64>,
    },
    /// Moves the palm by a world offset.
    Translate {
        /// Offset (world).
        by: [f64; 3],
        /// Duration, s (default: from the motion speeds).
        #[serde(default)]
        duration: Option<f64>,
    },
    /// Turns the palm about a world axis through `about` (default: the palm origin).
    Rotate {
        /// Axis (world; normalised).
        axis: [f64; 3],
        /// Angle, degrees.
        angle_deg: f64,
        /// A point on the axis (world).
        #[serde(default)]
        about: Option<[f64; 3]>,
        /// Duration, s (default: from the turn rate).
        #[serde(default)]
        duration: Option<f64>,
    },
    /// Raises the palm by `height`.
    Lift {
        /// Height.
        height: f64,
        /// Duration, s (default: from the motion speeds).
        #[serde(default)]
        duration: Option<f64>,
    },
    /// Moves the palm to the stored grasp on `object` at its current pose:
    /// fingers open, over it at the current (or safe) height, down to
    /// `clearance` above it, then slowly down (for a grasp of the automatic
    /// planner `clearance` back along its approach normal, and slowly in
    /// along it).
    Approach {
        /// Stored grasp.
        grasp: String,
        /// Body.
        object: String,
    },
    /// Closes the fingers to the stored grasp's joint values plus the squeeze;
    /// `object` is held from then on (slip and grip are recorded).
    Close {
        /// Stored grasp.
        grasp: String,
        /// The body being grasped.
        object: String,
    },
    /// Opens the fingers (to the search's start posture) and ends a carry.
    Open,
    /// The same as `Open`.
    Release,
    /// Keeps the hand still.
    Wait {
        /// Duration, s.
        duration: f64,
    },
    /// Lowers the held `object` onto `target` (rotate about vertical to its
    /// yaw at the safe height, move over it, descend slowly), releases it and
    /// retracts to the safe height.
    Place {
        /// Stored grasp.
        grasp: String,
        /// The body held.
        object: String,
        /// Target pose of the body (default: the body's `target`).
        #[serde(default)]
        target: Option<Pose>,
    },
    /// For each body: approach, close, lift to the safe height, then `Place`.
    /// A name ending in `*` stands for every body with that prefix and a target,
    /// in file order.
    PickPlace {
        /// Stored grasp.
        grasp: String,
        /// Bodies (names or `prefix*`).
        objects: Vec<String>,
    },
}

/// A stored grasp.
#[derive(Debug, Clone)]
pub struct StoredGrasp {
    /// Name.
    pub name: String,
    /// The body it was planned on.
    pub object: String,
    /// The contact model it was planned with.
    pub spec: crate::mechanics::ConeSpec,
    /// The grasp: palm pose in the object frame, the planner's joint values
    /// per finger, ε, contacts (and rank and approach when the automatic
    /// planner chose it).
    pub grasp: crate::synthesis::Grasp,
    /// The closed state used in the simulation: joints plus the squeeze.
    pub squeezed: Vec<Vec<f64>>,
    /// Open joint values (profile starts).
    pub open: Vec<Vec<f64>>,
    /// What the planner reported (result.json's `grasp` entry).
    pub report: crate::synthesis::GraspReport,
    /// The squeeze used and how it was chosen (result.json's `squeeze` entry).
    pub squeeze: SqueezeReport,
    /// The automatic planner's run, when it chose the palm.
    pub planned: Option<crate::synthesis::planner::PlanReport>,
}

/// How a grasp's squeeze was chosen.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SqueezeReport {
    /// Fingertip travel past the planned contacts, length units.
    pub value: f64,
    /// `"motion.squeeze"` (given) or `"motion.grip"` (derived).
    pub rule: &'static str,
    /// Derived only: the body's mass.
    pub mass: Option<f64>,
    /// Derived only: the norm of the worst-case load wrench (force units).
    pub load: Option<f64>,
    /// Derived only: the grasp's ε.
    pub epsilon: Option<f64>,
    /// Derived only: the total normal force needed, `safety · load / ε`.
    pub grip_needed: Option<f64>,
}

/// One carry: from closing on a body to opening.
#[derive(Debug, Clone, Serialize)]
pub struct Carry {
    /// The body.
    pub object: String,
    /// Simulated time of the first contact while closing (the carry's
    /// start: slip is measured from here), s.
    pub from_s: f64,
    /// When the fingers had closed and settled, s (null if the carry ended first).
    pub closed_s: Option<f64>,
    /// End, s.
    pub to_s: f64,
    /// Largest drift of the body relative to the palm, length units.
    pub max_slip: f64,
    /// Largest rotation of the body relative to the palm, degrees.
    pub max_slip_deg: f64,
    /// Mean normal force per hand link on the body over the carry (force units).
    pub grip: Vec<(String, f64)>,
    /// The body's weight (m·|g|), for comparison.
    pub weight: f64,
    /// Hand links touching the body (non-zero normal force), averaged over
    /// the carry's steps from the first contact on.
    pub contacts_mean: f64,
    /// The fewest hand links touching the body in any step after the
    /// fingers had closed (0: it was let go of, or the carry ended first).
    pub contacts_min: usize,
}

/// A task list that cannot be carried out, found before simulating: which
/// task (index in `tasks`) and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("tasks[{task}]: {message}")]
pub struct TaskError {
    /// Index of the task in the scene's `tasks`.
    pub task: usize,
    /// What is wrong.
    pub message: String,
}

impl TaskError {
    pub(crate) fn new(task: usize, message: impl Into<String>) -> Self {
        TaskError {
            task,
            message: message.into(),
        }
    }
}
