//! The disturbance-test protocol ([`Protocol`], a RON file; lengths in
//! metres, converted by `length_unit`) and its checks.

use crate::error::FieldError;
use crate::physics::hand::Actuators;
use serde::{Deserialize, Serialize};

/// The phase of a test from which contact recycling is on
/// ([`Protocol::recycle_from`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecycleFrom {
    /// From the closing's first step.
    Closing,
    /// From the settling (the hand holding the closed targets).
    Settle,
    /// During the pushes only.
    Pushes,
}

/// The disturbance-test protocol (RON; lengths in metres, converted by
/// `length_unit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Protocol {
    /// Length units of the hand and object per metre (1: metres; 100:
    /// centimetres). Left out: the hand's own unit ([`Hand::length_unit`]:
    /// a hand file's `length_unit`, 1 for URDF and MJCF), filled in by
    /// [`crate::validate::Validator::protocol`].
    ///
    /// [`Hand::length_unit`]: crate::model::Hand::length_unit
    #[serde(with = "crate::util::plain_some")]
    pub length_unit: Option<f64>,
    /// Friction coefficient of the hand and the object.
    pub mu: f64,
    /// Object density, kg/m³.
    pub density: f64,
    /// Time to close from the pre-grasp to the squeezed grasp, s.
    pub close_time: f64,
    /// Hold after closing, before the push, s.
    pub settle: f64,
    /// Extra fingertip travel past the grasp, m.
    pub squeeze: f64,
    /// Push acceleration, m/s².
    pub acceleration: f64,
    /// Push duration per direction, s.
    pub duration: f64,
    /// Largest object translation relative to the palm for a success, m.
    pub max_translation: f64,
    /// Largest object rotation relative to the palm for a success, degrees.
    pub max_rotation_deg: f64,
    /// Physics step, s.
    pub dt: f64,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// Actuated drive: physics steps per `dt` (each `dt / actuated_substeps`;
    /// the servo targets, the motion limits' checks and the states files
    /// stay on `dt`). rapier's multibody servos at 1/120 s are not converged:
    /// with no push at all a held grasp's object crept 2–40° in a second,
    /// and 17 of 50 Prototype1 × rook verdicts (7 of 40 robot16 × rook)
    /// differed from those at 1/480 s; at 2 (1/240 s) 1 and 2 did, in about
    /// the same time on those rooks (up to twice on a sphere whose grasps all
    /// hold; docs/validate.md). The kinematic drive always steps `dt`.
    pub actuated_substeps: usize,
    /// Contacts for ε are the surface points within this distance of a link, m.
    pub contact_distance: f64,
    /// A grasp whose links reach deeper than this into the object is refused
    /// (a per-grasp error), m.
    pub max_start_penetration: f64,
    /// Actuated drive: effort of joints the hand does not rate (N·m revolute,
    /// N prismatic).
    pub default_effort: f64,
    /// Actuated drive: every joint's effort limit is multiplied by this (the
    /// weak-hand control: 0.01).
    pub effort_scale: f64,
    /// Actuated drive: a revolute servo reaches its effort limit at this
    /// position error, rad.
    pub saturation_angle: f64,
    /// Actuated drive: a prismatic servo reaches its effort limit at this
    /// position error, m.
    pub saturation_length: f64,
    /// Actuated drive: servo damping ÷ stiffness, s.
    pub servo_damping_time: f64,
    /// Actuated drive: revolute joints that close are commanded this far
    /// past the squeezed grasp, rad.
    pub overshoot_angle: f64,
    /// Actuated drive: the same for prismatic joints, m.
    pub overshoot_length: f64,
    /// Actuated drive: reflected rotor inertia of each revolute joint
    /// (MuJoCo's `armature`), kg·m².
    pub armature: f64,
    /// Actuated drive: the same for prismatic joints, kg.
    pub armature_prismatic: f64,
    /// Actuated drive: joints whose hand file gives their servo's gains
    /// (MJCF `<position kp kv>`) use them instead of reaching the effort at
    /// `saturation_angle` (the effort limit still applies).
    pub file_servo_gains: bool,
    /// Actuated drive: joints whose hand file gives their armature or dry
    /// friction (MJCF `armature`, `frictionloss`; URDF `<dynamics friction>`)
    /// use them (the file's armature instead of `armature`; no friction
    /// without it).
    pub file_joint_dynamics: bool,
    /// Stop a direction once its verdict is known: failed as soon as the
    /// object moved past `max_translation` or turned past
    /// `max_rotation_deg` (certain: the largest motion only grows); held once
    /// it is at rest, `rest_after` into the push or later — it has moved at
    /// most `rest_fraction` of each limit,
    /// and its drift over the last `rest_window`, extrapolated linearly over
    /// the rest of the push and multiplied by `rest_margin`, keeps it there
    /// (a prediction; docs/validate.md gives how often it disagreed with the
    /// full push).
    pub decide_early: bool,
    /// The window of the rest test, s (0, the default: never decide a
    /// success early — verdicts are then those of full pushes exactly;
    /// 0.1 s makes held grasps ≈ 4× faster at a measured cost: 1 of 270
    /// directions called held broke free later, docs/validate.md).
    pub rest_window: f64,
    /// No rest decision before this long into the push, s.
    pub rest_after: f64,
    /// The margin of the rest test's extrapolation (≥ 1).
    pub rest_margin: f64,
    /// The rest test holds the motion to this fraction of each limit (0–1].
    pub rest_fraction: f64,
    /// Simulate the object's triangle mesh itself instead of its physics
    /// proxy (`simrun validate --exact`; see `physics::proxy`).
    pub exact_geometry: bool,
    /// The proxy may deviate from the mesh by this fraction of the object's
    /// size (the largest side of its bounding box); over it, the mesh itself.
    pub proxy_tolerance: f64,
    /// The proxy's deviation is also held within this fraction of `squeeze`
    /// (0: no such cap): a finger pressed `squeeze` into a bulge of the mesh
    /// must still touch the proxy (measured: the 22 cm rabbit's 1 % proxy,
    /// 2.0 mm off, held none of 15 Three Finger grasps of which the mesh
    /// holds 4; held to the 1 mm squeeze, 0.9 mm off, the same 4 —
    /// BENCHMARKS.md).
    pub proxy_squeeze_fraction: f64,
    /// Meshes with fewer triangles are simulated as they are: their contacts
    /// cost little, and a proxy would only change them (measured: a 12-
    /// triangle box as its 8-vertex hull let actuated pads press 18 % over
    /// their effort limit, and a point pinch hold a push it fails as a mesh).
    pub proxy_min_triangles: usize,
    /// A hand–object contact pair keeps its contact points while the two
    /// bodies have moved less than this relative to each other since the
    /// pair was last computed (rapier's contact recycling; the points'
    /// depths follow the motion), m, from the phase `recycle_from` on. 0:
    /// every pair is recomputed every step.
    pub recycle_distance: f64,
    /// A grasp stops at its first failed direction: the directions after it
    /// ([`DIRECTIONS`](super::DIRECTIONS) order) are not run and are
    /// reported with `"skipped": true` (not a success). The grasp's verdict is
    /// the same either way — it holds only if every direction does — and so
    /// are a held grasp's six tests. Left out: on where only the verdicts
    /// are kept ([`keep_holding`](super::select::keep_holding): `simrun
    /// plan`'s physics in the loop, Python's `plan(validate=True)`), off
    /// elsewhere (`simrun validate`, batch validation: every direction
    /// reported); off whenever pictures or states are written.
    #[serde(with = "crate::util::plain_some")]
    pub stop_at_failure: Option<bool>,
    /// The phase from which contacts are recycled: `closing` (the default:
    /// a moving finger's pairs are recomputed anyway once it has moved
    /// `recycle_distance`, so recycling acts where the smoothstep slows
    /// and while the hand settles), `settle` or `pushes` (before session 27).
    pub recycle_from: RecycleFrom,
    /// Robustness under noise: each grasp is also run this many times with
    /// the object's pose perturbed (0: off) — turned by `noise_rotation_deg`
    /// about a random axis through its bounding-box centre and moved by
    /// `noise_translation` along a random direction (fixed amounts, random
    /// directions, deterministic from `noise_seed` and the grasp's index) —
    /// and the fraction that held is reported (`noise` per grasp).
    pub noise_trials: usize,
    /// The perturbation's translation, m.
    pub noise_translation: f64,
    /// The perturbation's rotation, degrees.
    pub noise_rotation_deg: f64,
    /// Seed of the perturbations.
    pub noise_seed: u64,
}

