//! Automatic grasp planning — the thesis's own future work (§5.5: choosing the
//! palm placement and the finger order automatically): palm poses are sampled
//! around the object, the finger search order is chosen by a rule, the two
//! stages of Ch. 5 run at each pose, and the force-closure grasps are ranked
//! by ε and made pairwise distinct.
//!
//! **Approaches.** Attempt `k` is sample `k / (rolls · standoffs)` of an
//! area-weighted stream of surface points (triangle by area, point uniform in
//! it; [`SplitMix64`] seeded with the seed), roll `(k / standoffs) % rolls`
//! (`360° · r / rolls` about the approach axis) and standoff `k % standoffs`.
//! The palm's approach axis ([`approach_axis`]) is turned onto the inward
//! normal of the sample's triangle, its aim point (the palm's centre in the
//! plane across that axis) put on the normal line through the sample, backed
//! off beyond the object and moved in along the line until the palm touches
//! (bisection; as the experiment generator does), then backed off by the
//! standoff. Attempt `k` depends on nothing but `k`, the seed and the inputs,
//! so results are the same for any thread count, `attempts = K` bounds the
//! work exactly, and a run stopped by its time budget reports the prefix of
//! attempts it finished — rerunning with that many attempts reproduces it.
//!
//! **Finger order** ([`auto_order`]): each finger's closing direction is its
//! fingertip's travel from the profile start to the profile end, in the palm
//! frame, projected onto the palm plane (normal to the approach axis used,
//! given or inferred). First comes the finger most opposed
//! to the mean closing direction of the others (Rowdy's thumb, Prototype1's
//! thumb); then the others by how much they oppose that first finger (most
//! first), ties in hand order.
//!
//! **Distinct grasps**: two grasps are the same when their palm poses are
//! closer than `min_distance` (default a tenth of the object's bounding radius)
//! *and* turned by less than `min_angle_deg` (default 15°) from each other;
//! grasps are taken by decreasing ε (ties: lower attempt index first) and one
//! is kept only when it differs from every grasp kept before it.
//!
//! **Sizes**: tolerances (contact distance, sweep touch distance, touch
//! bisection) scale with the hand by powers of ten: `f = 10^round(log10(E /
//! 30))` for the hand's extent `E` at its open posture, so the thesis hands
//! (E ≈ 20–45 units) keep the defaults and a 0.2 m robot hand uses 1/100 of them.
//!
//! Frames: everything in the object frame (the object at the origin);
//!
//! **Stages** ([`Planner::run`] reads as this list, one function each):
//! [`Planner::prepare`] (hand analysis, tolerances, warnings, surface
//! samples) → [`Planner::attempts`] (every approach placed and planned, in
//! parallel, in index order; an attempt with a link inside the object at
//! its open posture ends before its search) → [`admit`] (force closure, no
//! link inside, closing path clear) → [`rank::distinct`] (by ε, pairwise distinct) →
//! [`Planner::report`].

mod approach;
mod file;
mod hand;
pub mod rank;
mod report;
mod settings;

pub use approach::{touching_offset, ApproachReport};
pub use file::{LoadedPlan, PlanFile};
pub use hand::{
    approach_axis, auto_order, hand_extent, length_scale, open_profiles, scaled_search,
};
pub use report::{PhysicsCheck, PlanReport};
pub use settings::{ApproachCone, PlanSettings};

