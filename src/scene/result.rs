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
    /// Where each of the scene's bodies ended (scene order).
    pub body_states: Vec<BodyFinal>,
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

/// Where a scene body ended and how far it went (world frame, scene units).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodyFinal {
    /// The body's name.
    pub name: String,
    /// Final position (the body frame's origin).
    pub position: [f64; 3],
    /// Final orientation, `[x, y, z, w]` with `w ≥ 0`.
    pub quaternion: [f64; 4],
    /// Distance from the start position to the final one, length units.
    pub moved: f64,
    /// Rotation from the start orientation to the final one, degrees.
    pub turned_deg: f64,
    /// Final linear speed, length/s.
    pub speed: f64,
    /// Final angular speed, rad/s.
    pub angular_speed: f64,
    /// At rest at the end: speed under 1 cm/s and angular speed under
    /// 0.1 rad/s (1 cm/s in the scene's `length_unit`).
    pub resting: bool,
}

impl BodyFinal {
    /// Body `id` of `world`, which started at `start`.
    pub fn of(
        world: &crate::physics::World,
        id: usize,
        start: &crate::model::kinematics::Mat4,
    ) -> Self {
        use super::motion::angle_of;
        use crate::model::kinematics::{inverse, mul, origin, origin_distance};
        let m = world.pose(id);
        let (v, w) = world.velocity(id);
        let speed = crate::geom::norm(v);
        let angular_speed = crate::geom::norm(w);
        let moved = origin_distance(start, &m);
        let turned_deg = angle_of(&mul(&inverse(start), &m)).to_degrees();
        let unit = world.settings().length_unit;
        BodyFinal {
            name: world.bodies[id].name.clone(),
            position: origin(&m),
            quaternion: crate::geom::quaternion(&m),
            moved,
            turned_deg,
            speed,
            angular_speed,
            resting: speed < 0.01 * unit && angular_speed < 0.1,
        }
    }
}
