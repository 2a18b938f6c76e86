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
/// The normal is the unit vector orthogonal to all rows, found by modified
/// Gram–Schmidt (twice, for stability) followed by projecting the coordinate
/// axis with the largest residual. Returns `None` when the rows are (nearly)
/// linearly dependent, i.e. the points do not span a hyperplane.
pub fn hyperplane_normal(rows: &[f64], d: usize, out: &mut [f64]) -> Option<()> {
    let m = d - 1;
    let mut q = [0.0f64; MAX_DIM * MAX_DIM];
    let q = &mut q[..m * d];
    q.copy_from_slice(&rows[..m * d]);
    for i in 0..m {
        let n0 = norm(&q[i * d..(i + 1) * d]);
        for _pass in 0..2 {
            for j in 0..i {
                let (head, tail) = q.split_at_mut(i * d);
                let qj = &head[j * d..(j + 1) * d];
                let qi = &mut tail[..d];
                let p = dot(qi, qj);
                for k in 0..d {
                    qi[k] -= p * qj[k];
                }
            }
        }
        let nn = norm(&q[i * d..(i + 1) * d]);
        if nn <= 1e-13 * n0.max(f64::MIN_POSITIVE) || nn == 0.0 {
            return None;
        }
        for k in 0..d {
            q[i * d + k] /= nn;
        }
    }
    // Residual of each axis after removing the row space; take the largest.
    let mut best = -1.0;
    let mut tmp = [0.0f64; MAX_DIM];
    for axis in 0..d {
        let e = &mut tmp[..d];
        e.iter_mut().for_each(|x| *x = 0.0);
        e[axis] = 1.0;
        for _pass in 0..2 {
            for j in 0..m {
                let qj = &q[j * d..(j + 1) * d];
                let p = dot(e, qj);
                for k in 0..d {
                    e[k] -= p * qj[k];
                }
            }
        }
        let nn = norm(e);
        if nn > best {
            best = nn;
            for k in 0..d {
                out[k] = e[k] / nn;
            }
        }
    }
    if best <= 0.0 {
        None
    } else {
        Some(())
    }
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
    let max_norm = (0..n)
        .map(|i| norm(&res[i * d..(i + 1) * d]))
        .fold(0.0f64, f64::max);
    if max_norm == 0.0 {
        return 0;
    }
    let mut basis: Vec<f64> = Vec::with_capacity(d * d);
    for r in 0..d.min(n) {
        let (mut bi, mut bn) = (0usize, -1.0f64);
        for i in 0..n {
            let v = norm(&res[i * d..(i + 1) * d]);
            if v > bn {
                bn = v;
                bi = i;
            }
        }
        if bn <= rel_tol * max_norm {
            return r;
        }
        let q: Vec<f64> = res[bi * d..(bi + 1) * d].iter().map(|x| x / bn).collect();
        for i in 0..n {
            let row = &mut res[i * d..(i + 1) * d];
            let p = dot(row, &q);
            for k in 0..d {
                row[k] -= p * q[k];
            }
        }
        basis.extend_from_slice(&q);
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
