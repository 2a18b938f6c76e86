//! Contact models and their linearised friction cones (thesis §3.1).
//!
//! Conventions (outside checks rely on them):
//! * `n` is the INWARD unit normal (pointing into the object); `p` is in object
//!   coordinates.
//! * Contact frame: `z = n`, `x = t1`, `y = t2 = n × t1`. If a contact gives a
//!   tangent hint `t`, `t1 = normalise(t − (t·n)n)`; otherwise
//!   `t1 = normalise(a − (a·n)n)` with `a` the world axis `e_k` of smallest
//!   `|n_k|` (lowest `k` on ties).
//! * Edge "forces" are `(fn, ft1, ft2, fs)` with unit normal component.

use std::f64::consts::PI;
use std::fmt;

/// The four contact models of thesis §3.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContactModel {
    /// Frictionless point contact (§3.1.2): one edge `[1,0,0,0]`.
    Fpc,
    /// Point contact with friction (§3.1.3, eq. 3.10): `m` pyramid edges.
    Pf,
    /// Soft finger, linear (§3.1.4, eq. 3.15): the PF edges plus `[1,0,0,±γ]`.
    SfcL,
    /// Soft finger, elliptical (§3.1.5, eq. 3.17): `2KQ − K + 2` edges.
    SfcE,
}

impl ContactModel {
    /// Parses `"FPC" | "PF" | "SFCL" | "SFCE"` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_uppercase().as_str() {
            "FPC" => Some(Self::Fpc),
            "PF" => Some(Self::Pf),
            "SFCL" => Some(Self::SfcL),
            "SFCE" => Some(Self::SfcE),
            _ => None,
        }
    }

    /// The canonical name used in JSON (`"FPC"`, `"PF"`, `"SFCL"`, `"SFCE"`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Fpc => "FPC",
            Self::Pf => "PF",
            Self::SfcL => "SFCL",
            Self::SfcE => "SFCE",
        }
    }
}

impl fmt::Display for ContactModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How a friction cone is linearised: the model and its edge counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeSpec {
    /// Contact model.
    pub model: ContactModel,
    /// `m` for PF/SFCl (pyramid edges), `K` for SFCe; ignored for FPC. Must be ≥ 3.
    pub edges: usize,
    /// `Q` for SFCe (latitude rings `q = −(Q−1)..(Q−1)`); must be ≥ 1.
    pub q: usize,
}

impl ConeSpec {
    /// PF with `m` edges.
    pub fn pf(m: usize) -> Self {
        Self {
            model: ContactModel::Pf,
            edges: m,
            q: 2,
        }
    }

    /// Number of edges this spec generates per contact.
    pub fn edge_count(&self) -> usize {
        match self.model {
            ContactModel::Fpc => 1,
            ContactModel::Pf => self.edges,
            ContactModel::SfcL => self.edges + 2,
            ContactModel::SfcE => 2 * self.edges * self.q - self.edges + 2,
        }
    }
}

/// One contact between a finger (or palm) and the object, in object coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Contact point `p` (object frame, length units of the object).
    pub p: [f64; 3],
    /// Inward unit normal `n` (into the object).
    pub n: [f64; 3],
    /// Optional tangent hint for `t1`.
    pub t: Option<[f64; 3]>,
    /// Coulomb friction coefficient μ ≥ 0.
    pub mu: f64,
    /// Torsional (spin) friction coefficient γ ≥ 0 (soft-finger models).
    pub gamma: f64,
}

/// Orthonormal contact frame: `t1`, `t2 = n × t1`, `n` (right-handed, z = n).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactFrame {
    /// First tangent (frame x axis).
    pub t1: [f64; 3],
    /// Second tangent `n × t1` (frame y axis).
    pub t2: [f64; 3],
    /// Inward unit normal (frame z axis).
    pub n: [f64; 3],
}

pub(crate) use crate::geom::{cross, dot as dot3, norm as norm3};

/// Why a contact frame cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// `n` has zero (or non-finite) length.
    #[error("normal has zero length")]
    ZeroNormal,
    /// The tangent hint is parallel to the normal.
    #[error("tangent hint is parallel to the normal")]
    TangentParallel,
}

impl ContactFrame {
    /// Builds the frame of the conventions above. `n` is normalised here.
    pub fn new(n: [f64; 3], t: Option<[f64; 3]>) -> Result<Self, FrameError> {
        let nl = norm3(n);
        if !(nl > 1e-12) || !nl.is_finite() {
            return Err(FrameError::ZeroNormal);
        }
        let n = [n[0] / nl, n[1] / nl, n[2] / nl];
        let a = match t {
            Some(t) => t,
            None => {
                let mut k = 0;
                for i in 1..3 {
                    if n[i].abs() < n[k].abs() {
                        k = i;
                    }
                }
                let mut a = [0.0; 3];
                a[k] = 1.0;
                a
            }
        };
        let an = dot3(a, n);
        let t1 = [a[0] - an * n[0], a[1] - an * n[1], a[2] - an * n[2]];
        let tl = norm3(t1);
        if !(tl > 1e-9 * norm3(a).max(f64::MIN_POSITIVE)) {
            return Err(FrameError::TangentParallel);
        }
        let t1 = [t1[0] / tl, t1[1] / tl, t1[2] / tl];
        let t2 = cross(n, t1);
        Ok(Self { t1, t2, n })
    }

