//! The recursive CCD search of thesis Alg. 4.3 (`RecursiveCCDSearch` /
//! `findContactPoints`): finger configuration candidates = joint values at a
//! time of contact plus the contacts the finger makes there.
//!
//! For actuated joint `j` (base to tip), with the joints before it fixed and the
//! joints after it at their profile starts, the joint sweeps from its profile
//! start to its end and the CCD tests the joint's own link group — its row and
//! the rows up to the next actuated joint whose axis does not pass through this
//! joint's axis point (so a universal joint's abduction sweeps its knuckle and
//! first phalanx), as the thesis tests link `l_i` alone:
//! 1. CCD against the environment (palm, placed fingers): interference at the
//!    start ends this branch; a contact at `TOC_env` shortens the sweep to it.
//! 2. CCD against the object over what is left (so `TOC_obj > TOC_env` counts as
//!    free, the thesis's rule): interference at the start ends the branch; a
//!    contact records a candidate at `θ_TOC` and shortens the range to it.
//! 3. For `steps + 1` values from the (shortened) end back to the start, the
//!    search recurses into joint `j + 1`.
//!
//! A candidate is recorded only when the whole finger at its pose is free of
//! the object and the environment (the swept group was free up to the TOC, the
//! proximal links were validated at their own level, and the distal links are
//! tested there), so every candidate is physically valid. Self-collision
//! between the links of one finger is not tested, nor the palm against the
//! rows attached to it (`Finger::palm_rows`, MuJoCo's parent–child rule).

use super::{sweep, ConvexBody, Environment, Hinge, Obstacle, SweepFlag, SweepOptions, Target};
use crate::geom::pose_of;
use crate::model::hand::{Finger, JointProfile};
use crate::model::kinematics::{JointKind, Mat4};

/// A contact of a finger link with the object (object coordinates, inward normal).
#[derive(Debug, Clone, PartialEq)]
pub struct FingerContact {
    /// Index of the link (joint row) in the finger's chain.
    pub link: usize,
    /// Contact point on the object surface.
    pub p: [f64; 3],
    /// Unit inward normal (into the object).
    pub n: [f64; 3],
}

/// A finger configuration candidate `FConf` (thesis §5.2 b).
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Actuated joint values.
    pub q: Vec<f64>,
    /// The contact group at `q`.
    pub contacts: Vec<FingerContact>,
}

/// Work counters of one search.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct SearchStats {
    /// CCD sweeps (each against the environment or the object).
    pub ccd_sweeps: u64,
    /// Conservative-advancement iterations over all sweeps.
    pub ccd_iterations: u64,
    /// Candidates recorded (after removing duplicates).
    pub candidates: u64,
    /// Sweeps that stopped at their iteration cap (counted as collision free).
    pub unconverged: u64,
}

/// Search settings.
#[derive(Debug, Clone, Copy)]
pub struct SearchOptions {
    /// Sweep tolerances.
    pub sweep: SweepOptions,
    /// Contacts are reported for links within this distance of the object.
    pub contact_distance: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            sweep: SweepOptions::default(),
            contact_distance: 1e-3,
        }
    }
}

/// The collision bodies of a finger's links (one per joint row).
pub fn finger_bodies(f: &Finger) -> Vec<ConvexBody> {
    f.links.iter().map(ConvexBody::from_geometry).collect()
}

/// Contacts of every link of `finger` at actuated values `q` with the object.
pub fn finger_contacts(
    finger: &Finger,
    bodies: &[ConvexBody],
    palm: &Mat4,
    q: &[f64],
    target: &Target,
    distance: f64,
) -> Vec<FingerContact> {
    let frames = finger.frames(palm, q);
    let mut out = Vec::new();
    for (k, (b, fr)) in bodies.iter().zip(&frames).enumerate() {
        if b.is_empty() {
            continue;
        }
        let pose = pose_of(fr);
        if target.distance(b, &pose, distance) > distance {
            continue;
        }
        for (p, n) in target.contacts(b, &pose, distance) {
            out.push(FingerContact { link: k, p, n });
        }
    }
    out
}

struct Search<'a> {
    finger: &'a Finger,
    bodies: &'a [ConvexBody],
    palm: &'a Mat4,
    profiles: &'a [JointProfile],
    target: &'a Target,
    env: &'a Environment,
    /// `env` without the palm, for the rows attached to it (`Finger::palm_rows`).
    free: Environment,
    opts: &'a SearchOptions,
    act: Vec<usize>,
    out: Vec<Candidate>,
    stats: SearchStats,
}