use super::{run_stages, Grasp, GraspResult, PlanError, PlanInput};
use crate::collision::search::SearchOptions;
use crate::collision::{ConvexBody, Environment, Obstacle, Target};
use crate::geom::{norm, pose_of};
use crate::mechanics::{ConeSpec, TorqueScale};
use crate::model::hand::{Hand, JointProfile};
use crate::model::kinematics::{Mat4, IDENTITY};
use crate::model::shape::LinkGeometry;
use crate::model::TriMesh;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Everything the planner needs: the hand, the object and how to plan on it.
/// Built with [`Planner::new`] and the setters (the defaults: the hand's
/// contact model and μ, `MaxRadius` torque scale, no obstacles, default
/// [`PlanSettings`]).
#[derive(Debug, Clone)]
pub struct Planner<'a> {
    /// The hand.
    pub hand: &'a Hand,
    /// The object (object frame).
    pub object: &'a TriMesh,
    /// Object name for the report.
    pub object_name: String,
    /// Cone linearisation.
    pub spec: ConeSpec,
    /// Friction coefficient.
    pub mu: f64,
    /// Torque scale.
    pub torque_scale: TorqueScale,
    /// Obstacles in the object frame (e.g. a floor): no link may touch them.
    pub obstacles: Vec<(Mat4, LinkGeometry)>,
    /// Settings.
    pub settings: PlanSettings,
}

impl<'a> Planner<'a> {
    /// A planner for `hand` on `object` with the defaults (see [`Planner`]).
    pub fn new(hand: &'a Hand, object: &'a TriMesh) -> Self {
        Planner {
            hand,
            object,
            object_name: String::new(),
            spec: hand.cone_spec(),
            mu: hand.mu,
            torque_scale: TorqueScale::MaxRadius,
            obstacles: Vec::new(),
            settings: PlanSettings::default(),
        }
    }

    /// The object's name in the report and in messages.
    pub fn object_name(mut self, name: impl Into<String>) -> Self {
        self.object_name = name.into();
        self
    }

    /// The contact model (cone linearisation) and friction coefficient.
    pub fn contact(mut self, spec: ConeSpec, mu: f64) -> Self {
        self.spec = spec;
        self.mu = mu;
        self
    }

    /// The torque scale.
    pub fn torque_scale(mut self, t: TorqueScale) -> Self {
        self.torque_scale = t;
        self
    }

    /// Obstacles in the object frame.
    pub fn obstacles(mut self, o: Vec<(Mat4, LinkGeometry)>) -> Self {
        self.obstacles = o;
        self
    }

    /// The settings.
    pub fn settings(mut self, s: PlanSettings) -> Self {
        self.settings = s;
        self
    }
}

/// What [`Planner::prepare`] derives once per run, before any attempt.
struct Prepared {
    /// Joint profiles searched (open posture as their starts; `steps` applied).
    profiles: Vec<Vec<JointProfile>>,
    /// Fingers whose start posture was replaced.
    replaced: Vec<usize>,
    /// Finger search order.
    order: Vec<usize>,
    /// The hand's extent and its decade tolerance scale.
    extent: f64,
    f: f64,
    search: SearchOptions,
    /// Palm-frame approach axis and aim point.
    axis: [f64; 3],
    aim: [f64; 3],
    /// The object's bounding radius about its bounding-box centre.
    radius: f64,
    warnings: Vec<String>,
    min_distance: f64,
    rolls: usize,
    standoffs: Vec<f64>,
    samples: Vec<([f64; 3], [f64; 3])>,
}

impl Prepared {
    /// Approach `k` (module docs: sample `k / (rolls · standoffs)`, roll
    /// `(k / standoffs) % rolls`, standoff `k % standoffs`).
    fn approach(&self, k: usize) -> ApproachReport {
        let n = self.standoffs.len();
        let (point, normal) = self.samples[k / (self.rolls * n)];
        ApproachReport {
            attempt: k,
            point,
            normal,
            roll_deg: 360.0 * ((k / n) % self.rolls) as f64 / self.rolls as f64,
            standoff: self.standoffs[k % n],
        }
    }
}

/// One finished attempt.
#[derive(Clone)]
struct Attempt {
    /// A link (of a used or an unused finger) inside the object or an
    /// obstacle at the final posture: `"FINGER link L"`.
    inside: Option<String>,
    /// A link inside the object or an obstacle at the open posture (after
    /// `open_inside`'s restarts), which ended the attempt before its search.
    open_inside: Option<String>,
    /// The posture this attempt's fingers started from, per finger, when it
    /// is not the hand file's (`Grasp::pregrasp`).
    pregrasp: Option<BTreeMap<String, Vec<f64>>>,
    /// Fingers restarted at their opening limits because their open
    /// posture was inside the object at this palm.
    opened: Vec<usize>,
    palm: Option<Mat4>,
    result: Option<GraspResult>,
    time_s: f64,
    done_at_s: f64,
    approach: ApproachReport,
}