    /// World (object-frame) force for the contact-frame components `(fn, ft1, ft2)`.
    pub fn force(&self, f_n: f64, ft1: f64, ft2: f64) -> [f64; 3] {
        let mut f = [0.0; 3];
        for k in 0..3 {
            f[k] = f_n * self.n[k] + ft1 * self.t1[k] + ft2 * self.t2[k];
        }
        f
    }
}

/// The linearised cone's edges as `(fn, ft1, ft2, fs)` with `fn = 1`, in the order
/// of the thesis equations (see [`ContactModel`]). `mu`, `gamma` ≥ 0.
pub fn cone_edges(spec: ConeSpec, mu: f64, gamma: f64) -> Vec<[f64; 4]> {
    let m = spec.edges;
    let mut out = Vec::with_capacity(spec.edge_count());
    let pyramid = |out: &mut Vec<[f64; 4]>| {
        for j in 0..m {
            let a = 2.0 * PI * j as f64 / m as f64;
            out.push([1.0, mu * a.cos(), mu * a.sin(), 0.0]);
        }
    };
    match spec.model {
        ContactModel::Fpc => out.push([1.0, 0.0, 0.0, 0.0]),
        ContactModel::Pf => pyramid(&mut out),
        ContactModel::SfcL => {
            pyramid(&mut out);
            out.push([1.0, 0.0, 0.0, gamma]);
            out.push([1.0, 0.0, 0.0, -gamma]);
        }
        ContactModel::SfcE => {
            let qq = spec.q as i64;
            for q in -(qq - 1)..=(qq - 1) {
                let phi = q as f64 * PI / (2.0 * spec.q as f64);
                for k in 0..m {
                    let th = 2.0 * PI * k as f64 / m as f64;
                    out.push([
                        1.0,
                        mu * th.cos() * phi.cos(),
                        mu * th.sin() * phi.cos(),
                        gamma * phi.sin(),
                    ]);
                }
            }
            out.push([1.0, 0.0, 0.0, gamma]);
            out.push([1.0, 0.0, 0.0, -gamma]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_follows_the_documented_convention() {
        let f = ContactFrame::new([0.0, 0.0, 2.0], None).unwrap();
        assert_eq!(f.n, [0.0, 0.0, 1.0]);
        assert_eq!(f.t1, [1.0, 0.0, 0.0]); // e_0: tie between x and y, lowest k
        assert_eq!(f.t2, [0.0, 1.0, 0.0]);
        let g = ContactFrame::new([1.0, 0.0, 0.0], Some([1.0, 0.0, 1.0])).unwrap();
        assert_eq!(g.t1, [0.0, 0.0, 1.0]);
        assert_eq!(g.t2, [0.0, -1.0, 0.0]);
        assert_eq!(
            ContactFrame::new([0.0; 3], None),
            Err(FrameError::ZeroNormal)
        );
        assert_eq!(
            ContactFrame::new([0.0, 0.0, 1.0], Some([0.0, 0.0, 3.0])),
            Err(FrameError::TangentParallel)
        );
    }

    #[test]
    fn edge_counts_match_the_thesis() {
        for m in [3, 4, 8, 13] {
            for (model, q, want) in [
                (ContactModel::Fpc, 2, 1),
                (ContactModel::Pf, 2, m),
                (ContactModel::SfcL, 2, m + 2),
                (ContactModel::SfcE, 2, 2 * m * 2 - m + 2),
                (ContactModel::SfcE, 3, 2 * m * 3 - m + 2),
            ] {
                let spec = ConeSpec { model, edges: m, q };
                assert_eq!(cone_edges(spec, 0.5, 0.2).len(), want);
                assert_eq!(spec.edge_count(), want);
            }
        }
        let e = cone_edges(ConeSpec::pf(4), 0.5, 0.0);
        assert!((e[1][1]).abs() < 1e-15 && (e[1][2] - 0.5).abs() < 1e-15);
        let s = cone_edges(
            ConeSpec {
                model: ContactModel::SfcE,
                edges: 4,
                q: 2,
            },
            0.5,
            0.3,
        );
        // q = -1, 0, 1 rings of K = 4, then the poles.
        let ring = (std::f64::consts::PI / 4.0).cos();
        assert!((s[0][1] - 0.5 * ring).abs() < 1e-15 && (s[0][3] + 0.3 * ring).abs() < 1e-15);
        assert_eq!(s[12], [1.0, 0.0, 0.0, 0.3]);
        assert_eq!(s[13], [1.0, 0.0, 0.0, -0.3]);
    }
}
