//! The task-scene file format (`scenes/*.ron`), as written by people: world
//! settings, bodies, generators of repeated bodies, the hand, camera, frames,
//! motion settings, task actions and checks. [`super::Scene::load`] compiles
//! it into the runtime scene once.

use super::task::{Action, Motion};
use crate::model::shape::{Pose, Shape};
use crate::physics::BodyKind;
use serde::{Deserialize, Serialize};

fn d_gravity() -> [f64; 3] {
    [0.0, 0.0, -981.0]
}
fn d_dt() -> f64 {
    1.0 / 120.0
}
fn d_iters() -> usize {
    4
}
fn d_max_speed() -> f64 {
    5000.0
}
fn d_bounds() -> ([f64; 3], [f64; 3]) {
    ([-1000.0; 3], [1000.0; 3])
}
fn d_density() -> f64 {
    1.0
}
fn d_friction() -> f64 {
    0.5
}
fn d_color() -> [f32; 3] {
    [0.7, 0.7, 0.72]
}
fn d_fps() -> f64 {
    30.0
}
fn d_size() -> (u32, u32) {
    (640, 480)
}
fn d_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}
fn d_held_deg() -> f64 {
    5.0
}
fn d_fov() -> f64 {
    45.0
}

/// World settings of a scene (all have the documented defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Gravity, length units / s² (default (0, 0, −981): cm).
    #[serde(default = "d_gravity")]
    pub gravity: [f64; 3],
    /// Time step, s (default 1/120).
    #[serde(default = "d_dt")]
    pub dt: f64,
    /// Solver iterations (default 4).
    #[serde(default = "d_iters")]
    pub solver_iterations: usize,
    /// Simulated duration, s (default: until the task list is done; required
    /// without tasks).
    #[serde(default)]
    pub duration: Option<f64>,
    /// World bounds (min, max); a body leaving them stops the run (default ±1000).
    #[serde(default = "d_bounds")]
    pub bounds: ([f64; 3], [f64; 3]),
    /// Speed limit of the runaway watchdog (default 5000).
    #[serde(default = "d_max_speed")]
    pub max_speed: f64,
    /// Let bodies at rest sleep (rapier islands; default false). Faster for
    /// scenes where most bodies stand still, e.g. a finished tower level.
    #[serde(default)]
    pub sleep: bool,
    /// rapier's contact recycling (default false: stale normals on held bodies).
    #[serde(default)]
    pub contact_recycling: bool,
    /// Warm-start coefficient (default 1).
    #[serde(default = "d_warm")]
    pub warmstart: f64,
    /// Length units per metre; rapier's contact tolerances are set to the
    /// same physical values in any unit. Left out: the hand file's unit
    /// ([`crate::model::Hand::length_unit`]: a RON hand's `length_unit`, 1 for
    /// URDF and MJCF) when the scene has a hand, else 100 (centimetres);
    /// [`crate::scene::Scene::load`] fills it in.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "crate::util::plain_some"
    )]
    pub length_unit: Option<f64>,
}

impl WorldSpec {
    /// Length units per metre: the given or filled-in `length_unit`, else 100.
    pub fn unit(&self) -> f64 {
        self.length_unit.unwrap_or(100.0)
    }
}

fn d_warm() -> f64 {
    1.0
}

/// One body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name.
    pub name: String,
    /// Shape (as in hand files; meshes relative to the scene).
    pub shape: Shape,
    /// `Static` or `Dynamic`.
    pub kind: BodyKind,
    /// Initial pose.
    #[serde(default)]
    pub pose: Pose,
    /// Density (default 1).
    #[serde(default = "d_density")]
    pub density: f64,
    /// Mass (overrides `density` when given).
    #[serde(default)]
    pub mass: Option<f64>,
    /// Friction coefficient (default 0.5).
    #[serde(default = "d_friction")]
    pub friction: f64,
    /// Restitution (default 0).
    #[serde(default)]
    pub restitution: f64,
    /// Colour, linear RGB.
    #[serde(default = "d_color")]
    pub color: [f32; 3],
    /// Angular velocity damping, 1/s (default 0; a stand-in for rolling
    /// resistance, which rapier does not model).
    #[serde(default)]
    pub angular_damping: f64,
    /// Where the tasks should leave this body (checked by `AtTarget`).
    #[serde(default)]
    pub target: Option<Pose>,
}

