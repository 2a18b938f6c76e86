//! GJK distance from an arbitrary point to a convex set in N dimensions
//! (thesis §4.1, eq. 4.4–4.7, Alg. 4.1).
//!
//! Written by hand: the GJK implementations in parry and friends are 2-D/3-D
//! only, and the thesis needs the 6-D wrench space. The simplex sub-problem
//! (Johnson's distance sub-algorithm, eq. 4.4) is solved by the affine system
//! of eq. 4.4 on the current vertex set; where some barycentric coordinates are
//! non-positive, we recurse on the faces opposite those vertices and keep the
//! closest (the thesis drops all of them at once, which can miss the closest
//! face; the recursion is exact: the constrained minimiser always lies on a face
//! opposite a vertex with a negative affine coordinate).

use super::linalg::{dot, solve_in_place};
use super::support::SupportMap;

/// Result of [`gjk_distance`].
#[derive(Debug, Clone, PartialEq)]
pub struct GjkResult {
    /// `d(p, C)`: 0 when `p` lies in `C` (within tolerance).
    pub distance: f64,
    /// The point of `C` closest to `p`.
    pub closest: Vec<f64>,
    /// Vertices (support points) of the final simplex, flat.
    pub simplex: Vec<f64>,
    /// Number of GJK iterations (support queries).
    pub iterations: usize,
}

