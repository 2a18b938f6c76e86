//! What validation gives: per direction ([`DirectionTest`]), per grasp
//! ([`GraspOutcome`]) and over a set ([`Summary`]: success rate and the ROC
//! AUC of ε predicting success, the one place these are computed).

use serde::{Deserialize, Serialize};

/// One direction's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DirectionTest {
    /// Push direction (unit axis).
    pub direction: [f64; 3],
    /// Within both limits.
    pub success: bool,
    /// Largest translation relative to the palm, m.
    pub translation: f64,
    /// Largest rotation relative to the palm, degrees.
    pub rotation_deg: f64,
    /// Set when the simulation stopped (a watchdog: the object flew off).
    pub stopped: Option<String>,
    /// Set when the verdict became certain before the push ended (a limit
    /// exceeded; [`Protocol::decide_early`](super::Protocol::decide_early)):
    /// seconds into the push. `translation`/`rotation_deg` are then the
    /// motion up to that moment (at least one of them over its limit).
    pub decided_at: Option<f64>,
    /// Not run: an earlier direction of the grasp failed and the protocol
    /// stops there ([`Protocol::stop_at_failure`](super::Protocol::stop_at_failure)).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub skipped: bool,
    /// Snapshots for pictures ([`Validator::frames_per_test`]; not written).
    #[serde(skip)]
    pub frames: Vec<Snapshot>,
    /// States after each `states_every` steps from the start of the test
    /// (closing included; [`Validator::states_every`](super::Validator); not
    /// written here: `simrun validate --states DIR` writes them per file).
    #[serde(skip)]
    pub states: Vec<(u64, crate::physics::states::Observation)>,
}

impl DirectionTest {
    /// A test along `direction` not run yet: nothing moved, not a success.
    pub fn begin(direction: [f64; 3]) -> Self {
        DirectionTest {
            direction,
            success: false,
            translation: 0.0,
            rotation_deg: 0.0,
            stopped: None,
            decided_at: None,
            skipped: false,
            frames: Vec::new(),
            states: Vec::new(),
        }
    }
}

/// The hand's joint values and the object's pose (object frame at the start)
/// at one moment of a test.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Simulated time, s.
    pub time: f64,
    /// Actuated joint values per finger (as driven, or as the servos reached).
    pub joints: Vec<Vec<f64>>,
    /// The object's pose.
    pub object: crate::model::kinematics::Mat4,
}

/// One grasp's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspOutcome {
    /// Index in the input (0-based).
    pub index: usize,
    /// Every direction succeeded (false on error).
    pub success: bool,
    /// The six directions.
    pub tests: Vec<DirectionTest>,
    /// Deepest penetration of a hand link into the object at the grasp, m.
    pub penetration_depth: f64,
    /// Deepest penetration between hand bodies (links of different fingers,
    /// the palm and links not attached to it) at the grasp, m.
    pub self_penetration: f64,
    /// Hand bodies touching the object after closing, with their normal force.
    pub contacts: Vec<(String, f64)>,
    /// ε of the grasp (given, or computed from its contacts).
    pub epsilon: Option<f64>,
    /// Why the grasp could not be validated.
    pub error: Option<String>,
    /// Wall time per phase (not part of the result: two outcomes that differ
    /// only in it are equal).
    pub time: PhaseTimes,
    /// The noisy-pose repetitions (`noise_trials` > 0 in the protocol).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseTrials>,
}

impl GraspOutcome {
    /// The outcome of grasp `index` before its test (ε as the input gives it).
    pub fn begin(index: usize, epsilon: Option<f64>) -> Self {
        GraspOutcome {
            index,
            success: false,
            tests: Vec::new(),
            penetration_depth: 0.0,
            self_penetration: 0.0,
            contacts: Vec::new(),
            epsilon,
            error: None,
            time: PhaseTimes::default(),
            noise: None,
        }
    }

    /// Every direction given the outcome `t` of a closing that did not end
    /// (a refused start or a watchdog: no push ran).
    pub fn fail_every_direction(&mut self, t: &DirectionTest) {
        for d in DIRECTIONS {
            self.tests.push(DirectionTest {
                direction: d,
                ..t.clone()
            });
        }
    }
}

/// A grasp repeated under perturbed object poses (the protocol's
/// `noise_trials`, `noise_translation`, `noise_rotation_deg`, `noise_seed`):
/// how many of the repetitions held all six pushes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoiseTrials {
    /// Repetitions run.
    pub trials: usize,
    /// Repetitions in which the grasp held every push (a perturbed start
    /// deeper in the object than `max_start_penetration` counts as failed).
    pub held: usize,
    /// `held / trials`.
    pub fraction: f64,
}

/// Wall time of one grasp's phases, s: `setup` (the start's penetration
/// check and ε), `close` (closing and settling, once), `push` (the six
/// directions, each from a fork of the closed world).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct PhaseTimes {
    /// Penetration check and ε.
    pub setup: f64,
    /// Closing and settling.
    pub close: f64,
    /// The six pushes.
    pub push: f64,
}

impl PartialEq for PhaseTimes {
    /// Always equal: timings never make two outcomes differ (thread-count
    /// and before/after comparisons compare results).
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The six push directions, in the order tested.
pub const DIRECTIONS: [[f64; 3]; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];

/// ROC AUC of `score` predicting `label` (Mann–Whitney: the probability that
/// a random success scores above a random failure, ties counting half);
/// `None` without both classes.
pub fn auc(pairs: &[(f64, bool)]) -> Option<f64> {
    let pos: Vec<f64> = pairs.iter().filter(|p| p.1).map(|p| p.0).collect();
    let neg: Vec<f64> = pairs.iter().filter(|p| !p.1).map(|p| p.0).collect();
    if pos.is_empty() || neg.is_empty() {
        return None;
    }
    let mut s = 0.0;
    for a in &pos {
        for b in &neg {
            s += if a > b {
                1.0
            } else if a == b {
                0.5
            } else {
                0.0
            };
        }
    }
    Some(s / (pos.len() * neg.len()) as f64)
}

/// Success rate and ε AUC over a set of outcomes (refused grasps aside).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Grasps validated (refused ones aside).
    pub validated: usize,
    /// Grasps that held in every direction.
    pub succeeded: usize,
    /// succeeded / validated (None when none was validated).
    pub success_rate: Option<f64>,
    /// ROC AUC of ε predicting success (None without both classes).
    pub epsilon_auc: Option<f64>,
    /// Validated grasps that held in each push direction ([`DIRECTIONS`] order).
    #[serde(default)]
    pub held_per_direction: [usize; 6],
}

impl Summary {
    /// The summary of `outcomes`.
    pub fn of(outcomes: &[GraspOutcome]) -> Self {
        let valid: Vec<&GraspOutcome> = outcomes.iter().filter(|o| o.error.is_none()).collect();
        let ok = valid.iter().filter(|o| o.success).count();
        let pairs: Vec<(f64, bool)> = valid
            .iter()
            .filter_map(|o| o.epsilon.map(|e| (e, o.success)))
            .collect();
        let mut held = [0; 6];
        for o in &valid {
            for (k, t) in o.tests.iter().enumerate().take(6) {
                held[k] += t.success as usize;
            }
        }
        Summary {
            validated: valid.len(),
            succeeded: ok,
            success_rate: (!valid.is_empty()).then(|| ok as f64 / valid.len() as f64),
            epsilon_auc: auc(&pairs),
            held_per_direction: held,
        }
    }
}
