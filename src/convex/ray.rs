//! Ray shooting (thesis §4.2, eq. 4.8, Alg. 4.2): where a ray from an interior
//! point leaves a convex set, found by repeated GJK distance queries.

use super::gjk::{gjk_distance, GjkOptions};
use super::linalg::dot;
use super::support::SupportMap;

/// Result of [`ray_shoot`].
#[derive(Debug, Clone, PartialEq)]
pub struct RayResult {
    /// Distance `t` along the unit direction from the ray's origin to the boundary point.
    pub t: f64,
    /// The boundary point `z(u, C)`.
    pub z: Vec<f64>,
    /// Ray-shooting iterations (GJK calls).
    pub iterations: usize,
    /// Total GJK iterations over all calls.
    pub gjk_iterations: usize,
    /// Set when the search stopped early because `t` fell below `stop_below`.
    pub stopped_early: bool,
    /// False when the iteration cap (or a GJK call's cap) ended the search
    /// before the tolerance: `t` is then not the boundary distance.
    pub converged: bool,
}

/// Most ray-shooting steps of [`ray_shoot`].
pub const RAY_MAX_ITER: usize = 1000;

/// Shoots the ray `R(u) = v_c + t·u, t ≥ 0` from `v_c` (assumed inside `C`) and
/// returns where it crosses the boundary of `C`.
///
/// `u` must be a unit vector. Starts at `b_0 = v_c + (u·(s_C(u) − v_c))·u`, on the
/// supporting hyperplane with normal `u`, and iterates eq. 4.8 until `d(b_k, C) ≤ eps`.
/// If `stop_below` is given, stops as soon as the (decreasing) upper bound `t_k`
/// drops to or below it: the boundary is then known to be no farther than that.
pub fn ray_shoot<S: SupportMap + ?Sized>(
    set: &S,
    vc: &[f64],
    u: &[f64],
    eps: f64,
    stop_below: Option<f64>,
) -> RayResult {
    ray_shoot_capped(set, vc, u, eps, stop_below, RAY_MAX_ITER, 500)
}

/// [`ray_shoot`] with explicit caps: at most `max_iter` steps of at most
/// `gjk_max_iter` GJK iterations each; hitting either sets `converged: false`.
pub fn ray_shoot_capped<S: SupportMap + ?Sized>(
    set: &S,
    vc: &[f64],
    u: &[f64],
    eps: f64,
    stop_below: Option<f64>,
    max_iter: usize,
    gjk_max_iter: usize,
) -> RayResult {
    let d = set.dim();
    let mut s = vec![0.0; d];
    let h = set.support(u, &mut s);
    let mut t = h - dot(u, vc);
    let opts = GjkOptions {
        eps_abs: eps * 0.5,
        eps_rel: 1e-9,
        max_iter: gjk_max_iter,
    };
    let mut converged = true;
    let mut b: Vec<f64> = vc.iter().zip(u).map(|(c, ui)| c + t * ui).collect();
    let mut warm: Option<Vec<f64>> = Some(s.clone());
    let mut iterations = 0;
    let mut gjk_iterations = 0;
    loop {
        if let Some(lim) = stop_below {
            if t <= lim {
                return RayResult {
                    t,
                    z: b,
                    iterations,
                    gjk_iterations,
                    stopped_early: true,
                    converged,
                };
            }
        }
        if t <= 0.0 {
            return RayResult {
                t: 0.0,
                z: vc.to_vec(),
                iterations,
                gjk_iterations,
                stopped_early: false,
                converged,
            };
        }
        let g = gjk_distance(set, &b, warm.as_deref(), opts);
        iterations += 1;
        gjk_iterations += g.iterations;
        converged &= g.converged;
        if g.distance > eps && iterations >= max_iter {
            converged = false;
        }
        if g.distance <= eps || iterations >= max_iter {
            return RayResult {
                t: dot(u, &g.closest) - dot(u, vc),
                z: g.closest,
                iterations,
                gjk_iterations,
                stopped_early: false,
                converged,
            };
        }
        let denom: f64 = b
            .iter()
            .zip(&g.closest)
            .zip(u)
            .map(|((bi, vi), ui)| (bi - vi) * ui)
            .sum();
        if denom <= 0.0 {
            // b is not beyond the set along u (numerical corner): the ray leaves at v_c.
            return RayResult {
                t: dot(u, &g.closest) - dot(u, vc),
                z: g.closest,
                iterations,
                gjk_iterations,
                stopped_early: false,
                converged,
            };
        }
        let step = g.distance * g.distance / denom;
        t -= step;
        for (bi, ui) in b.iter_mut().zip(u) {
            *bi -= step * ui;
        }
        warm = Some(g.simplex);
    }
}
