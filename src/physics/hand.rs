//! A kinematically driven hand in a [`World`]: the palm and every finger link
//! is a kinematic position-based body whose colliders are the link's convex
//! collision pieces (the same [`LinkGeometry`] the planner sweeps and the
//! renderer draws). Each step the program sets a [`HandState`] (palm pose and
//! joint values, clamped into the joint limits) and forward kinematics places
//! every link for the end of the step; the solver then pushes dynamic bodies,
//! so a held object is held by contact friction alone.
//!
//! [`SimHand::add_actuated`] builds the actuated hand instead (thesis §8.2's
//! dynamic hand): the palm kinematic, every finger row a dynamic body of one
//! rapier multibody rooted at the palm, each joint a position servo with an
//! effort limit, so contact forces push the fingers back and a weak hand
//! loses what a strong one holds.

use super::{ArticulationJoint, BodyKind, Material, World};
use crate::model::hand::{Hand, HandState};
use crate::model::kinematics::{mul, JointKind, Mat4};
use serde::{Deserialize, Serialize};

/// How a simulated hand's joints are driven.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Drive {
    /// Joints follow their targets exactly (kinematic bodies: the thesis's hand).
    #[default]
    Kinematic,
    /// Joints are effort-limited position servos of a multibody (thesis §8.2).
    Actuated,
}

impl Drive {
    /// `"kinematic"` or `"actuated"`.
    pub fn parse(s: &str) -> Option<Drive> {
        match s {
            "kinematic" => Some(Drive::Kinematic),
            "actuated" => Some(Drive::Actuated),
            _ => None,
        }
    }

    /// The drive `hand`'s own file describes: [`Drive::Actuated`] when it
    /// rates or servos any joint of its fingers (URDF `<limit effort>`, MJCF
    /// actuators — `forcerange`, or position servos' gains — a hand file's
    /// `effort`): a robot whose joints are motors; else
    /// [`Drive::Kinematic`] (the thesis's hand files, which name no
    /// actuators: the thesis drives its hands kinematically).
    pub fn of_hand(hand: &Hand) -> Drive {
        let driven = hand.fingers.iter().any(|f| {
            f.chain
                .joints
                .iter()
                .any(|j| j.effort.is_some() || j.servo_gains.is_some())
        });
        if driven {
            Drive::Actuated
        } else {
            Drive::Kinematic
        }
    }
}

/// A drive as a user chooses it: one of the two, or `auto` — the hand's
/// own ([`Drive::of_hand`]). The default of `simrun plan`'s physics, `simrun
/// validate`, batch manifests and Python's `validate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum DriveChoice {
    /// The hand's own drive ([`Drive::of_hand`]).
    #[default]
    Auto,
    /// [`Drive::Kinematic`].
    Kinematic,
    /// [`Drive::Actuated`].
    Actuated,
}

impl DriveChoice {
    /// `"auto"`, `"kinematic"` or `"actuated"`.
    pub fn parse(s: &str) -> Option<DriveChoice> {
        match s {
            "auto" => Some(DriveChoice::Auto),
            "kinematic" => Some(DriveChoice::Kinematic),
            "actuated" => Some(DriveChoice::Actuated),
            _ => None,
        }
    }

    /// The drive this choice gives `hand`.
    pub fn resolve(self, hand: &Hand) -> Drive {
        match self {
            DriveChoice::Auto => Drive::of_hand(hand),
            DriveChoice::Kinematic => Drive::Kinematic,
            DriveChoice::Actuated => Drive::Actuated,
        }
    }
}

