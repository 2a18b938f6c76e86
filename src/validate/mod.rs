//! Grasp validation in physics: the field's disturbance test (closing the
//! hand on a free object, then pushing it along ±x, ±y, ±z) on rapier, for
//! grasps from `simrun plan` or from any tool (JSON Lines).
//!
//! The protocol ([`Protocol`], a RON file; every parameter written into the
//! output) is modelled on the six-direction test of DexGraspNet (Wang et al.,
//! ICRA 2023) and its successors (DexGraspBench/BODex): the object is free
//! with gravity off; the hand is placed at the pre-grasp (the open posture,
//! or the grasp's `pregrasp`), its joints driven over `close_time` to the
//! grasp pushed `squeeze` further along each finger's closing direction, and
//! held there for `settle`; then an acceleration `acceleration` acts on the
//! object along one axis direction for `duration`. A direction succeeds when
//! the object's pose relative to the palm moved less than `max_translation`
//! and turned less than `max_rotation_deg` from where it was when the push
//! began; a grasp succeeds when every direction does. Each direction is its
//! own simulation from the start (same closing), so directions do not
//! influence each other. Lengths and accelerations are given in metres and
//! m/s² and converted with `length_unit` (scene length units per metre: 1 for
//! metre-scale robot hands, 100 for the centimetre-scale thesis hands); the
//! thresholds are this project's (DexGraspNet's published threshold is not
//! restated here).
//!
//! Drives ([`Drive`]): `kinematic` (the thesis's: joints follow their
//! targets exactly, an infinitely strong hand) and `actuated` (thesis §8.2's
//! dynamic hand: the palm fixed, the fingers one rapier multibody whose
//! joints are position servos — stiffness `effort / saturation_angle`
//! (revolute) or `effort / saturation_length` (prismatic), damping
//! `servo_damping_time` × stiffness — limited to each joint's rated effort
//! (URDF `effort`, MJCF actuator `forcerange`, a hand file's `effort`, else
//! `default_effort`) × `effort_scale`). Each finger is commanded past the
//! squeezed grasp along its closing direction (grasp − pre-grasp), its
//! most-moving joint by `overshoot_angle` (`overshoot_length`), the others in
//! proportion ("close until blocked"), so a finger the object stops presses
//! with its full effort.
//!
//! Frames: the object at the origin of the world (object frame); the palm at
//! `palm_in_object`.

use crate::collision::search::finger_contacts;
use crate::collision::{ConvexBody, Target};
use crate::geom::pose_of;
use crate::mechanics::{ConeSpec, TorqueScale};
use crate::model::hand::{Hand, HandState};
use crate::model::kinematics::{inverse, mul, JointKind, IDENTITY};
use crate::model::shape::Pose;
use crate::model::TriMesh;
use crate::physics::hand::{Actuators, Servo, SimHand};
use crate::physics::{BodyKind, Material, World, WorldSettings};
use crate::synthesis::{quality_of, GraspContact, Source};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

fn d_unit() -> f64 {
    1.0
}

/// The disturbance-test protocol (RON; lengths in metres, converted by
/// `length_unit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Protocol {
    /// Scene length units per metre (1: metres; 100: centimetres).
    pub length_unit: f64,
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
}

pub use crate::physics::hand::Drive;

impl Default for Protocol {
    fn default() -> Self {
        Protocol {
            length_unit: d_unit(),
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
        }
    }
}

impl Protocol {
    /// The protocol's actuator settings (masses in kg: densities are kg/m³).
    pub fn actuators(&self) -> Actuators {
        Actuators {
            length_unit: self.length_unit,
            mass_unit: 1.0,
            default_effort: self.default_effort,
            effort_scale: self.effort_scale,
            saturation_angle: self.saturation_angle,
            saturation_length: self.saturation_length,
            servo_damping_time: self.servo_damping_time,
            armature: self.armature,
            armature_prismatic: self.armature_prismatic,
        }
    }

