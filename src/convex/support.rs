//! Support mappings (thesis eq. 4.1): `s_A(v) = argmax_{x ∈ A} v·x`.

use super::linalg::dot;

/// A convex set described implicitly by its support mapping, in `dim()` dimensions.
pub trait SupportMap {
    /// Dimension of the ambient space.
    fn dim(&self) -> usize;
    /// Writes a point `s ∈ A` maximising `dir · s` into `out`; returns `dir · s`.
    fn support(&self, dir: &[f64], out: &mut [f64]) -> f64;
}

/// The convex hull of a finite point set, stored flat (`n × dim`, row-major).
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    dim: usize,
    data: Vec<f64>,
}

impl PointSet {
    /// Builds a point set from flat row-major coordinates. Panics if `data.len()` is not a
    /// multiple of `dim` or `dim == 0` (a programming error, not an input error).
    pub fn new(dim: usize, data: Vec<f64>) -> Self {
        assert!(
            dim > 0 && data.len().is_multiple_of(dim),
            "flat data must be n × dim"
        );
        Self { dim, data }
    }

    /// Builds a point set from fixed-size rows.
    pub fn from_rows<const D: usize>(rows: &[[f64; D]]) -> Self {
        Self::new(D, rows.iter().flat_map(|r| r.iter().copied()).collect())
    }

    /// Dimension of the points.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.data.len() / self.dim
    }

    /// True when the set has no points.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Point `i` as a slice.
    #[inline]
    pub fn point(&self, i: usize) -> &[f64] {
        &self.data[i * self.dim..(i + 1) * self.dim]
    }

    /// All coordinates, row-major.
    pub fn as_flat(&self) -> &[f64] {
        &self.data
    }

    /// Index of a support point in direction `dir` (lowest index on ties) and its value.
    pub fn support_index(&self, dir: &[f64]) -> (usize, f64) {
        let mut best = f64::NEG_INFINITY;
        let mut bi = 0;
        for (i, p) in self.data.chunks_exact(self.dim).enumerate() {
            let v = dot(p, dir);
            if v > best {
                best = v;
                bi = i;
            }
        }
        (bi, best)
    }

    /// Mean of the points (the centroid of the vertex set).
    pub fn mean(&self) -> Vec<f64> {
        let mut c = vec![0.0; self.dim];
        for p in self.data.chunks_exact(self.dim) {
            for (ci, x) in c.iter_mut().zip(p) {
                *ci += x;
            }
        }
        let n = self.len().max(1) as f64;
        c.iter_mut().for_each(|x| *x /= n);
        c
    }

    /// Largest absolute coordinate (a scale for tolerances); 0 for an empty set.
    pub fn scale(&self) -> f64 {
        self.data.iter().fold(0.0f64, |m, x| m.max(x.abs()))
    }
}

impl SupportMap for PointSet {
    fn dim(&self) -> usize {
        self.dim
    }
    fn support(&self, dir: &[f64], out: &mut [f64]) -> f64 {
        let (i, v) = self.support_index(dir);
        out.copy_from_slice(self.point(i));
        v
    }
}
