//! The two-stage grasp synthesis of thesis Ch. 5: stage 1 (Alg. 5.1) finds a
//! force-closure grasp with as few fingers as possible using the hyperplanes of
//! `T = conv(W ∪ O)` through the origin and support points; stage 2 (Alg. 5.2)
//! improves it with the facets of `W` nearest the origin. Fingers are searched
//! in the given order with the recursive CCD search (Alg. 4.3), each placed
//! finger joining the obstacle environment. Choices where the text is silent
//! are in `docs/synthesis.md`.
//!
//! Frames: the palm and the object are placed in the world; contacts are in
//! object coordinates with inward normals; torques about the object frame's
//! origin, scaled by the torque scale.

pub mod experiments;
pub mod grasp;
pub mod planner;
pub mod report;
pub mod result;
pub mod scene;
pub mod select;
pub mod wrenches;

pub use grasp::{ContactSource, Grasp, PalmPose};
pub use report::{FingerReport, GraspReport};
pub use result::{
    ClosingHit, FingerOutcome, GraspContact, GraspResult, PlanError, Source, StageReport,
};
pub use wrenches::{contacts_json, mechanics_contacts, quality_of, wrench_space};

use crate::collision::environment::PALM;
use crate::collision::search::{
    finger_bodies, recursive_ccd_search, Candidate, SearchOptions, SearchStats,
};
use crate::collision::{ConvexBody, Environment, Obstacle, Target};
use crate::geom::pose_of;
use crate::mechanics::{ConeSpec, Contact, TorqueScale, WrenchSet};
use crate::model::hand::{Hand, JointProfile};
use crate::model::kinematics::Mat4;
use crate::model::shape::LinkGeometry;
use crate::model::TriMesh;
use std::time::Instant;

/// Everything a synthesis run needs.
#[derive(Debug, Clone)]
pub struct PlanInput<'a> {
    /// The hand model.
    pub hand: &'a Hand,
    /// The object mesh (object frame).
    pub object: &'a TriMesh,
    /// Object pose in the world.
    pub object_pose: Mat4,
    /// Palm pose in the world.
    pub palm: Mat4,
    /// Finger search order (finger indices).
    pub order: Vec<usize>,
    /// Joint profiles per finger (one per actuated joint).
    pub profiles: Vec<Vec<JointProfile>>,
    /// Friction cone linearisation.
    pub spec: ConeSpec,
    /// Friction coefficient μ.
    pub mu: f64,
    /// Torque scale (`MaxRadius` uses the object's largest vertex radius from its origin).
    pub torque_scale: TorqueScale,
    /// Search tolerances.
    pub search: SearchOptions,
    /// Whether to compute each stage's wrench-space volume (full hull; not timed).
    pub volume: bool,
    /// Extra obstacles at world poses (e.g. the floor under the object): no
    /// link may touch them, and they give no contacts.
    pub obstacles: Vec<(Mat4, LinkGeometry)>,
    /// Keep only finger candidates whose own closing motion is clear: the
    /// joints interpolated linearly from the profile starts to the
    /// candidate (followers along theirs), tested as [`GraspResult::closing_hit`]
    /// tests the grasp, against the object, the palm and the obstacles. The
    /// search reaches a candidate moving one joint after another, a hand (and
    /// the validation) closes all joints at once; `simrun plan` sets it (it
    /// rejects grasps with a blocked closing), the thesis's experiments do
    /// not (the thesis has no such test).
    pub clear_closing: bool,
}

struct State<'a> {
    input: &'a PlanInput<'a>,
    target: &'a Target,
    env: Environment,
    bodies: Vec<Vec<ConvexBody>>,
    sets: Vec<WrenchSet>,
    contacts: Vec<GraspContact>,
    s: f64,
    /// Per finger, the fingers that follow it (see [`followers`]).
    followers: Vec<Vec<usize>>,
    /// Per finger, the finger it follows.
    leader: Vec<Option<usize>>,
    /// The palm and the obstacles (no fingers), and the same without the
    /// palm: what a closing motion is tested against.
    fixed: (Environment, Environment),
}

