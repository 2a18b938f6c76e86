//! Task actions of a scene and the controller that turns them into hand
//! states step by step. Actions are expanded into primitives (palm motions,
//! joint motions, waits, carry marks); a primitive resolves its goal from the
//! world when it starts (so "grasp block_3" uses the block's pose at that
//! moment) and is interpolated with a smoothstep in time (zero speed at both
//! ends): palm position linearly or on an arc about a pivot, palm rotation by
//! slerp, joints linearly (clamped into their limits by the hand).

use crate::model::hand::HandState;
use crate::model::kinematics::{inverse, mul, origin, origin_distance, rot_axis, Mat4};
use crate::physics::hand::SimHand;
use crate::physics::World;
use std::collections::VecDeque;

pub use super::actions::{
    Action, Carry, ContactSpec, GripRule, Motion, SqueezeReport, StoredGrasp, TaskError,
};

/// Where a palm motion goes, resolved when it starts.
#[derive(Debug, Clone)]
enum PalmGoal {
    World(Mat4),
    Translate([f64; 3]),
    Rotate {
        axis: [f64; 3],
        angle: f64,
        about: Option<[f64; 3]>,
    },
    UpTo(f64),
    /// Stored grasp on the body's current pose, raised by `up` (NaN: at the
    /// safe height, or the palm's current height when higher).
    AtGrasp {
        grasp: usize,
        object: usize,
        up: f64,
    },
    /// The palm pose that puts the held body at `target`, raised by `up`.
    PlaceAt {
        grasp: usize,
        target: Mat4,
        up: f64,
    },
    /// Turn about the vertical through the held body's planned centre to the
    /// orientation of `PlaceAt { target }`.
    YawFor {
        grasp: usize,
        target: Mat4,
    },
}

#[derive(Debug, Clone)]
enum JointGoal {
    Open,
    Grasp(usize),
}

#[derive(Debug, Clone)]
enum Prim {
    Palm {
        goal: PalmGoal,
        slow: bool,
        duration: Option<f64>,
    },
    Joints(JointGoal),
    Wait(f64),
    /// Closing on body `o` begins: its carry is measured from the first
    /// contact of any hand link with it (so a shove while closing counts).
    Touch(usize),
    CarryStart(usize),
    CarryEnd,
    /// The fingers are open and the hand is clear: poses for drift checks.
    Released,
}

struct CarryState {
    object: usize,
    from: f64,
    /// When the fingers had closed and settled (the old carry start).
    closed: Option<f64>,
    rel0: Mat4,
    max_slip: f64,
    max_deg: f64,
    grip: std::collections::BTreeMap<String, f64>,
    samples: u64,
    /// Hand links touching the body, summed over the samples.
    links_sum: u64,
    /// Fewest hand links touching the body in a sample after closing.
    links_min: Option<usize>,
}

impl CarryState {
    fn new(object: usize, from: f64, rel0: Mat4) -> Self {
        CarryState {
            object,
            from,
            closed: None,
            rel0,
            max_slip: 0.0,
            max_deg: 0.0,
            grip: Default::default(),
            samples: 0,
            links_sum: 0,
            links_min: None,
        }
    }
}

struct Active {
    from: HandState,
    to: HandState,
    pivot: Option<([f64; 3], [f64; 3], f64)>,
    duration: f64,
    t: f64,
}

/// Turns actions into hand states, one step at a time.
pub struct Controller {
    queue: VecDeque<Prim>,
    active: Option<Active>,
    motion: Motion,
    /// Stored grasps (index = grasp id).
    pub grasps: Vec<StoredGrasp>,
    carrying: Option<CarryState>,
    /// A body the fingers are closing on, until they first touch it.
    touch: Option<usize>,
    /// Finished carries.
    pub carries: Vec<Carry>,
    /// Dynamic body poses at the last release (for drift checks) and its time.
    pub last_release: Option<(f64, Vec<Mat4>)>,
}

use super::motion::{along, angle_of, interp_palm, smooth, turned, world_z};