/// Options for [`gjk_distance`].
#[derive(Debug, Clone, Copy)]
pub struct GjkOptions {
    /// Absolute termination tolerance `ε_abs` of eq. 4.7 (same units as the points).
    pub eps_abs: f64,
    /// Relative tolerance: stop when the duality gap is below `eps_rel · ‖p − v‖`.
    pub eps_rel: f64,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for GjkOptions {
    fn default() -> Self {
        Self {
            eps_abs: 1e-12,
            eps_rel: 1e-12,
            max_iter: 500,
        }
    }
}

/// Closest point of the simplex with vertices `verts` (flat, `m × d`) to `p`.
///
/// Returns `(squared distance, barycentric weights)`; weights of dropped
/// vertices are zero. Exact recursive Johnson sub-algorithm (see module doc).
pub fn closest_on_simplex(verts: &[f64], d: usize, p: &[f64]) -> (f64, Vec<f64>) {
    let m = verts.len() / d;
    assert!((1..=16).contains(&m));
    // x_i = y_i - p, so the task is the min-norm point of conv{x_i}.
    let x: Vec<f64> = verts
        .chunks_exact(d)
        .flat_map(|y| y.iter().zip(p).map(|(a, b)| a - b))
        .collect();
    let scale = x.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(f64::MIN_POSITIVE);
    let full: u32 = (1u32 << m) - 1;
    let mut visited = vec![false; 1usize << m];
    let mut best = (f64::INFINITY, vec![0.0; m]);
    recurse(&x, d, m, full, scale, &mut visited, &mut best);
    best
}

fn recurse(
    x: &[f64],
    d: usize,
    m: usize,
    mask: u32,
    scale: f64,
    visited: &mut [bool],
    best: &mut (f64, Vec<f64>),
) {
    if visited[mask as usize] {
        return;
    }
    visited[mask as usize] = true;
    let idx: Vec<usize> = (0..m).filter(|i| mask & (1 << i) != 0).collect();
    let k = idx.len();
    let lam = if k == 1 {
        Some(vec![1.0])
    } else {
        // Eq. 4.4 with p at the origin: [1 … 1; (x_i − x_1)·x_j] λ = [1; 0 …].
        let mut a = vec![0.0; k * k];
        let mut b = vec![0.0; k];
        for j in 0..k {
            a[j] = 1.0;
        }
        b[0] = 1.0;
        let x1 = &x[idx[0] * d..idx[0] * d + d];
        for r in 1..k {
            let xi = &x[idx[r] * d..idx[r] * d + d];
            for j in 0..k {
                let xj = &x[idx[j] * d..idx[j] * d + d];
                let mut s = 0.0;
                for t in 0..d {
                    s += (xi[t] - x1[t]) * xj[t];
                }
                a[r * k + j] = s;
            }
        }
        if solve_in_place(&mut a, &mut b, k, 1e-14 * scale * scale) {
            Some(b)
        } else {
            None
        }
    };
    match lam {
        Some(l) if l.iter().all(|&v| v > 0.0) => {
            let mut v = vec![0.0; d];
            for (w, &i) in l.iter().zip(&idx) {
                for t in 0..d {
                    v[t] += w * x[i * d + t];
                }
            }
            let d2 = dot(&v, &v);
            if d2 < best.0 {
                let mut full = vec![0.0; m];
                for (w, &i) in l.iter().zip(&idx) {
                    full[i] = *w;
                }
                *best = (d2, full);
            }
        }
        other => {
            for (pos, &i) in idx.iter().enumerate() {
                let drop = match &other {
                    Some(l) => l[pos] <= 0.0,
                    None => true, // affinely dependent: try every face
                };
                if drop {
                    recurse(x, d, m, mask & !(1 << i), scale, visited, best);
                }
            }
        }
    }
}

/// GJK distance `d(p, C)` (eq. 4.6) and the closest point, for any [`SupportMap`].
///
/// `warm` optionally seeds the simplex with points of `C` (flat), e.g. the
/// simplex of a previous call during ray shooting. The termination test is
/// the duality gap `(p − v)·(w − v) ≤ max(ε_abs, ε_rel‖p − v‖)·‖p − v‖`, which is
/// eq. 4.7 written for an arbitrary query point `p`.
pub fn gjk_distance<S: SupportMap + ?Sized>(
    set: &S,
    p: &[f64],
    warm: Option<&[f64]>,
    opts: GjkOptions,
) -> GjkResult {
    let d = set.dim();
    let mut simplex: Vec<f64> = Vec::with_capacity((d + 1) * d);
    let mut v = vec![0.0; d];
    let mut w = vec![0.0; d];
    match warm {
        Some(ws) if !ws.is_empty() => {
            simplex.extend_from_slice(ws);
            let (_, lam) = closest_on_simplex(&simplex, d, p);
            reduce(&mut simplex, &lam, d, &mut v);
        }
        _ => {
            // Arbitrary start: the support point in the direction of p.
            set.support(p, &mut w);
            simplex.extend_from_slice(&w);
            v.copy_from_slice(&w);
        }
    }
    let mut dir = vec![0.0; d];
    let mut last = f64::INFINITY;
    let mut iterations = 0;
    loop {
        for t in 0..d {
            dir[t] = p[t] - v[t];
        }
        let dist = dot(&dir, &dir).sqrt();
        if dist <= opts.eps_abs || simplex.len() / d > d {
            return GjkResult {
                distance: if simplex.len() / d > d { 0.0 } else { dist },
                closest: v,
                simplex,
                iterations,
            };
        }
        if iterations >= opts.max_iter || dist >= last {
            return GjkResult {
                distance: dist.min(last),
                closest: v,
                simplex,
                iterations,
            };
        }
        last = dist;
        iterations += 1;
        let hw = set.support(&dir, &mut w);
        let gap = hw - dot(&dir, &v);
        if gap <= opts.eps_abs.max(opts.eps_rel * dist) * dist {
            return GjkResult {
                distance: dist,
                closest: v,
                simplex,
                iterations,
            };
        }
        simplex.extend_from_slice(&w);
        let (_, lam) = closest_on_simplex(&simplex, d, p);
        reduce(&mut simplex, &lam, d, &mut v);
    }
}

/// Keeps the vertices with positive weight and writes the convex combination to `v`.
fn reduce(simplex: &mut Vec<f64>, lam: &[f64], d: usize, v: &mut [f64]) {
    v.iter_mut().for_each(|x| *x = 0.0);
    let mut kept = Vec::with_capacity(simplex.len());
    for (i, &l) in lam.iter().enumerate() {
        if l > 0.0 {
            let y = &simplex[i * d..(i + 1) * d];
            for t in 0..d {
                v[t] += l * y[t];
            }
            kept.extend_from_slice(y);
        }
    }
    *simplex = kept;
}
