//! One direction of the test: a world with the free object and the hand at
//! the pre-grasp, the fingers closed (smoothstep) onto the squeezed grasp —
//! past it for the actuated drive — held, then the object pushed; the largest
//! motion relative to the palm.

use super::outcome::{DirectionTest, Snapshot};
use super::{Drive, RecycleFrom, Refusal, Validator};
use crate::model::hand::HandState;
use crate::model::kinematics::{inverse, mul, rotation_angle, JointKind, Mat4, IDENTITY};
use crate::physics::hand::{Servo, SimHand};
use crate::physics::proxy::Proxy;
use crate::physics::{BodyKind, BodyShapes, Material, World, WorldSettings};

impl Validator<'_> {
    /// The object's largest vertex distance from its origin.
    pub(super) fn radius(&self) -> f64 {
        self.object
            .vertices
            .iter()
            .map(|v| crate::geom::norm(*v))
            .fold(0.0, f64::max)
    }

    /// Physics steps per protocol step: `actuated_substeps` for the
    /// actuated drive, 1 for the kinematic drive.
    pub(super) fn substeps(&self) -> usize {
        match self.drive {
            Drive::Actuated => self.protocol.actuated_substeps.max(1),
            _ => 1,
        }
    }

    /// A fresh world for one simulation: gravity off, the protocol's step
    /// (divided by [`substeps`](Self::substeps)) and solver iterations,
    /// bounds 20 × the object's size (the watchdog).
    pub(super) fn world(&self) -> World {
        let p = &self.protocol;
        let r = self.radius();
        let reach = 20.0 * (r + 0.5 * p.unit());
        World::new(WorldSettings {
            gravity: [0.0; 3],
            dt: p.dt / self.substeps() as f64,
            solver_iterations: p.solver_iterations,
            bounds: ([-reach; 3], [reach; 3]),
            max_speed: 100.0 * p.unit(),
            contact_recycling: false,
            warmstart: 1.0,
            length_unit: p.unit(),
        })
    }

    /// The joint targets the fingers close to: the grasp `q` pushed the
    /// protocol's squeeze further along each finger's closing direction
    /// (`q − open`), and for the actuated drive past that.
    pub fn closing_targets(&self, open: &[Vec<f64>], q: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let p = &self.protocol;
        let unit = p.unit();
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
        let u = self.protocol.unit();
        Material {
            density: self.protocol.density / (u * u * u),
            friction: self.protocol.mu,
            restitution: 0.0,
            angular_damping: 0.0,
            mass: None,
        }
    }

    /// The object in the world: its physics proxy ([`Validator::proxy`];
    /// the triangle mesh itself when exact), with its convex hull's mass
    /// properties either way (shapes built once per validator).
    pub(super) fn add_object(&self, w: &mut World) -> Result<usize, Refusal> {
        let s = self
            .shapes
            .proxy
            .get_or_init(|| BodyShapes::of_mesh(self.object, &self.proxy, self.material()));
        self.add_built(w, s)
    }

    /// The object as its own triangle mesh (the start's penetration check
    /// measures against the true surface).
    pub(super) fn add_exact_object(&self, w: &mut World) -> Result<usize, Refusal> {
        let s = self.shapes.exact.get_or_init(|| {
            let exact = Proxy::exact(self.object, 0.0, "");
            BodyShapes::of_mesh(self.object, &exact, self.material())
        });
        self.add_built(w, s)
    }

    fn add_built(
        &self,
        w: &mut World,
        s: &Result<BodyShapes, crate::physics::PhysicsError>,
    ) -> Result<usize, Refusal> {
        match s {
            Ok(s) => Ok(w.add_shapes("object", s, &IDENTITY, BodyKind::Dynamic, self.material())),
            Err(e) => Err(Refusal::Object(e.clone())),
        }
    }

    /// The hand at `start` in `w`, in the validator's drive (the refusal's
    /// message when it cannot be built).
    fn add_hand(&self, w: &mut World, start: HandState) -> Result<SimHand, String> {
        let p = &self.protocol;
        let built = match self.drive {
            Drive::Kinematic => SimHand::add(w, self.hand.clone(), start, "hand", self.material()),
            Drive::Actuated => {
                // Hand–object contacts are dynamic–dynamic here: give them
                // the softness rapier gives contacts with a non-dynamic body
                // (the kinematic drive's), so the drives differ only in how
                // the joints move (measured: at rapier's 30 Hz the pads of a
                // parallel gripper sink into the object and slip).
                w.set_contact_softness(60.0, 10.0);
                // Rows without pieces: a 5 mm ball of the material.
                let u = p.unit();
                let r = 0.005 * u;
                let m = self.material().density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
                SimHand::add_actuated(
                    w,
                    self.hand.clone(),
                    start,
                    "hand",
                    self.material(),
                    &self.servos(),
                    m,
                    r,
                    None,
                )
            }
        };
        built.map_err(|e| e.to_string())
    }

    /// Closes the hand and lets it settle: the world every direction's push
    /// starts from (a refused start or a watchdog during the closing is
    /// every direction's outcome: `Err` holds it, direction unset).
    pub(super) fn close(
        &self,
        palm: &crate::model::kinematics::Mat4,
        pre: &[Vec<f64>],
        closed: &[Vec<f64>],
    ) -> Result<Closed, Box<DirectionTest>> {
        let mut t = DirectionTest::begin([0.0; 3]);
        let mut w = self.world();
        let obj = match self.add_object(&mut w) {
            Ok(o) => o,
            Err(e) => {
                t.stopped = Some(e.to_string());
                return Err(Box::new(t));
            }
        };
        let start = HandState {
            palm: *palm,
            joints: pre.to_vec(),
        };
        let mut sh = match self.add_hand(&mut w, start) {
            Ok(h) => h,
            Err(e) => {
                t.stopped = Some(e);
                return Err(Box::new(t));
            }
        };
        let mut w = w;
        let mut kept = Kept::default();
        if self.states_every > 0 {
            kept.states
                .push((0, crate::physics::states::observe(&w, Some(&sh), &[obj])));
        }
        let n = self.phase_steps();
        let path = Path {
            palm,
            pre,
            closed,
            object: obj,
        };
        // Contact recycling from the protocol's phase on (the pushes turn
        // it on in their forks when it starts there).
        let recycle_at = match self.protocol.recycle_from {
            RecycleFrom::Closing => Some(0),
            RecycleFrom::Settle => Some(n.close),
            RecycleFrom::Pushes => None,
        };
        for k in 0..n.close + n.settle {
            if Some(k) == recycle_at {
                w.set_contact_recycling(self.protocol.recycle_distance * self.protocol.unit());
            }
            if let Err(e) = self.step(&mut w, &mut sh, &path, k, &mut kept) {
                let mut t = stopped(t, e);
                kept.into_test(&mut t);
                return Err(Box::new(t));
            }
        }
        Ok(Closed { w, sh, obj, kept })
    }

    /// Steps from the start of a test to the end of closing and to the
    /// start of the push (closing, then settling; the states files' `events`).
    pub fn phase_starts(&self) -> (u64, u64) {
        let n = self.phase_steps();
        (n.close as u64, (n.close + n.settle) as u64)
    }

    /// Steps per phase.
    fn phase_steps(&self) -> PhaseSteps {
        let p = &self.protocol;
        PhaseSteps {
            close: p.steps(p.close_time).max(1),
            settle: p.steps(p.settle),
            push: p.steps(p.duration),
        }
    }

    /// What the hand is commanded for the end of step `k` of a test: the
    /// joints along the smoothstep closing (as the task scenes close), held
    /// at the closed targets once there.
    fn command(&self, path: &Path, k: usize) -> HandState {
        let n = self.phase_steps();
        let u = ((k + 1) as f64 / n.close as f64).min(1.0);
        let s = crate::geom::smoothstep(u);
        let joints = path
            .pre
            .iter()
            .zip(path.closed)
            .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect())
            .collect();
        HandState {
            palm: *path.palm,
            joints,
        }
    }

    /// Step `k` of a test: the joints driven along the smoothstep closing
    /// (held at the closed targets once there), one physics step, and the
    /// snapshot due at this step.
    fn step(
        &self,
        w: &mut World,
        sh: &mut SimHand,
        path: &Path,
        k: usize,
        kept: &mut Kept,
    ) -> Result<(), crate::physics::Watchdog> {
        let object = path.object;
        let n = self.phase_steps();
        sh.drive(w, self.command(path, k));
        for _ in 0..self.substeps() {
            w.step()?;
        }
        let total = n.close + n.settle + n.push;
        let nf = self.frames_per_test;
        if nf > 0 && (0..nf).any(|j| (j + 1) * total / nf == k + 1) {
            kept.frames.push(Snapshot {
                time: w.time,
                joints: sh.joint_values(w),
                object: w.pose(object),
            });
        }
        let every = self.states_every;
        if every > 0 && (k + 1).is_multiple_of(every) {
            let o = crate::physics::states::observe(w, Some(sh), &[object]);
            kept.states.push(((k + 1) as u64, o));
        }
        Ok(())
    }

    /// One direction, from a fork of the closed world: push; the largest
    /// motion relative to the palm (until the verdict is certain, when the
    /// protocol decides early).
    pub(super) fn push(
        &self,
        c: &Closed,
        palm: &crate::model::kinematics::Mat4,
        pre: &[Vec<f64>],
        closed: &[Vec<f64>],
        dir: [f64; 3],
    ) -> DirectionTest {
        let p = &self.protocol;
        let t = DirectionTest::begin(dir);
        let mut kept = c.kept.clone();
        let mut w = c.w.fork();
        let mut sh = c.sh.clone();
        let obj = c.obj;
        let n = self.phase_steps();
        let a = p.acceleration * p.unit();
        w.set_gravity(dir.map(|v| v * a));
        w.set_contact_recycling(p.recycle_distance * p.unit());
        let mut track = Track::new(self, t, sh.relative(&w, obj));
        let begin = n.close + n.settle;
        let path = Path {
            palm,
            pre,
            closed,
            object: obj,
        };
        // Pictures and states files show every test to its end.
        let decide = p.decide_early && self.frames_per_test == 0 && self.states_every == 0;
        for k in begin..begin + n.push {
            if let Err(e) = self.step(&mut w, &mut sh, &path, k, &mut kept) {
                let mut t = track.stopped(e);
                kept.into_test(&mut t);
                return t;
            }
            if track.observe(self, sh.relative(&w, obj), k + 1 - begin, decide) {
                return track.t;
            }
        }
        let mut t = track.finish(self);
        kept.into_test(&mut t);
        t
    }
}

