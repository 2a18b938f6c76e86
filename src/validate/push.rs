//! One direction of the test: a world with the free object and the hand at
//! the pre-grasp, the fingers closed (smoothstep) onto the squeezed grasp —
//! past it for the actuated drive — held, then the object pushed; the largest
//! motion relative to the palm.

use super::outcome::{DirectionTest, Snapshot};
use super::{Drive, Refusal, Validator};
use crate::model::hand::HandState;
use crate::model::kinematics::{inverse, mul, rotation_angle, JointKind, IDENTITY};
use crate::physics::hand::{Servo, SimHand};
use crate::physics::{BodyKind, Material, World, WorldSettings};

impl Validator<'_> {
    /// The object's largest vertex distance from its origin.
    pub(super) fn radius(&self) -> f64 {
        self.object
            .vertices
            .iter()
            .map(|v| crate::geom::norm(*v))
            .fold(0.0, f64::max)
    }

    /// A fresh world for one simulation: gravity off, the protocol's step
    /// and solver iterations, bounds 20 × the object's size (the watchdog).
    pub(super) fn world(&self) -> World {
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

    /// The joint targets the fingers close to: the grasp `q` pushed the
    /// protocol's squeeze further along each finger's closing direction
    /// (`q − open`), and for the actuated drive past that.
    pub(super) fn closing_targets(&self, open: &[Vec<f64>], q: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let p = &self.protocol;
        let unit = p.length_unit;
        let mut closed = crate::model::squeeze::squeezed(self.hand, open, q, p.squeeze * unit);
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
        closed
    }

    /// The actuated drive's servos per finger and row (scene units).
    pub fn servos(&self) -> Vec<Vec<Servo>> {
        self.protocol.actuators().servos(self.hand)
    }

    pub(super) fn material(&self) -> Material {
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
    pub(super) fn add_object(&self, w: &mut World) -> Result<usize, Refusal> {
        w.add_trimesh(
            "object",
            self.object,
            &IDENTITY,
            BodyKind::Dynamic,
            self.material(),
        )
        .map_err(Refusal::Object)
    }

    /// One direction: close, settle, push; the largest relative motion.
    pub(super) fn push(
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
                t.stopped = Some(e.to_string());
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
            let s = crate::geom::smoothstep(u);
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
                t.rotation_deg = t.rotation_deg.max(rotation_angle(&d).to_degrees());
            }
        }
        t.success = t.translation < p.max_translation && t.rotation_deg < p.max_rotation_deg;
        t
    }
}
