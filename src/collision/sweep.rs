//! The CCDTest (thesis §4.5.1): bodies swept about one joint axis (or along
//! it), conservative advancement specialised to rotation, finished by bisection.

use super::{ConvexBody, Obstacle};
use crate::geom::v3;
use parry3d_f64::math::{Pose, Rotation};

/// The three outcomes of a CCD test (thesis §4.5.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepFlag {
    /// Some body overlaps (or lies inside) the obstacle at the start.
    InterferenceAtStart,
    /// No contact over the whole sweep.
    CollisionFree,
    /// First contact at `t`.
    TocFound,
}

/// Result of a sweep: the flag and the time of contact `t ∈ [0, 1]` (1 when free).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepResult {
    /// Outcome.
    pub flag: SweepFlag,
    /// Time of contact (fraction of the sweep); the last separated time found.
    pub t: f64,
    /// Conservative-advancement iterations.
    pub iterations: u32,
    /// False when the iteration cap ended the sweep (reported as collision free).
    pub converged: bool,
}

/// Most conservative-advancement iterations of one sweep (each advances `t`
/// by at least `min_step`, so a finite sweep ends long before).
pub const MAX_SWEEP_ITER: u32 = 100_000;

/// Sweep tolerances.
#[derive(Debug, Clone, Copy)]
pub struct SweepOptions {
    /// Smallest advancement step (fraction of the sweep); below it the sweep steps
    /// by this much and tests intersection, then bisects.
    pub min_step: f64,
    /// Bisection precision in `t` (1e-6: the tests ask for agreement to 1e-5).
    pub t_tol: f64,
    /// Distance at which the bodies count as touching (length units).
    pub touch: f64,
    /// Distance each advancement step leaves between the bodies (length
    /// units; < `touch`). [`sweep`] sets it to `touch / 2` for a slide: a
    /// translation's bound is exact, so a step of `d / r` lands a flat face
    /// on a flat face at distance 0 — touching, which the planner's
    /// inside-the-object test counts as overlap for sharp pieces (measured:
    /// every force closure of a box-jawed parallel gripper on a cube
    /// dropped as "inside at the grasp"). A rotation's bound is
    /// conservative and never lands there; 0 keeps it as it was.
    pub backoff: f64,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            min_step: 2.5e-4,
            t_tol: 1e-6,
            touch: 1e-7,
            backoff: 0.0,
        }
    }
}

/// A one-joint motion: a rotation about a world axis through `point` along unit
/// `axis` (revolute), or a translation along `axis` (prismatic, `slide`).
#[derive(Debug, Clone, Copy)]
pub struct Hinge {
    /// A point on the axis (world).
    pub point: [f64; 3],
    /// Unit axis direction (world).
    pub axis: [f64; 3],
    /// Translation along the axis instead of rotation about it.
    pub slide: bool,
}

impl Hinge {
    /// The rigid motion for joint displacement `amount` (radians, or length when sliding).
    pub fn motion(&self, amount: f64) -> Pose {
        if self.slide {
            return Pose::from_translation(v3(self.axis) * amount);
        }
        let c = v3(self.point);
        let r = Rotation::from_axis_angle(v3(self.axis), amount);
        Pose::from_translation(c) * Pose::from_rotation(r) * Pose::from_translation(-c)
    }

    /// Largest speed of any point of a body (bounding sphere) at `pose` per unit
    /// displacement: its greatest distance from the axis (1 when sliding).
    fn reach(&self, body: &ConvexBody, pose: &Pose) -> f64 {
        if self.slide {
            return 1.0;
        }
        let c = body.world_center(pose) - v3(self.point);
        let a = v3(self.axis);
        (c - a * c.dot(a)).length() + body.radius
    }
}

