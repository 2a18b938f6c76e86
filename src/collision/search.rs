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

use super::{
    sweep, sweep_path, ConvexBody, Environment, Hinge, Obstacle, SweepFlag, SweepOptions,
    SweepResult, Target,
};
use crate::geom::{norm, pose_of, sub};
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
    /// Joint subtrees skipped because none of their links can reach the
    /// object from where the joint stands.
    pub pruned: u64,
}

/// Search settings.
#[derive(Debug, Clone, Copy)]
pub struct SearchOptions {
    /// Sweep tolerances.
    pub sweep: SweepOptions,
    /// Contacts are reported for links within this distance of the object.
    pub contact_distance: f64,
    /// The same for the links of a finger that follows another through a
    /// cross-finger coupling (a parallel gripper's second jaw), at the
    /// candidate its leader's sweep found: the leader stops at its own touch,
    /// where a jaw the coupling moves is touching only if the object sits
    /// exactly between them, and a real gripper closes on until both touch
    /// (the object slides; validation's closing overshoot does the same).
    /// Default 0.3 length units (3 mm in the thesis hands' centimetres; the
    /// planner scales it with the hand like `contact_distance`).
    pub follower_gap: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            sweep: SweepOptions::default(),
            contact_distance: 1e-3,
            follower_gap: 0.3,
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
    /// Per actuated joint `j`, a bound on how far any point of the links
    /// from row `act[j]` on can be from that joint's axis point, for any
    /// joint values ([`subtree_reach`]).
    reach: Vec<f64>,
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
        // Candidates come only from sweeps that touch the object: when no
        // link this joint and the later ones move can reach it, whatever
        // their values, the whole subtree of sweeps is skipped (the same
        // candidates, fewer sweeps).
        if self.out_of_reach(j, point) {
            self.stats.pruned += 1;
            return;
        }
        // The link group: up to the next actuated joint whose axis point differs.
        let group_end = self.group_end(j, q);
        let moving: Vec<(&ConvexBody, _)> = (ji..group_end)
            .map(|k| (&self.bodies[k], pose_of(&frames[k])))
            .collect();
        let hinge = Hinge {
            point,
            axis,
            slide: self.finger.chain.joints[ji].kind == JointKind::Prismatic,
        };
        let range = end - start;
        let coupled = self.coupled_group(ji, group_end);
        let run = |s: &Self, q: &[f64], span: f64, obstacle: &dyn Obstacle| -> SweepResult {
            match &coupled {
                Some(rows) => s.sweep_coupled(j, (rows, group_end), q, start, span, obstacle),
                None => sweep(&moving, &hinge, span, obstacle, &s.opts.sweep),
            }
        };
        let re = run(self, q, range, self.env_for(ji));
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
        let ro = run(self, q, range * t_env, self.target);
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
            // Rows that follow a mimic inside a group swept rigidly (a
            // prismatic coupling) turn relative to it: they are tested at the
            // real pose too. A coupled group's sweep followed them exactly.
            let check_from = if coupled.is_some() {
                group_end
            } else {
                (ji + 1..group_end)
                    .find(|&k| self.finger.chain.joints[k].mimic.is_some())
                    .unwrap_or(group_end)
            };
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
    /// Whether the object lies beyond the reach of joint `j`'s subtree from
    /// its axis point `point` (world): the point's distance to the mesh
    /// exceeds the bound by more than the contact distance.
    fn out_of_reach(&self, j: usize, point: [f64; 3]) -> bool {
        use parry3d_f64::query::PointQuery;
        let r = self.reach[j] + self.opts.contact_distance + self.opts.sweep.touch;
        if !r.is_finite() {
            return false;
        }
        let p = crate::geom::v3(point);
        let t = self.target;
        if (p - crate::geom::v3(t.center)).length() - t.radius > r {
            return true;
        }
        let proj = t.shape.project_point(&t.pose, p, false);
        (proj.point - p).length() > r
    }

