//! Denavit–Hartenberg kinematics (thesis §6.5) with revolute, prismatic and
//! universal joints.
//!
//! Convention: standard (Craig/Spong) DH, `F_i = Rot_z(θ_i)·Trans_z(d_i)·Trans_x(a_i)·Rot_x(α_i)`
//! (the thesis's eq. 6.1 prints `Rot_x(θ_i)` and a wrong (2,3) entry; this is the
//! matrix it actually uses — Fig. 6.4 is reproduced by the tests). Frames are
//! 4×4 homogeneous matrices, row-major; lengths in the hand's units (the thesis
//! uses centimetres), angles in radians.

pub use crate::geom::Mat4;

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

/// What a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum JointKind {
    /// The variable is an angle (radians) about the joint axis.
    Revolute,
    /// The variable is a displacement (length units) along the joint axis.
    Prismatic,
    /// No variable.
    Fixed,
}

/// One DH row with its joint and limits (the hand-file view of a joint).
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

/// A joint variable that follows another one of the same chain (URDF
/// `<mimic>`, MJCF `<equality joint>`): `q = offset + multiplier · x +
/// higher[0] · x² + higher[1] · x³ + higher[2] · x⁴` with `x = q[joint]`
/// (linear unless an MJCF `polycoef` says otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// Index (into the chain's joints) of the joint that is copied; it must come
    /// earlier in the chain and be actuated.
    pub joint: usize,
    /// Multiplier.
    pub multiplier: f64,
    /// Offset (radians or length units).
    pub offset: f64,
    /// Coefficients of x², x³ and x⁴ (0 for a linear coupling).
    pub higher: [f64; 3],
}

impl Mimic {
    /// The follower's value when the leader is at `x`.
    pub fn value(&self, x: f64) -> f64 {
        poly_value(self.offset, self.multiplier, self.higher, x)
    }

    /// A bound on |dq/dx| for the leader anywhere in `limits`.
    pub fn rate_bound(&self, limits: (f64, f64)) -> f64 {
        poly_rate_bound(self.multiplier, self.higher, limits)
    }
}

/// `c0 + c1·x + h0·x² + h1·x³ + h2·x⁴` (Horner).
pub fn poly_value(c0: f64, c1: f64, h: [f64; 3], x: f64) -> f64 {
    c0 + x * (c1 + x * (h[0] + x * (h[1] + x * h[2])))
}

/// `|c1| + 2|h0|m + 3|h1|m² + 4|h2|m³` with `m` the largest |x| in `limits`:
/// a bound on the slope of [`poly_value`] there.
pub fn poly_rate_bound(c1: f64, h: [f64; 3], limits: (f64, f64)) -> f64 {
    let m = limits.0.abs().max(limits.1.abs());
    c1.abs() + m * (2.0 * h[0].abs() + m * (3.0 * h[1].abs() + m * 4.0 * h[2].abs()))
}

/// A general joint: `T(q) = origin · M(axis, offset + q) · post`, where `M` is a
/// rotation about (revolute) or translation along (prismatic) the unit `axis`,
/// expressed in the frame `parent · origin`. A DH row is `origin = I`,
/// `axis = z`, `post = Trans_z(d)·Trans_x(a)·Rot_x(α)` (revolute; prismatic moves
/// `Rot_z(θ)` into `origin`); a URDF joint is its `<origin>`, `<axis>` and `post = I`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint type.
    pub kind: JointKind,
    /// Fixed transform before the motion (in the parent frame).
    pub origin: Mat4,
    /// Unit motion axis in the frame `parent · origin`.
    pub axis: [f64; 3],
    /// Constant added to the variable.
    pub offset: f64,
    /// Fixed transform after the motion.
    pub post: Mat4,
    /// Limits `(min, max)` of the variable (radians or length units).
    pub limits: (f64, f64),
    /// Set when the variable follows another joint instead of being actuated.
    pub mimic: Option<Mimic>,
    /// Rated effort of the joint's actuator in SI units whatever the file's
    /// length unit (N·m for revolute, N for prismatic joints): URDF
    /// `<limit effort>`, MJCF actuator `forcerange` (or `ctrlrange` of a
    /// `<motor>`) × gear, or a hand file's `effort`. `None`: not rated.
    pub effort: Option<f64>,
    /// The gains of the position servo the file puts on the joint, SI units
    /// per unit of the joint's coordinate (MJCF `<position kp kv>` or a
    /// `<general>` servo's gain and bias, × gear²; the joint's own `damping`
    /// added to the servo's): `(stiffness N·m/rad,
    /// damping N·m·s/rad)` for revolute joints, N/m and N·s/m prismatic.
    /// Used by the actuated drive only with `file_servo_gains`.
    pub servo_gains: Option<(f64, f64)>,
    /// The joint's own dynamics from the file, SI units whatever the file's
    /// length unit: reflected rotor inertia (MJCF `armature`: kg·m² revolute,
    /// kg prismatic) and dry friction (MJCF `frictionloss`, URDF `<dynamics
    /// friction>`: N·m or N). Used by the actuated drive only with
    /// `file_joint_dynamics` ([`crate::physics::hand::Actuators`]).
    pub dynamics: JointDynamics,
}

