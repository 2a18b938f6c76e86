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
    /// False when the iteration cap stopped the search before its tolerance
    /// (the distance is then only an upper bound).
    pub converged: bool,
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

/// Largest simplex (vertex count) the Johnson sub-algorithm accepts.
pub const MAX_SIMPLEX: usize = 12;

/// Closest point of the simplex with vertices `verts` (flat, `m × d`) to `p`.
///
/// Returns `(squared distance, barycentric weights)`; weights of dropped
/// vertices are zero. Exact recursive Johnson sub-algorithm (see module doc),
/// working on the Gram matrix `G_ij = (y_i − p)·(y_j − p)` so that each face's
/// system (eq. 4.4) costs O(k³) independent of the dimension.
pub fn closest_on_simplex(verts: &[f64], d: usize, p: &[f64]) -> (f64, Vec<f64>) {
    closest_on_simplex_keeping(verts, d, p, None)
}

/// [`closest_on_simplex`] restricted to faces that contain vertex `keep`.
///
/// GJK calls it with the newest support point `w`: when `w` passed the
/// termination test, the old simplex's closest point `v` is not the closest of
/// the new one (moving from `v` towards `w` decreases the distance), so the
/// minimiser's support set contains `w` and faces without it need no solve.
pub fn closest_on_simplex_keeping(
    verts: &[f64],
    d: usize,
    p: &[f64],
    keep: Option<usize>,
) -> (f64, Vec<f64>) {
    let m = verts.len() / d;
    assert!((1..=MAX_SIMPLEX).contains(&m), "simplex of {m} vertices");
    let mut g = [0.0f64; MAX_SIMPLEX * MAX_SIMPLEX];
    let mut scale = f64::MIN_POSITIVE;
    for i in 0..m {
        for j in i..m {
            let mut s = 0.0;
            for t in 0..d {
                s += (verts[i * d + t] - p[t]) * (verts[j * d + t] - p[t]);
            }
            g[i * MAX_SIMPLEX + j] = s;
            g[j * MAX_SIMPLEX + i] = s;
        }
        scale = scale.max(g[i * MAX_SIMPLEX + i]);
    }
    let mut visited = [0u64; (1 << MAX_SIMPLEX) / 64];
    let mut best = (f64::INFINITY, [0.0f64; MAX_SIMPLEX]);
    let full: u32 = (1u32 << m) - 1;
    let keep_mask = keep.map_or(0u32, |k| 1u32 << k);
    recurse(&g, m, full, keep_mask, scale, &mut visited, &mut best);
    if !best.0.is_finite() && keep_mask != 0 {
        // Numerical corner: fall back to the unrestricted search.
        visited = [0u64; (1 << MAX_SIMPLEX) / 64];
        recurse(&g, m, full, 0, scale, &mut visited, &mut best);
    }
    (best.0, best.1[..m].to_vec())
}

fn recurse(
    g: &[f64; MAX_SIMPLEX * MAX_SIMPLEX],
    m: usize,
    mask: u32,
    keep: u32,
    scale: f64,
    visited: &mut [u64; (1 << MAX_SIMPLEX) / 64],
    best: &mut (f64, [f64; MAX_SIMPLEX]),
) {
    let (w, b) = (mask as usize / 64, mask as usize % 64);
    if visited[w] & (1 << b) != 0 {
        return;
    }
    visited[w] |= 1 << b;
    let mut idx = [0usize; MAX_SIMPLEX];
    let mut k = 0;
    for i in 0..m {
        if mask & (1 << i) != 0 {
            idx[k] = i;
            k += 1;
        }
    }
    let mut lam = [0.0f64; MAX_SIMPLEX];
    let mut abuf = [0.0f64; 64];
    let mut avec;
    let solved = if k == 1 {
        lam[0] = 1.0;
        true
    } else {
        // Eq. 4.4 with p at the origin: [1 … 1; (x_i − x_1)·x_j] λ = [1; 0 …].
        let a: &mut [f64] = if k * k <= 64 {
            &mut abuf[..k * k]
        } else {
            avec = vec![0.0f64; k * k];
            &mut avec[..]
        };
        for j in 0..k {
            a[j] = 1.0;
        }
        lam[0] = 1.0;
        let i0 = idx[0];
        for r in 1..k {
            let ir = idx[r];
            for j in 0..k {
                let ij = idx[j];
                a[r * k + j] = g[ir * MAX_SIMPLEX + ij] - g[i0 * MAX_SIMPLEX + ij];
            }
        }
        solve_in_place(a, &mut lam[..k], k, 1e-14 * scale)
    };
    if solved && lam[..k].iter().all(|&v| v > 0.0) {
        let mut d2 = 0.0;
        for r in 0..k {
            for c in 0..k {
                d2 += lam[r] * lam[c] * g[idx[r] * MAX_SIMPLEX + idx[c]];
            }
        }
        let d2 = d2.max(0.0);
        if d2 < best.0 {
            best.0 = d2;
            best.1 = [0.0; MAX_SIMPLEX];
            for r in 0..k {
                best.1[idx[r]] = lam[r];
            }
        }
    } else {
        for pos in 0..k {
            if (!solved || lam[pos] <= 0.0) && keep & (1 << idx[pos]) == 0 {
                recurse(g, m, mask & !(1 << idx[pos]), keep, scale, visited, best);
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
                converged: true,
            };
        }
        if iterations >= opts.max_iter || dist >= last {
            // No progress (dist ≥ last) is the numerical floor: converged.
            return GjkResult {
                distance: dist.min(last),
                closest: v,
                simplex,
                converged: iterations < opts.max_iter,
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
                converged: true,
            };
        }
        simplex.extend_from_slice(&w);
        let newest = simplex.len() / d - 1;
        let (_, lam) = closest_on_simplex_keeping(&simplex, d, p, Some(newest));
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
