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
//! began; a grasp succeeds when every direction does. The hand closes once
//! and each direction pushes from its own copy of the closed world, so
//! directions do not influence each other. Lengths and accelerations are given in metres and
//! m/s² and converted with `length_unit` (scene length units per metre: 1 for
//! metre-scale robot hands, 100 for the centimetre-scale thesis hands); the
//! thresholds are this project's (DexGraspNet's published threshold is not
//! restated here).
//!
//! Drives ([`Drive`]): `kinematic` (the thesis's: joints follow their
//! targets exactly, an infinitely strong hand) and `actuated` (thesis §8.2's
//! dynamic hand: the palm fixed, each finger a rapier multibody whose
//! joints are position servos — stiffness `effort / saturation_angle`
//! (revolute) or `effort / saturation_length` (prismatic), damping
//! `servo_damping_time` × stiffness — limited to each joint's rated effort
//! (URDF `effort`, MJCF actuator `forcerange`, a hand file's `effort`, else
//! `default_effort`) × `effort_scale`). Each finger is commanded past the
//! squeezed grasp along its closing direction (grasp − pre-grasp), its
//! most-moving joint by `overshoot_angle` (`overshoot_length`), the others in
//! proportion ("close until blocked"), so a finger the object stops presses
//! with its full effort. By default ([`DriveChoice::Auto`]) a hand gets the
//! drive its file describes ([`Drive::of_hand`]): actuated for robots whose
//! file rates or servos their joints (URDF, MJCF), kinematic for the
//! thesis's hand files. Measured on 13 hands (BENCHMARKS.md, 2026-12-22):
//! rigid kinematic fingers let grasps roll out that servos, which follow the
//! object, hold — in MuJoCo too.
//!
//! Frames: the object at the origin of the world (object frame); the palm at
//! `palm_in_object`.
//!
//! Files by concern: [`protocol`] (the settings), [`input`] (grasps in,
//! joint vectors, refusals), `push` (closing once, one direction's push),
//! [`outcome`] (results and their summary), [`select`] (physics in the loop
//! for the planner); this file holds the [`Validator`], the per-grasp
//! sequence and the noisy-pose repetitions.

pub mod input;
pub mod outcome;
pub mod protocol;
mod push;
pub mod select;

pub use crate::physics::hand::{Drive, DriveChoice};
pub use input::{joint_vectors, parse_grasps, read_grasps, Refusal};
pub use outcome::{
    auc, DirectionTest, GraspOutcome, NoiseTrials, PhaseTimes, Snapshot, Summary, DIRECTIONS,
};
pub use protocol::{Protocol, RecycleFrom};

use crate::collision::search::finger_contacts;
use crate::collision::{ConvexBody, Target};
use crate::geom::pose_of;
use crate::mechanics::{ConeSpec, TorqueScale};
use crate::model::hand::{Hand, HandState};
use crate::model::kinematics::{Mat4, IDENTITY};
use crate::model::TriMesh;
use crate::physics::hand::SimHand;
pub use crate::physics::proxy::{Proxy, ProxyKind};
use crate::synthesis::{quality_of, Grasp, GraspContact, Source};

/// What is validated against, and how. Built with [`Validator::new`] and
/// the setters (defaults: [`Protocol::default`], the hand's contact model
/// for ε, the kinematic drive, no snapshots).
#[derive(Debug, Clone)]
pub struct Validator<'a> {
    /// The hand.
    pub hand: &'a Hand,
    /// The object (object frame, at the world origin).
    pub object: &'a TriMesh,
    /// The protocol.
    pub protocol: Protocol,
    /// Cone linearisation for ε.
    pub spec: ConeSpec,
    /// Whether the object is convex ([`TriMesh::is_convex`]; reported, the
    /// simulation uses the mesh itself either way).
    pub convex: bool,
    /// How the hand is driven (default: the hand's own, [`Drive::of_hand`]).
    pub drive: Drive,
    /// Snapshots kept per direction, evenly over the test (0: none).
    pub frames_per_test: usize,
    /// Steps between the states kept per direction (0: none). Keeping
    /// states runs every direction to the end of its push (no early verdict).
    pub states_every: usize,
    /// What stands in for the object's surface in the simulation (from the
    /// protocol's `exact_geometry`, `proxy_tolerance` and
    /// `proxy_squeeze_fraction`; set with it).
    pub proxy: Proxy,
    /// The object's colliders, built on first use and shared by every world.
    shapes: ObjectShapes,
}

/// The object's colliders as simulated and as the exact mesh.
/// A grasp ready to close ([`Validator::prepare`]): the palm (object
/// frame), the pre-grasp joints and the closing targets.
struct Prepared {
    palm: Mat4,
    pre: Vec<Vec<f64>>,
    closed: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Default)]
struct ObjectShapes {
    proxy: std::sync::OnceLock<Result<crate::physics::BodyShapes, crate::physics::PhysicsError>>,
    exact: std::sync::OnceLock<Result<crate::physics::BodyShapes, crate::physics::PhysicsError>>,
}