impl Default for Protocol {
    fn default() -> Self {
        Protocol {
            length_unit: None,
            mu: 0.5,
            density: 1000.0,
            close_time: 0.5,
            settle: 0.25,
            squeeze: 0.001,
            acceleration: 9.81,
            duration: 1.0,
            max_translation: 0.02,
            max_rotation_deg: 15.0,
            dt: 1.0 / 120.0,
            solver_iterations: 4,
            actuated_substeps: 2,
            contact_distance: 0.001,
            max_start_penetration: 0.01,
            default_effort: 1.0,
            effort_scale: 1.0,
            saturation_angle: 0.004,
            saturation_length: 0.0002,
            servo_damping_time: 0.02,
            overshoot_angle: 0.1,
            overshoot_length: 0.0005,
            armature: 0.01,
            armature_prismatic: 0.01,
            file_servo_gains: false,
            file_joint_dynamics: false,
            decide_early: true,
            rest_window: 0.0,
            rest_after: 0.5,
            rest_margin: 4.0,
            rest_fraction: 0.5,
            exact_geometry: false,
            proxy_tolerance: 0.01,
            proxy_squeeze_fraction: 1.0,
            proxy_min_triangles: 256,
            recycle_distance: 0.0001,
            recycle_from: RecycleFrom::Closing,
            stop_at_failure: None,
            noise_trials: 0,
            noise_translation: 0.005,
            noise_rotation_deg: 5.0,
            noise_seed: 0,
        }
    }
}

