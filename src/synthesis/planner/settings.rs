//! The planner's settings ([`PlanSettings`], the `settings` of a plan file)
//! and their checks.

use crate::error::FieldError;
use crate::geom::norm;
use serde::{Deserialize, Serialize};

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
    /// With physics in the loop (`simrun plan`): when fewer than `grasps`
    /// hold, plan again with 4 × the attempts, up to this many (each
    /// round's result is exactly that of its attempt count). None: one round.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_attempts: Option<usize>,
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
    /// Restart a finger whose open posture is inside the object at a placed
    /// palm at its opening limits (each joint at the limit away from its
    /// profile's end) when that posture is clear: left inside, the finger
    /// cannot move and the attempt is rejected; the grasp then records the
    /// posture its closing starts from (`pregrasp`).
    pub open_inside: bool,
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
    /// The palm-frame direction the hand approaches along (its palm normal,
    /// need not be unit). Default: inferred ([`super::approach_axis`]: of
    /// ±x, ±y, ±z the one along which the mean fingertip at half closure
    /// stands farthest beyond the palm's bounding box).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub palm_axis: Option<[f64; 3]>,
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
            max_attempts: None,
            time_budget_s: None,
            rolls: 4,
            standoffs: vec![0.0],
            min_distance: None,
            min_angle_deg: 15.0,
            clear_closing: true,
            open_inside: true,
            improve: true,
            steps: None,
            approach_cone: None,
            palm_axis: None,
        }
    }
}

impl PlanSettings {
    /// Checks every value; the field and why.
    pub fn check(&self) -> Result<(), FieldError> {
        let s = self;
        if s.grasps == 0 {
            return Err(FieldError::new("grasps", "must be ≥ 1"));
        }
        if s.attempts == 0 || s.attempts > 10_000_000 {
            return Err(FieldError::new("attempts", "must be in 1..=10000000"));
        }
        if s.steps
            .is_some_and(|n| n == 0 || n > crate::model::hand::MAX_PROFILE_STEPS)
        {
            return Err(FieldError::new("steps", "must be in 1..=10000"));
        }
        if s.rolls == 0 || s.rolls > 360 {
            return Err(FieldError::new("rolls", "must be in 1..=360"));
        }
        if s.standoffs.len() > 64 || s.standoffs.iter().any(|v| *v < 0.0) {
            return Err(FieldError::new("standoffs", "at most 64 values, each ≥ 0"));
        }
        if s.max_attempts == Some(0) {
            return Err(FieldError::new("max_attempts", "must be ≥ 1"));
        }
        if let Some(b) = s.time_budget_s {
            if !(b > 0.0) {
                return Err(FieldError::new("time_budget_s", "must be > 0"));
            }
        }
        if let Some(d) = s.min_distance {
            if d < 0.0 {
                return Err(FieldError::new("min_distance", "must be ≥ 0"));
            }
        }
        if !(s.min_angle_deg >= 0.0) {
            return Err(FieldError::new("min_angle_deg", "must be ≥ 0"));
        }
        if let Some(a) = s.palm_axis {
            if !(norm(a) > 1e-12) {
                return Err(FieldError::new("palm_axis", "must not be zero"));
            }
        }
        if let Some(c) = &s.approach_cone {
            if !(norm(c.dir) > 1e-12) {
                return Err(FieldError::new("approach_cone.dir", "must not be zero"));
            }
            if !(0.0..=180.0).contains(&c.max_deg) {
                return Err(FieldError::new(
                    "approach_cone.max_deg",
                    "must be in [0, 180] degrees",
                ));
            }
        }
        Ok(())
    }
}