    /// Checks every value; the error is `(field, message)`.
    pub fn check(&self) -> Result<(), (String, String)> {
        for (n, v) in [
            ("length_unit", self.length_unit),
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
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err((n.into(), "must be finite and > 0".into()));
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
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((n.into(), "must be finite and ≥ 0".into()));
            }
        }
        if !(1..=100).contains(&self.solver_iterations) {
            return Err(("solver_iterations".into(), "must be in 1..=100".into()));
        }
        if self.steps(self.close_time + self.settle + self.duration) > 10_000_000 {
            return Err(("dt".into(), "more than 10^7 steps per test".into()));
        }
        Ok(())
    }

    fn steps(&self, t: f64) -> usize {
        (t / self.dt).round() as usize
    }
}

/// One grasp to validate: the palm in the object frame and joint values by
/// finger name (fingers not named stay at their open posture).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspInput {
    /// Palm pose in the object frame.
    pub palm_in_object: Pose,
    /// Joint values per finger name.
    pub joints: BTreeMap<String, Vec<f64>>,
    /// Pre-grasp joint values per finger (default: the open posture).
    #[serde(default)]
    pub pregrasp: Option<BTreeMap<String, Vec<f64>>>,
    /// ε if the producer computed it (else computed here).
    #[serde(default)]
    pub epsilon: Option<f64>,
}

impl From<&crate::synthesis::planner::PlannedGrasp> for GraspInput {
    /// A planned grasp as validation input (no pre-grasp; its ε kept for the AUC).
    fn from(g: &crate::synthesis::planner::PlannedGrasp) -> Self {
        GraspInput {
            palm_in_object: g.palm_in_object,
            joints: g.joints.clone(),
            pregrasp: None,
            epsilon: Some(g.epsilon),
        }
    }
}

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
    /// Snapshots for pictures ([`Validator::frames_per_test`]; not written).
    #[serde(skip)]
    pub frames: Vec<Snapshot>,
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

/// What is validated against.
pub struct Validator<'a> {
    /// The hand.
    pub hand: &'a Hand,
    /// The object (object frame, at the world origin).
    pub object: &'a TriMesh,
    /// The protocol.
    pub protocol: Protocol,
    /// Cone linearisation for ε.
    pub spec: ConeSpec,
    /// Whether the object is convex ([`is_convex`]): simulated as its hull.
    pub convex: bool,
    /// How the hand is driven.
    pub drive: Drive,
    /// Snapshots kept per direction, evenly over the test (0: none).
    pub frames_per_test: usize,
}

/// Whether a closed mesh is convex: its volume within 0.1 % of its convex
/// hull's.
pub fn is_convex(mesh: &TriMesh) -> bool {
    let v = mesh.signed_volume().abs();
    let pts: Vec<parry3d_f64::math::Vector> = mesh
        .vertices
        .iter()
        .map(|p| parry3d_f64::math::Vector::new(p[0], p[1], p[2]))
        .collect();
    match parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&pts) {
        Some(h) => {
            let hv = parry3d_f64::shape::Shape::mass_properties(&h, 1.0).mass();
            mesh.is_closed() && hv > 0.0 && (hv - v).abs() <= 1e-3 * hv
        }
        None => false,
    }
}

fn rotation_deg(m: &crate::model::kinematics::Mat4) -> f64 {
    let tr = m[0][0] + m[1][1] + m[2][2];
    ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos().to_degrees()
}