/// The hand of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandSpec {
    /// Hand file (`.ron`, `.urdf` or MJCF `.xml`), relative to the scene.
    pub file: String,
    /// Folder URDF `package://` paths resolve against (relative to the scene;
    /// then `ROS_PACKAGE_PATH`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub package_root: Option<String>,
    /// URDF/MJCF: the hand's root body or link ([`crate::model::LoadOptions`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root: Option<String>,
    /// URDF/MJCF: the palm body or link ([`crate::model::LoadOptions`];
    /// `palm` is the palm's pose).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub palm_body: Option<String>,
    /// MJCF: the angle unit of a file whose `<compiler>` sets none
    /// ([`crate::model::LoadOptions::mjcf_angle`]; `radian` for robosuite's
    /// gripper fragments).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mjcf_angle: Option<crate::model::AngleUnit>,
    /// Initial palm pose (world).
    #[serde(default)]
    pub palm: Pose,
    /// Initial joint values per finger name (default: the search's start
    /// posture, i.e. the profile starts, when the scene synthesizes a grasp;
    /// else 0 clamped into the limits).
    #[serde(default)]
    pub joints: std::collections::BTreeMap<String, Vec<f64>>,
    /// Friction of the links (default 0.5).
    #[serde(default = "d_friction")]
    pub friction: f64,
    /// Colour.
    #[serde(default = "d_hand_color")]
    pub color: [f32; 3],
    /// How the joints are driven: `kinematic` (default; the thesis's hand,
    /// infinitely strong) or `actuated` (effort-limited joint servos of a
    /// rapier multibody, the palm kinematic; see `actuators`).
    #[serde(default)]
    pub drive: crate::physics::hand::Drive,
    /// The actuated drive's servos (SI efforts from the hand file, converted
    /// by `length_unit`/`mass_unit`; defaults: centimetres and grams).
    #[serde(default)]
    pub actuators: crate::physics::hand::Actuators,
}

fn d_hand_color() -> [f32; 3] {
    [0.42, 0.45, 0.52]
}

/// Repeated bodies (RON has no loops).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Generator {
    /// `counts` bodies along x, y, z from `origin` with `spacing`; named `name_i_j_k`.
    Grid {
        /// Name prefix.
        name: String,
        /// The body (its `pose` is ignored; `name` is the prefix).
        body: BodySpec,
        /// Centre of the first body.
        origin: [f64; 3],
        /// Counts along x, y, z.
        counts: [u32; 3],
        /// Spacing along x, y, z.
        spacing: [f64; 3],
    },
    /// Ch. 7's tower: `rows × per_row` bodies starting in rows, each with a
    /// target in a ring tower of `per_level` bodies per level, level `L`
    /// turned by `L · twist_deg`. Body `i` (named `name_i`) starts at
    /// `start + (i mod per_row)·along + (i div per_row)·across` with yaw
    /// `start_yaw_deg`; its target is level `L = i div per_level`, slot
    /// `j = i mod per_level`: angle `φ = L·twist + j·360°/per_level`, centre
    /// `center + radius·(cos φ, sin φ, 0) + (0, 0, L·level_height)`, yaw `φ`
    /// (the body's y axis along the ring's tangent).
    TowerRing {
        /// Name prefix.
        name: String,
        /// The body (its `pose` and `target` are ignored).
        body: BodySpec,
        /// Centre of the first start body.
        start: [f64; 3],
        /// Step between bodies of a row.
        along: [f64; 3],
        /// Step between rows.
        across: [f64; 3],
        /// Bodies per row.
        per_row: u32,
        /// Rows.
        rows: u32,
        /// Yaw of the start bodies, degrees.
        #[serde(default)]
        start_yaw_deg: f64,
        /// Centre of the tower's first level (body centres' height).
        center: [f64; 3],
        /// Distance of a body centre from the tower axis.
        radius: f64,
        /// Bodies per level.
        per_level: u32,
        /// Height between levels.
        level_height: f64,
        /// Turn of each level from the one below, degrees.
        twist_deg: f64,
    },
}