/// A joint's own dynamics as its file gives them ([`Joint::dynamics`]);
/// `None` where the file says nothing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointDynamics {
    /// Reflected rotor inertia: kg·m² (revolute) or kg (prismatic).
    pub armature: Option<f64>,
    /// Dry (Coulomb) joint friction: the largest torque (N·m) or force (N) it
    /// resists with.
    pub friction: Option<f64>,
}

impl From<&DhRow> for Joint {
    fn from(r: &DhRow) -> Self {
        let tail = mul(&translation(r.a, 0.0, 0.0), &rot_x(r.alpha));
        let (origin, offset, post) = match r.kind {
            JointKind::Revolute | JointKind::Fixed => {
                (IDENTITY, r.theta, mul(&translation(0.0, 0.0, r.d), &tail))
            }
            JointKind::Prismatic => (rot_z(r.theta), r.d, tail),
        };
        let (origin, offset) = if r.kind == JointKind::Fixed {
            (rot_z(r.theta), 0.0)
        } else {
            (origin, offset)
        };
        Joint {
            kind: r.kind,
            origin,
            axis: [0.0, 0.0, 1.0],
            offset,
            post,
            limits: r.limits,
            mimic: None,
            effort: None,
            servo_gains: None,
            dynamics: JointDynamics::default(),
        }
    }
}

/// Rotation by `t` radians about the unit axis `k` (Rodrigues).
pub fn rot_axis(k: [f64; 3], t: f64) -> Mat4 {
    let (s, c) = t.sin_cos();
    let v = 1.0 - c;
    let [x, y, z] = k;
    [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s, 0.0],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s, 0.0],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

impl Joint {
    /// Whether the joint has its own variable (not fixed, not a mimic).
    pub fn actuated(&self) -> bool {
        self.kind != JointKind::Fixed && self.mimic.is_none()
    }

    /// The joint's transform for variable value `q` (ignored when fixed).
    pub fn transform(&self, q: f64) -> Mat4 {
        let v = self.offset + q;
        let m = match self.kind {
            JointKind::Revolute => rot_axis(self.axis, v),
            JointKind::Prismatic => {
                translation(self.axis[0] * v, self.axis[1] * v, self.axis[2] * v)
            }
            JointKind::Fixed => IDENTITY,
        };
        mul(&self.origin, &mul(&m, &self.post))
    }
}

/// A serial chain: a base pose and joints. A universal joint (§6.5: abduction–
/// adduction then flexion–extension about two axes through one point) is two
/// revolute DH rows, the first with `a = d = 0` and `α = ±π/2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Pose of the chain's base in its parent's frame (a finger's base in the palm).
    pub base: Mat4,
    /// The joints, base to tip.
    pub joints: Vec<Joint>,
}

impl Chain {
    /// A chain of DH rows.
    pub fn from_dh(base: Mat4, rows: &[DhRow]) -> Self {
        Chain {
            base,
            joints: rows.iter().map(Joint::from).collect(),
        }
    }

    /// Number of actuated joint variables (not fixed, not mimic).
    pub fn dof(&self) -> usize {
        self.joints.iter().filter(|j| j.actuated()).count()
    }

    /// Indices of the actuated joints, in order.
    pub fn actuated(&self) -> Vec<usize> {
        (0..self.joints.len())
            .filter(|&i| self.joints[i].actuated())
            .collect()
    }

    /// The value of every joint (fixed ones 0, mimic ones computed) from the
    /// actuated values `q`. Panics if `q.len() != self.dof()`.
    pub fn expand(&self, q: &[f64]) -> Vec<f64> {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        let mut all = vec![0.0; self.joints.len()];
        let mut qi = q.iter();
        for (i, j) in self.joints.iter().enumerate() {
            all[i] = match (j.kind, j.mimic) {
                (JointKind::Fixed, _) => 0.0,
                (_, Some(m)) => m.value(all[m.joint]),
                _ => *qi.next().unwrap(),
            };
        }
        all
    }

