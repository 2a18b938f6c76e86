//! Force closure (thesis §3.3, eq. 3.22–3.23) and grasp quality (§3.4).

use super::wrench::WrenchSpace;
use crate::convex::{
    convex_hull, largest_ball, linalg, BallResult, HullError, HullOptions, PointSet,
};

/// Relative tolerance of the rank test (of the largest wrench norm).
pub const RANK_TOL: f64 = 1e-10;

/// Outcome of the ray-shooting force-closure test.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceClosure {
    /// Origin strictly inside `W` (and `rank(W) = 6`).
    pub force_closure: bool,
    /// Linear rank of the wrench set.
    pub rank: usize,
    /// `|w_c|`, the distance from the centroid to the origin.
    pub centroid_distance: f64,
    /// `|w_c z|`: distance from the centroid to the boundary along the ray to the
    /// origin (a bound when the search stopped early); `None` when not shot.
    pub boundary_distance: Option<f64>,
    /// Ray-shooting iterations.
    pub ray_iterations: usize,
    /// GJK iterations over all ray-shooting steps.
    pub gjk_iterations: usize,
    /// False when ray shooting or GJK stopped at an iteration cap: force
    /// closure is then not claimed (`force_closure` is false).
    pub converged: bool,
}

/// Force closure of the point set `w` (6-D wrenches) by ray shooting.
///
/// The ray starts at the centroid `w_c` of the generating wrenches (eq. 3.22:
/// with equal edge counts per contact this is the mean of the contacts' normal
/// wrenches; we drop the thesis's `1/(p+1)` origin weight, which can put `w_c`
/// outside `W`) and runs towards the origin; the grasp is force closure when
/// the boundary is strictly farther than the origin, `|w_c O| < |w_c z|`
/// (eq. 3.23), and the wrenches span all six dimensions. A centroid at the
/// origin (undefined ray) is force closure exactly when the rank is 6.
pub fn force_closure_points(w: &PointSet) -> ForceClosure {
    force_closure_capped(w, crate::convex::RAY_MAX_ITER, 500)
}

/// [`force_closure_points`] with explicit ray-shooting and GJK iteration caps.
pub fn force_closure_capped(
    w: &PointSet,
    ray_max_iter: usize,
    gjk_max_iter: usize,
) -> ForceClosure {
    let rank = linalg::rank(w.as_flat(), 6, RANK_TOL);
    let mut out = ForceClosure {
        force_closure: false,
        rank,
        centroid_distance: 0.0,
        boundary_distance: None,
        ray_iterations: 0,
        gjk_iterations: 0,
        converged: true,
    };
    if rank < 6 {
        return out;
    }
    let scale = w.scale();
    let wc = w.mean();
    let dc = linalg::norm(&wc);
    out.centroid_distance = dc;
    if dc <= 1e-12 * scale {
        out.force_closure = true;
        return out;
    }
    let u: Vec<f64> = wc.iter().map(|x| -x / dc).collect();
    let margin = 1e-9 * scale;
    let r = crate::convex::ray_shoot_capped(
        w,
        &wc,
        &u,
        1e-10 * scale,
        Some(dc + margin),
        ray_max_iter,
        gjk_max_iter,
    );
    out.boundary_distance = Some(r.t);
    out.ray_iterations = r.iterations;
    out.gjk_iterations = r.gjk_iterations;
    out.converged = r.converged;
    // An unconverged boundary distance is no proof: FC is not claimed from it.
    out.force_closure = r.converged && !r.stopped_early && r.t > dc + margin;
    out
}

/// Force closure of a wrench space (see [`force_closure_points`]).
pub fn force_closure(ws: &WrenchSpace) -> ForceClosure {
    force_closure_points(&ws.points())
}

/// Options for [`evaluate`].
#[derive(Debug, Clone, Copy)]
pub struct QualityOptions {
    /// Also build the full hull for the volume of `W` (costly for large sets).
    pub volume: bool,
    /// Hull tolerances and facet budget.
    pub hull: HullOptions,
}

impl Default for QualityOptions {
    fn default() -> Self {
        Self {
            volume: true,
            hull: HullOptions::default(),
        }
    }
}

/// Force closure and quality of a grasp's wrench space.
#[derive(Debug, Clone, PartialEq)]
pub struct Quality {
    /// Ray-shooting force closure.
    pub force_closure: bool,
    /// Largest-ball (Ferrari–Canny) radius ε about the origin; 0 when not FC.
    pub epsilon: f64,
    /// 6-D volume of `W` (0 when rank < 6); `None` when not requested.
    pub volume: Option<f64>,
    /// Linear rank of the wrenches.
    pub rank: usize,
    /// Number of wrenches.
    pub n_wrenches: usize,
    /// Torque scale `s` used.
    pub torque_scale_used: f64,
    /// Details of the FC test.
    pub closure: ForceClosure,
    /// Details of the incremental ε computation.
    pub ball: BallResult,
}

/// Evaluates FC (ray shooting), ε (incremental largest ball) and optionally the volume.
pub fn evaluate(ws: &WrenchSpace, opts: QualityOptions) -> Result<Quality, HullError> {
    let pts = ws.points();
    evaluate_points(&pts, ws.torque_scale, opts)
}

/// [`evaluate`] on raw 6-D wrench points.
pub fn evaluate_points(
    pts: &PointSet,
    torque_scale: f64,
    opts: QualityOptions,
) -> Result<Quality, HullError> {
    let closure = force_closure_points(pts);
    // Fewer than 7 points (or rank < 6) come back as "not full-dimensional", ε 0.
    let ball = largest_ball(pts, opts.hull)?;
    let volume = if opts.volume {
        Some(if closure.rank == 6 && pts.len() >= 7 {
            convex_hull(pts, opts.hull)?.volume
        } else {
            0.0
        })
    } else {
        None
    };
    Ok(Quality {
        force_closure: closure.force_closure,
        epsilon: if closure.force_closure {
            ball.epsilon
        } else {
            0.0
        },
        volume,
        rank: closure.rank,
        n_wrenches: pts.len(),
        torque_scale_used: torque_scale,
        closure,
        ball,
    })
}
