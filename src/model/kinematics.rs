//! Denavit–Hartenberg kinematics (thesis §6.5) with revolute, prismatic and
//! universal joints.
//!
//! Convention: standard (Craig/Spong) DH, `F_i = Rot_z(θ_i)·Trans_z(d_i)·Trans_x(a_i)·Rot_x(α_i)`
//! (the thesis's eq. 6.1 prints `Rot_x(θ_i)` and a wrong (2,3) entry; this is the
//! matrix it actually uses — Fig. 6.4 is reproduced by the tests). Frames are
//! 4×4 homogeneous matrices, row-major; lengths in the hand's units (the thesis
//! uses centimetres), angles in radians.

/// A 4×4 homogeneous transform, row-major.
pub type Mat4 = [[f64; 4]; 4];

/// The identity transform.
pub const IDENTITY: Mat4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Matrix product `a · b`.
pub fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// Rotation about z by `t` radians.
pub fn rot_z(t: f64) -> Mat4 {
    let (s, c) = t.sin_cos();
    [
        [c, -s, 0.0, 0.0],
        [s, c, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Rotation about x by `t` radians.
pub fn rot_x(t: f64) -> Mat4 {
    let (s, c) = t.sin_cos();
    [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c, -s, 0.0],
        [0.0, s, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Rotation about y by `t` radians.
pub fn rot_y(t: f64) -> Mat4 {
    let (s, c) = t.sin_cos();
    [
        [c, 0.0, s, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [-s, 0.0, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Translation by `(x, y, z)`.
pub fn translation(x: f64, y: f64, z: f64) -> Mat4 {
    [
        [1.0, 0.0, 0.0, x],
        [0.0, 1.0, 0.0, y],
        [0.0, 0.0, 1.0, z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Pose from position and roll–pitch–yaw (`Rot_z(yaw)·Rot_y(pitch)·Rot_x(roll)`).
pub fn pose_xyz_rpy(p: [f64; 3], rpy: [f64; 3]) -> Mat4 {
    let r = mul(&rot_z(rpy[2]), &mul(&rot_y(rpy[1]), &rot_x(rpy[0])));
    mul(&translation(p[0], p[1], p[2]), &r)
}

/// The standard DH link transform `Rot_z(θ)·Trans_z(d)·Trans_x(a)·Rot_x(α)`.
pub fn dh(a: f64, alpha: f64, d: f64, theta: f64) -> Mat4 {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    [
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// What a DH row's joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// The joint variable is θ (radians), added to the row's θ offset.
    Revolute,
    /// The joint variable is d (length units), added to the row's d offset.
    Prismatic,
    /// No variable.
    Fixed,
}

/// One DH row with its joint and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct DhRow {
    /// Link length `a`.
    pub a: f64,
    /// Link twist `α` (radians).
    pub alpha: f64,
    /// Link offset `d` (offset added to a prismatic variable).
    pub d: f64,
    /// Joint angle `θ` (offset added to a revolute variable).
    pub theta: f64,
    /// Joint type.
    pub kind: JointKind,
    /// Joint limits `(min, max)` of the variable.
    pub limits: (f64, f64),
}

impl DhRow {
    /// The row's transform for joint value `q` (ignored for fixed rows).
    pub fn transform(&self, q: f64) -> Mat4 {
        match self.kind {
            JointKind::Revolute => dh(self.a, self.alpha, self.d, self.theta + q),
            JointKind::Prismatic => dh(self.a, self.alpha, self.d + q, self.theta),
            JointKind::Fixed => dh(self.a, self.alpha, self.d, self.theta),
        }
    }
}

/// A serial chain: a base pose and DH rows. A universal joint (§6.5: abduction–
/// adduction then flexion–extension about two axes through one point) is two
/// revolute rows, the first with `a = d = 0` and `α = ±π/2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Pose of the chain's base in its parent's frame (a finger's base in the palm).
    pub base: Mat4,
    /// The DH rows, base to tip.
    pub rows: Vec<DhRow>,
}

impl Chain {
    /// Number of joint variables (non-fixed rows).
    pub fn dof(&self) -> usize {
        self.rows
            .iter()
            .filter(|r| r.kind != JointKind::Fixed)
            .count()
    }

    /// Every row's frame `parent · base · F_1 ⋯ F_i` (the convention of Fig. 6.4),
    /// for joint values `q` (one per non-fixed row). Panics if `q` has the wrong length.
    pub fn frames(&self, parent: &Mat4, q: &[f64]) -> Vec<Mat4> {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        let mut t = mul(parent, &self.base);
        let mut qi = q.iter();
        self.rows
            .iter()
            .map(|r| {
                let v = if r.kind == JointKind::Fixed {
                    0.0
                } else {
                    *qi.next().unwrap()
                };
                t = mul(&t, &r.transform(v));
                t
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn rev(a: f64, alpha: f64) -> DhRow {
        DhRow {
            a,
            alpha,
            d: 0.0,
            theta: 0.0,
            kind: JointKind::Revolute,
            limits: (-PI, PI),
        }
    }

    fn close(a: &Mat4, b: &Mat4, tol: f64) -> bool {
        (0..4).all(|i| (0..4).all(|j| (a[i][j] - b[i][j]).abs() <= tol))
    }

    #[test]
    fn reproduces_thesis_figure_6_4() {
        // Prototype1 index finger, planar part: a = (3.81, 2.7, 2.26), α = d = 0.
        let chain = Chain {
            base: IDENTITY,
            rows: vec![rev(3.81, 0.0), rev(2.7, 0.0), rev(2.26, 0.0)],
        };
        let f = chain.frames(&IDENTITY, &[PI / 10.0, PI / 6.0, PI / 6.0]);
        let want = [
            ([0.9511, -0.3090, 0.3090, 0.9511], [3.6235, 1.1774]),
            ([0.6691, -0.7431, 0.7431, 0.6691], [5.4302, 3.1838]),
            ([0.2079, -0.9781, 0.9781, 0.2079], [5.9001, 5.3945]),
        ];
        for (fr, (r, t)) in f.iter().zip(want) {
            assert!((fr[0][0] - r[0]).abs() < 1e-4 && (fr[0][1] - r[1]).abs() < 1e-4);
            assert!((fr[1][0] - r[2]).abs() < 1e-4 && (fr[1][1] - r[3]).abs() < 1e-4);
            assert!(
                (fr[0][3] - t[0]).abs() < 1e-4 && (fr[1][3] - t[1]).abs() < 1e-4,
                "{fr:?}"
            );
            assert!((fr[2][2] - 1.0).abs() < 1e-12 && fr[2][3].abs() < 1e-12);
        }
    }

    #[test]
    fn universal_joint_is_two_rotations_about_one_point() {
        // Universal base (a = 0, α = π/2) then a flexion link of length 5.
        let chain = Chain {
            base: translation(1.0, 2.0, 0.5),
            rows: vec![rev(0.0, PI / 2.0), rev(5.0, 0.0)],
        };
        for (aa, fe) in [(0.0, 0.0), (0.3, -0.7), (-0.4, 1.2)] {
            let f = chain.frames(&IDENTITY, &[aa, fe]);
            // Explicit: about z by the abduction angle, tilt the flexion axis by α, flex, reach a.
            let explicit = mul(
                &translation(1.0, 2.0, 0.5),
                &mul(
                    &rot_z(aa),
                    &mul(
                        &rot_x(PI / 2.0),
                        &mul(&rot_z(fe), &translation(5.0, 0.0, 0.0)),
                    ),
                ),
            );
            assert!(close(&f[1], &explicit, 1e-12));
            // Both axes pass through the base point: the first frame has no translation.
            assert!((f[0][0][3] - 1.0).abs() < 1e-12 && (f[0][1][3] - 2.0).abs() < 1e-12);
        }
    }
}