/// The actuated drive's servo settings, in SI units, converted to a world's
/// units by `length_unit` and `mass_unit` (one description shared by
/// `simrun validate`'s protocol and the task scenes' `hand.actuators`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Actuators {
    /// World length units per metre (100: centimetres, the thesis scenes').
    /// Left out: the world's unit (a scene's `world.length_unit`; the
    /// protocol's for validation), else 100.
    #[serde(
        skip_serializing_if = "Option::is_none",
        with = "crate::util::plain_some"
    )]
    pub length_unit: Option<f64>,
    /// World mass units per kilogram (1000: grams; with centimetres a
    /// density of 1 is water's).
    pub mass_unit: f64,
    /// Effort of joints the hand does not rate (N·m revolute, N prismatic).
    pub default_effort: f64,
    /// Every joint's effort limit is multiplied by this.
    pub effort_scale: f64,
    /// A revolute servo reaches its effort limit at this position error, rad.
    pub saturation_angle: f64,
    /// A prismatic servo reaches its effort limit at this position error, m.
    pub saturation_length: f64,
    /// Servo damping ÷ stiffness, s.
    pub servo_damping_time: f64,
    /// Reflected rotor inertia of each revolute joint (MuJoCo's
    /// `armature`), kg·m².
    pub armature: f64,
    /// The same for prismatic joints, kg.
    pub armature_prismatic: f64,
    /// Joints whose file gives their servo's gains (MJCF `<position kp
    /// kv>`: [`Joint::servo_gains`]) use them as stiffness and damping
    /// instead of effort ÷ saturation error (the effort limit still
    /// applies).
    ///
    /// [`Joint::servo_gains`]: crate::model::kinematics::Joint::servo_gains
    pub file_servo_gains: bool,
    /// Joints whose hand file gives their own dynamics
    /// ([`Joint::dynamics`]: MJCF `armature` and `frictionloss`, URDF
    /// `<dynamics friction>`) get that armature instead of `armature` /
    /// `armature_prismatic`, and that dry friction (rapier's multibody joint
    /// friction, MuJoCo's `frictionloss`: it resists motion of the joint with
    /// up to that torque or force); without it every joint has the
    /// protocol's armature and no friction.
    ///
    /// [`Joint::dynamics`]: crate::model::kinematics::Joint::dynamics
    pub file_joint_dynamics: bool,
}

impl Default for Actuators {
    fn default() -> Self {
        Actuators {
            length_unit: None,
            mass_unit: 1000.0,
            default_effort: 1.0,
            effort_scale: 1.0,
            saturation_angle: 0.004,
            saturation_length: 0.0002,
            servo_damping_time: 0.02,
            armature: 0.01,
            armature_prismatic: 0.01,
            file_servo_gains: false,
            file_joint_dynamics: false,
        }
    }
}

impl Actuators {
    /// World length units per metre: the given `length_unit`, else 100.
    pub fn unit(&self) -> f64 {
        self.length_unit.unwrap_or(100.0)
    }

    /// Checks every value; the error names the field.
    pub fn check(&self) -> Result<(), crate::error::FieldError> {
        for (n, v, zero_ok) in [
            ("length_unit", self.unit(), false),
            ("mass_unit", self.mass_unit, false),
            ("default_effort", self.default_effort, false),
            ("effort_scale", self.effort_scale, false),
            ("saturation_angle", self.saturation_angle, false),
            ("saturation_length", self.saturation_length, false),
            ("servo_damping_time", self.servo_damping_time, true),
            ("armature", self.armature, true),
            ("armature_prismatic", self.armature_prismatic, true),
        ] {
            let ok = v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0));
            if !ok {
                let want = if zero_ok { ">= 0" } else { "> 0" };
                return Err(crate::error::FieldError::new(
                    n,
                    format!("must be finite and {want}"),
                ));
            }
        }
        Ok(())
    }

    /// The servo of every finger row of `hand`, in world units (torque
    /// mass·length²/s², force mass·length/s²): the joint's rated effort
    /// (its own, its mimic leader's, or `default_effort`) × `effort_scale`;
    /// stiffness = effort ÷ saturation error; damping = stiffness ×
    /// `servo_damping_time` (with `file_servo_gains`, a joint's file gains
    /// instead).
    pub fn servos(&self, hand: &Hand) -> Vec<Vec<Servo>> {
        let (u, m) = (self.unit(), self.mass_unit);
        hand.fingers
            .iter()
            .map(|fin| {
                let js = &fin.chain.joints;
                js.iter()
                    .map(|j| {
                        let rated = j
                            .effort
                            .or_else(|| j.mimic.and_then(|mm| js[mm.joint].effort))
                            .unwrap_or(self.default_effort)
                            * self.effort_scale;
                        let own = if self.file_joint_dynamics {
                            j.dynamics
                        } else {
                            Default::default()
                        };
                        // SI to world units: torque and rotor inertia scale
                        // as mass·length², force as mass·length, mass as mass.
                        let (max_force, sat, armature, friction) = match j.kind {
                            JointKind::Revolute => (
                                rated * m * u * u,
                                self.saturation_angle,
                                own.armature.unwrap_or(self.armature) * m * u * u,
                                own.friction.unwrap_or(0.0) * m * u * u,
                            ),
                            JointKind::Prismatic => (
                                rated * m * u,
                                self.saturation_length * u,
                                own.armature.unwrap_or(self.armature_prismatic) * m,
                                own.friction.unwrap_or(0.0) * m * u,
                            ),
                            JointKind::Fixed => (0.0, 1.0, 0.0, 0.0),
                        };
                        let stiffness = max_force / sat;
                        let damping = stiffness * self.servo_damping_time;
                        // The file's gains, SI per coordinate unit: torque
                        // per radian scales as mass·length², force per
                        // length as mass.
                        let (stiffness, damping) = match (self.file_servo_gains, j.servo_gains) {
                            (true, Some((kp, kv))) => match j.kind {
                                JointKind::Revolute => (kp * m * u * u, kv * m * u * u),
                                JointKind::Prismatic => (kp * m, kv * m),
                                JointKind::Fixed => (stiffness, damping),
                            },
                            _ => (stiffness, damping),
                        };
                        Servo {
                            max_force,
                            stiffness,
                            damping,
                            armature,
                            friction,
                        }
                    })
                    .collect()
            })
            .collect()
    }
}