/// Finished attempts kept between runs of one planner that differ only in
/// `attempts`, `grasps` or the time budget: attempt `k`'s outcome depends
/// on `k` alone (its surface sample, roll and standoff come in index order
/// from the seed), so a run with more attempts takes the first ones from
/// here and plans only the rest — the same report (times aside) as planning
/// from scratch. `simrun plan --max-attempts` uses one for its rounds. A
/// cache filled by a planner with other settings, hand, object or contact
/// model is not used (it is refilled).
#[derive(Default)]
pub struct AttemptCache {
    /// The settings, contact model, obstacles and object (by content, in a
    /// string) and the hand (a copy, compared field by field: formatting a
    /// mesh hand for a key took 6 % of a short plan).
    key: Option<(String, Hand)>,
    done: Vec<Attempt>,
}

/// The attempts that finished (the prefix `0..len`) and whether the time
/// budget stopped the run.
struct Attempts {
    done: Vec<Attempt>,
    stopped: bool,
}

/// What [`admit`] keeps and counts.
#[derive(Default)]
struct Admitted {
    /// Indices of admitted attempts, with their ε.
    kept: Vec<(usize, f64)>,
    unplaced: usize,
    closing_rejected: usize,
    inside_rejected: usize,
    open_rejected: usize,
    closing_hits: BTreeMap<String, usize>,
    first_grasp_s: Option<f64>,
    closing_blocked_candidates: u64,
    opened: BTreeMap<usize, usize>,
}

/// The admission stage: an attempt is admitted when its palm was placed, it
/// reached force closure, no link is inside the object or an obstacle, and
/// (with `clear_closing`) its closing path is clear; the rejections are
/// counted by reason and where they hit.
fn admit(attempts: &[Attempt], clear_closing: bool) -> Admitted {
    let mut a = Admitted::default();
    for (k, at) in attempts.iter().enumerate() {
        for &f in &at.opened {
            *a.opened.entry(f).or_insert(0) += 1;
        }
        if let Some(l) = &at.open_inside {
            a.open_rejected += 1;
            *a.closing_hits
                .entry(format!("{l} inside at the open posture"))
                .or_insert(0) += 1;
            continue;
        }
        let Some(r) = &at.result else {
            a.unplaced += 1;
            continue;
        };
        a.closing_blocked_candidates += r.stages.iter().map(|s| s.closing_blocked).sum::<u64>();
        let Some(last) = r.stages.last() else {
            continue;
        };
        if !r.force_closure() {
            continue;
        }
        if let Some(l) = &at.inside {
            a.inside_rejected += 1;
            *a.closing_hits
                .entry(format!("{l} inside at the grasp"))
                .or_insert(0) += 1;
            continue;
        }
        if let (true, Some(h)) = (clear_closing, &r.closing_hit) {
            a.closing_rejected += 1;
            *a.closing_hits
                .entry(format!("{} link {} with {}", h.finger, h.link, h.with))
                .or_insert(0) += 1;
            continue;
        }
        if a.first_grasp_s.is_none() {
            a.first_grasp_s = Some(at.done_at_s);
        }
        a.kept.push((k, last.epsilon));
    }
    a
}