/// The camera of the frames.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Eye.
    pub eye: [f64; 3],
    /// Target.
    pub target: [f64; 3],
    /// Up (default +z).
    #[serde(default = "d_up")]
    pub up: [f64; 3],
    /// Vertical field of view, degrees (default 45).
    #[serde(default = "d_fov")]
    pub fov_y_deg: f64,
}

/// Frame settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// Frames per simulated second (default 30).
    #[serde(default = "d_fps")]
    pub fps: f64,
    /// Width × height (default 640 × 480).
    #[serde(default = "d_size")]
    pub size: (u32, u32),
}

impl Default for FrameSpec {
    fn default() -> Self {
        Self {
            fps: d_fps(),
            size: d_size(),
        }
    }
}

/// A check evaluated at the end of the run. `bodies` patterns are a name or
/// a prefix ending in `*`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Check {
    /// Every matching body with a target lies within `position_tol` of it and,
    /// when `yaw_tol_deg` is given, within that yaw (about world z).
    AtTarget {
        /// Bodies.
        bodies: String,
        /// Position tolerance (length units).
        position_tol: f64,
        /// Yaw tolerance, degrees.
        #[serde(default)]
        yaw_tol_deg: Option<f64>,
        /// Tilt tolerance (angle between the body's and the target's z axes), degrees.
        #[serde(default)]
        tilt_tol_deg: Option<f64>,
    },
    /// Every carry kept its body within `max_slip` and `max_rotation_deg` of
    /// where it sat relative to the palm at the first contact while closing
    /// (nothing dropped, shoved or turned in the hand).
    Held {
        /// Largest allowed slip, length units.
        max_slip: f64,
        /// Largest allowed rotation in the hand, degrees (default 5).
        #[serde(default = "d_held_deg")]
        max_rotation_deg: f64,
    },
    /// Matching bodies moved at most `max_drift` from the last release (fingers
    /// open, hand retracted) to the end: the structure stands.
    MaxDrift {
        /// Bodies.
        bodies: String,
        /// Largest allowed drift, length units.
        max_drift: f64,
    },
    /// The hand never entered a static body (floor, pedestals) deeper than
    /// `max_depth` at any step (rapier itself ignores kinematic–static pairs).
    HandClear {
        /// Largest allowed penetration, length units.
        max_depth: f64,
    },
    /// Every dynamic body moves slower than `max_speed` (length units / s).
    AllAtRest {
        /// Speed limit.
        max_speed: f64,
    },
    /// Every dynamic body's centre lies above `z_min` (nothing fell through):
    /// at the end, or with `during: true` at every step of the run.
    NoneBelow {
        /// Height limit.
        z_min: f64,
        /// Check every step, not only the end (default false).
        #[serde(default)]
        during: bool,
    },
}

/// A task scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskScene {
    /// Name (default output folder `out/<name>`).
    pub name: String,
    /// World settings.
    pub world: WorldSpec,
    /// Bodies.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Generators of repeated bodies.
    #[serde(default)]
    pub generators: Vec<Generator>,
    /// Camera.
    pub camera: CameraSpec,
    /// Frame settings.
    #[serde(default)]
    pub frames: FrameSpec,
    /// The hand (required by grasp actions).
    #[serde(default)]
    pub hand: Option<HandSpec>,
    /// Motion settings of the tasks.
    #[serde(default)]
    pub motion: Motion,
    /// Task actions, in order.
    #[serde(default)]
    pub tasks: Vec<Action>,
    /// Checks.
    #[serde(default)]
    pub checks: Vec<Check>,
}
