//! The grasp map (eq. 3.4), wrench sets, wrench groups and the L1 wrench space
//! `W = conv(∪ wrench sets)` (eq. 3.21).
//!
//! Wrench of an edge `(fn, ft1, ft2, fs)` at contact `p`:
//! `f = fn·n + ft1·t1 + ft2·t2`, `w = [f ; (r × f + fs·n) / s]`, `r = p − center`,
//! `s` the torque scale (an explicit setting, see [`TorqueScale`]).

use super::contact::{cone_edges, cross, norm3, ConeSpec, Contact, ContactFrame, FrameError};
use crate::convex::PointSet;

/// How torques are made commensurate with forces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TorqueScale {
    /// `s = 1` (OpenRAVE's choice).
    None,
    /// A given length `s > 0`.
    Value(f64),
    /// The object's maximum radius from `center` (GraspIt!'s choice); the value
    /// must be supplied by whoever knows the object (see [`TorqueScale::resolve`]).
    MaxRadius,
}

impl TorqueScale {
    /// The number `s` used. `max_radius` is the object's maximum radius from the
    /// center (for contact-only inputs: the largest `|p − center|`). A zero or
    /// non-finite radius falls back to `s = 1`.
    pub fn resolve(self, max_radius: f64) -> f64 {
        match self {
            TorqueScale::None => 1.0,
            TorqueScale::Value(s) => s,
            TorqueScale::MaxRadius => {
                if max_radius > 0.0 && max_radius.is_finite() {
                    max_radius
                } else {
                    1.0
                }
            }
        }
    }
}

/// The grasp map `G_i` (eq. 3.4) of a contact for a model: a `6 × k` matrix
/// (row-major, `k` = 1 for FPC, 3 for PF, 4 for soft fingers) mapping contact-frame
/// components `(fn, ft1, ft2[, fs])` to the wrench, with torque scale `s` and
/// torques about `center`.
pub fn grasp_map(
    c: &Contact,
    model: super::ContactModel,
    center: [f64; 3],
    s: f64,
) -> Result<Vec<[f64; 6]>, FrameError> {
    let fr = ContactFrame::new(c.n, c.t)?;
    let r = [c.p[0] - center[0], c.p[1] - center[1], c.p[2] - center[2]];
    let col = |v: [f64; 3]| {
        let tq = cross(r, v);
        [v[0], v[1], v[2], tq[0] / s, tq[1] / s, tq[2] / s]
    };
    let mut cols = vec![col(fr.n)];
    use super::ContactModel::*;
    if matches!(model, Pf | SfcL | SfcE) {
        cols.push(col(fr.t1));
        cols.push(col(fr.t2));
    }
    if matches!(model, SfcL | SfcE) {
        cols.push([0.0, 0.0, 0.0, fr.n[0] / s, fr.n[1] / s, fr.n[2] / s]);
    }
    Ok(cols)
}

/// The wrenches of one contact's linearised cone.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchSet {
    /// The contact's frame.
    pub frame: ContactFrame,
    /// The wrench of the contact's normal force `[n ; r × n / s]` (used by the
    /// centroid of the force-closure test, eq. 3.22).
    pub normal_wrench: [f64; 6],
    /// One wrench per cone edge.
    pub wrenches: Vec<[f64; 6]>,
}

impl WrenchSet {
    /// Builds the wrench set of `c` under `spec`, torques about `center` scaled by `s`.
    pub fn new(c: &Contact, spec: ConeSpec, center: [f64; 3], s: f64) -> Result<Self, FrameError> {
        let frame = ContactFrame::new(c.n, c.t)?;
        let r = [c.p[0] - center[0], c.p[1] - center[1], c.p[2] - center[2]];
        let w_of = |e: &[f64; 4]| {
            let f = frame.force(e[0], e[1], e[2]);
            let tq = cross(r, f);
            [
                f[0],
                f[1],
                f[2],
                (tq[0] + e[3] * frame.n[0]) / s,
                (tq[1] + e[3] * frame.n[1]) / s,
                (tq[2] + e[3] * frame.n[2]) / s,
            ]
        };
        let wrenches = cone_edges(spec, c.mu, c.gamma).iter().map(w_of).collect();
        Ok(Self {
            frame,
            normal_wrench: w_of(&[1.0, 0.0, 0.0, 0.0]),
            wrenches,
        })
    }

    /// Support point of this set in direction `dir` (thesis §5.2: one hyperplane
    /// test per wrench set); returns `(index, value)`.
    pub fn support(&self, dir: &[f64; 6]) -> (usize, f64) {
        let mut best = (0, f64::NEG_INFINITY);
        for (i, w) in self.wrenches.iter().enumerate() {
            let v: f64 = w.iter().zip(dir).map(|(a, b)| a * b).sum();
            if v > best.1 {
                best = (i, v);
            }
        }
        best
    }
}

/// A wrench group: the wrench sets of all contacts of one finger configuration
/// (thesis §5.2 b–c).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WrenchGroup {
    /// One set per contact.
    pub sets: Vec<WrenchSet>,
}

/// The L1 wrench space `W = conv(∪ wrench sets)` (eq. 3.21) as its generating points.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchSpace {
    /// The wrench sets, one per contact.
    pub sets: Vec<WrenchSet>,
    /// Torque scale `s` used.
    pub torque_scale: f64,
    /// Reference point for torques (object frame).
    pub center: [f64; 3],
}

impl WrenchSpace {
    /// Builds `W` for `contacts` (each with its own μ, γ) under one cone spec.
    /// Returns the index of the first contact whose frame fails, with the error.
    pub fn new(
        contacts: &[Contact],
        spec: ConeSpec,
        center: [f64; 3],
        scale: TorqueScale,
        object_max_radius: Option<f64>,
    ) -> Result<Self, (usize, FrameError)> {
        let radius = object_max_radius.unwrap_or_else(|| {
            contacts
                .iter()
                .map(|c| norm3([c.p[0] - center[0], c.p[1] - center[1], c.p[2] - center[2]]))
                .fold(0.0, f64::max)
        });
        let s = scale.resolve(radius);
        let sets = contacts
            .iter()
            .enumerate()
            .map(|(i, c)| WrenchSet::new(c, spec, center, s).map_err(|e| (i, e)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            sets,
            torque_scale: s,
            center,
        })
    }

    /// Adds the sets of a wrench group (e.g. a finger configuration's contacts).
    pub fn extend(&mut self, group: &WrenchGroup) {
        self.sets.extend(group.sets.iter().cloned());
    }

    /// Number of wrenches (points generating `W`).
    pub fn len(&self) -> usize {
        self.sets.iter().map(|s| s.wrenches.len()).sum()
    }

    /// True when `W` has no generating points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// All wrenches as a 6-D point set.
    pub fn points(&self) -> PointSet {
        PointSet::new(
            6,
            self.sets
                .iter()
                .flat_map(|s| s.wrenches.iter().flat_map(|w| w.iter().copied()))
                .collect(),
        )
    }
}
