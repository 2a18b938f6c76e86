//! A task scene's outcome ([`SceneResult`], `result.json`): the verdicts,
//! the grasps it planned and their squeezes, the carries, and the run's
//! counts. Fields in the order the file writes them (alphabetical, as the
//! file always had them).

use super::checks::CheckResult;
use super::task::{Carry, SqueezeReport};
use crate::synthesis::GraspReport;
use serde::Serialize;
use std::collections::BTreeMap;

/// What a task-scene run did (`DIR/result.json`). Lengths in scene units,
/// times in seconds.
#[derive(Debug, Clone, Serialize)]
pub struct SceneResult {
    /// Bodies in the scene.
    pub bodies: usize,
    /// Every carry (closing on a body to opening).
    pub carries: Vec<Carry>,
    /// The verdicts, in file order (`tasks_done` first, `watchdog` last).
    pub checks: Vec<CheckResult>,
    /// Frames written.
    pub frames: u64,
    /// The synthesized grasps by name.
    pub grasp: BTreeMap<String, GraspReport>,
    /// Every check passed.
    pub passed: bool,
    /// The scene's name.
    pub scene: String,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// The squeeze of each grasp by name.
    pub squeeze: BTreeMap<String, SqueezeReport>,
    /// Physics steps.
    pub steps: u64,
    /// Why the watchdog stopped the run, if it did.
    pub stopped: Option<String>,
    /// Wall time of the run, s.
    pub wall_time_s: f64,
}