/// Fingers whose every actuated joint copies a joint of one other finger
/// (URDF `<mimic>` across fingers: a parallel gripper's second jaw, the
/// Robotiq 2F-85's three coupled chains): `(followers per finger, leader per
/// finger)`. A follower is not searched: it moves with its leader — placed
/// at the coupled values whenever the leader is, its contacts joining the
/// leader's candidates, a candidate that drives it into the object or an
/// obstacle dropped — and it is no obstacle to its leader or to the
/// leader's other followers (one mechanism: such chains overlap at their
/// shared pins). Hands without cross-finger couplings have no followers.
pub(crate) fn followers(hand: &Hand) -> (Vec<Vec<usize>>, Vec<Option<usize>>) {
    let n = hand.fingers.len();
    let mut leader = vec![None; n];
    for (g, fin) in hand.fingers.iter().enumerate() {
        let cs: Vec<_> = hand.couplings.iter().filter(|c| c.finger == g).collect();
        let all = fin.dof() > 0
            && (0..fin.dof()).all(|j| cs.iter().any(|c| c.joint == j))
            && cs
                .iter()
                .all(|c| c.leader_finger == cs[0].leader_finger && c.leader_finger != g);
        if all {
            leader[g] = Some(cs[0].leader_finger);
        }
    }
    // A leader that itself follows (a chain of followers) is left alone.
    let chained: Vec<bool> = (0..n)
        .map(|g| leader[g].is_some_and(|l| leader[l].is_some()))
        .collect();
    for g in 0..n {
        if chained[g] {
            leader[g] = None;
        }
    }
    let mut followers = vec![Vec::new(); n];
    for (g, l) in leader.iter().enumerate() {
        if let Some(l) = l {
            followers[*l].push(g);
        }
    }
    (followers, leader)
}

/// Follower `g`'s joint values `start` with its coupled joints set from its
/// leader's values `q` (radians or length units, as the joints are).
fn coupled_values(hand: &Hand, mut start: Vec<f64>, g: usize, q: &[f64]) -> Vec<f64> {
    for c in hand.couplings.iter().filter(|c| c.finger == g) {
        start[c.joint] = c.value(q[c.leader_joint]);
    }
    start
}

