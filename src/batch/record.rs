//! One item's result ([`Record`], `DIR/items/<id>.json`, a line of
//! `records.jsonl`) and what it holds.

use crate::scene::CheckResult;
use crate::synthesis::Grasp;
use crate::validate::Drive;
use serde::{Deserialize, Serialize};

/// Whether an item ran to the end (`"ok"`) or failed (`"failed"`, with its error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Planned (and validated or simulated when asked).
    Ok,
    /// Stopped by an error (the record's `error`).
    Failed,
}

/// Provenance written into every record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The crate version.
    pub grasplab_version: String,
    /// The git commit the binary was built from (when known).
    pub git_commit: Option<String>,
    /// Manifest hash.
    pub manifest_hash: String,
    /// The item's settings hash.
    pub settings_hash: String,
    /// Seed.
    pub seed: u64,
    /// Host name.
    pub host: String,
    /// Wall time of the item, s.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
}

/// One kept grasp in a record: the grasp as the planner returned it, and
/// whether it held in validation (when validated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordGrasp {
    /// The grasp.
    #[serde(flatten)]
    pub grasp: Grasp,
    /// Whether it held in validation (when validated).
    pub success: Option<bool>,
}

/// What planning found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    /// Attempts made.
    pub attempts: usize,
    /// Attempts that reached force closure.
    pub force_closure_attempts: usize,
    /// Distinct grasps kept.
    pub grasps_found: usize,
    /// Best ε.
    pub best_epsilon: Option<f64>,
    /// Planning time, s.
    pub time_s: f64,
    /// The kept grasps.
    pub grasps: Vec<RecordGrasp>,
}

/// What validation found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationSummary {
    /// The drive.
    pub drive: Drive,
    /// Grasps validated (refused ones aside).
    pub validated: usize,
    /// Grasps that held in every direction.
    pub succeeded: usize,
    /// succeeded / validated.
    pub success_rate: Option<f64>,
    /// ROC AUC of ε predicting success.
    pub epsilon_auc: Option<f64>,
    /// Validated grasps that held in each push direction (+x, −x, +y, −y,
    /// +z, −z; zeros in records written before this field).
    #[serde(default)]
    pub held_per_direction: [usize; 6],
    /// Validation time, s.
    pub time_s: f64,
}

/// One item's result (`DIR/items/<id>.json`, a line of `records.jsonl`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Item id.
    pub id: String,
    /// Object file (manifest label).
    pub object: String,
    /// Object scale.
    pub scale: f64,
    /// Hand file (manifest label).
    pub hand: String,
    /// The hand's name.
    pub hand_name: String,
    /// Seed.
    pub seed: u64,
    /// `"ok"` or `"failed"`.
    pub status: Status,
    /// Why the item failed.
    pub error: Option<String>,
    /// Planning.
    pub plan: Option<PlanSummary>,
    /// Validation.
    pub validation: Option<ValidationSummary>,
    /// The task scene's outcome (with a scene template).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<SceneSummary>,
    /// Provenance.
    pub provenance: Provenance,
}

/// What the item's task scene did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneSummary {
    /// Every check passed.
    pub passed: bool,
    /// The checks.
    pub checks: Vec<CheckResult>,
    /// Why the watchdog stopped the run, if it did.
    pub stopped: Option<String>,
    /// ε of the grasp the scene used (the planner's best that its
    /// `from_above_deg` allows).
    pub grasp_epsilon: Option<f64>,
    /// Rank of that grasp among the planner's.
    pub grasp_rank: Option<usize>,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Wall time of the simulation, s.
    pub time_s: f64,
    /// The full `result.json`, relative to the output folder.
    pub result: String,
}

/// This build's git commit (build script), if known.
pub fn git_commit() -> Option<String> {
    let c = env!("GRASPLAB_GIT_COMMIT");
    (!c.is_empty()).then(|| c.to_string())
}

/// The host name (Linux: `/proc/sys/kernel/hostname`; else `$HOSTNAME`).
pub fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}