impl Search<'_> {
    fn find(&mut self, j: usize, q: &mut Vec<f64>) {
        for k in j..q.len() {
            q[k] = self.profiles[k].start;
        }
        let ji = self.act[j];
        let (start, end) = (self.profiles[j].start, self.profiles[j].end);
        let frames = self.finger.frames(self.palm, q);
        let (point, axis) = self.finger.chain.joint_axis(self.palm, q, ji);
        // The link group: up to the next actuated joint whose axis point differs.
        let mut group_end = self.bodies.len();
        for &jn in &self.act[j + 1..] {
            let (pn, _) = self.finger.chain.joint_axis(self.palm, q, jn);
            let d = ((pn[0] - point[0]).powi(2)
                + (pn[1] - point[1]).powi(2)
                + (pn[2] - point[2]).powi(2))
            .sqrt();
            if d > 1e-9 {
                group_end = jn;
                break;
            }
        }
        let moving: Vec<(&ConvexBody, _)> = (ji..group_end)
            .map(|k| (&self.bodies[k], pose_of(&frames[k])))
            .collect();
        let hinge = Hinge {
            point,
            axis,
            slide: self.finger.chain.joints[ji].kind == JointKind::Prismatic,
        };
        let range = end - start;
        let re = sweep(&moving, &hinge, range, self.env_for(ji), &self.opts.sweep);
        self.stats.ccd_sweeps += 1;
        self.stats.ccd_iterations += re.iterations as u64;
        self.stats.unconverged += u64::from(!re.converged);
        if re.flag == SweepFlag::InterferenceAtStart {
            return;
        }
        let t_env = if re.flag == SweepFlag::TocFound {
            re.t
        } else {
            1.0
        };
        let ro = sweep(
            &moving,
            &hinge,
            range * t_env,
            self.target,
            &self.opts.sweep,
        );
        self.stats.ccd_sweeps += 1;
        self.stats.ccd_iterations += ro.iterations as u64;
        self.stats.unconverged += u64::from(!ro.converged);
        if ro.flag == SweepFlag::InterferenceAtStart {
            return;
        }
        let mut end_j = start + range * t_env;
        if ro.flag == SweepFlag::TocFound {
            end_j = start + range * t_env * ro.t;
            q[j] = end_j;
            // Rows that follow a mimic inside the swept group turn relative to it
            // (the sweep moved them rigidly): they are tested at the real pose too.
            let check_from = (ji + 1..group_end)
                .find(|&k| self.finger.chain.joints[k].mimic.is_some())
                .unwrap_or(group_end);
            if !self.out.iter().any(|c| c.q == *q) && self.distal_free(q, check_from) {
                let contacts = finger_contacts(
                    self.finger,
                    self.bodies,
                    self.palm,
                    q,
                    self.target,
                    self.opts.contact_distance,
                );
                if !contacts.is_empty() {
                    self.out.push(Candidate {
                        q: q.clone(),
                        contacts,
                    });
                }
            }
        }
        if j + 1 < q.len() {
            let steps = self.profiles[j].steps.max(1);
            for k in 0..=steps {
                q[j] = end_j - (end_j - start) * k as f64 / steps as f64;
                self.find(j + 1, q);
            }
        }
    }
}

impl Search<'_> {
    /// The obstacles of row `k`: without the palm for the rows attached to it.
    fn env_for(&self, k: usize) -> &Environment {
        if k < self.finger.palm_rows {
            &self.free
        } else {
            self.env
        }
    }

    /// Whether the links from row `from` on are free of the object and the
    /// environment at `q` (the rest of the finger at a candidate pose).
    fn distal_free(&self, q: &[f64], from: usize) -> bool {
        if from >= self.bodies.len() {
            return true;
        }
        let frames = self.finger.frames(self.palm, q);
        (from..self.bodies.len()).all(|k| {
            let p = pose_of(&frames[k]);
            let b = &self.bodies[k];
            b.is_empty() || (!self.target.intersects(b, &p) && !self.env_for(k).intersects(b, &p))
        })
    }
}

/// `RecursiveCCDSearch(F, OBJ, J, ENV)`: the candidates of `finger` (palm at
/// `palm`, joint profiles `profiles`, one per actuated joint) against `target`
/// with obstacles `env`, in the deterministic order the recursion finds them.
/// Fingers with mimic joints inside them are searched with the mimics at their
/// leader's value only through FK (their sweeps are not exact rotations);
/// hand files have none.
pub fn recursive_ccd_search(
    finger: &Finger,
    bodies: &[ConvexBody],
    palm: &Mat4,
    profiles: &[JointProfile],
    target: &Target,
    env: &Environment,
    opts: &SearchOptions,
) -> (Vec<Candidate>, SearchStats) {
    let act = finger.chain.actuated();
    let mut s = Search {
        finger,
        bodies,
        palm,
        profiles,
        target,
        env,
        free: if finger.palm_rows > 0 {
            env.without(super::environment::PALM)
        } else {
            Environment::default()
        },
        opts,
        act,
        out: Vec::new(),
        stats: SearchStats::default(),
    };
    if !s.act.is_empty() {
        let mut q: Vec<f64> = profiles.iter().map(|p| p.start).collect();
        s.find(0, &mut q);
    }
    s.stats.candidates = s.out.len() as u64;
    (s.out, s.stats)
}