impl<'a> Validator<'a> {
    /// A validator for `hand` on `object` with the defaults (see [`Validator`]).
    pub fn new(hand: &'a Hand, object: &'a TriMesh) -> Self {
        let protocol = Protocol::default().for_hand_unit(hand.length_unit);
        Validator {
            hand,
            object,
            proxy: proxy_for(object, &protocol),
            protocol,
            spec: hand.cone_spec(),
            convex: object.is_convex(),
            drive: Drive::of_hand(hand),
            frames_per_test: 0,
            states_every: 0,
            shapes: ObjectShapes::default(),
        }
    }

    /// The protocol (the proxy is rebuilt when its geometry settings change);
    /// a `length_unit` left out is the hand's ([`Hand::length_unit`]).
    pub fn protocol(mut self, p: Protocol) -> Self {
        let p = p.for_hand_unit(self.hand.length_unit);
        let size = crate::physics::proxy::size_of(self.object);
        if (p.exact_geometry, p.proxy_bound(size), p.proxy_min_triangles)
            != (
                self.protocol.exact_geometry,
                self.protocol.proxy_bound(size),
                self.protocol.proxy_min_triangles,
            )
        {
            self.proxy = proxy_for(self.object, &p);
        }
        self.shapes = ObjectShapes::default();
        self.protocol = p;
        self
    }

    /// The cone linearisation for ε.
    pub fn spec(mut self, s: ConeSpec) -> Self {
        self.spec = s;
        self
    }

    /// The drive.
    pub fn drive(mut self, d: Drive) -> Self {
        self.drive = d;
        self
    }

    /// Snapshots kept per direction (for pictures).
    pub fn frames_per_test(mut self, n: usize) -> Self {
        self.frames_per_test = n;
        self
    }

    /// States kept per direction every `n` steps (0: none; for files).
    pub fn states_every(mut self, n: usize) -> Self {
        self.states_every = n;
        self
    }
}

