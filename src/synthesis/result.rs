//! What a synthesis run returns: the contacts (object frame, inward normals)
//! and their sources, one report per stage, per-finger outcomes, and the
//! planner's error type.

/// Where a contact comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The palm.
    Palm,
    /// A finger link: `(finger index, link index in its chain)`.
    Finger(usize, usize),
}

/// A contact of the grasp (object coordinates, inward normal).
#[derive(Debug, Clone, PartialEq)]
pub struct GraspContact {
    /// Palm or finger link.
    pub source: Source,
    /// Point on the object surface.
    pub p: [f64; 3],
    /// Unit inward normal.
    pub n: [f64; 3],
}

/// One stage's outcome and work.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct StageReport {
    /// 1 or 2.
    pub stage: u32,
    /// Force closure of the stage's grasp.
    pub force_closure: bool,
    /// Largest-ball quality ε (exact, as `simrun quality` computes it).
    pub epsilon: f64,
    /// Volume of W (null when not computed).
    pub volume: Option<f64>,
    /// Wall time of the stage (search + selection + its final ε), seconds.
    pub time_s: f64,
    /// Fingers searched so far (cumulative, as the thesis's tables count).
    pub fingers_searched: usize,
    /// Fingers whose candidate this stage added.
    pub fingers_added: Vec<String>,
    /// Contacts in the grasp at the end of the stage.
    pub contacts: usize,
    /// CCD sweeps of this stage.
    pub ccd_sweeps: u64,
    /// Conservative-advancement iterations of this stage.
    pub ccd_iterations: u64,
    /// Finger configuration candidates considered.
    pub candidates: u64,
    /// Candidates dropped before selection because their closing motion
    /// hits the object, the palm or an obstacle
    /// ([`PlanInput::clear_closing`](super::PlanInput::clear_closing)).
    pub closing_blocked: u64,
    /// Hull constructions (T in stage 1, nearest facets of W in stage 2).
    pub hull_evaluations: u64,
    /// Quality / force-closure evaluations (exact FC checks and ε).
    pub quality_evaluations: u64,
    /// Support-point queries against hyperplanes.
    pub support_queries: u64,
    /// Force-closure tests and CCD sweeps that stopped at an iteration cap
    /// (0 on every run seen; an unconverged test never claims force closure).
    pub unconverged: u64,
}

/// Per-finger outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerOutcome {
    /// Stage in which it was searched (0: never).
    pub stage: u32,
    /// Chosen joint values (None: not used; the finger stays at its profile start).
    pub joints: Option<Vec<f64>>,
    /// Candidates found.
    pub candidates: usize,
    /// Why it was not used, if so.
    pub note: String,
}

/// The result of a synthesis run.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspResult {
    /// Stage 1 and (when stage 1 succeeded) stage 2.
    pub stages: Vec<StageReport>,
    /// Per finger (hand order).
    pub fingers: Vec<FingerOutcome>,
    /// Final contacts.
    pub contacts: Vec<GraspContact>,
    /// Contacts at the end of stage 1.
    pub stage1_contacts: Vec<GraspContact>,
    /// Torque scale used.
    pub torque_scale: f64,
    /// Set when no force-closure grasp was found.
    pub failure: Option<String>,
    /// Joint values for every finger at the end (profile start for unused fingers).
    pub final_joints: Vec<Vec<f64>>,
    /// Where the closing motion the simulator plays (every joint interpolated
    /// linearly from the open posture to `final_joints`) first enters the
    /// object or an obstacle before arriving; `None`: the path is clear.
    pub closing_hit: Option<ClosingHit>,
}

impl GraspResult {
    /// Whether the grasp is force closure: no failure and the last stage run
    /// closed (computed by the mechanics, never assumed). The one place this
    /// is decided for a synthesis result.
    pub fn force_closure(&self) -> bool {
        self.failure.is_none() && self.stages.last().is_some_and(|s| s.force_closure)
    }

    /// ε of the last stage run (None when no stage ran).
    pub fn epsilon(&self) -> Option<f64> {
        self.stages.last().map(|s| s.epsilon)
    }
}

/// A collision on the closing path (see [`GraspResult::closing_hit`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ClosingHit {
    /// Finger name.
    pub finger: String,
    /// Link index in its chain.
    pub link: usize,
    /// Fraction of the closing motion at the first hit, in (0, 1).
    pub at: f64,
    /// `"object"`, or `"palm or obstacle"`.
    pub with: &'static str,
}

/// A synthesis error: input the planner cannot work with, or a geometric
/// computation that failed (not a negative result: "no force closure" is a
/// [`GraspResult::failure`]).
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The profile lists do not match the hand's fingers.
    #[error("{lists} profile lists for {fingers} fingers")]
    ProfileLists {
        /// Lists given.
        lists: usize,
        /// Fingers of the hand.
        fingers: usize,
    },
    /// A finger's profile count differs from its actuated joints.
    #[error("finger {finger:?}: {profiles} joint profiles for {dof} actuated joints")]
    Profiles {
        /// Finger name.
        finger: String,
        /// Profiles given.
        profiles: usize,
        /// Actuated joints.
        dof: usize,
    },
    /// No surface point to approach (no triangle with area, or none inside
    /// the approach cone).
    #[error("{0}")]
    NoSurface(String),
    /// The object mesh cannot be queried.
    #[error(transparent)]
    Object(#[from] crate::collision::TargetError),
    /// A convex hull (of T in stage 1, of W in stage 2, or for ε) failed.
    #[error("hull of {of}: {source}")]
    Hull {
        /// Which set (`"T"`, `"W"`, `"the wrench space"`).
        of: &'static str,
        /// Why.
        source: crate::convex::HullError,
    },
    /// A contact whose frame cannot be built (zero normal).
    #[error("contact {index}: {source}")]
    Contact {
        /// Index in the grasp's contact list.
        index: usize,
        /// Why.
        source: crate::mechanics::FrameError,
    },
}