/// Test `t` stopped by the watchdog (in the closing or a push): every
/// limit counts as exceeded.
fn stopped(mut t: DirectionTest, e: crate::physics::Watchdog) -> DirectionTest {
    t.stopped = Some(e.to_string());
    t.translation = f64::INFINITY;
    t.rotation_deg = 180.0;
    t
}

/// One direction's push as it goes: the object's pose relative to the palm
/// when the push began, the poses since (for the rest decision), the
/// largest motion so far.
struct Track {
    s0: Mat4,
    history: Vec<Mat4>,
    /// The direction's outcome so far.
    t: DirectionTest,
}

impl Track {
    fn new(v: &Validator, t: DirectionTest, s0: Mat4) -> Self {
        let mut history = Vec::with_capacity(v.phase_steps().push + 1);
        history.push(s0);
        Track { s0, history, t }
    }

    /// The outcome of a push the watchdog stopped.
    fn stopped(self, e: crate::physics::Watchdog) -> DirectionTest {
        stopped(self.t, e)
    }

    /// The object at `rel` (relative to the palm) `done` steps into the
    /// push; with `decide`, whether the verdict is known now
    /// (`decide_early`: failed past a limit, or at rest with `rest_window`).
    fn observe(&mut self, v: &Validator, rel: Mat4, done: usize, decide: bool) -> bool {
        let p = &v.protocol;
        let t = &mut self.t;
        let (dt, dr) = motion(&self.s0, &rel, p.unit());
        t.translation = t.translation.max(dt);
        t.rotation_deg = t.rotation_deg.max(dr);
        if !decide {
            return false;
        }
        if t.translation >= p.max_translation || t.rotation_deg >= p.max_rotation_deg {
            t.decided_at = Some(done as f64 * p.dt);
            return true;
        }
        // At rest, from `rest_after` into the push on: far inside both
        // limits, and the drift over the last window, extrapolated over
        // what is left of the push with a margin, stays that far inside
        // (measured: a point pinch turning slowly at 11.6° of 15° was
        // called held, then tipped over; rook grasps at rest 0.1–0.22 s
        // into the push broke free at 0.11–0.38 s — of 112 failures on
        // one set, the latest began 0.73 s in).
        self.history.push(rel);
        let n = v.phase_steps();
        let window = p.steps(p.rest_window);
        let after = p.steps(p.rest_after);
        if done >= window && window > 0 && done >= after {
            let (wt, wr) = motion(&self.history[done - window], &rel, p.unit());
            let left = (n.push - done) as f64 / window as f64;
            let m = p.rest_margin * left;
            let (lt, lr) = (
                p.rest_fraction * p.max_translation,
                p.rest_fraction * p.max_rotation_deg,
            );
            if t.translation <= lt
                && t.rotation_deg <= lr
                && t.translation + m * wt < lt
                && t.rotation_deg + m * wr < lr
            {
                t.decided_at = Some(done as f64 * p.dt);
                t.success = true;
                return true;
            }
        }
        false
    }

