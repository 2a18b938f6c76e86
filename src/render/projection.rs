//! Camera and light matrices (row-major 4×4, f64) and their f32 form for the GPU.

use crate::geom::{cross, dot, sub, unit};

/// Matrix product `a · b` (row-major 4×4).
pub fn mm(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    crate::model::kinematics::mul(a, b)
}

/// Right-handed look-at view matrix (row-major).
pub fn look_at(eye: [f64; 3], target: [f64; 3], up: [f64; 3]) -> [[f64; 4]; 4] {
    let f = unit(sub(target, eye));
    let mut s = cross(f, up);
    if dot(s, s) < 1e-18 {
        s = cross(f, [0.0, 1.0, 0.0]);
    }
    let s = unit(s);
    let u = cross(s, f);
    [
        [s[0], s[1], s[2], -dot(s, eye)],
        [u[0], u[1], u[2], -dot(u, eye)],
        [-f[0], -f[1], -f[2], dot(f, eye)],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Perspective projection to wgpu clip space (depth 0..1), row-major.
pub fn perspective(fov_y: f64, aspect: f64, near: f64, far: f64) -> [[f64; 4]; 4] {
    let f = 1.0 / (fov_y / 2.0).tan();
    [
        [f / aspect, 0.0, 0.0, 0.0],
        [0.0, f, 0.0, 0.0],
        [0.0, 0.0, far / (near - far), near * far / (near - far)],
        [0.0, 0.0, -1.0, 0.0],
    ]
}

/// Orthographic projection (depth 0..1), row-major.
pub fn ortho(half: f64, near: f64, far: f64) -> [[f64; 4]; 4] {
    [
        [1.0 / half, 0.0, 0.0, 0.0],
        [0.0, 1.0 / half, 0.0, 0.0],
        [0.0, 0.0, 1.0 / (near - far), near / (near - far)],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Row-major f64 to column-major f32 (WGSL's layout).
pub fn gpu(m: &[[f64; 4]; 4]) -> [[f32; 4]; 4] {
    let mut o = [[0f32; 4]; 4];
    for c in 0..4 {
        for r in 0..4 {
            o[c][r] = m[r][c] as f32;
        }
    }
    o
}