impl State<'_> {
    fn wrench_sets(&self, cs: &[GraspContact]) -> Vec<WrenchSet> {
        cs.iter()
            .filter_map(|c| {
                let contact = Contact {
                    p: c.p,
                    n: c.n,
                    t: None,
                    mu: self.input.mu,
                    gamma: 0.0,
                };
                WrenchSet::new(&contact, self.input.spec, [0.0; 3], self.s).ok()
            })
            .collect()
    }

    /// The joint values of follower `g` when its leader is at `q`.
    fn coupled(&self, g: usize, q: &[f64]) -> Vec<f64> {
        coupled_values(self.input.hand, self.start(g), g, q)
    }

    /// Puts finger `f` into the environment at `q` (replacing where it
    /// was), and its followers at the coupled values.
    fn place(&mut self, f: usize, q: &[f64]) {
        for g in self.followers[f].clone() {
            let qg = self.coupled(g, q);
            self.place_one(g, &qg);
        }
        self.place_one(f, q);
    }

    fn place_one(&mut self, f: usize, q: &[f64]) {
        self.env.remove_owned(f);
        let frames = self.input.hand.fingers[f].frames(&self.input.palm, q);
        for (b, fr) in self.bodies[f].iter().zip(&frames) {
            self.env.push_owned(pose_of(fr), b.clone(), Some(f));
        }
    }

    /// The obstacles finger `f` is tested against when some fingers never
    /// touch it ([`crate::model::Hand::apart`]): `self.env` without them;
    /// `None` when that is `self.env` itself.
    fn env_of(&self, f: usize) -> Option<Environment> {
        let apart = |g: usize| g != PALM && self.input.hand.apart.contains(&(f.min(g), f.max(g)));
        self.env
            .owners
            .iter()
            .any(|o| o.is_some_and(apart))
            .then(|| self.env.without_owners(apart))
    }

    fn search(&mut self, f: usize) -> (Vec<Candidate>, SearchStats) {
        self.env.remove_owned(f);
        for g in self.followers[f].clone() {
            self.env.remove_owned(g);
        }
        let own = self.env_of(f);
        let (mut cands, stats) = recursive_ccd_search(
            &self.input.hand.fingers[f],
            &self.bodies[f],
            &self.input.palm,
            &self.input.profiles[f],
            self.target,
            own.as_ref().unwrap_or(&self.env),
            &self.input.search,
        );
        if !self.followers[f].is_empty() {
            cands = self.with_followers(f, cands);
        }
        (cands, stats)
    }

    /// Whether the followers of `f` are free of the object and the obstacles
    /// (not of their own mechanism) with `f` at `q`.
    fn followers_free(&self, f: usize, q: &[f64], free: &Environment) -> bool {
        self.followers[f]
            .iter()
            .all(|&g| self.finger_free(g, &self.coupled(g, q), free))
    }

    /// Whether finger `f` at `q` is free of the object and the obstacles
    /// (`free`: the obstacles without the palm, for its palm rows).
    fn finger_free(&self, f: usize, q: &[f64], free: &Environment) -> bool {
        let fin = &self.input.hand.fingers[f];
        let frames = fin.frames(&self.input.palm, q);
        let own = self.env_of(f);
        let own_free = own.as_ref().map(|e| e.without(PALM));
        let (all, free) = match (&own, &own_free) {
            (Some(e), Some(fr)) => (e, fr),
            _ => (&self.env, free),
        };
        self.bodies[f]
            .iter()
            .zip(&frames)
            .enumerate()
            .all(|(k, (b, fr))| {
                let p = pose_of(fr);
                let env = if k < fin.palm_rows { free } else { all };
                b.is_empty() || !(self.target.intersects(b, &p) || env.intersects(b, &p))
            })
    }

    /// The candidates of leader `f` with its followers moving along: kept
    /// where the followers are free; where a follower would be inside the
    /// object (it touched first), the whole mechanism is backed off along
    /// the straight path from the open posture to the candidate until the
    /// follower is just free (bisection, 40 halvings; the path's start must be
    /// free), the leader's contacts then those within `follower_gap`. The
    /// followers' own contacts join in [`State::group`].
    fn with_followers(&self, f: usize, cands: Vec<Candidate>) -> Vec<Candidate> {
        let free = self.env.without(PALM);
        let fin = &self.input.hand.fingers[f];
        let start = self.start(f);
        let at = |u: f64, q: &[f64]| -> Vec<f64> {
            start.iter().zip(q).map(|(a, b)| a + u * (b - a)).collect()
        };
        let mut out: Vec<Candidate> = Vec::new();
        for c in cands {
            let c = if self.followers_free(f, &c.q, &free) {
                c
            } else {
                if !self.followers_free(f, &start, &free) {
                    continue;
                }
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if self.followers_free(f, &at(mid, &c.q), &free) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let q = at(lo, &c.q);
                if !self.finger_free(f, &q, &free) {
                    continue;
                }
                let contacts = crate::collision::search::finger_contacts(
                    fin,
                    &self.bodies[f],
                    &self.input.palm,
                    &q,
                    self.target,
                    self.input
                        .search
                        .follower_gap
                        .max(self.input.search.contact_distance),
                );
                Candidate { q, contacts }
            };
            if !out.iter().any(|o| o.q == c.q) {
                out.push(c);
            }
        }
        out
    }

    /// Why a finger has no candidates: its start posture already overlaps the
    /// object or an obstacle, or its sweeps never touch the object.
    fn no_candidate_note(&self, f: usize, start: &[f64]) -> String {
        use crate::collision::Obstacle;
        let finger = &self.input.hand.fingers[f];
        let frames = finger.frames(&self.input.palm, start);
        let own = self.env_of(f);
        let all = own.as_ref().unwrap_or(&self.env);
        let free = all.without(PALM);
        for (k, (b, fr)) in self.bodies[f].iter().zip(&frames).enumerate() {
            if b.is_empty() {
                continue;
            }
            let p = pose_of(fr);
            if self.target.intersects(b, &p) {
                return format!(
                    "no contact candidates: link {k} overlaps the object at the profile start"
                );
            }
            let env = if k < finger.palm_rows { &free } else { all };
            if env.intersects(b, &p) {
                return format!("no contact candidates: link {k} overlaps the palm or a placed finger at the profile start");
            }
        }
        "no contact candidates".into()
    }

    /// Searches finger `f` (Alg. 4.3) and accounts for it in `report` and
    /// `outcome`. Without candidates the finger stays at its profile start (as
    /// an obstacle) and `None` comes back; otherwise the candidates with their
    /// contact groups and wrench groups.
    #[allow(clippy::type_complexity)]
    fn search_finger(
        &mut self,
        f: usize,
        stage: u32,
        report: &mut StageReport,
        outcome: &mut FingerOutcome,
    ) -> Option<(Vec<Candidate>, Vec<Vec<GraspContact>>, Vec<Vec<WrenchSet>>)> {
        outcome.stage = stage;
        let (cands, stats) = self.search(f);
        report.ccd_sweeps += stats.ccd_sweeps;
        report.ccd_iterations += stats.ccd_iterations;
        report.unconverged += stats.unconverged;
        report.candidates += cands.len() as u64;
        outcome.candidates = cands.len();
        if cands.is_empty() {
            let start = self.start(f);
            outcome.note = self.no_candidate_note(f, &start);
            self.place(f, &start);
            return None;
        }
        let groups: Vec<Vec<GraspContact>> = cands.iter().map(|c| self.group(f, c)).collect();
        let gsets: Vec<Vec<WrenchSet>> = groups.iter().map(|g| self.wrench_sets(g)).collect();
        Some((cands, groups, gsets))
    }

    /// Records finger `f`'s followers at the values coupled to its `q` (added
    /// in `stage` with their leader).
    fn follow(&self, f: usize, q: &[f64], stage: u32, fingers: &mut [FingerOutcome]) {
        for &g in &self.followers[f] {
            fingers[g].stage = stage;
            fingers[g].joints = Some(self.coupled(g, q));
        }
    }

    /// The profile-start joint values of finger `f`.
    fn start(&self, f: usize) -> Vec<f64> {
        self.input.profiles[f].iter().map(|p| p.start).collect()
    }

    /// The first link of finger `f` that hits the object (`"object"`) or
    /// the palm or an obstacle at fraction `u` of its closing: its joints
    /// interpolated linearly from the profile starts to `q`.
    fn closing_hit_at(&self, f: usize, q: &[f64], u: f64) -> Option<(usize, &'static str)> {
        let fin = &self.input.hand.fingers[f];
        let at: Vec<f64> = self
            .start(f)
            .iter()
            .zip(q)
            .map(|(a, b)| a + u * (b - a))
            .collect();
        let frames = fin.frames(&self.input.palm, &at);
        for (l, (b, fr)) in self.bodies[f].iter().zip(&frames).enumerate() {
            let pose = pose_of(fr);
            let env = if l < fin.palm_rows {
                &self.fixed.0
            } else {
                &self.fixed.1
            };
            if self.target.intersects(b, &pose) {
                return Some((l, "object"));
            }
            if env.intersects(b, &pose) {
                return Some((l, "palm or obstacle"));
            }
        }
        None
    }

    /// The candidate `pick` chooses among finger `f`'s; with
    /// [`PlanInput::clear_closing`], one whose closing motion is blocked
    /// ([`Self::closing_clear`]) is dropped (counted in the report's
    /// `closing_blocked`) and the choice made again among the rest — the
    /// choice the selection makes among the clear candidates, testing only
    /// those it picks.
    #[allow(clippy::type_complexity)]
    fn pick_clear(
        &self,
        f: usize,
        (cands, groups, gsets): &mut (Vec<Candidate>, Vec<Vec<GraspContact>>, Vec<Vec<WrenchSet>>),
        report: &mut StageReport,
        outcome: &mut FingerOutcome,
        pick: impl Fn(&[Vec<WrenchSet>], &mut StageReport) -> Result<Option<usize>, PlanError>,
    ) -> Result<Option<usize>, PlanError> {
        let mut blocked = 0;
        loop {
            let Some(i) = pick(gsets, report)? else {
                if blocked > 0 {
                    outcome.note = format!(
                        "no candidate with a clear closing path chosen ({blocked} blocked)"
                    );
                }
                return Ok(None);
            };
            if !self.input.clear_closing || self.closing_clear(f, &cands[i].q) {
                return Ok(Some(i));
            }
            blocked += 1;
            report.closing_blocked += 1;
            cands.remove(i);
            groups.remove(i);
            gsets.remove(i);
            if cands.is_empty() {
                outcome.note = format!("every candidate's closing path is blocked ({blocked})");
                return Ok(None);
            }
        }
    }

    /// Whether the closing of finger `f` to `q` and its followers' to their
    /// coupled values is clear at every sample [`closing_path_hit`] tests.
    fn closing_clear(&self, f: usize, q: &[f64]) -> bool {
        let mut moving = vec![(f, q.to_vec())];
        for &g in &self.followers[f] {
            moving.push((g, self.coupled(g, q)));
        }
        (1..CLOSING_SAMPLES).all(|k| {
            let u = k as f64 / CLOSING_SAMPLES as f64;
            moving
                .iter()
                .all(|(g, qg)| self.closing_hit_at(*g, qg, u).is_none())
        })
    }

    /// Adds candidate `c` of finger `f` (its contacts and wrench sets) to the grasp
    /// and places the finger there.
    fn add(
        &mut self,
        f: usize,
        c: &Candidate,
        group: &[GraspContact],
        sets: &[WrenchSet],
        report: &mut StageReport,
        outcome: &mut FingerOutcome,
    ) {
        self.contacts.extend(group.iter().cloned());
        self.sets.extend(sets.iter().cloned());
        self.place(f, &c.q);
        outcome.joints = Some(c.q.clone());
        report
            .fingers_added
            .push(self.input.hand.fingers[f].name.clone());
    }

    /// Closes a stage's report: its ε and FC through the `simrun quality` path,
    /// the time since `t0`, and (untimed) the volume when asked.
    fn finish(
        &self,
        report: &mut StageReport,
        t0: Instant,
        searched: usize,
    ) -> Result<(), PlanError> {
        let (spec, mu) = (self.input.spec, self.input.mu);
        let (fc, eps, _) = quality_of(&self.contacts, spec, mu, self.s, false)?;
        report.quality_evaluations += 1;
        report.time_s = t0.elapsed().as_secs_f64();
        report.force_closure = fc;
        report.epsilon = eps;
        report.fingers_searched = searched;
        report.contacts = self.contacts.len();
        if self.input.volume {
            report.volume = quality_of(&self.contacts, spec, mu, self.s, true)?.2;
        }
        Ok(())
    }

    /// The contact group of candidate `c` of finger `f`: its own contacts,
    /// then its followers' at the coupled values.
    fn group(&self, f: usize, c: &Candidate) -> Vec<GraspContact> {
        let mut out: Vec<GraspContact> = c
            .contacts
            .iter()
            .map(|fc| GraspContact {
                source: Source::Finger(f, fc.link),
                p: fc.p,
                n: fc.n,
            })
            .collect();
        for &g in &self.followers[f] {
            let contacts = crate::collision::search::finger_contacts(
                &self.input.hand.fingers[g],
                &self.bodies[g],
                &self.input.palm,
                &self.coupled(g, &c.q),
                self.target,
                self.input
                    .search
                    .follower_gap
                    .max(self.input.search.contact_distance),
            );
            out.extend(contacts.iter().map(|fc| GraspContact {
                source: Source::Finger(g, fc.link),
                p: fc.p,
                n: fc.n,
            }));
        }
        out
    }
}