impl Validator<'_> {
    /// Joint vectors (hand order) from names; unknown fingers, wrong counts
    /// and values outside the limits are errors.
    fn joints(
        &self,
        named: &BTreeMap<String, Vec<f64>>,
        what: &str,
    ) -> Result<Vec<Vec<f64>>, String> {
        let mut q = self.hand.profile_starts();
        for (name, v) in named {
            let f = self
                .hand
                .finger(name)
                .ok_or_else(|| format!("{what}: no finger named {name:?}"))?;
            let fin = &self.hand.fingers[f];
            if v.len() != fin.dof() {
                return Err(format!(
                    "{what}[{name:?}]: {} values for {} actuated joints",
                    v.len(),
                    fin.dof()
                ));
            }
            for (k, (x, l)) in v.iter().zip(fin.limits()).enumerate() {
                if !(x.is_finite() && *x >= l.0 - 1e-9 && *x <= l.1 + 1e-9) {
                    return Err(format!(
                        "{what}[{name:?}][{k}] = {x} is outside the limits ({}, {})",
                        l.0, l.1
                    ));
                }
            }
            q[f] = v.clone();
        }
        Ok(q)
    }

    /// The object's largest vertex distance from its origin.
    fn radius(&self) -> f64 {
        self.object
            .vertices
            .iter()
            .map(|v| crate::geom::norm(*v))
            .fold(0.0, f64::max)
    }

    fn world(&self) -> World {
        let p = &self.protocol;
        let r = self.radius();
        let reach = 20.0 * (r + 0.5 * p.length_unit);
        World::new(WorldSettings {
            gravity: [0.0; 3],
            dt: p.dt,
            solver_iterations: p.solver_iterations,
            bounds: ([-reach; 3], [reach; 3]),
            max_speed: 100.0 * p.length_unit,
            contact_recycling: false,
            warmstart: 1.0,
        })
    }

    /// ε from the contacts the links and the palm make within
    /// `contact_distance` at the grasp.
    fn epsilon(&self, palm: &crate::model::kinematics::Mat4, q: &[Vec<f64>]) -> Option<f64> {
        let p = &self.protocol;
        let d = p.contact_distance * p.length_unit;
        let target = Target::new(self.object, &IDENTITY).ok()?;
        let mut cs = Vec::new();
        let pb = ConvexBody::from_geometry(&self.hand.palm);
        for (pt, n) in target.contacts(&pb, &pose_of(palm), d) {
            cs.push(GraspContact {
                source: Source::Palm,
                p: pt,
                n,
            });
        }
        for (f, fin) in self.hand.fingers.iter().enumerate() {
            let bodies = crate::collision::search::finger_bodies(fin);
            for c in finger_contacts(fin, &bodies, palm, &q[f], &target, d) {
                cs.push(GraspContact {
                    source: Source::Finger(f, c.link),
                    p: c.p,
                    n: c.n,
                });
            }
        }
        if cs.is_empty() {
            return Some(0.0);
        }
        let r = self.radius();
        let s = TorqueScale::MaxRadius.resolve(r);
        quality_of(&cs, self.spec, p.mu, s, false).ok().map(|x| x.1)
    }

    /// Validates grasp `index`.
    pub fn validate(&self, index: usize, g: &GraspInput) -> GraspOutcome {
        let mut out = GraspOutcome {
            index,
            success: false,
            tests: Vec::new(),
            penetration_depth: 0.0,
            self_penetration: 0.0,
            contacts: Vec::new(),
            epsilon: g.epsilon,
            error: None,
        };
        let q = match self.joints(&g.joints, "joints") {
            Ok(q) => q,
            Err(e) => {
                out.error = Some(e);
                return out;
            }
        };
        let pre = match &g.pregrasp {
            None => self.hand.profile_starts(),
            Some(m) => match self.joints(m, "pregrasp") {
                Ok(q) => q,
                Err(e) => {
                    out.error = Some(e);
                    return out;
                }
            },
        };
        let palm = g.palm_in_object.matrix();
        if !palm.iter().flatten().all(|v| v.is_finite()) {
            out.error = Some("palm_in_object is not finite".into());
            return out;
        }
        let p = &self.protocol;
        let unit = p.length_unit;
        // Penetrations at the grasp posture.
        {
            let mut w = self.world();
            let obj = self.add_object(&mut w);
            let sh = match SimHand::add(
                &mut w,
                self.hand.clone(),
                HandState {
                    palm,
                    joints: q.clone(),
                },
                "hand",
                self.material(),
            ) {
                Ok(h) => h,
                Err(e) => {
                    out.error = Some(format!("hand: {e}"));
                    return out;
                }
            };
            let obj = match obj {
                Ok(o) => o,
                Err(e) => {
                    out.error = Some(e);
                    return out;
                }
            };
            let ids: Vec<usize> = sh.names.iter().map(|(_, id)| *id).collect();

            out.penetration_depth = ids
                .iter()
                .map(|&id| w.depth_between(id, obj))
                .fold(0.0, f64::max)
                / unit;
            out.self_penetration = self_penetration(&sh, &w) / unit;
            if out.penetration_depth > p.max_start_penetration {
                out.error = Some(format!(
                    "the hand starts {:.4} m inside the object (limit {} m)",
                    out.penetration_depth, p.max_start_penetration
                ));
                return out;
            }
        }
        if out.epsilon.is_none() {
            out.epsilon = self.epsilon(&palm, &q);
        }
        let open: Vec<Vec<f64>> = pre.clone();
        let mut closed = crate::scene::task::squeezed(self.hand, &open, &q, p.squeeze * unit);
        if self.drive == Drive::Actuated {
            // A servo presses only as hard as its position error asks: every
            // joint that closes is commanded `overshoot` past the squeezed
            // grasp, so a finger the object stops presses with its joints'
            // full effort ("close until blocked"; measured: with the squeeze
            // alone, or 2 × saturation past it, the Three Finger hand's
            // knuckles reached their targets by sinking into the soft
            // contact and pressed at 0.5–2 N of their 33 N; every sphere
            // grasp slipped).
            for (f, fin) in self.hand.fingers.iter().enumerate() {
                let js = &fin.chain.joints;
                let rows = fin.chain.actuated();
                // Along the finger's closing direction (q − open), the joint
                // that moves most going `overshoot` further (abduction joints
                // that barely move stay nearly where they are).
                for prismatic in [false, true] {
                    let of_kind: Vec<usize> = (0..rows.len())
                        .filter(|&k| (js[rows[k]].kind == JointKind::Prismatic) == prismatic)
                        .collect();
                    let m = of_kind
                        .iter()
                        .map(|&k| (q[f][k] - open[f][k]).abs())
                        .fold(0.0, f64::max);
                    if m < 1e-12 {
                        continue;
                    }
                    let over = if prismatic {
                        p.overshoot_length * unit
                    } else {
                        p.overshoot_angle
                    };
                    for &k in &of_kind {
                        closed[f][k] += over * (q[f][k] - open[f][k]) / m;
                    }
                }
            }
        }
        let mut all = true;
        for (di, d) in DIRECTIONS.iter().enumerate() {
            let t = self.push(&palm, &pre, &closed, *d, di == 0, &mut out.contacts);
            all &= t.success;
            out.tests.push(t);
        }
        out.success = all;
        out
    }

    /// The actuated drive's servos per finger and row (scene units).
    pub fn servos(&self) -> Vec<Vec<Servo>> {
        self.protocol.actuators().servos(self.hand)
    }

    fn material(&self) -> Material {
        let u = self.protocol.length_unit;
        Material {
            density: self.protocol.density / (u * u * u),
            friction: self.protocol.mu,
            restitution: 0.0,
            angular_damping: 0.0,
            mass: None,
        }
    }

    /// The object as its own triangle mesh (fingers rest in its hollows as
    /// the planner placed them), with its convex hull's mass properties.
    fn add_object(&self, w: &mut World) -> Result<usize, String> {
        w.add_trimesh(
            "object",
            self.object,
            &IDENTITY,
            BodyKind::Dynamic,
            self.material(),
        )
        .map_err(|e| format!("object: {e}"))
    }

    /// One direction: close, settle, push; the largest relative motion.
    fn push(
        &self,
        palm: &crate::model::kinematics::Mat4,
        pre: &[Vec<f64>],
        closed: &[Vec<f64>],
        dir: [f64; 3],
        record_contacts: bool,
        contacts: &mut Vec<(String, f64)>,
    ) -> DirectionTest {
        let p = &self.protocol;
        let mut t = DirectionTest {
            direction: dir,
            success: false,
            translation: 0.0,
            rotation_deg: 0.0,
            stopped: None,
            frames: Vec::new(),
        };
        let mut w = self.world();
        let obj = match self.add_object(&mut w) {
            Ok(o) => o,
            Err(e) => {
                t.stopped = Some(e);
                return t;
            }
        };
        let start = HandState {
            palm: *palm,
            joints: pre.to_vec(),
        };
        let built = match self.drive {
            Drive::Kinematic => {
                SimHand::add(&mut w, self.hand.clone(), start, "hand", self.material())
            }
            Drive::Actuated => {
                // Hand–object contacts are dynamic–dynamic here: give them
                // the softness rapier gives contacts with a non-dynamic body
                // (the kinematic drive's), so the drives differ only in how
                // the joints move (measured: at rapier's 30 Hz the pads of a
                // parallel gripper sink into the object and slip).
                w.set_contact_softness(60.0, 10.0);
                // Rows without pieces: a 5 mm ball of the material.
                let u = p.length_unit;
                let r = 0.005 * u;
                let m = self.material().density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
                SimHand::add_actuated(
                    &mut w,
                    self.hand.clone(),
                    start,
                    "hand",
                    self.material(),
                    &self.servos(),
                    m,
                    r,
                )
            }
        };
        let mut sh = match built {
            Ok(h) => h,
            Err(e) => {
                t.stopped = Some(e.to_string());
                return t;
            }
        };
        let n_close = p.steps(p.close_time).max(1);
        let n_settle = p.steps(p.settle);
        let n_push = p.steps(p.duration);
        let lerp = |u: f64| -> Vec<Vec<f64>> {
            pre.iter()
                .zip(closed)
                .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x + u * (y - x)).collect())
                .collect()
        };
        let mut start = None;
        for k in 0..n_close + n_settle + n_push {
            let u = ((k + 1) as f64 / n_close as f64).min(1.0);
            // Smoothstep closing, as the task scenes close.
            let s = u * u * (3.0 - 2.0 * u);
            sh.drive(
                &mut w,
                HandState {
                    palm: *palm,
                    joints: lerp(s),
                },
            );
            if k == n_close + n_settle {
                let a = p.acceleration * p.length_unit;
                w.set_gravity(dir.map(|v| v * a));
                start = Some(sh.relative(&w, obj));
                if record_contacts {
                    *contacts = sh.grip(&w, obj);
                }
            }
            if let Err(e) = w.step() {
                t.stopped = Some(e.to_string());
                t.translation = f64::INFINITY;
                t.rotation_deg = 180.0;
                return t;
            }
            let total = n_close + n_settle + n_push;
            let nf = self.frames_per_test;
            if nf > 0 && (0..nf).any(|j| (j + 1) * total / nf == k + 1) {
                t.frames.push(Snapshot {
                    time: w.time,
                    joints: sh.joint_values(&w),
                    object: w.pose(obj),
                });
            }
            if let Some(s0) = &start {
                let rel = sh.relative(&w, obj);
                let d = mul(&inverse(s0), &rel);
                let dp = [0, 1, 2].map(|i| rel[i][3] - s0[i][3]);
                t.translation = t.translation.max(crate::geom::norm(dp) / p.length_unit);
                t.rotation_deg = t.rotation_deg.max(rotation_deg(&d));
            }
        }
        t.success = t.translation < p.max_translation && t.rotation_deg < p.max_rotation_deg;
        t
    }
}