impl Planner<'_> {
    /// Plans: tries the approaches on `threads` threads and returns the
    /// ranked, distinct force-closure grasps (see the module docs).
    pub fn run(&self, threads: usize) -> Result<PlanReport, PlanError> {
        self.run_cached(threads, &mut AttemptCache::default())
    }

    /// [`Planner::run`], taking the attempts `cache` holds from an earlier
    /// run of this planner with fewer attempts and leaving this run's
    /// attempts in it (see [`AttemptCache`]).
    pub fn run_cached(
        &self,
        threads: usize,
        cache: &mut AttemptCache,
    ) -> Result<PlanReport, PlanError> {
        let t0 = Instant::now();
        let key = self.cache_key();
        let same = cache
            .key
            .as_ref()
            .is_some_and(|(k, hand)| *k == key && hand == self.hand);
        if !same {
            *cache = AttemptCache {
                key: Some((key, self.hand.clone())),
                done: Vec::new(),
            };
        }
        let prep = self.prepare()?;
        let attempts = self.attempts(&prep, threads, t0, &cache.done)?;
        let admitted = admit(&attempts.done, self.settings.clear_closing);
        let candidates: Vec<rank::Candidate> = admitted
            .kept
            .iter()
            .map(|&(k, epsilon)| rank::Candidate {
                epsilon,
                attempt: k,
                palm: attempts.done[k]
                    .palm
                    .expect("admitted attempts have a palm"),
            })
            .collect();
        let kept = rank::distinct(
            &candidates,
            self.settings.grasps,
            prep.min_distance,
            self.settings.min_angle_deg,
        );
        let kept: Vec<(usize, f64)> = kept.iter().map(|&i| admitted.kept[i]).collect();
        let report = self.report(prep, &attempts, admitted, &kept, threads, t0);
        if attempts.done.len() > cache.done.len() {
            cache.done = attempts.done;
        }
        Ok(report)
    }

    /// prepare: the hand analysis (open posture, order, extent, tolerance
    /// scale, approach axis), the object's size, warnings, and the surface
    /// samples the attempts use.
    fn prepare(&self) -> Result<Prepared, PlanError> {
        let set = &self.settings;
        let hand = self.hand;
        let (mut profiles, replaced) = open_profiles(hand);
        if let Some(n) = set.steps {
            for p in profiles.iter_mut().flatten() {
                p.steps = n;
            }
        }
        let axis = match set.palm_axis {
            Some(a) => crate::geom::normalize(a),
            None => approach_axis(hand),
        };
        // The order's closing directions lie in the palm plane of the axis
        // used (a given `palm_axis` too: before, always the inferred one).
        let order = auto_order(hand, &profiles, axis);
        let extent = hand_extent(hand, &profiles);
        let f = length_scale(extent);
        let aim = hand::aim_point(hand, axis);
        let radius = object_radius(self.object);
        let mut warnings: Vec<String> = size_warning(hand, extent, radius)
            .map(|w| format!("{}: {w}", self.object_name))
            .into_iter()
            .collect();
        if !self.object.is_closed() {
            warnings.push(format!(
                "{}: the mesh is not closed ({} open edges): planned on as is — contacts and penetration are tested on its triangles, a link is wholly inside it only where the surface winds more than half around the link's centre (generalized winding number)",
                self.object_name,
                self.object.open_edge_count()
            ));
        }
        let rolls = set.rolls.max(1);
        let standoffs = if set.standoffs.is_empty() {
            vec![0.0]
        } else {
            set.standoffs.clone()
        };
        let samples = approach::surface_samples(
            self.object,
            set.seed,
            set.attempts.div_ceil(rolls * standoffs.len()),
            set.approach_cone.as_ref(),
        );
        if samples.is_empty() {
            return Err(PlanError::NoSurface(match set.approach_cone {
                Some(c) => format!(
                    "no triangle of {} faces within {}° of the approach cone's direction {:?}",
                    self.object_name, c.max_deg, c.dir
                ),
                None => format!("{}: the mesh has no triangle with area", self.object_name),
            }));
        }
        Ok(Prepared {
            profiles,
            replaced,
            order,
            extent,
            f,
            search: scaled_search(f),
            axis,
            aim,
            radius,
            warnings,
            min_distance: set.min_distance.unwrap_or(0.1 * radius),
            rolls,
            standoffs,
            samples,
        })
    }

    /// attempts: every attempt `0..attempts` on `threads` threads (each with
    /// its own object queries): the palm placed, both stages run, the links
    /// checked at the grasp. The finished prefix in index order.
    fn attempts(
        &self,
        prep: &Prepared,
        threads: usize,
        t0: Instant,
        prior: &[Attempt],
    ) -> Result<Attempts, PlanError> {
        let set = &self.settings;
        let palm_body = ConvexBody::from_geometry(&self.hand.palm);
        let starts = hand::StartCheck::new(self.hand);
        let file_starts = self.hand.profile_starts();
        let stopped = AtomicBool::new(false);
        let go_on = || match set.time_budget_s {
            Some(b) if t0.elapsed().as_secs_f64() >= b => {
                stopped.store(true, Ordering::Relaxed);
                false
            }
            _ => true,
        };
        let init = || -> Result<(Target, Environment), PlanError> {
            let target = Target::new(self.object, &IDENTITY)?;
            let mut obstacles = Environment::default();
            for (pose, g) in &self.obstacles {
                obstacles.push(pose_of(pose), ConvexBody::from_geometry(g));
            }
            Ok((target, obstacles))
        };
        // Overlap a link may have and still count as touching, not inside.
        let tol = 0.1 * prep.search.contact_distance;
        let work = |(target, obstacles): &mut (Target, Environment), k: usize| {
            if let Some(a) = prior.get(k) {
                return Ok(a.clone());
            }
            let approach = prep.approach(k);
            let ta = Instant::now();
            target.clear_hints();
            let placement = approach::Placement {
                target,
                obstacles,
                palm: &palm_body,
                axis: prep.axis,
                aim: prep.aim,
                reach: prep.radius + prep.extent,
                f: prep.f,
            };
            let palm = placement.palm(&approach);
            let mut profiles = prep.profiles.clone();
            let opened = match (&palm, set.open_inside) {
                (Some(p), true) => starts.open_clear_of(&mut profiles, p, target),
                _ => Vec::new(),
            };
            let now: Vec<Vec<f64>> = profiles
                .iter()
                .map(|ps| ps.iter().map(|p| p.start).collect())
                .collect();
            // A link inside the object (or an obstacle) at the open posture
            // stays there: every sweep that would move it starts in
            // interference, so the search cannot take it out and the attempt
            // would be rejected at the grasp (`inside_rejected`) after the
            // whole search — measured 2026-12-22 on the thesis hands × rook
            // and rabbit, 384 attempts: each of the 172 attempts with a link
            // inside at the open posture had it inside at the grasp, none
            // other did. The attempt ends here instead.
            let open_inside =
                palm.and_then(|p| self.link_inside(&starts, target, obstacles, &p, &now, tol));
            let pregrasp = (now != file_starts).then(|| {
                self.hand
                    .fingers
                    .iter()
                    .zip(now)
                    .map(|(f, q)| (f.name.clone(), q))
                    .collect()
            });
            let result = match palm {
                None => None,
                Some(_) if open_inside.is_some() => None,
                Some(palm) => {
                    let input = PlanInput {
                        hand: self.hand,
                        object: self.object,
                        object_pose: IDENTITY,
                        palm,
                        order: prep.order.clone(),
                        profiles,
                        spec: self.spec,
                        mu: self.mu,
                        torque_scale: self.torque_scale,
                        search: prep.search,
                        volume: false,
                        obstacles: self.obstacles.clone(),
                        clear_closing: set.clear_closing,
                    };
                    Some(run_stages(&input, target, set.improve)?)
                }
            };
            let inside = match (&result, palm) {
                (Some(r), Some(palm)) => {
                    self.link_inside(&starts, target, obstacles, &palm, &r.final_joints, tol)
                }
                _ => None,
            };
            Ok(Attempt {
                inside,
                open_inside,
                pregrasp,
                opened,
                palm,
                result,
                time_s: ta.elapsed().as_secs_f64(),
                done_at_s: t0.elapsed().as_secs_f64(),
                approach,
            })
        };
        let done = crate::util::ordered_map(set.attempts, threads, init, work, go_on)?;
        Ok(Attempts {
            stopped: stopped.load(Ordering::Relaxed) && done.len() < set.attempts,
            done,
        })
    }

    /// What an [`AttemptCache`] must have been filled under, besides the
    /// hand (compared whole): everything else an attempt's outcome depends
    /// on (the settings but their attempt count, grasps wanted and time
    /// budget; the object, obstacles and contact model, by content).
    fn cache_key(&self) -> String {
        let settings = PlanSettings {
            attempts: 0,
            grasps: 0,
            max_attempts: None,
            time_budget_s: None,
            ..self.settings.clone()
        };
        // FNV-1a over the hand's and the object's full descriptions.
        let fnv = |bytes: &mut dyn Iterator<Item = u64>| {
            bytes.fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                (h ^ b).wrapping_mul(0x100_0000_01b3)
            })
        };
        let object = fnv(&mut self
            .object
            .vertices
            .iter()
            .flat_map(|v| v.map(f64::to_bits))
            .chain(self.object.triangles.iter().flat_map(|t| t.map(u64::from))));
        format!(
            "{settings:?} {:?} {} {:?} {:?} {object:x}",
            self.spec, self.mu, self.torque_scale, self.obstacles,
        )
    }

    /// The first link of the hand at `joints` that is inside the object (by
    /// more than a tenth of the contact distance: see [`deeper_than`]) or an
    /// obstacle (the search checks the fingers it uses; the others stand at
    /// their open posture unchecked).
    fn link_inside(
        &self,
        starts: &hand::StartCheck,
        target: &Target,
        obstacles: &Environment,
        palm: &Mat4,
        joints: &[Vec<f64>],
        tol: f64,
    ) -> Option<String> {
        self.hand.fingers.iter().enumerate().find_map(|(f, fin)| {
            starts
                .first_link(f, palm, &joints[f], |b, p| {
                    deeper_than(target, b, p, tol)
                        || (!obstacles.is_empty() && obstacles.intersects(b, p))
                })
                .map(|k| format!("{} link {k}", fin.name))
        })
    }

    /// report: the last stage, with the kept attempts `(index, ε)` as
    /// ranked grasps.
    fn report(
        &self,
        prep: Prepared,
        attempts: &Attempts,
        admitted: Admitted,
        kept: &[(usize, f64)],
        threads: usize,
        t0: Instant,
    ) -> PlanReport {
        let hand = self.hand;
        let names = |ix: &[usize]| ix.iter().map(|&i| hand.fingers[i].name.clone()).collect();
        let grasps = kept
            .iter()
            .enumerate()
            .map(|(i, &(k, eps))| {
                let a = &attempts.done[k];
                let r = a.result.clone().expect("kept attempts have a result");
                let palm = a.palm.expect("kept attempts have a palm");
                Grasp {
                    rank: Some(i + 1),
                    epsilon: Some(eps),
                    time_s: Some(a.time_s),
                    approach: Some(a.approach.clone()),
                    pregrasp: a.pregrasp.clone(),
                    // The palm as the file gives it to `simrun validate`:
                    // physics in the loop then validates the written grasp.
                    palm: crate::synthesis::PalmPose::as_written(palm),
                    ..Grasp::from_result(hand, palm, r, self.spec, self.mu)
                }
            })
            .collect();
        let set = &self.settings;
        PlanReport {
            hand: hand.name.clone(),
            object: self.object_name.clone(),
            seed: set.seed,
            threads: threads.max(1),
            attempts: attempts.done.len(),
            attempts_requested: set.attempts,
            stopped_by_budget: attempts.stopped,
            time_s: t0.elapsed().as_secs_f64(),
            force_closure_attempts: admitted.kept.len()
                + admitted.closing_rejected
                + admitted.inside_rejected,
            unplaced_attempts: admitted.unplaced,
            closing_rejected: admitted.closing_rejected,
            closing_blocked_candidates: admitted.closing_blocked_candidates,
            opened_inside: admitted
                .opened
                .iter()
                .map(|(&f, &n)| (hand.fingers[f].name.clone(), n))
                .collect(),
            inside_rejected: admitted.inside_rejected,
            open_inside_rejected: admitted.open_rejected,
            closing_hits: admitted.closing_hits,
            first_grasp_s: admitted.first_grasp_s,
            search_order: names(&prep.order),
            open_posture: hand
                .fingers
                .iter()
                .zip(&prep.profiles)
                .map(|(fi, ps)| (fi.name.clone(), ps.iter().map(|p| p.start).collect()))
                .collect(),
            open_posture_replaced: names(&prep.replaced),
            length_scale: prep.f,
            min_distance: prep.min_distance,
            min_angle_deg: set.min_angle_deg,
            warnings: prep.warnings,
            validation: None,
            grasps,
            order: prep.order,
            profiles: prep.profiles,
        }
    }
}