/// The hand's bodies in a world.
#[derive(Debug, Clone)]
pub struct SimHand {
    /// The model.
    pub hand: Hand,
    /// Body id of the palm (`None` when the palm has no collision pieces).
    pub palm: Option<usize>,
    /// Body id per finger and link (`None` for links without collision pieces).
    pub links: Vec<Vec<Option<usize>>>,
    /// The state last commanded (limits and couplings applied).
    pub state: HandState,
    /// Every hand body id with its link name (`"palm"`, `"<finger>/<link>"`),
    /// named once here rather than on every grip readout.
    pub names: Vec<(String, usize)>,
    /// The actuated drive: per finger and row, the row's body and its joint
    /// (`None`: the kinematic drive).
    pub servos: Option<Vec<Vec<(usize, ArticulationJoint)>>>,
    /// The actuated drive's articulation roots, one per finger
    /// (collider-less, at the palm; empty with the kinematic drive).
    pub bases: Vec<usize>,
    /// Whether the root is carried (dynamic, welded to the palm) rather than
    /// placed at the palm each step (see [`SimHand::add_actuated`]).
    pub carried: bool,
}

/// One joint's actuator for [`SimHand::add_actuated`] (scene units: force
/// mass·length/s², torque mass·length²/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    /// Largest force or torque.
    pub max_force: f64,
    /// Stiffness (per radian or length unit of error).
    pub stiffness: f64,
    /// Damping (per radian/s or length unit/s).
    pub damping: f64,
    /// Reflected rotor inertia of the joint (mass·length² or mass).
    pub armature: f64,
    /// Dry joint friction: the largest torque (mass·length²/s²) or force
    /// (mass·length/s²) with which the joint resists moving.
    pub friction: f64,
}