/// The deepest overlap between hand bodies that may not touch: links of
/// different fingers, and the palm with links not attached to it.
fn self_penetration(sh: &SimHand, w: &World) -> f64 {
    let mut d: f64 = 0.0;
    let bodies: Vec<(usize, usize, usize)> = sh
        .links
        .iter()
        .enumerate()
        .flat_map(|(f, ids)| {
            ids.iter()
                .enumerate()
                .filter_map(move |(l, id)| id.map(|id| (f, l, id)))
        })
        .collect();
    for (i, &(fa, _, a)) in bodies.iter().enumerate() {
        for &(fb, _, b) in &bodies[i + 1..] {
            if fa != fb {
                d = d.max(w.depth_between(a, b));
            }
        }
    }
    if let Some(palm) = sh.palm {
        for &(f, l, id) in &bodies {
            if l >= sh.hand.fingers[f].palm_rows {
                d = d.max(w.depth_between(palm, id));
            }
        }
    }
    d
}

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

/// Validates every grasp on `threads` threads (results in input order, the
/// same for any thread count: each grasp is its own simulations).
pub fn validate_all(v: &Validator, grasps: &[GraspInput], threads: usize) -> Vec<GraspOutcome> {
    validate_all_with(v, grasps, threads, &|_, _| {})
}

/// [`validate_all`], calling `progress(done, total)` after each grasp (from
/// the worker threads; for a progress display).
pub fn validate_all_with(
    v: &Validator,
    grasps: &[GraspInput],
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<GraspOutcome> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let out = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= grasps.len() {
                    break;
                }
                let r = v.validate(k, &grasps[k]);
                out.lock().unwrap().push(r);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, grasps.len());
            });
        }
    });
    let mut out = out.into_inner().unwrap();
    out.sort_by_key(|o| o.index);
    out
}