/// CCDTest (thesis §4.5.1): `bodies` (each at its world pose at the start)
/// rotate together by `angle` radians about `hinge`; the first contact with `obstacle`.
///
/// Conservative advancement specialised to rotation: a point at distance `r`
/// from the axis moves at most `r·|angle|` per unit `t`, so with the current
/// distance `d_i` of body `i` the step `min_i d_i / (r_i·|angle|)` cannot pass
/// through a contact. The bound holds both ways, so a query at `t` clears
/// `[t − s, t + s]` (`s` its safe step): the next query is placed beyond
/// `t + s` where the safe step's trend says its own interval will reach back
/// to `t + s`, and kept only when it does (else the plain step is taken) —
/// a two-sided advancement, 6–16 % fewer instructions in the planner than
/// stepping from `t + s` (BENCHMARKS.md, session 28). When that step falls below `min_step` the sweep steps by
/// `min_step` and tests intersection; the first intersecting step is bisected to
/// `t_tol`. A contact missed this way would have to enter and leave within one
/// `min_step` (a graze shallower than `r·|angle|·min_step`).
pub fn sweep(
    bodies: &[(&ConvexBody, Pose)],
    hinge: &Hinge,
    angle: f64,
    obstacle: &dyn Obstacle,
    opts: &SweepOptions,
) -> SweepResult {
    let bodies: Vec<&(&ConvexBody, Pose)> = bodies.iter().filter(|(b, _)| !b.is_empty()).collect();
    let shapes: Vec<&ConvexBody> = bodies.iter().map(|(b, _)| *b).collect();
    let rates: Vec<f64> = bodies
        .iter()
        .map(|(b, p)| hinge.reach(b, p) * angle.abs())
        .collect();
    let at = |t: f64| -> Vec<Pose> {
        let m = hinge.motion(angle * t);
        bodies.iter().map(|(_, p)| m * p).collect()
    };
    let opts = SweepOptions {
        backoff: if hinge.slide {
            0.5 * opts.touch
        } else {
            opts.backoff
        },
        ..*opts
    };
    sweep_path(&shapes, &at, &rates, obstacle, &opts)
}