    /// The rows of the group `ji..group_end` when some of them follow `ji`
    /// through a coupling (mimic) and every joint that moves with it is
    /// revolute: `(row, bound on the rate of its joint per unit of the leader's over the leader's limits)` for the
    /// leader and its followers, base to tip. `None`: a rigid sweep is exact
    /// (no follower) or the coupling is prismatic (swept rigidly, the
    /// followers checked at the candidate pose).
    fn coupled_group(&self, ji: usize, group_end: usize) -> Option<Vec<(usize, f64)>> {
        let joints = &self.finger.chain.joints;
        let mut rows = vec![(ji, 1.0)];
        for (k, jk) in joints.iter().enumerate().take(group_end).skip(ji + 1) {
            if let Some(m) = jk.mimic {
                let rate = m.rate_bound(joints[ji].limits);
                if m.joint == ji && rate != 0.0 {
                    rows.push((k, rate));
                }
            }
        }
        let revolute = rows
            .iter()
            .all(|&(k, _)| joints[k].kind == JointKind::Revolute);
        (rows.len() > 1 && revolute).then_some(rows)
    }

    /// The CCDTest of joint `j`'s group (rows before `group_end`) moving along its coupling: the
    /// leader from `start` by `span`, its followers with it (forward
    /// kinematics at every tested moment), against `obstacle`. The speed
    /// bound of a body is `Σ |rate_i| · R_i` over the moving joints before
    /// it, `R_i` the length of the chain from joint `i`'s axis point through
    /// the later moving joints' axis points to the body's bounding sphere —
    /// constant along the motion (each piece of it is rigid), so the bound
    /// holds on the whole path.
    fn sweep_coupled(
        &self,
        j: usize,
        (rows, group_end): (&[(usize, f64)], usize),
        q: &[f64],
        start: f64,
        span: f64,
        obstacle: &dyn Obstacle,
    ) -> SweepResult {
        let (ks, rates) = coupled_rates(self.finger, self.bodies, self.palm, q, rows, group_end);
        let bodies: Vec<&ConvexBody> = ks.iter().map(|&k| &self.bodies[k]).collect();
        let rates: Vec<f64> = rates.iter().map(|r| r * span.abs()).collect();
        let at = |t: f64| {
            let mut qq = q.to_vec();
            qq[j] = start + span * t;
            let f = self.finger.frames(self.palm, &qq);
            ks.iter().map(|&k| pose_of(&f[k])).collect::<Vec<_>>()
        };
        sweep_path(&bodies, &at, &rates, obstacle, &self.opts.sweep)
    }

