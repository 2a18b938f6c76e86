//! Small palm-motion helpers of the task controller: world-z offsets, the
//! rotation angle of a transform, turns about a point, the smoothstep and
//! palm interpolation (slerp for the rotation). Row-major 4×4 world poses,
//! radians.

use crate::model::kinematics::{mul, translation, Mat4};

/// `m` raised by `up` along world z.
pub(crate) fn world_z(m: &Mat4, up: f64) -> Mat4 {
    let mut r = *m;
    r[2][3] += up;
    r
}

/// `m` moved by `dist` along the unit world direction `d`.
pub(crate) fn along(m: &Mat4, d: [f64; 3], dist: f64) -> Mat4 {
    let mut r = *m;
    for k in 0..3 {
        r[k][3] += dist * d[k];
    }
    r
}

pub(crate) use crate::model::kinematics::rotation_angle as angle_of;

/// `m` turned by rotation `r` about the point `c` (world): T(c) · r · T(−c) · m.
pub(crate) fn turned(c: [f64; 3], r: &Mat4, m: &Mat4) -> Mat4 {
    let about = mul(
        &translation(c[0], c[1], c[2]),
        &mul(r, &translation(-c[0], -c[1], -c[2])),
    );
    mul(&about, m)
}

pub(crate) use crate::geom::smoothstep as smooth;

/// The palm pose a fraction `s` of the way from `a` to `b`: linear position, slerped rotation.
pub(crate) fn interp_palm(a: &Mat4, b: &Mat4, s: f64) -> Mat4 {
    use crate::geom::{mat_of, pose_of};
    let (pa, pb) = (pose_of(a), pose_of(b));
    let rot = pa.rotation.slerp(pb.rotation, s);
    let t = pa.translation + (pb.translation - pa.translation) * s;
    mat_of(&rapier3d_f64::prelude::Pose::from_parts(t, rot))
}