/// The CCDTest for any motion: `at(t)` gives every body's world pose for
/// `t ∈ [0, 1]`, and no point of body `i` moves faster than `rates[i]` per
/// unit `t` anywhere on the path (the bound conservative advancement needs;
/// a finger whose coupled joints turn together is such a path). The same
/// advancement, stepping and bisection as [`sweep`], which is this with a
/// rigid rotation. Bodies without pieces must be left out by the caller.
pub fn sweep_path(
    bodies: &[&ConvexBody],
    at: &dyn Fn(f64) -> Vec<Pose>,
    rates: &[f64],
    obstacle: &dyn Obstacle,
    opts: &SweepOptions,
) -> SweepResult {
    if obstacle.is_empty() || bodies.is_empty() {
        return SweepResult {
            flag: SweepFlag::CollisionFree,
            t: 1.0,
            iterations: 0,
            converged: true,
        };
    }
    let hit = |poses: &[Pose]| {
        bodies
            .iter()
            .zip(poses)
            .any(|(b, p)| obstacle.intersects(b, p))
    };
    // The distances at `t` (each body's bound cut off at the remaining sweep)
    // and whether the bodies intersect the obstacle there. The same verdict as
    // `hit`, cheaper: a body the distance query found clear of every surface
    // (beyond `touch`) can only intersect by lying wholly inside.
    // Each body's distance, its bound cut off at `cut` of the sweep's travel.
    let distances_cut = |poses: &[Pose], cut: f64| -> Vec<f64> {
        bodies
            .iter()
            .zip(poses)
            .zip(rates)
            .map(|((b, p), r)| obstacle.distance(b, p, r * cut))
            .collect()
    };
    let distances = |t: f64, poses: &[Pose]| distances_cut(poses, 1.0 - t);
    let probe = |t: f64| -> (Vec<f64>, bool) {
        let poses = at(t);
        let d = distances(t, &poses);
        let hit = if d.iter().all(|&di| di > opts.touch) {
            bodies
                .iter()
                .zip(&poses)
                .any(|(b, p)| obstacle.engulfs(b, p))
        } else {
            hit(&poses)
        };
        (d, hit)
    };
    let (mut dist, at_start) = probe(0.0);
    if at_start {
        return SweepResult {
            flag: SweepFlag::InterferenceAtStart,
            t: 0.0,
            iterations: 0,
            converged: true,
        };
    }
    let mut t = 0.0;
    let mut it = 0;
    // The query before the last: `(t, safe step)`, for the step's trend.
    let mut prev: Option<(f64, f64)> = None;
    loop {
        it += 1;
        let (step, touching) = safe_step(&dist, rates, opts);
        if touching {
            return SweepResult {
                flag: SweepFlag::TocFound,
                t,
                iterations: it,
                converged: true,
            };
        }
        if t + step >= 1.0 {
            return SweepResult {
                flag: SweepFlag::CollisionFree,
                t: 1.0,
                iterations: it,
                converged: true,
            };
        }
        if step >= opts.min_step {
            // `[t − step, t + step]` is clear (the bound holds both ways).
            // Query ahead of its end, where the step's trend says the next
            // clear interval will still reach back to it; if it does, the
            // sweep is clear to there and on, else query at the end.
            let end = t + step;
            if let Some(ahead) = prev.and_then(|(tp, sp)| lookahead(t, step, tp, sp)) {
                let tq = (end + ahead).min(1.0);
                let dq = distances_cut(&at(tq), (1.0 - tq).max(tq - end));
                it += 1;
                let (sq, touch_q) = safe_step(&dq, rates, opts);
                if !touch_q && tq - sq <= end {
                    prev = Some((t, step));
                    t = tq;
                    dist = dq;
                    continue;
                }
                prev = Some((tq, sq));
            } else {
                prev = Some((t, step));
            }
            t = end;
            dist = distances(t, &at(t));
            continue;
        }
        let next = (t + opts.min_step).min(1.0);
        // Below the smallest step: step by it and test; short of the end the
        // test's distances serve the next iteration.
        let (next_dist, next_hit) = if next >= 1.0 {
            (Vec::new(), hit(&at(next)))
        } else {
            probe(next)
        };
        if next_hit {
            let (mut lo, mut hi) = (t, next);
            while hi - lo > opts.t_tol {
                let mid = 0.5 * (lo + hi);
                if hit(&at(mid)) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            // The bisection's free end may touch to rounding: back off by
            // `backoff` at the fastest rate (never behind the last safe `t`).
            if opts.backoff > 0.0 {
                let rmax = rates.iter().fold(0.0f64, |a, &r| a.max(r));
                if rmax > 0.0 {
                    lo = (lo - opts.backoff / rmax).max(t);
                }
            }
            return SweepResult {
                flag: SweepFlag::TocFound,
                t: lo,
                iterations: it,
                converged: true,
            };
        }
        if next >= 1.0 {
            return SweepResult {
                flag: SweepFlag::CollisionFree,
                t: 1.0,
                iterations: it,
                converged: true,
            };
        }
        t = next;
        dist = next_dist;
        if it > MAX_SWEEP_ITER {
            return SweepResult {
                flag: SweepFlag::CollisionFree,
                t: 1.0,
                iterations: it,
                converged: false,
            };
        }
    }
}

/// The step every body can take safely from distances `dist` at speed
/// bounds `rates` (the least `(d − backoff) / r`), and whether one touches.
fn safe_step(dist: &[f64], rates: &[f64], opts: &SweepOptions) -> (f64, bool) {
    let mut step = f64::INFINITY;
    let mut touching = false;
    for (d, r) in dist.iter().zip(rates) {
        if *d <= opts.touch {
            touching = true;
        }
        if *r > 0.0 {
            step = step.min((d - opts.backoff) / r);
        }
    }
    (step, touching)
}

/// How far beyond the clear interval's end `t + step` to query next, from
/// the safe steps at `t` and at an earlier query `tp` (`sp`): the safe step
/// taken as changing at their slope σ (≥ −1, the bound's worst case), the
/// query `δ` beyond the end whose own interval reaches back to it with a
/// quarter to spare — `δ = κ s (1 + σ) / (1 − κ σ)`, κ = 0.75, at most twice
/// `step` — or `None` when that is under a tenth of `step` (a plain step).
fn lookahead(t: f64, step: f64, tp: f64, sp: f64) -> Option<f64> {
    const KAPPA: f64 = 0.75;
    if tp == t {
        return None;
    }
    let sigma = ((step - sp) / (t - tp)).max(-1.0);
    let delta = (KAPPA * step * (1.0 + sigma) / (1.0 - KAPPA * sigma).max(1e-3)).min(2.0 * step);
    (delta > 0.1 * step).then_some(delta)
}