impl Protocol {
    /// Length units per metre: the given `length_unit`, else 1 (metres).
    pub fn unit(&self) -> f64 {
        self.length_unit.unwrap_or(1.0)
    }

    /// The protocol with `length_unit` taken from the hand where it is left
    /// out (units per metre of the hand's geometry).
    pub fn for_hand_unit(mut self, hand_unit: f64) -> Self {
        self.length_unit.get_or_insert(hand_unit);
        self
    }

    /// The largest deviation the object's physics proxy may have, in the
    /// protocol's length units: `proxy_tolerance` × `size` (the object's
    /// largest bounding-box side, length units), held within
    /// `proxy_squeeze_fraction` × `squeeze` where that is set and > 0.
    pub fn proxy_bound(&self, size: f64) -> f64 {
        let b = self.proxy_tolerance * size;
        let cap = self.proxy_squeeze_fraction * self.squeeze * self.unit();
        if cap > 0.0 {
            b.min(cap)
        } else {
            b
        }
    }

    /// The protocol's actuator settings (masses in kg: densities are kg/m³).
    pub fn actuators(&self) -> Actuators {
        Actuators {
            length_unit: Some(self.unit()),
            mass_unit: 1.0,
            default_effort: self.default_effort,
            effort_scale: self.effort_scale,
            saturation_angle: self.saturation_angle,
            saturation_length: self.saturation_length,
            servo_damping_time: self.servo_damping_time,
            armature: self.armature,
            armature_prismatic: self.armature_prismatic,
            file_servo_gains: self.file_servo_gains,
            file_joint_dynamics: self.file_joint_dynamics,
        }
    }

    /// Checks every value; the error names the field.
    pub fn check(&self) -> Result<(), FieldError> {
        for (n, v) in [
            ("length_unit", self.unit()),
            ("density", self.density),
            ("dt", self.dt),
            ("max_translation", self.max_translation),
            ("max_rotation_deg", self.max_rotation_deg),
            ("contact_distance", self.contact_distance),
            ("max_start_penetration", self.max_start_penetration),
            ("default_effort", self.default_effort),
            ("effort_scale", self.effort_scale),
            ("saturation_angle", self.saturation_angle),
            ("saturation_length", self.saturation_length),
            ("proxy_tolerance", self.proxy_tolerance),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(FieldError::new(n, "must be finite and > 0"));
            }
        }
        for (n, v) in [
            ("mu", self.mu),
            ("close_time", self.close_time),
            ("settle", self.settle),
            ("squeeze", self.squeeze),
            ("acceleration", self.acceleration),
            ("duration", self.duration),
            ("servo_damping_time", self.servo_damping_time),
            ("overshoot_angle", self.overshoot_angle),
            ("overshoot_length", self.overshoot_length),
            ("armature", self.armature),
            ("armature_prismatic", self.armature_prismatic),
            ("rest_window", self.rest_window),
            ("rest_after", self.rest_after),
            ("recycle_distance", self.recycle_distance),
            ("proxy_squeeze_fraction", self.proxy_squeeze_fraction),
            ("noise_translation", self.noise_translation),
            ("noise_rotation_deg", self.noise_rotation_deg),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(FieldError::new(n, "must be finite and ≥ 0"));
            }
        }
        if !(self.rest_fraction > 0.0 && self.rest_fraction <= 1.0) {
            return Err(FieldError::new("rest_fraction", "must be in (0, 1]"));
        }
        if !(self.rest_margin.is_finite() && self.rest_margin >= 1.0) {
            return Err(FieldError::new("rest_margin", "must be finite and ≥ 1"));
        }
        if !(1..=100).contains(&self.solver_iterations) {
            return Err(FieldError::new("solver_iterations", "must be in 1..=100"));
        }
        if !(1..=64).contains(&self.actuated_substeps) {
            return Err(FieldError::new("actuated_substeps", "must be in 1..=64"));
        }
        if self.steps(self.close_time + self.settle + self.duration) > 10_000_000 {
            return Err(FieldError::new("dt", "more than 10^7 steps per test"));
        }
        Ok(())
    }

    /// Steps of `dt` in `t` seconds (rounded).
    pub fn steps(&self, t: f64) -> usize {
        (t / self.dt).round() as usize
    }
}