    /// The outcome of a push run to its end.
    fn finish(self, v: &Validator) -> DirectionTest {
        let p = &v.protocol;
        let mut t = self.t;
        t.success = t.translation < p.max_translation && t.rotation_deg < p.max_rotation_deg;
        t
    }
}

/// Translation (m) and rotation (degrees) of pose `b` relative to pose `a`
/// (scene units converted with `unit`).
fn motion(a: &Mat4, b: &Mat4, unit: f64) -> (f64, f64) {
    let d = mul(&inverse(a), b);
    let dp = [0, 1, 2].map(|i| b[i][3] - a[i][3]);
    (
        crate::geom::norm(dp) / unit,
        rotation_angle(&d).to_degrees(),
    )
}

/// The joint path of a test: from `pre` to `closed` with the palm at
/// `palm`; `object` is the object's body id.
#[derive(Clone, Copy)]
struct Path<'a> {
    palm: &'a crate::model::kinematics::Mat4,
    pre: &'a [Vec<f64>],
    closed: &'a [Vec<f64>],
    object: usize,
}

/// Steps per phase of a test.
struct PhaseSteps {
    close: usize,
    settle: usize,
    push: usize,
}

/// The world after closing and settling, which each direction forks.
pub(super) struct Closed {
    /// The world.
    pub w: World,
    /// The hand.
    pub sh: SimHand,
    /// The object's body id.
    pub obj: usize,
    /// Snapshots and states taken while closing.
    pub kept: Kept,
}

/// What a test keeps beside its verdict: snapshots for pictures
/// ([`Validator::frames_per_test`]) and states for files
/// ([`Validator::states_every`]).
#[derive(Debug, Clone, Default)]
pub(super) struct Kept {
    pub frames: Vec<Snapshot>,
    pub states: Vec<(u64, crate::physics::states::Observation)>,
}

impl Kept {
    /// Moves what was kept into the direction's outcome.
    fn into_test(self, t: &mut DirectionTest) {
        t.frames = self.frames;
        t.states = self.states;
    }
}