/// Half the largest distance of `object`'s vertices from its bounding-box
/// centre (object units).
fn object_radius(object: &TriMesh) -> f64 {
    let (lo, hi) = object.bbox();
    let centre = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
    object
        .vertices
        .iter()
        .map(|v| norm([v[0] - centre[0], v[1] - centre[1], v[2] - centre[2]]))
        .fold(0.0, f64::max)
}

/// The warning for an object whose size is implausible for the hand: more
/// than 20× or less than 1/20 of the hand's span (`extent`, hand units, open
/// posture); `radius` is the object's half-size in the same units.
fn size_warning(hand: &Hand, extent: f64, radius: f64) -> Option<String> {
    let across = 2.0 * radius;
    (extent > 0.0 && (across > 20.0 * extent || across < extent / 20.0)).then(|| {
        let r = across / extent;
        let ratio = if r >= 1.0 {
            format!("{r:.0}×")
        } else {
            format!("1/{:.0} of", 1.0 / r)
        };
        format!(
            "the object ({across:.4} across) is {ratio} the hand's span ({extent:.4}): implausible for the hand (its file is in {} length units per metre) — check --scale and the units",
            hand.length_unit
        )
    })
}

/// [`size_warning`] for `hand` in its open posture and `object` (both in the
/// hand's length units): `None` when the object is between 1/20 and 20
/// times the hand's span.
pub fn implausible_size(hand: &Hand, object: &TriMesh) -> Option<String> {
    let (profiles, _) = open_profiles(hand);
    size_warning(hand, hand_extent(hand, &profiles), object_radius(object))
}