impl Validator<'_> {
    /// Validates grasp `index`: a refused grasp (see [`Refusal`]) gets its
    /// `error` and no tests; the others the six directions.
    pub fn validate(&self, index: usize, g: &Grasp) -> GraspOutcome {
        let mut out = GraspOutcome::begin(index, g.epsilon);
        let stop = self.protocol.stop_at_failure == Some(true);
        if let Err(e) = self.run_tests(g, &mut out, stop) {
            out.error = Some(e.to_string());
            return out;
        }
        let n = self.protocol.noise_trials;
        if n > 0 {
            let held = (0..n)
                .filter(|&t| {
                    let mut moved = g.clone();
                    moved.palm = crate::synthesis::PalmPose::new(self.perturbed(index, t, &g.palm));
                    // The nominal outcome's ε is kept (not recomputed).
                    let mut o = out.clone();
                    o.tests.clear();
                    // Only whether it held counts: a repetition stops at
                    // its first failed direction.
                    self.run_tests(&moved, &mut o, true).is_ok() && o.success
                })
                .count();
            out.noise = Some(NoiseTrials {
                trials: n,
                held,
                fraction: held as f64 / n as f64,
            });
        }
        out
    }

    /// The palm pose (object frame) of noisy repetition `trial` of grasp
    /// `index`: the object turned by `noise_rotation_deg` about a random unit
    /// axis through its bounding-box centre and moved by `noise_translation`
    /// along a random unit direction, seen from the object (the palm moves by
    /// the inverse). Directions are uniform on the sphere (normalised normal
    /// samples) from a SplitMix64 seeded by the seed, the index and the trial.
    fn perturbed(&self, index: usize, trial: usize, palm: &Mat4) -> Mat4 {
        use crate::model::kinematics::{inverse, mul, rot_axis, translation};
        let p = &self.protocol;
        let seed = p.noise_seed
            ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (trial as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut rng = crate::util::SplitMix64::new(seed);
        let mut unit = || loop {
            let v = [rng.normal(), rng.normal(), rng.normal()];
            let n = crate::geom::norm(v);
            if n > 1e-9 {
                return v.map(|x| x / n);
            }
        };
        let (axis, dir) = (unit(), unit());
        let (lo, hi) = self.object.bbox();
        let c = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        let d = p.noise_translation * p.unit();
        let turn = mul(
            &translation(c[0], c[1], c[2]),
            &mul(
                &rot_axis(axis, p.noise_rotation_deg.to_radians()),
                &translation(-c[0], -c[1], -c[2]),
            ),
        );
        let object = mul(&translation(dir[0] * d, dir[1] * d, dir[2] * d), &turn);
        mul(&inverse(&object), palm)
    }

    /// The per-grasp sequence: joints → penetration at the grasp → ε →
    /// closing targets → the six pushes.
    /// A grasp's input read and its start checked (joints, palm, the
    /// penetration at the grasp, ε when the input has none; `out.time.setup`):
    /// what its closing needs.
    fn prepare(&self, g: &Grasp, out: &mut GraspOutcome) -> Result<Prepared, Refusal> {
        let q = joint_vectors(self.hand, &g.joints, "joints")?;
        let pre = match &g.pregrasp {
            None => self.hand.profile_starts(),
            Some(m) => joint_vectors(self.hand, m, "pregrasp")?,
        };
        let palm = *g.palm;
        if !palm.iter().flatten().all(|v| v.is_finite()) {
            return Err(Refusal::PalmNotFinite);
        }
        let t0 = std::time::Instant::now();
        self.penetrations(&palm, &q, out)?;
        if out.epsilon.is_none() {
            out.epsilon = self.epsilon(&palm, &q);
        }
        out.time.setup = t0.elapsed().as_secs_f64();
        let closed = self.closing_targets(&pre, &q);
        Ok(Prepared { palm, pre, closed })
    }

    /// `stop_at_failure`: the directions after a failed one are skipped.
    fn run_tests(
        &self,
        g: &Grasp,
        out: &mut GraspOutcome,
        stop_at_failure: bool,
    ) -> Result<(), Refusal> {
        let Prepared { palm, pre, closed } = self.prepare(g, out)?;
        let t0 = std::time::Instant::now();
        let c = self.close(&palm, &pre, &closed);
        out.time.close = t0.elapsed().as_secs_f64();
        match c {
            Ok(c) => {
                // The grip as the push begins (the same in every direction).
                out.contacts = c.sh.grip(&c.w, c.obj);
                let t0 = std::time::Instant::now();
                // Pictures and states files show every direction.
                let stop = stop_at_failure && self.frames_per_test == 0 && self.states_every == 0;
                for d in DIRECTIONS {
                    if stop && out.tests.iter().any(|t| !t.success) {
                        let mut t = DirectionTest::begin(d);
                        t.skipped = true;
                        out.tests.push(t);
                    } else {
                        out.tests.push(self.push(&c, &palm, &pre, &closed, d));
                    }
                }
                out.time.push = t0.elapsed().as_secs_f64();
            }
            Err(t) => out.fail_every_direction(&t),
        }
        out.success = out.tests.iter().all(|t| t.success);
        Ok(())
    }

    fn penetrations(
        &self,
        palm: &Mat4,
        q: &[Vec<f64>],
        out: &mut GraspOutcome,
    ) -> Result<(), Refusal> {
        let p = &self.protocol;
        let unit = p.unit();
        let mut w = self.world();
        let obj = self.add_exact_object(&mut w);
        let state = HandState {
            palm: *palm,
            joints: q.to_vec(),
        };
        let sh = SimHand::add(&mut w, self.hand.clone(), state, "hand", self.material())
            .map_err(Refusal::Hand)?;
        let obj = obj?;
        out.penetration_depth = sh
            .names
            .iter()
            .map(|&(_, id)| w.depth_between(id, obj))
            .fold(0.0, f64::max)
            / unit;
        out.self_penetration = sh.self_penetration(&w) / unit;
        if out.penetration_depth > p.max_start_penetration {
            return Err(Refusal::DeepStart {
                depth: out.penetration_depth,
                limit: p.max_start_penetration,
            });
        }
        Ok(())
    }

    /// ε from the contacts the links and the palm make within
    /// `contact_distance` at the grasp.
    fn epsilon(&self, palm: &Mat4, q: &[Vec<f64>]) -> Option<f64> {
        let p = &self.protocol;
        let d = p.contact_distance * p.unit();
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
}

/// The output's `object_proxy` entry: the proxy's kind, pieces, vertices,
/// and its deviation, bound and the object's size in metres (scene units
/// ÷ `length_unit`), with the reason the exact mesh is used when it is.
pub fn proxy_report(px: &Proxy, length_unit: f64) -> serde_json::Value {
    serde_json::json!({
        "kind": px.kind,
        "pieces": px.piece_count,
        "vertices": px.vertices,
        "deviation": px.deviation / length_unit,
        "bound": px.bound / length_unit,
        "size": px.size / length_unit,
        "reason": px.reason,
    })
}

/// The object's physics proxy under protocol `p`.
fn proxy_for(object: &TriMesh, p: &Protocol) -> Proxy {
    let bound = p.proxy_bound(crate::physics::proxy::size_of(object));
    if p.exact_geometry {
        Proxy::exact_within(object, bound, "exact geometry asked for")
    } else if object.triangles.len() < p.proxy_min_triangles {
        Proxy::exact_within(
            object,
            bound,
            &format!(
                "{} triangles, fewer than proxy_min_triangles ({}): the mesh is as cheap",
                object.triangles.len(),
                p.proxy_min_triangles
            ),
        )
    } else {
        Proxy::within(object, bound)
    }
}

/// Validates every grasp on `threads` threads (results in input order, the
/// same for any thread count: each grasp is its own simulations).
pub fn validate_all(v: &Validator, grasps: &[Grasp], threads: usize) -> Vec<GraspOutcome> {
    validate_all_with(v, grasps, threads, &|_, _| {})
}

/// [`validate_all`], calling `progress(done, total)` after each grasp (from
/// the worker threads; for a progress display).
pub fn validate_all_with(
    v: &Validator,
    grasps: &[Grasp],
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<GraspOutcome> {
    let done = std::sync::atomic::AtomicUsize::new(0);
    crate::util::par_map(grasps.len(), threads, |k| {
        let r = v.validate(k, &grasps[k]);
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(n, grasps.len());
        r
    })
}
