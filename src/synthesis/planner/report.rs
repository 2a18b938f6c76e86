//! What a planning run reports ([`PlanReport`], `simrun plan --json`): the
//! counts of every stage, the hand analysis used, and the ranked grasps.

use crate::model::hand::JointProfile;
use crate::synthesis::Grasp;
use serde::Serialize;
use std::collections::BTreeMap;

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
    /// Force-closure attempts dropped because their closing path collides
    /// (0 with `clear_closing`: the search drops such candidates first).
    pub closing_rejected: usize,
    /// Finger candidates the selection chose and dropped, over all attempts,
    /// because their own closing motion (joints interpolated linearly from
    /// the open posture) hits the object, the palm or an obstacle; the
    /// selection then chose among the rest (docs/plan.md).
    pub closing_blocked_candidates: u64,
    /// Per finger, the attempts (with a placed palm) that restarted it at
    /// its opening limits because its open posture was inside the object
    /// (`PlanSettings::open_inside`; those grasps carry `pregrasp`).
    pub opened_inside: BTreeMap<String, usize>,
    /// Force-closure attempts dropped because a link — often of a finger the
    /// grasp does not use, left at its open posture — is inside the object
    /// or an obstacle at the grasp.
    pub inside_rejected: usize,
    /// Attempts ended before their search because a link was inside the
    /// object or an obstacle at the open posture (after the `opened_inside`
    /// restarts): no sweep can move such a link, so the grasp would have it
    /// inside (before 2026-12-22 these ran the whole search and counted in
    /// `inside_rejected` when they reached force closure).
    pub open_inside_rejected: usize,
    /// Where those closing paths collide first (`"FINGER link L with WHAT"`)
    /// and which links were inside (`"FINGER link L inside at the grasp"`,
    /// `"FINGER link L inside at the open posture"`) → count.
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
    /// Physics in the loop (`simrun plan` without `--no-validate`): how the
    /// candidates were validated and why those not returned were dropped;
    /// null when the grasps were not validated.
    pub validation: Option<PhysicsCheck>,
    /// Ranked, distinct grasps (by robustness when validated, else by ε).
    pub grasps: Vec<Grasp>,
    /// The search order as finger indices.
    #[serde(skip)]
    pub order: Vec<usize>,
    /// The joint profiles searched (open posture as their starts; `steps` applied).
    #[serde(skip)]
    pub profiles: Vec<Vec<JointProfile>>,
}

/// How a plan's candidates were validated in physics (filled by
/// `validate::select::keep_holding`; plain data here so that planning does not
/// depend on the simulator).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhysicsCheck {
    /// The drive (`kinematic` or `actuated`).
    pub drive: String,
    /// How it was chosen, where a caller says (`simrun plan`: `"auto"` —
    /// the hand's own drive, the default — or the `--drive` given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drive_choice: Option<String>,
    /// Every protocol parameter.
    pub protocol: serde_json::Value,
    /// Distinct force-closure candidates the planner offered.
    pub candidates: usize,
    /// Candidates validated (in ε order, in chunks of the number wanted).
    pub validated: usize,
    /// Validated candidates that held.
    pub held: usize,
    /// Grasps returned (at most the number wanted).
    pub returned: usize,
    /// Validated candidates dropped, by reason (`"failed +x"`: the first
    /// push that moved the object past a limit; `"error: …"`).
    pub dropped: BTreeMap<String, usize>,
    /// Wall time of the validation, seconds.
    pub time_s: f64,
    /// Attempts of each planning round (`max_attempts`: when fewer than the
    /// grasps wanted held, the run planned again with 4 × the attempts);
    /// the last is the report's `attempts`. Empty (not written) where no
    /// round was planned (a batch's or a library caller's validation).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub rounds: Vec<usize>,
}