/// Samples of the closing path tested by [`closing_path_hit`].
pub const CLOSING_SAMPLES: usize = 32;

/// The first collision of the closing motion: each used finger's joints
/// interpolated linearly from its open posture (profile starts) to its final
/// values, tested at `k / CLOSING_SAMPLES` for k = 1 … CLOSING_SAMPLES − 1
/// against the object and the palm and obstacles (fingers are not tested
/// against each other, as in the search).
fn closing_path_hit(
    st: &State,
    fingers: &[FingerOutcome],
    final_joints: &[Vec<f64>],
) -> Option<ClosingHit> {
    let hand = st.input.hand;
    for k in 1..CLOSING_SAMPLES {
        let u = k as f64 / CLOSING_SAMPLES as f64;
        for (f, fin) in hand.fingers.iter().enumerate() {
            if fingers[f].joints.is_none() {
                continue;
            }
            if let Some((link, with)) = st.closing_hit_at(f, &final_joints[f], u) {
                return Some(ClosingHit {
                    finger: fin.name.clone(),
                    link,
                    at: u,
                    with,
                });
            }
        }
    }
    None
}

/// Runs both stages (the object's collision target built from `input`).
pub fn plan(input: &PlanInput) -> Result<GraspResult, PlanError> {
    let target = Target::new(input.object, &input.object_pose)?;
    plan_on(input, &target)
}