/// Whether `body` at `pose` overlaps the object by more than `tol`: it
/// intersects, and moving it by `tol` along the object's normal at its
/// contacts (either way) does not free it. A link a sweep stopped on a face
/// touches it to rounding: a slide's flat jaw on a flat face lands at
/// distance 0, which a sharp piece's intersection test counts as overlap
/// (measured: every force closure of a box-jawed parallel gripper on a cube
/// was dropped as inside at the grasp). Deeper overlaps stay overlaps.
fn deeper_than(
    target: &Target,
    body: &ConvexBody,
    pose: &parry3d_f64::math::Pose,
    tol: f64,
) -> bool {
    if !target.intersects(body, pose) {
        return false;
    }
    let contacts = target.contacts(body, pose, tol);
    if contacts.is_empty() || tol <= 0.0 {
        return true;
    }
    let mut n = [0.0; 3];
    for (_, c) in &contacts {
        for (a, b) in n.iter_mut().zip(c) {
            *a += b;
        }
    }
    let len = norm(n);
    if len < 1e-12 {
        return true;
    }
    [tol, -tol].iter().all(|s| {
        let d = crate::geom::v3([n[0] * s / len, n[1] * s / len, n[2] * s / len]);
        let moved = parry3d_f64::math::Pose::from_translation(d) * *pose;
        target.intersects(body, &moved)
    })
}
