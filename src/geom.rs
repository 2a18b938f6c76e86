//! The bottom floor: 3-vectors as `[f64; 3]`, rigid transforms as row-major
//! 4×4 matrices ([`Mat4`]), and the conversions between those matrices and
//! parry/rapier poses. Written once here, below `model`, `collision`,
//! `physics` and `render`, so that no room carries its own copy.
//!
//! Frames and units are whatever the caller's are: nothing here knows of
//! grasps, hands or scenes.

use parry3d_f64::math::{Pose, Vector};

/// A 4×4 homogeneous transform, row-major (`m[row][col]`, translation in column 3).
pub type Mat4 = [[f64; 4]; 4];

/// Dot product `a · b`.
#[inline]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product `a × b`.
#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Difference `a − b`.
#[inline]
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Euclidean length `|a|`.
#[inline]
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// `a / |a|` (no guard: a zero vector gives NaNs; see [`unit`]).
#[inline]
pub fn normalize(a: [f64; 3]) -> [f64; 3] {
    let l = norm(a);
    a.map(|x| x / l)
}

/// `a / |a|` with the length floored at 1e-300 (a zero vector stays zero).
#[inline]
pub fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = norm(a).max(1e-300);
    a.map(|x| x / l)
}

/// A 3-array as a parry vector.
#[inline]
pub fn v3(a: [f64; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

/// A parry vector as a 3-array.
#[inline]
pub fn a3(v: Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A row-major 4×4 rigid transform as a parry (and rapier) pose; the rotation
/// part is turned into a unit quaternion.
pub fn pose_of(m: &Mat4) -> Pose {
    use parry3d_f64::glamx::{DMat3, DQuat, DVec3};
    let r = DMat3::from_cols(
        DVec3::new(m[0][0], m[1][0], m[2][0]),
        DVec3::new(m[0][1], m[1][1], m[2][1]),
        DVec3::new(m[0][2], m[1][2], m[2][2]),
    );
    Pose::from_parts(
        Vector::new(m[0][3], m[1][3], m[2][3]),
        DQuat::from_mat3(&r).normalize(),
    )
}

/// A parry (or rapier) pose as a row-major 4×4 transform.
pub fn mat_of(p: &Pose) -> Mat4 {
    let x = a3(p.rotation * Vector::X);
    let y = a3(p.rotation * Vector::Y);
    let z = a3(p.rotation * Vector::Z);
    let t = a3(p.translation);
    [
        [x[0], y[0], z[0], t[0]],
        [x[1], y[1], z[1], t[1]],
        [x[2], y[2], z[2], t[2]],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Smoothstep 3u² − 2u³ of `u` clamped to [0, 1] (zero speed at both
/// ends): how task-scene motions and the validation's closing are timed.
pub fn smoothstep(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}

/// `m · p` for a point `p` (rotation and translation).
pub fn transform_point(m: &Mat4, p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3])
}

/// `m · v` for a direction `v` (rotation only).
pub fn transform_vector(m: &Mat4, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

/// `[x, y, z, w]` of the rotation of a rigid transform `m` (unit, `w ≥ 0`):
/// the order glTF and scipy use.
pub fn quaternion(m: &Mat4) -> [f64; 4] {
    let q = pose_of(m).rotation;
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [s * q.x, s * q.y, s * q.z, s * q.w]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_round_trips_through_parry() {
        let m = crate::model::kinematics::pose_xyz_rpy([1.0, -2.0, 3.5], [0.3, -0.7, 2.9]);
        let back = mat_of(&pose_of(&m));
        for i in 0..4 {
            for j in 0..4 {
                assert!((m[i][j] - back[i][j]).abs() < 1e-12, "{i},{j}");
            }
        }
    }

    #[test]
    fn vector_helpers() {
        let (a, b) = ([1.0, 2.0, 3.0], [-2.0, 0.5, 4.0]);
        let c = cross(a, b);
        assert!(dot(c, a).abs() < 1e-12 && dot(c, b).abs() < 1e-12);
        assert_eq!(sub(a, b), [3.0, 1.5, -1.0]);
        assert!((norm(normalize(b)) - 1.0).abs() < 1e-15);
        assert_eq!(unit([0.0; 3]), [0.0; 3]);
    }
}
