//! Hyperplanes and half-space tests (thesis §4.3, eq. 4.9).

use super::linalg::{dot, norm};

/// Which side of a hyperplane a point lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Halfspace {
    /// `a·x + b > tol`: the side the normal points to.
    Positive,
    /// `|a·x + b| ≤ tol`: on the plane (neutral).
    On,
    /// `a·x + b < −tol`.
    Negative,
}

/// The hyperplane `a·x + b = 0` (eq. 4.9) with unit normal `a`.
#[derive(Debug, Clone, PartialEq)]
pub struct Hyperplane {
    /// Unit normal `a`.
    pub normal: Vec<f64>,
    /// Offset `b`: the plane is `{x : a·x + b = 0}`.
    pub b: f64,
}

impl Hyperplane {
    /// From a (not necessarily unit) normal and the offset `b` of eq. 4.9;
    /// `None` for a zero normal.
    pub fn new(normal: &[f64], b: f64) -> Option<Self> {
        let n = norm(normal);
        if n == 0.0 || !n.is_finite() {
            return None;
        }
        Some(Self {
            normal: normal.iter().map(|x| x / n).collect(),
            b: b / n,
        })
    }

    /// The hyperplane through `point` with the given normal.
    pub fn through(normal: &[f64], point: &[f64]) -> Option<Self> {
        let n = norm(normal);
        if n == 0.0 || !n.is_finite() {
            return None;
        }
        let a: Vec<f64> = normal.iter().map(|x| x / n).collect();
        let b = -dot(&a, point);
        Some(Self { normal: a, b })
    }

    /// Signed distance `a·x + b`.
    pub fn signed_distance(&self, x: &[f64]) -> f64 {
        dot(&self.normal, x) + self.b
    }

    /// Half-space of `x` with tolerance `tol`.
    pub fn side(&self, x: &[f64], tol: f64) -> Halfspace {
        let s = self.signed_distance(x);
        if s > tol {
            Halfspace::Positive
        } else if s < -tol {
            Halfspace::Negative
        } else {
            Halfspace::On
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn sides() {
        let h = Hyperplane::through(&[0.0, 2.0], &[0.0, 1.0]).unwrap();
        assert_eq!(h.side(&[5.0, 3.0], 1e-12), Halfspace::Positive);
        assert_eq!(h.side(&[5.0, 1.0], 1e-12), Halfspace::On);
        assert_eq!(h.side(&[5.0, -1.0], 1e-12), Halfspace::Negative);
        assert!((h.signed_distance(&[0.0, 4.0]) - 3.0).abs() < 1e-15);
        assert!(Hyperplane::new(&[0.0, 0.0], 1.0).is_none());
    }
}