impl Controller {
    /// Expands `actions` (Synthesize entries already resolved into `grasps`;
    /// `grasp_id` and `body_id` map names; `targets` gives body targets).
    pub fn new(
        actions: &[Action],
        motion: Motion,
        grasps: Vec<StoredGrasp>,
        body_id: &dyn Fn(&str) -> Option<usize>,
        body_names: &[String],
        targets: &dyn Fn(usize) -> Option<Mat4>,
    ) -> Result<Self, TaskError> {
        let gid = |g: &str, i: usize| -> Result<usize, TaskError> {
            grasps.iter().position(|x| x.name == g).ok_or_else(|| {
                TaskError::new(i, format!("no grasp named {g:?} was synthesized before"))
            })
        };
        let bid = |o: &str, i: usize| -> Result<usize, TaskError> {
            body_id(o).ok_or_else(|| TaskError::new(i, format!("no dynamic body named {o:?}")))
        };
        let safe = |i: usize| -> Result<f64, TaskError> {
            motion
                .safe_z
                .ok_or_else(|| TaskError::new(i, "pick and place needs motion.safe_z"))
        };
        let mut q = VecDeque::new();
        let palm = |goal, slow| Prim::Palm {
            goal,
            slow,
            duration: None,
        };
        for (i, a) in actions.iter().enumerate() {
            match a {
                Action::Synthesize { .. } => {}
                Action::Move { to, duration } => q.push_back(Prim::Palm {
                    goal: PalmGoal::World(to.matrix()),
                    slow: false,
                    duration: *duration,
                }),
                Action::Translate { by, duration } => q.push_back(Prim::Palm {
                    goal: PalmGoal::Translate(*by),
                    slow: false,
                    duration: *duration,
                }),
                Action::Lift { height, duration } => q.push_back(Prim::Palm {
                    goal: PalmGoal::Translate([0.0, 0.0, *height]),
                    slow: false,
                    duration: *duration,
                }),
                Action::Rotate {
                    axis,
                    angle_deg,
                    about,
                    duration,
                } => {
                    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
                    if !(n > 1e-12) {
                        return Err(TaskError::new(i, "Rotate axis is zero"));
                    }
                    q.push_back(Prim::Palm {
                        goal: PalmGoal::Rotate {
                            axis: axis.map(|v| v / n),
                            angle: angle_deg.to_radians(),
                            about: *about,
                        },
                        slow: false,
                        duration: *duration,
                    })
                }
                Action::Wait { duration } => {
                    if !(*duration >= 0.0 && duration.is_finite()) {
                        return Err(TaskError::new(i, "Wait duration must be ≥ 0"));
                    }
                    q.push_back(Prim::Wait(*duration))
                }
                Action::Open | Action::Release => {
                    q.push_back(Prim::CarryEnd);
                    q.push_back(Prim::Joints(JointGoal::Open));
                    q.push_back(Prim::Wait(motion.settle));
                    q.push_back(Prim::Released);
                }
                Action::Approach { grasp, object } => {
                    let (g, o) = (gid(grasp, i)?, bid(object, i)?);
                    q.push_back(Prim::Joints(JointGoal::Open));
                    q.push_back(palm(
                        PalmGoal::AtGrasp {
                            grasp: g,
                            object: o,
                            up: f64::NAN,
                        },
                        false,
                    ));
                    let up = motion.clearance;
                    q.push_back(palm(
                        PalmGoal::AtGrasp {
                            grasp: g,
                            object: o,
                            up,
                        },
                        false,
                    ));
                    q.push_back(palm(
                        PalmGoal::AtGrasp {
                            grasp: g,
                            object: o,
                            up: 0.0,
                        },
                        true,
                    ));
                }
                Action::Close { grasp, object } => {
                    let (g, o) = (gid(grasp, i)?, bid(object, i)?);
                    q.push_back(Prim::Touch(o));
                    q.push_back(Prim::Joints(JointGoal::Grasp(g)));
                    q.push_back(Prim::Wait(motion.settle));
                    q.push_back(Prim::CarryStart(o));
                }
                Action::Place {
                    grasp,
                    object,
                    target,
                } => {
                    let (g, o) = (gid(grasp, i)?, bid(object, i)?);
                    let t = match target {
                        Some(p) => p.matrix(),
                        None => targets(o).ok_or_else(|| {
                            TaskError::new(i, format!("body {object:?} has no target"))
                        })?,
                    };
                    Self::place(&mut q, &motion, g, t, safe(i)?);
                }
                Action::PickPlace { grasp, objects } => {
                    let g = gid(grasp, i)?;
                    let s = safe(i)?;
                    let mut ids = Vec::new();
                    for o in objects {
                        if let Some(prefix) = o.strip_suffix('*') {
                            let before = ids.len();
                            for (b, n) in body_names.iter().enumerate() {
                                if n.starts_with(prefix)
                                    && targets(b).is_some()
                                    && body_id(n).is_some()
                                {
                                    ids.push(b);
                                }
                            }
                            if ids.len() == before {
                                return Err(TaskError::new(
                                    i,
                                    format!("no body with a target matches {o:?}"),
                                ));
                            }
                        } else {
                            ids.push(bid(o, i)?);
                        }
                    }
                    for o in ids {
                        let t = targets(o).ok_or_else(|| {
                            TaskError::new(i, format!("body {:?} has no target", body_names[o]))
                        })?;
                        q.push_back(Prim::Joints(JointGoal::Open));
                        q.push_back(palm(PalmGoal::UpTo(s), false));
                        q.push_back(palm(
                            PalmGoal::AtGrasp {
                                grasp: g,
                                object: o,
                                up: f64::NAN, // = to the safe height
                            },
                            false,
                        ));
                        q.push_back(palm(
                            PalmGoal::AtGrasp {
                                grasp: g,
                                object: o,
                                up: motion.clearance,
                            },
                            false,
                        ));
                        q.push_back(palm(
                            PalmGoal::AtGrasp {
                                grasp: g,
                                object: o,
                                up: 0.0,
                            },
                            true,
                        ));
                        q.push_back(Prim::Touch(o));
                        q.push_back(Prim::Joints(JointGoal::Grasp(g)));
                        q.push_back(Prim::Wait(motion.settle));
                        q.push_back(Prim::CarryStart(o));
                        q.push_back(palm(PalmGoal::UpTo(s), false));
                        Self::place(&mut q, &motion, g, t, s);
                    }
                }
            }
        }
        Ok(Controller {
            queue: q,
            active: None,
            motion,
            grasps,
            carrying: None,
            touch: None,
            carries: Vec::new(),
            last_release: None,
        })
    }