    /// Every joint's frame `parent · base · T_1 ⋯ T_i` (for DH rows the convention
    /// of Fig. 6.4), for actuated joint values `q`. Panics if `q` has the wrong length.
    pub fn frames(&self, parent: &Mat4, q: &[f64]) -> Vec<Mat4> {
        let all = self.expand(q);
        let mut t = mul(parent, &self.base);
        self.joints
            .iter()
            .zip(all)
            .map(|(j, v)| {
                t = mul(&t, &j.transform(v));
                t
            })
            .collect()
    }

    /// World position and unit direction of joint `i`'s axis for actuated values
    /// `q` (the frame before the motion: `parent · base · T_1 ⋯ T_{i−1} · origin_i`).
    pub fn joint_axis(&self, parent: &Mat4, q: &[f64], i: usize) -> ([f64; 3], [f64; 3]) {
        let f = self.frames(parent, q);
        let before = if i == 0 {
            mul(parent, &self.base)
        } else {
            f[i - 1]
        };
        let m = mul(&before, &self.joints[i].origin);
        let a = self.joints[i].axis;
        let dir = [0, 1, 2].map(|r| m[r][0] * a[0] + m[r][1] * a[1] + m[r][2] * a[2]);
        ([m[0][3], m[1][3], m[2][3]], dir)
    }
}

/// The translation (origin) of a transform.
pub fn origin(m: &Mat4) -> [f64; 3] {
    [m[0][3], m[1][3], m[2][3]]
}

/// Distance between the origins of two transforms.
pub fn origin_distance(a: &Mat4, b: &Mat4) -> f64 {
    let (p, q) = (origin(a), origin(b));
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// The rotation angle of a transform's rotation part, radians in [0, π]
/// (from its trace).
pub fn rotation_angle(m: &Mat4) -> f64 {
    let tr = m[0][0] + m[1][1] + m[2][2];
    ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

/// The inverse of a rigid transform (rotation + translation).
pub fn inverse(m: &Mat4) -> Mat4 {
    let mut r = [[0.0; 4]; 4];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = m[j][i];
        }
        r[i][3] = -(0..3).map(|k| m[k][i] * m[k][3]).sum::<f64>();
    }
    r[3][3] = 1.0;
    r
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
        let chain = Chain::from_dh(IDENTITY, &[rev(3.81, 0.0), rev(2.7, 0.0), rev(2.26, 0.0)]);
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
        let chain = Chain::from_dh(
            translation(1.0, 2.0, 0.5),
            &[rev(0.0, PI / 2.0), rev(5.0, 0.0)],
        );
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

    #[test]
    fn general_joint_equals_dh_row_for_every_kind() {
        let mut rng = crate::util::SplitMix64::new(7);
        for kind in [JointKind::Revolute, JointKind::Prismatic, JointKind::Fixed] {
            for _ in 0..50 {
                let r = DhRow {
                    a: rng.range(-3.0, 3.0),
                    alpha: rng.range(-PI, PI),
                    d: rng.range(-2.0, 2.0),
                    theta: rng.range(-PI, PI),
                    kind,
                    limits: (-1.0, 1.0),
                };
                let q = rng.range(-1.0, 1.0);
                assert!(close(&Joint::from(&r).transform(q), &r.transform(q), 1e-12));
            }
        }
        for (k, m) in [([1.0, 0.0, 0.0], rot_x(0.7)), ([0.0, 1.0, 0.0], rot_y(0.7))] {
            assert!(close(&rot_axis(k, 0.7), &m, 1e-15));
        }
    }

    #[test]
    fn joint_axis_is_the_previous_frame_z_for_dh_chains() {
        let chain = Chain::from_dh(
            translation(1.0, 0.0, 0.0),
            &[rev(0.0, PI / 2.0), rev(5.0, 0.0), rev(4.0, 0.0)],
        );
        let q = [0.3, 0.5, -0.2];
        let f = chain.frames(&IDENTITY, &q);
        let (p, d) = chain.joint_axis(&IDENTITY, &q, 2);
        assert!((0..3).all(|r| (p[r] - f[1][r][3]).abs() < 1e-12));
        assert!((0..3).all(|r| (d[r] - f[1][r][2]).abs() < 1e-12));
        let (p0, d0) = chain.joint_axis(&IDENTITY, &q, 0);
        assert_eq!((p0, d0), ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]));
    }
}