    /// The end of joint `j`'s link group at `q`: the next actuated joint
    /// whose axis point differs from joint `j`'s (else the finger's end).
    fn group_end(&self, j: usize, q: &[f64]) -> usize {
        let ji = self.act[j];
        let (point, _) = self.finger.chain.joint_axis(self.palm, q, ji);
        for &jn in &self.act[j + 1..] {
            let (pn, _) = self.finger.chain.joint_axis(self.palm, q, jn);
            if norm(sub(pn, point)) > 1e-9 {
                return jn;
            }
        }
        self.bodies.len()
    }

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

/// The rows of a coupled group that have pieces (`rows[0]` the leader, then
/// its followers with their rates; the group ends before row `group_end`) and
/// for each a bound on the speed of its points per unit of the leader's
/// displacement anywhere on the coupled motion from `q`: `Σ |rate_i| · R_i`
/// over the moving joints at or before the row, `R_i` the chain length from
/// joint `i`'s axis point through the later moving joints' axis points to
/// the row's bounding sphere (each piece of that chain is rigid, so the
/// bound does not change along the motion).
fn coupled_rates(
    finger: &Finger,
    bodies: &[ConvexBody],
    palm: &Mat4,
    q: &[f64],
    rows: &[(usize, f64)],
    group_end: usize,
) -> (Vec<usize>, Vec<f64>) {
    let frames = finger.frames(palm, q);
    let pivots: Vec<(usize, f64, [f64; 3])> = rows
        .iter()
        .map(|&(k, c)| (k, c, finger.chain.joint_axis(palm, q, k).0))
        .collect();
    let dist = |a: [f64; 3], b: [f64; 3]| norm(sub(a, b));
    let mut ks = Vec::new();
    let mut rates = Vec::new();
    for (k, b) in bodies.iter().enumerate().take(group_end).skip(rows[0].0) {
        if b.is_empty() {
            continue;
        }
        let c = b.world_center(&pose_of(&frames[k]));
        let c = [c.x, c.y, c.z];
        let before: Vec<&(usize, f64, [f64; 3])> = pivots.iter().filter(|p| p.0 <= k).collect();
        let mut rate = 0.0;
        for (i, p) in before.iter().enumerate() {
            let mut r: f64 = before[i..].windows(2).map(|w| dist(w[0].2, w[1].2)).sum();
            r += dist(before[before.len() - 1].2, c) + b.radius;
            rate += p.1.abs() * r;
        }
        ks.push(k);
        rates.push(rate);
    }
    (ks, rates)
}

/// `RecursiveCCDSearch(F, OBJ, J, ENV)`: the candidates of `finger` (palm at
/// `palm`, joint profiles `profiles`, one per actuated joint) against `target`
/// with obstacles `env`, in the deterministic order the recursion finds them.
/// A joint whose followers (mimic joints, MJCF `<equality joint>` couplings
/// inside the finger) are in its link group sweeps along the coupling: the
/// followers turn with it as forward kinematics places them (a
/// prismatic coupling is swept rigidly and its followers checked at the
/// candidate pose).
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
    let start: Vec<f64> = profiles.iter().map(|p| p.start).collect();
    let reach = act
        .iter()
        .map(|&i| subtree_reach(finger, bodies, palm, &start, i))
        .collect();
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
        reach,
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

/// A bound on the distance from row `i`'s joint axis point to any point of
/// the links from row `i` on, for any joint values: the longest chain from
/// that point through the later rows' axis points to a link's bounding
/// sphere. Every piece of the chain is rigid (an axis point is fixed in the
/// frames on both sides of its joint, a link in its own frame), so the
/// lengths measured at `q` hold everywhere; a prismatic row changes them
/// (infinite: no bound).
fn subtree_reach(finger: &Finger, bodies: &[ConvexBody], palm: &Mat4, q: &[f64], i: usize) -> f64 {
    let chain = &finger.chain;
    if chain.joints[i..]
        .iter()
        .any(|j| j.kind == JointKind::Prismatic)
    {
        return f64::INFINITY;
    }
    let frames = finger.frames(palm, q);
    let mut reach: f64 = 0.0;
    let mut along = 0.0;
    let mut prev = chain.joint_axis(palm, q, i).0;
    for k in i..bodies.len() {
        let p = chain.joint_axis(palm, q, k).0;
        along += norm(sub(p, prev));
        prev = p;
        let b = &bodies[k];
        if b.is_empty() {
            continue;
        }
        let c = crate::geom::a3(b.world_center(&pose_of(&frames[k])));
        reach = reach.max(along + norm(sub(c, p)) + b.radius);
    }
    reach
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hand::Hand;
    use std::path::Path;

    #[test]
    fn a_subtree_reach_bounds_its_links_at_any_joint_values() {
        let palm = crate::model::kinematics::IDENTITY;
        let mut rng = crate::util::SplitMix64::new(7);
        let mut checked = 0;
        for file in [
            "hands/rowdy.ron",
            "hands/prototype1.ron",
            "hands/three_finger.ron",
            "hands/robot16/robot16.xml",
        ] {
            let hand = Hand::load(Path::new(file), Some(Path::new("hands/robot16"))).unwrap();
            for f in &hand.fingers {
                let bodies = finger_bodies(f);
                let act = f.chain.actuated();
                let start: Vec<f64> = f.profiles.iter().map(|p| p.start).collect();
                for (j, &ji) in act.iter().enumerate() {
                    let reach = subtree_reach(f, &bodies, &palm, &start, ji);
                    assert!(reach.is_finite() && reach > 0.0, "{file} {}", f.name);
                    let mut farthest: f64 = 0.0;
                    for _ in 0..200 {
                        // Any values within the limits (the earlier joints too:
                        // the bound is about the subtree's own geometry).
                        let q: Vec<f64> = act
                            .iter()
                            .map(|&k| {
                                let (lo, hi) = f.chain.joints[k].limits;
                                lo + (hi - lo) * rng.next_f64()
                            })
                            .collect();
                        let p = f.chain.joint_axis(&palm, &q, ji).0;
                        let frames = f.frames(&palm, &q);
                        for k in ji..bodies.len() {
                            let b = &bodies[k];
                            if b.is_empty() {
                                continue;
                            }
                            let c = crate::geom::a3(b.world_center(&pose_of(&frames[k])));
                            let d = norm(sub(c, p)) + b.radius;
                            assert!(
                                d <= reach * (1.0 + 1e-9),
                                "{file} {} joint {j}: link {k} at {d} > {reach}",
                                f.name
                            );
                            farthest = farthest.max(d);
                        }
                    }
                    // Not a vacuous bound: a chain that straightens reaches most of it.
                    assert!(
                        farthest > 0.5 * reach,
                        "{file} {} joint {j}: {farthest} of {reach}",
                        f.name
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked >= 40, "{checked}");
    }

    #[test]
    fn the_coupled_speed_bound_holds_along_the_motion() {
        // robot16.xml: each finger's distal joint follows its middle joint.
        let hand = Hand::load(Path::new("hands/robot16/robot16.xml"), None).unwrap();
        let mut checked = 0;
        for f in &hand.fingers {
            let bodies = finger_bodies(f);
            let act = f.chain.actuated();
            let palm = crate::model::kinematics::IDENTITY;
            for (j, &ji) in act.iter().enumerate() {
                let rows: Vec<(usize, f64)> = std::iter::once((ji, 1.0))
                    .chain((ji + 1..f.chain.joints.len()).filter_map(|k| {
                        f.chain.joints[k]
                            .mimic
                            .filter(|m| m.joint == ji)
                            .map(|m| (k, m.multiplier))
                    }))
                    .collect();
                if rows.len() < 2 {
                    continue;
                }
                let q: Vec<f64> = act.iter().map(|&k| f.chain.joints[k].limits.0).collect();
                let (ks, rates) = coupled_rates(f, &bodies, &palm, &q, &rows, bodies.len());
                let (lo, hi) = f.chain.joints[ji].limits;
                let n = 2000;
                let at = |t: f64| {
                    let mut qq = q.clone();
                    qq[j] = lo + (hi - lo) * t;
                    f.frames(&palm, &qq)
                };
                let mut prev = at(0.0);
                for s in 1..=n {
                    let cur = at(s as f64 / n as f64);
                    let dt = (hi - lo) / n as f64;
                    for (&k, &r) in ks.iter().zip(&rates) {
                        let b = &bodies[k];
                        // Points of the bounding sphere along its axes.
                        for d in 0..6 {
                            let mut p = b.center;
                            p[d / 2] += if d % 2 == 0 { b.radius } else { -b.radius };
                            let a = pose_of(&prev[k]) * crate::geom::v3(p);
                            let c = pose_of(&cur[k]) * crate::geom::v3(p);
                            let moved = (a - c).length();
                            assert!(
                                moved <= r * dt * (1.0 + 1e-9),
                                "{} row {k}: moved {moved} > bound {}",
                                f.name,
                                r * dt
                            );
                        }
                    }
                    prev = cur;
                }
                checked += 1;
            }
        }
        assert_eq!(checked, 3, "robot16.xml has three coupled fingers");
    }
}