    fn place(q: &mut VecDeque<Prim>, m: &Motion, g: usize, t: Mat4, safe: f64) {
        let palm = |goal, slow| Prim::Palm {
            goal,
            slow,
            duration: None,
        };
        q.push_back(palm(PalmGoal::UpTo(safe), false));
        q.push_back(palm(
            PalmGoal::YawFor {
                grasp: g,
                target: t,
            },
            false,
        ));
        q.push_back(palm(
            PalmGoal::PlaceAt {
                grasp: g,
                target: t,
                up: f64::NAN,
            },
            false,
        ));
        q.push_back(palm(
            PalmGoal::PlaceAt {
                grasp: g,
                target: t,
                up: m.clearance,
            },
            false,
        ));
        q.push_back(palm(
            PalmGoal::PlaceAt {
                grasp: g,
                target: t,
                up: m.release_gap,
            },
            true,
        ));
        q.push_back(Prim::CarryEnd);
        q.push_back(Prim::Joints(JointGoal::Open));
        q.push_back(Prim::Wait(m.settle));
        q.push_back(palm(PalmGoal::UpTo(safe), false));
        q.push_back(Prim::Released);
    }

    /// Whether every action is done.
    pub fn done(&self) -> bool {
        self.queue.is_empty() && self.active.is_none()
    }

