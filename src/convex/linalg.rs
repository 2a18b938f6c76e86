//! Small dense linear-algebra helpers over `f64` slices in any dimension.
//!
//! Written by hand because the convex-geometry code works on runtime-sized
//! points stored in flat arrays (6-D wrenches, 3-D tests, N-d in general) and
//! needs only a handful of kernels: dot products, Gaussian elimination with
//! partial pivoting, a hyperplane normal through `d` points, determinants and
//! a pivoted Gram–Schmidt rank.

/// Dot product of two equally long slices.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Euclidean norm.
#[inline]
pub fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// `out = a - b`.
#[inline]
pub fn sub_into(a: &[f64], b: &[f64], out: &mut [f64]) {
    for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
        *o = x - y;
    }
}

/// Solves `A x = b` in place by Gaussian elimination with partial pivoting.
///
/// `a` is `n × n` row-major and is destroyed; on success `b` holds `x`.
/// Returns `false` when a pivot is smaller than `tiny` (singular system).
pub fn solve_in_place(a: &mut [f64], b: &mut [f64], n: usize, tiny: f64) -> bool {
    for col in 0..n {
        let mut piv = col;
        let mut best = a[col * n + col].abs();
        for r in col + 1..n {
            let v = a[r * n + col].abs();
            if v > best {
                best = v;
                piv = r;
            }
        }
        if best <= tiny || !best.is_finite() {
            return false;
        }
        if piv != col {
            for c in 0..n {
                a.swap(col * n + c, piv * n + c);
            }
            b.swap(col, piv);
        }
        let d = a[col * n + col];
        for r in col + 1..n {
            let f = a[r * n + col] / d;
            if f != 0.0 {
                for c in col..n {
                    a[r * n + c] -= f * a[col * n + c];
                }
                b[r] -= f * b[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut s = b[col];
        for c in col + 1..n {
            s -= a[col * n + c] * b[c];
        }
        b[col] = s / a[col * n + col];
    }
    true
}

/// Determinant of an `n × n` row-major matrix (destroyed) by LU with partial pivoting.
pub fn det_in_place(a: &mut [f64], n: usize) -> f64 {
    let mut det = 1.0;
    for col in 0..n {
        let mut piv = col;
        let mut best = a[col * n + col].abs();
        for r in col + 1..n {
            let v = a[r * n + col].abs();
            if v > best {
                best = v;
                piv = r;
            }
        }
        if best == 0.0 {
            return 0.0;
        }
        if piv != col {
            for c in 0..n {
                a.swap(col * n + c, piv * n + c);
            }
            det = -det;
        }
        let d = a[col * n + col];
        det *= d;
        for r in col + 1..n {
            let f = a[r * n + col] / d;
            if f != 0.0 {
                for c in col..n {
                    a[r * n + c] -= f * a[col * n + c];
                }
            }
        }
    }
    det
}

/// Unit normal of the hyperplane through `d` points in `d` dimensions.
///
/// `rows` holds the `d - 1` edge vectors `v_k - v_0` (row-major, `(d-1) × d`).
/// The normal spans the null space of that matrix: Gaussian elimination with
/// complete pivoting leaves one free column, back substitution gives the
/// vector, which is then normalised. Returns `None` when a pivot falls below
/// `1e-13 ·` the largest entry (the points do not span a hyperplane).
pub fn hyperplane_normal(rows: &[f64], d: usize, out: &mut [f64]) -> Option<()> {
    let m = d - 1;
    let mut a = [0.0f64; MAX_DIM * MAX_DIM];
    a[..m * d].copy_from_slice(&rows[..m * d]);
    let mut perm = [0usize; MAX_DIM];
    for (i, p) in perm.iter_mut().enumerate().take(d) {
        *p = i;
    }
    let amax = a[..m * d].iter().fold(0.0f64, |x, v| x.max(v.abs()));
    if !(amax > 0.0) || !amax.is_finite() {
        return None;
    }
    for r in 0..m {
        let (mut bi, mut bj, mut bv) = (r, r, -1.0);
        for i in r..m {
            for j in r..d {
                let v = a[i * d + j].abs();
                if v > bv {
                    bv = v;
                    bi = i;
                    bj = j;
                }
            }
        }
        if bv <= 1e-13 * amax {
            return None;
        }
        if bi != r {
            for j in 0..d {
                a.swap(r * d + j, bi * d + j);
            }
        }
        if bj != r {
            for i in 0..m {
                a.swap(i * d + r, i * d + bj);
            }
            perm.swap(r, bj);
        }
        let piv = a[r * d + r];
        for i in r + 1..m {
            let f = a[i * d + r] / piv;
            if f != 0.0 {
                for j in r..d {
                    a[i * d + j] -= f * a[r * d + j];
                }
            }
        }
    }
    // Unknowns in permuted order: x[d-1] = 1 (free), back-substitute the rest.
    let mut x = [0.0f64; MAX_DIM];
    x[d - 1] = 1.0;
    for r in (0..m).rev() {
        let mut s = 0.0;
        for j in r + 1..d {
            s += a[r * d + j] * x[j];
        }
        x[r] = -s / a[r * d + r];
    }
    let nn = norm(&x[..d]);
    if !(nn > 0.0) || !nn.is_finite() {
        return None;
    }
    for j in 0..d {
        out[perm[j]] = x[j] / nn;
    }
    Some(())
}

/// Largest dimension supported by the fixed-size scratch buffers of the hull code.
pub const MAX_DIM: usize = 9;

/// Linear rank of a set of `n` points in `d` dimensions (flat, row-major).
///
/// Pivoted modified Gram–Schmidt: at each step the vector with the largest
/// residual becomes the next basis vector; the rank is the number of steps
/// whose residual exceeds `rel_tol · max_norm`.
pub fn rank(points: &[f64], d: usize, rel_tol: f64) -> usize {
    let n = points.len() / d;
    if n == 0 {
        return 0;
    }
    let mut res = points.to_vec();
    let mut norms2: Vec<f64> = res.chunks_exact(d).map(|r| dot(r, r)).collect();
    let max_norm = norms2.iter().fold(0.0f64, |a, &b| a.max(b)).sqrt();
    if max_norm == 0.0 {
        return 0;
    }
    let mut q = vec![0.0; d];
    for r in 0..d.min(n) {
        let (mut bi, mut bn2) = (0usize, -1.0f64);
        for (i, &v) in norms2.iter().enumerate() {
            if v > bn2 {
                bn2 = v;
                bi = i;
            }
        }
        // Recompute the chosen residual's norm exactly (the running norms drift).
        let bn = norm(&res[bi * d..(bi + 1) * d]);
        if bn <= rel_tol * max_norm {
            return r;
        }
        for k in 0..d {
            q[k] = res[bi * d + k] / bn;
        }
        for (row, n2) in res.chunks_exact_mut(d).zip(norms2.iter_mut()) {
            let p = dot(row, &q);
            for k in 0..d {
                row[k] -= p * q[k];
            }
            *n2 = (*n2 - p * p).max(0.0);
        }
        norms2[bi] = 0.0;
    }
    d.min(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_and_det_agree_on_known_system() {
        let mut a = vec![2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0];
        let mut a2 = a.clone();
        let mut b = vec![3.0, 5.0, 5.0];
        assert!(solve_in_place(&mut a, &mut b, 3, 1e-300));
        for (x, e) in b.iter().zip([1.0, 1.0, 1.0]) {
            assert!((x - e).abs() < 1e-12);
        }
        assert!((det_in_place(&mut a2, 3) - 18.0).abs() < 1e-12);
    }

    #[test]
    fn normal_is_orthogonal_and_rank_counts() {
        let rows = [1.0, 0.0, 0.0, 0.0, 1.0, 1.0];
        let mut n = [0.0; 3];
        hyperplane_normal(&rows, 3, &mut n).unwrap();
        assert!(dot(&rows[0..3], &n).abs() < 1e-14 && dot(&rows[3..6], &n).abs() < 1e-14);
        assert!((norm(&n) - 1.0).abs() < 1e-14);
        let pts = [1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        assert_eq!(rank(&pts, 3, 1e-12), 2);
        assert!(hyperplane_normal(&[1.0, 0.0, 0.0, 2.0, 0.0, 0.0], 3, &mut n).is_none());
    }
}