/// A rotation whose x axis is the unit vector `a` (the joint frames of an
/// articulation move about or along their x axis).
fn x_to(a: [f64; 3]) -> Mat4 {
    let x = a;
    let h = if x[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let y = cross(x, h);
    let n = crate::geom::norm(y);
    let y = y.map(|v| v / n);
    let z = cross(x, y);
    [
        [x[0], y[0], z[0], 0.0],
        [x[1], y[1], z[1], 0.0],
        [x[2], y[2], z[2], 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

impl SimHand {
    /// Adds the hand's bodies to `world` at `state` (body names `prefix/palm`,
    /// `prefix/<finger>/<link>`).
    pub fn add(
        world: &mut World,
        hand: Hand,
        state: HandState,
        prefix: &str,
        material: Material,
    ) -> Result<Self, super::PhysicsError> {
        let state = clamp_state(&hand, state);
        let palm = if hand.palm.collision.is_empty() {
            None
        } else {
            Some(world.add_pieces(
                &format!("{prefix}/palm"),
                &hand.palm.collision,
                &state.palm,
                BodyKind::Kinematic,
                material,
            )?)
        };
        let frames = hand.frames(&state);
        let mut links = Vec::new();
        for (f, fin) in hand.fingers.iter().enumerate() {
            let mut ids = Vec::new();
            for (l, g) in fin.links.iter().enumerate() {
                ids.push(if g.collision.is_empty() {
                    None
                } else {
                    Some(world.add_pieces(
                        &format!("{prefix}/{}/{l}", fin.name),
                        &g.collision,
                        &frames[f][l],
                        BodyKind::Kinematic,
                        material,
                    )?)
                });
            }
            links.push(ids);
        }
        let mut names: Vec<(String, usize)> =
            palm.map(|p| ("palm".into(), p)).into_iter().collect();
        for (f, ids) in links.iter().enumerate() {
            for (l, id) in ids.iter().enumerate() {
                if let Some(id) = id {
                    names.push((format!("{}/{l}", hand.fingers[f].name), *id));
                }
            }
        }
        Ok(SimHand {
            hand,
            palm,
            links,
            state,
            names,
            servos: None,
            bases: Vec::new(),
            carried: false,
        })
    }

    /// Adds the actuated hand at `state`: the palm a kinematic body (given
    /// collision pieces or not), every row of every finger a dynamic body
    /// (links without pieces get `empty_mass` as a ball of `empty_radius`)
    /// joined to its parent by a multibody joint with servo `servos[f][row]`
    /// (fixed rows ignore theirs). Gravity does not act on the hand's bodies.
    /// Contacts between the hand's own bodies are off, as in the kinematic
    /// drive.
    #[allow(clippy::too_many_arguments)]
    pub fn add_actuated(
        world: &mut World,
        hand: Hand,
        state: HandState,
        prefix: &str,
        material: Material,
        servos: &[Vec<Servo>],
        empty_mass: f64,
        empty_radius: f64,
        carry: Option<(f64, f64)>,
    ) -> Result<Self, super::PhysicsError> {
        let state = clamp_state(&hand, state);
        let palm = world.add_pieces(
            &format!("{prefix}/palm"),
            &hand.palm.collision,
            &state.palm,
            BodyKind::Kinematic,
            material,
        )?;
        // The articulation's root: a collider-less body at the palm (fixed,
        // or dynamic when carried; see below), so the palm's own contacts
        // are those of the kinematic drive
        // (measured: with the palm itself as the multibody's kinematic root,
        // a palm merely touching the object pushed it away at ≈ 1 m/s in the
        // first step).
        //
        // With `carry: Some((mass, radius))` the root is a dynamic body of
        // that mass (a solid ball of that radius) welded to the palm: a
        // multibody's kinematic root moves its links by placing them (rapier
        // gives a non-dynamic root no velocity), so fingers under a moving
        // palm would not drag a held object by friction; a dynamic root
        // pulled by the weld moves them with the palm's velocity.
        //
        // Each finger is its own multibody on its own root: the fingers of a
        // hand whose palm is driven do not move each other, and rapier's
        // multibody cost grows with the square of its degrees of freedom
        // (measured: one 16-DOF multibody spent 62 % of robot16's actuated
        // validation building its mass matrix).
        let frames = hand.frames(&state);
        let mut links = Vec::new();
        let mut all = Vec::new();
        let mut bases = Vec::new();
        for (f, fin) in hand.fingers.iter().enumerate() {
            let root = world.add_pieces(
                &format!("{prefix}/base/{}", fin.name),
                &[],
                &state.palm,
                // Without a carry the root is a fixed body, placed where the
                // palm is commanded ([`World::move_root`]): rapier 0.36
                // advances the coordinates of a multibody rooted at a
                // kinematic body at about twice their velocity (measured: a
                // lever falling on a free hinge turned with twice gravity's
                // angular acceleration while its bodies' velocities rose at
                // the right rate; on a fixed root both are right).
                if carry.is_some() {
                    BodyKind::Dynamic
                } else {
                    BodyKind::Static
                },
                material,
            )?;
            if let Some((m, r)) = carry {
                world.add_mass(root, m, r);
                world.set_gravity_scale(root, 0.0);
                world.weld(palm, root);
            }
            bases.push(root);
            let values = fin.chain.expand(&state.joints[f]);
            let mut ids = Vec::new();
            let mut rows = Vec::new();
            let mut parent = root;
            for (l, g) in fin.links.iter().enumerate() {
                let id = world.add_pieces(
                    &format!("{prefix}/{}/{l}", fin.name),
                    &g.collision,
                    &frames[f][l],
                    BodyKind::Dynamic,
                    material,
                )?;
                if g.collision.is_empty() {
                    world.add_mass(id, empty_mass, empty_radius);
                }
                world.set_gravity_scale(id, 0.0);
                let j = &fin.chain.joints[l];
                let r = x_to(j.axis);
                let before = if l == 0 {
                    mul(&fin.chain.base, &j.origin)
                } else {
                    j.origin
                };
                let sv = servos[f][l];
                let aj = ArticulationJoint {
                    kind: j.kind,
                    frame1: mul(&before, &r),
                    frame2: mul(&crate::model::kinematics::inverse(&j.post), &r),
                    limits: (j.offset + j.limits.0, j.offset + j.limits.1),
                    start: j.offset + values[l],
                    stiffness: sv.stiffness,
                    damping: sv.damping,
                    max_force: sv.max_force,
                    armature: sv.armature,
                    friction: sv.friction,
                };
                if !world.articulate(parent, id, &aj) {
                    return Err(super::PhysicsError::DegenerateHull);
                }
                rows.push((id, aj));
                ids.push((!g.collision.is_empty()).then_some(id));
                parent = id;
            }
            links.push(ids);
            all.push(rows);
        }
        world.place_articulations();
        let mut own = vec![palm];
        own.extend(all.iter().flatten().map(|r| r.0));
        world.exclude_mutual_contacts(&own);
        let mut names: Vec<(String, usize)> = if hand.palm.collision.is_empty() {
            Vec::new()
        } else {
            vec![("palm".into(), palm)]
        };
        for (f, ids) in links.iter().enumerate() {
            for (l, id) in ids.iter().enumerate() {
                if let Some(id) = id {
                    names.push((format!("{}/{l}", hand.fingers[f].name), *id));
                }
            }
        }
        Ok(SimHand {
            hand,
            palm: Some(palm),
            links,
            state,
            names,
            servos: Some(all),
            bases,
            carried: carry.is_some(),
        })
    }

    /// The actuated joint values the hand has now (the actuated drive: read
    /// from the multibody; the kinematic drive: the commanded state).
    pub fn joint_values(&self, world: &World) -> Vec<Vec<f64>> {
        let Some(servos) = &self.servos else {
            return self.state.joints.clone();
        };
        self.hand
            .fingers
            .iter()
            .zip(servos)
            .map(|(fin, rows)| {
                fin.chain
                    .actuated()
                    .iter()
                    .map(|&i| world.joint_coordinate(rows[i].0) - fin.chain.joints[i].offset)
                    .collect()
            })
            .collect()
    }

    /// Commands `state` (clamped into the joint limits, couplings applied) for
    /// the end of the next step.
    /// With the actuated drive, the joints' servo targets are set instead
    /// (mimic and coupled rows follow their leaders' targets).
    pub fn drive(&mut self, world: &mut World, state: HandState) {
        self.state = clamp_state(&self.hand, state);
        if let Some(p) = self.palm {
            world.set_kinematic(p, &self.state.palm);
        }
        // The fingers follow their roots at the start of the step, the
        // palm's colliders during it: the fingers lead by one step. A carried
        // root follows the palm through its weld.
        if !self.carried {
            for &b in &self.bases {
                world.move_root(b, &self.state.palm);
            }
        }
        if let Some(servos) = &self.servos {
            for (f, rows) in servos.iter().enumerate() {
                let fin = &self.hand.fingers[f];
                let values = fin.chain.expand(&self.state.joints[f]);
                for (l, (id, j)) in rows.iter().enumerate() {
                    world.set_joint_target(*id, fin.chain.joints[l].offset + values[l], j);
                }
            }
            return;
        }
        let frames = self.hand.frames(&self.state);
        for (f, ids) in self.links.iter().enumerate() {
            for (l, id) in ids.iter().enumerate() {
                if let Some(id) = id {
                    world.set_kinematic(*id, &frames[f][l]);
                }
            }
        }
    }

    /// Normal contact force of every hand body on body `object` in the last
    /// step, by link name (zero forces left out).
    pub fn grip(&self, world: &World, object: usize) -> Vec<(String, f64)> {
        self.names
            .iter()
            .filter_map(|(n, id)| {
                let f = world.contact_force(*id, object);
                (f > 0.0).then(|| (n.clone(), f))
            })
            .collect()
    }

    /// The deepest overlap (world length units) between hand bodies that
    /// may not touch: links of different fingers, and the palm with links
    /// not attached to it.
    pub fn self_penetration(&self, world: &World) -> f64 {
        let mut d: f64 = 0.0;
        let bodies: Vec<(usize, usize, usize)> = self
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
                    d = d.max(world.depth_between(a, b));
                }
            }
        }
        if let Some(palm) = self.palm {
            for &(f, l, id) in &bodies {
                if l >= self.hand.fingers[f].palm_rows {
                    d = d.max(world.depth_between(palm, id));
                }
            }
        }
        d
    }

    /// The world pose of `object` relative to the palm body (palm⁻¹ · object).
    pub fn relative(&self, world: &World, object: usize) -> Mat4 {
        let palm = match self.palm {
            Some(p) => world.pose(p),
            None => self.state.palm,
        };
        mul(
            &crate::model::kinematics::inverse(&palm),
            &world.pose(object),
        )
    }
}

/// `state` with every joint clamped into its limits and couplings applied.
pub fn clamp_state(hand: &Hand, mut state: HandState) -> HandState {
    for (f, q) in state.joints.iter_mut().enumerate() {
        for (v, l) in q.iter_mut().zip(hand.fingers[f].limits()) {
            *v = v.clamp(l.0, l.1);
        }
    }
    hand.apply_couplings(&mut state);
    state
}