    /// The hand state for the end of the next step of length `dt` (the
    /// current state when idle). `time` is the simulated time now.
    pub fn next(&mut self, world: &World, hand: &SimHand, dt: f64, time: f64) -> HandState {
        let cur = hand.state.clone();
        while self.active.is_none() {
            let Some(p) = self.queue.pop_front() else {
                return cur;
            };
            self.start(p, world, hand, &cur, time);
        }
        let a = self.active.as_mut().expect("set above");
        a.t += dt;
        let u = if a.duration > 0.0 {
            a.t / a.duration
        } else {
            1.0
        };
        let s = smooth(u);
        let mut st = HandState {
            palm: match a.pivot {
                Some((c, axis, angle)) => turned(c, &rot_axis(axis, angle * s), &a.from.palm),
                None => interp_palm(&a.from.palm, &a.to.palm, s),
            },
            joints: a
                .from
                .joints
                .iter()
                .zip(&a.to.joints)
                .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p + (q - p) * s).collect())
                .collect(),
        };
        if u >= 1.0 - 1e-12 {
            if a.pivot.is_none() {
                st = a.to.clone();
            }
            self.active = None;
        }
        st
    }

    fn start(&mut self, p: Prim, world: &World, hand: &SimHand, cur: &HandState, time: f64) {
        let m = self.motion;
        let mut to = cur.clone();
        let mut pivot = None;
        let duration = match p {
            Prim::Wait(d) => d,
            Prim::Joints(g) => {
                to.joints = match g {
                    JointGoal::Open => self
                        .grasps
                        .first()
                        .map(|g| g.open.clone())
                        .unwrap_or_else(|| hand.hand.rest_state(cur.palm).joints),
                    JointGoal::Grasp(g) => self.grasps[g].squeezed.clone(),
                };
                let moved = to
                    .joints
                    .iter()
                    .flatten()
                    .zip(cur.joints.iter().flatten())
                    .any(|(a, b)| (a - b).abs() > 1e-9);
                if moved {
                    m.close_time
                } else {
                    0.0
                }
            }
            Prim::Touch(o) => {
                self.touch = Some(o);
                return;
            }
            Prim::CarryStart(o) => {
                self.touch = None;
                match &mut self.carrying {
                    // Measured since the first contact: keep going.
                    Some(c) if c.object == o => c.closed = Some(time),
                    // No contact seen while closing: measure from now.
                    _ => {
                        self.carrying = Some(CarryState::new(o, time, hand.relative(world, o)));
                        if let Some(c) = &mut self.carrying {
                            c.closed = Some(time);
                        }
                    }
                }
                return;
            }
            Prim::Released => {
                let poses = (0..world.bodies.len()).map(|i| world.pose(i)).collect();
                self.last_release = Some((time, poses));
                return;
            }
            Prim::CarryEnd => {
                if let Some(c) = self.carrying.take() {
                    let g = world.settings().gravity;
                    let gn = crate::geom::norm(g);
                    self.carries.push(Carry {
                        object: world.bodies[c.object].name.clone(),
                        from_s: c.from,
                        closed_s: c.closed,
                        to_s: time,
                        max_slip: c.max_slip,
                        max_slip_deg: c.max_deg,
                        grip: c
                            .grip
                            .iter()
                            .map(|(k, v)| (k.clone(), v / c.samples.max(1) as f64))
                            .collect(),
                        weight: world.mass(c.object) * gn,
                        contacts_mean: c.links_sum as f64 / c.samples.max(1) as f64,
                        contacts_min: c.links_min.unwrap_or(0),
                    });
                }
                return;
            }
            Prim::Palm {
                goal,
                slow,
                duration,
            } => {
                let p0 = cur.palm;
                // Placing aims the replayed grasp transform (the planned palm
                // pose in the object frame, the thesis's way) at the target;
                // with `motion.place_feedback` it aims the body's measured
                // pose in the hand instead (ground truth a robot lacks).
                let held = |g: usize| match (&self.carrying, m.place_feedback) {
                    (Some(c), true) => inverse(&hand.relative(world, c.object)),
                    _ => *self.grasps[g].grasp.palm,
                };
                let grasp_of = |g: usize, obj: &Mat4, up: f64, placing: bool| {
                    let rel = if placing {
                        held(g)
                    } else {
                        *self.grasps[g].grasp.palm
                    };
                    let p = mul(obj, &rel);
                    // An automatically planned grasp was approached along the
                    // inward normal of its surface sample: the hand backs off
                    // from it along that normal (its pre-grasp), not straight
                    // up — a palm tilted from the vertical, lowered straight
                    // down with its fingers open, swings them sideways over
                    // the object (measured: lowered straight down from the
                    // clearance height, the Three Finger hand's open fingertip
                    // knocked the example batch's sphere 0.44 cm and 8° aside,
                    // and the grasp, following the object, then closed a
                    // finger 0.59 cm into the pedestal; backed off along the
                    // normal, 0.19 cm).
                    let away = (!placing)
                        .then(|| self.grasps[g].grasp.approach.as_ref())
                        .flatten()
                        .map(|a| {
                            let w = [0, 1, 2]
                                .map(|i| (0..3).map(|k| obj[i][k] * a.normal[k]).sum::<f64>());
                            crate::geom::normalize(w)
                        });
                    if up.is_nan() {
                        // Over the pose at the safe height (or the current one when higher).
                        let mut r = match away {
                            Some(d) => along(&p, d, m.clearance),
                            None => p,
                        };
                        r[2][3] = m.safe_z.unwrap_or(f64::NEG_INFINITY).max(p0[2][3]);
                        r
                    } else {
                        match away {
                            Some(d) => along(&p, d, up),
                            None => world_z(&p, up),
                        }
                    }
                };
                let p1 = match goal {
                    PalmGoal::World(x) => x,
                    PalmGoal::Translate(d) => {
                        let mut r = p0;
                        for k in 0..3 {
                            r[k][3] += d[k];
                        }
                        r
                    }
                    PalmGoal::UpTo(z) => {
                        let mut r = p0;
                        r[2][3] = z.max(p0[2][3]);
                        r
                    }
                    PalmGoal::Rotate { axis, angle, about } => {
                        let c = about.unwrap_or(origin(&p0));
                        pivot = Some((c, axis, angle));
                        turned(c, &rot_axis(axis, angle), &p0)
                    }
                    PalmGoal::AtGrasp { grasp, object, up } => {
                        grasp_of(grasp, &world.pose(object), up, false)
                    }
                    PalmGoal::PlaceAt { grasp, target, up } => grasp_of(grasp, &target, up, true),
                    PalmGoal::YawFor { grasp, target } => {
                        let rel = held(grasp);
                        let want = mul(&target, &rel);
                        let obj = mul(&p0, &inverse(&rel));
                        let c = origin(&obj);
                        // Δ = R_want · R_p0ᵀ, taken as a turn about world z.
                        let mut d = [[0.0; 4]; 4];
                        for i in 0..3 {
                            for j in 0..3 {
                                d[i][j] = (0..3).map(|k| want[i][k] * p0[j][k]).sum();
                            }
                        }
                        let yaw = d[1][0].atan2(d[0][0]);
                        pivot = Some((c, [0.0, 0.0, 1.0], yaw));
                        turned(c, &crate::model::kinematics::rot_z(yaw), &p0)
                    }
                };
                to.palm = p1;
                let dist = origin_distance(&p0, &p1);
                let rel = mul(&inverse(&p0), &p1);
                let ang = match pivot {
                    Some((_, _, t)) => t.abs(),
                    None => angle_of(&rel),
                };
                duration.unwrap_or_else(|| {
                    let v = if slow { m.slow_speed } else { m.speed };
                    (dist / v)
                        .max(ang.to_degrees() / m.turn_speed_deg)
                        .max((6.0 * dist / m.max_accel).sqrt())
                })
            }
        };
        self.active = Some(Active {
            from: cur.clone(),
            to,
            pivot,
            duration: duration.max(0.0),
            t: 0.0,
        });
    }

    /// Records slip and grip of the carried body after a step; while the
    /// fingers close on a body, starts its carry at the first contact.
    pub fn observe(&mut self, world: &World, hand: &SimHand) {
        if let (Some(o), None) = (self.touch, &self.carrying) {
            if hand.grip(world, o).iter().any(|(_, f)| *f > 0.0) {
                self.carrying = Some(CarryState::new(o, world.time, hand.relative(world, o)));
                self.touch = None;
            }
        }
        if let Some(c) = &mut self.carrying {
            let rel = hand.relative(world, c.object);
            let d = mul(&inverse(&c.rel0), &rel);
            let slip = origin_distance(&d, &crate::model::kinematics::IDENTITY);
            c.max_slip = c.max_slip.max(slip);
            c.max_deg = c.max_deg.max(angle_of(&d).to_degrees());
            let grip = hand.grip(world, c.object);
            let touching = grip.len();
            for (n, f) in grip {
                *c.grip.entry(n).or_insert(0.0) += f;
            }
            c.samples += 1;
            c.links_sum += touching as u64;
            if c.closed.is_some() {
                c.links_min = Some(c.links_min.map_or(touching, |m| m.min(touching)));
            }
        }
    }
}