/// Runs both stages against a prebuilt `target` (the object of `input` at
/// `input.object_pose`; built once when many palm poses are tried).
pub fn plan_on(input: &PlanInput, target: &Target) -> Result<GraspResult, PlanError> {
    run_stages(input, target, true)
}

/// Stage 1, then stage 2 when `improve` and stage 1 reached force closure.
pub(crate) fn run_stages(
    input: &PlanInput,
    target: &Target,
    improve: bool,
) -> Result<GraspResult, PlanError> {
    let hand = input.hand;
    let n = hand.fingers.len();
    if input.profiles.len() != n {
        return Err(PlanError::ProfileLists {
            lists: input.profiles.len(),
            fingers: n,
        });
    }
    for (f, p) in input.profiles.iter().enumerate() {
        if p.len() != hand.fingers[f].dof() {
            return Err(PlanError::Profiles {
                finger: hand.fingers[f].name.clone(),
                profiles: p.len(),
                dof: hand.fingers[f].dof(),
            });
        }
    }
    let max_radius = input
        .object
        .vertices
        .iter()
        .map(|v| crate::geom::norm(*v))
        .fold(0.0, f64::max);
    let s = input.torque_scale.resolve(max_radius);
    let (followers, leader) = followers(hand);
    let mut st = State {
        input,
        target,
        env: Environment::default(),
        bodies: hand.fingers.iter().map(finger_bodies).collect(),
        sets: Vec::new(),
        contacts: Vec::new(),
        s,
        followers,
        leader,
        fixed: Default::default(),
    };
    let mut fingers: Vec<FingerOutcome> = (0..n)
        .map(|_| FingerOutcome {
            stage: 0,
            joints: None,
            candidates: 0,
            note: String::new(),
        })
        .collect();
    // ---------------- Stage 1 (Alg. 5.1) ----------------
    let t1 = Instant::now();
    let mut r1 = StageReport {
        stage: 1,
        ..Default::default()
    };
    let palm_body = ConvexBody::from_geometry(&hand.palm);
    let palm_pose = pose_of(&input.palm);
    for (p, nrm) in st
        .target
        .contacts(&palm_body, &palm_pose, input.search.contact_distance)
    {
        st.contacts.push(GraspContact {
            source: Source::Palm,
            p,
            n: nrm,
        });
    }
    st.sets = st.wrench_sets(&st.contacts);
    st.env.push_owned(palm_pose, palm_body, Some(PALM));
    for (pose, g) in &input.obstacles {
        st.env.push(pose_of(pose), ConvexBody::from_geometry(g));
    }
    let mut fixed = Environment::default();
    for ((pose, body), owner) in st.env.bodies.iter().zip(&st.env.owners) {
        fixed.push_owned(*pose, body.clone(), *owner);
    }
    st.fixed = (fixed.without(PALM), fixed);
    // Fingers not searched yet stand at their profile starts and are obstacles
    // too (docs/synthesis.md); a finger leaves the environment while it is searched.
    // (A follower stands where its leader's start puts it.)
    for f in 0..n {
        if st.leader[f].is_none() {
            let start = st.start(f);
            st.place(f, &start);
        }
    }
    for f in 0..n {
        if let Some(l) = st.leader[f] {
            fingers[f].note = format!("follows finger {:?}", hand.fingers[l].name);
        }
    }
    let mut searched = 0;
    let mut next = 0;
    let mut closed = false;
    if !st.sets.is_empty() {
        r1.quality_evaluations += 1;
        closed = select::fc_counted(&select::points(&st.sets), &mut r1).force_closure;
    }
    while !closed && next < input.order.len() {
        let f = input.order[next];
        next += 1;
        if st.leader[f].is_some() {
            continue;
        }
        searched += 1;
        let Some(mut found) = st.search_finger(f, 1, &mut r1, &mut fingers[f]) else {
            continue;
        };
        let chosen = st.pick_clear(f, &mut found, &mut r1, &mut fingers[f], |g, r| {
            select::stage1(&st.sets, g, r)
        })?;
        let Some(i) = chosen else {
            let start = st.start(f);
            st.place(f, &start);
            continue;
        };
        let (cands, groups, gsets) = found;
        st.add(
            f,
            &cands[i],
            &groups[i],
            &gsets[i],
            &mut r1,
            &mut fingers[f],
        );
        st.follow(f, &cands[i].q, 1, &mut fingers);
        r1.quality_evaluations += 1;
        closed = select::fc_counted(&select::points(&st.sets), &mut r1).force_closure;
    }
    st.finish(&mut r1, t1, searched)?;
    let fc1 = r1.force_closure;
    let stage1_contacts = st.contacts.clone();
    let mut stages = vec![r1];
    let mut failure = None;
    if !fc1 {
        let mut why: Vec<String> = Vec::new();
        for &f in &input.order {
            if fingers[f].stage == 1 && fingers[f].joints.is_none() {
                why.push(format!(
                    "finger {:?}: {}",
                    hand.fingers[f].name, fingers[f].note
                ));
            }
        }
        failure = Some(format!(
            "no force-closure grasp after searching {searched} fingers ({} contacts){}",
            st.contacts.len(),
            if why.is_empty() {
                String::new()
            } else {
                format!("; {}", why.join("; "))
            }
        ));
    } else if improve {
        // ---------------- Stage 2 (Alg. 5.2) ----------------
        let t2 = Instant::now();
        let mut r2 = StageReport {
            stage: 2,
            ..Default::default()
        };
        while next < input.order.len() {
            let f = input.order[next];
            next += 1;
            if st.leader[f].is_some() {
                continue;
            }
            searched += 1;
            let Some(mut found) = st.search_finger(f, 2, &mut r2, &mut fingers[f]) else {
                continue;
            };
            let chosen = st.pick_clear(f, &mut found, &mut r2, &mut fingers[f], |g, r| {
                select::stage2(&st.sets, g, r)
            })?;
            let Some(i) = chosen else {
                if fingers[f].note.is_empty() {
                    fingers[f].note = "no candidate reaches beyond the nearest facet of W".into();
                }
                let start = st.start(f);
                st.place(f, &start);
                continue;
            };
            let (cands, groups, gsets) = found;
            st.add(
                f,
                &cands[i],
                &groups[i],
                &gsets[i],
                &mut r2,
                &mut fingers[f],
            );
            st.follow(f, &cands[i].q, 2, &mut fingers);
        }
        st.finish(&mut r2, t2, searched)?;
        stages.push(r2);
    }
    let final_joints: Vec<Vec<f64>> = (0..n)
        .map(|f| fingers[f].joints.clone().unwrap_or_else(|| st.start(f)))
        .collect();
    let closing_hit = closing_path_hit(&st, &fingers, &final_joints);
    Ok(GraspResult {
        closing_hit,
        stages,
        fingers,
        contacts: st.contacts,
        stage1_contacts,
        torque_scale: s,
        failure,
        final_joints,
    })
}
