//! Generators for the thesis objects (Table 5.1, Ch. 7) and hands (Tables 5.2,
//! 5.4, 5.6). The thesis's CAD models are not public: these are committed,
//! deterministic stand-ins with the published sizes, kinematics and roughly the
//! published triangle counts. `simrun generate-objects` / `generate-hands`
//! write them; tests check that the committed files equal this output.
//!
//! Object frames: every object's bounding box is centred at the origin, z up.

use crate::geom::cross;
use crate::model::hand::{ContactDefaults, FingerFile, HandFile, JointFile, JointProfile};
use crate::model::kinematics::{JointKind, Mat4};
use crate::model::mesh::TriMesh;
use crate::model::shape::{revolve_with, Piece, Pose, Shape};
use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};

/// Table 5.1's sphere: 8 across (radius 4), a 60 × 31 UV sphere (3,600 triangles).
pub fn sphere() -> TriMesh {
    TriMesh::uv_sphere(4.0, 60, 31)
}

/// The Ch. 7 block, 6 × 32 × 8.
pub fn block() -> TriMesh {
    TriMesh::cuboid(6.0, 32.0, 8.0)
}

/// A chess rook (Table 5.1: 5.47 × 5.45 × 10.5): a revolved outline (base
/// mouldings, tapered shaft, collar, head) with a hollow top whose rim has six
/// merlons and six notches 0.7 deep; 144 segments around, 6,624 triangles.
pub fn rook() -> TriMesh {
    let r0 = 5.47 / 2.0;
    // (r, z) bottom pole to top pole; the two points flagged `true` form the rim.
    let outline: [(f64, f64, bool); 25] = [
        (0.0, 0.0, false),
        (r0, 0.0, false),
        (r0, 0.45, false),
        (2.60, 0.62, false),
        (2.55, 0.85, false),
        (2.40, 1.00, false),
        (2.15, 1.15, false),
        (1.90, 1.35, false),
        (1.72, 1.65, false),
        (1.62, 2.20, false),
        (1.55, 3.20, false),
        (1.48, 4.40, false),
        (1.44, 5.60, false),
        (1.47, 6.50, false),
        (1.62, 7.10, false),
        (1.95, 7.55, false),
        (2.30, 7.80, false),
        (2.30, 8.10, false),
        (2.05, 8.30, false),
        (2.15, 8.55, false),
        (2.32, 8.75, false),
        (2.32, 10.5, true),
        (1.70, 10.5, true),
        (1.70, 9.40, false),
        (0.0, 9.40, false),
    ];
    let profile: Vec<[f64; 2]> = outline.iter().map(|&(r, z, _)| [r, z]).collect();
    let sectors = 12.0;
    let mut m = revolve_with(&profile, 144, |k, phi, z| {
        let notch = ((phi / (2.0 * PI) * sectors + 1e-9).floor() as i64) % 2 == 1;
        if outline[k].2 && notch {
            z - 0.7
        } else {
            z
        }
    });
    m.transform(&crate::model::kinematics::translation(0.0, 0.0, -5.25));
    m
}

/// Polynomial smooth minimum (blend width `k`).
fn smin(a: f64, b: f64, k: f64) -> f64 {
    let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
    b * (1.0 - h) + a * h - k * h * (1.0 - h)
}

/// The rabbit toy's implicit function (negative inside): a smooth union of
/// ellipsoids — body, head, snout, two ears, four feet, a tail.
fn rabbit_field(p: [f64; 3]) -> f64 {
    // (centre, radii, tilt about x in radians) — units before the final scaling.
    const PARTS: [([f64; 3], [f64; 3], f64); 11] = [
        ([0.0, 0.0, 6.0], [5.4, 3.3, 6.0], 0.0),       // body
        ([1.4, 0.0, 13.3], [3.1, 2.7, 3.0], 0.0),      // head
        ([4.1, 0.0, 12.6], [1.4, 1.3, 1.2], 0.0),      // snout
        ([0.3, 1.5, 18.6], [0.95, 0.55, 3.9], 0.25),   // ear (left, tilted out)
        ([0.6, -1.5, 18.4], [0.95, 0.55, 3.7], -0.27), // ear (right)
        ([3.6, 1.7, 0.9], [2.1, 0.95, 0.9], 0.0),      // front foot
        ([3.6, -1.7, 0.9], [2.1, 0.95, 0.9], 0.0),     // front foot
        ([-2.4, 2.2, 1.1], [3.0, 1.1, 1.1], 0.0),      // hind foot
        ([-2.4, -2.2, 1.1], [3.0, 1.1, 1.1], 0.0),     // hind foot
        ([-5.4, 0.0, 4.6], [1.2, 1.2, 1.2], 0.0),      // tail
        ([2.2, 0.0, 9.6], [2.4, 2.2, 1.8], 0.0),       // chest/neck
    ];
    let mut f = f64::INFINITY;
    for (c, r, tilt) in PARTS {
        let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        let (s, co) = tilt.sin_cos();
        let q = [d[0], co * d[1] + s * d[2], -s * d[1] + co * d[2]];
        let e = ((q[0] / r[0]).powi(2) + (q[1] / r[1]).powi(2) + (q[2] / r[2]).powi(2)).sqrt();
        let g = (e - 1.0) * r[0].min(r[1]).min(r[2]);
        f = if f.is_infinite() { g } else { smin(f, g, 0.8) };
    }
    f
}

/// Marching tetrahedra (Kuhn's 6 tetrahedra per cube, one diagonal direction
/// everywhere, so the surface is closed and manifold) of the zero set of `f`
/// (negative inside) on a grid of spacing `h` over `[lo, hi]`. Grid values
/// within `0.01·h` of zero are pushed off it so no triangle degenerates.
/// Written by hand: no maintained crate does closed, welded marching tetrahedra.
pub fn marching_tetrahedra(
    f: impl Fn([f64; 3]) -> f64,
    lo: [f64; 3],
    hi: [f64; 3],
    h: f64,
) -> TriMesh {
    let n = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / h).ceil() as usize + 1);
    let idx = |i: usize, j: usize, k: usize| (k * n[1] + j) * n[0] + i;
    let pos = |i: usize, j: usize, k: usize| {
        [
            lo[0] + i as f64 * h,
            lo[1] + j as f64 * h,
            lo[2] + k as f64 * h,
        ]
    };
    let mut val = vec![0.0; n[0] * n[1] * n[2]];
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let mut v = f(pos(i, j, k));
                if v.abs() < 0.01 * h {
                    v = if v < 0.0 { -0.01 * h } else { 0.01 * h };
                }
                val[idx(i, j, k)] = v;
            }
        }
    }
    let mut m = TriMesh::default();
    let mut edge_vertex: HashMap<(usize, usize), u32> = HashMap::new();
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for k in 0..n[2] - 1 {
        for j in 0..n[1] - 1 {
            for i in 0..n[0] - 1 {
                for p in perms {
                    // Path 000 → e_a → e_a + e_b → 111.
                    let mut c = [0usize; 3];
                    let mut tet = [(0usize, [0.0; 3]); 4];
                    for (s, t) in tet.iter_mut().enumerate() {
                        if s > 0 {
                            c[p[s - 1]] = 1;
                        }
                        let (a, b, d) = (i + c[0], j + c[1], k + c[2]);
                        *t = (idx(a, b, d), pos(a, b, d));
                    }
                    let inside: Vec<usize> = (0..4).filter(|&s| val[tet[s].0] < 0.0).collect();
                    let outside: Vec<usize> = (0..4).filter(|&s| val[tet[s].0] >= 0.0).collect();
                    if inside.is_empty() || outside.is_empty() {
                        continue;
                    }
                    let mut ev = |a: usize, b: usize, m: &mut TriMesh| -> u32 {
                        let (ia, pa) = tet[a];
                        let (ib, pb) = tet[b];
                        let key = if ia < ib { (ia, ib) } else { (ib, ia) };
                        *edge_vertex.entry(key).or_insert_with(|| {
                            let (fa, fb) = (val[ia], val[ib]);
                            let t = fa / (fa - fb);
                            m.vertices
                                .push([0, 1, 2].map(|q| pa[q] + t * (pb[q] - pa[q])));
                            m.vertices.len() as u32 - 1
                        })
                    };
                    let polys: Vec<[u32; 3]> = match inside.len() {
                        1 | 3 => {
                            let (one, rest) = if inside.len() == 1 {
                                (inside[0], &outside)
                            } else {
                                (outside[0], &inside)
                            };
                            vec![[
                                ev(one, rest[0], &mut m),
                                ev(one, rest[1], &mut m),
                                ev(one, rest[2], &mut m),
                            ]]
                        }
                        _ => {
                            let (a, b, c2, d) = (inside[0], inside[1], outside[0], outside[1]);
                            let q = [
                                ev(a, c2, &mut m),
                                ev(a, d, &mut m),
                                ev(b, d, &mut m),
                                ev(b, c2, &mut m),
                            ];
                            vec![[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
                        }
                    };
                    // Orient outward: along inside → outside.
                    let mean = |s: &[usize]| {
                        let mut v = [0.0; 3];
                        for &x in s {
                            for q in 0..3 {
                                v[q] += tet[x].1[q] / s.len() as f64;
                            }
                        }
                        v
                    };
                    let (mi, mo) = (mean(&inside), mean(&outside));
                    let out = [mo[0] - mi[0], mo[1] - mi[1], mo[2] - mi[2]];
                    for t in polys {
                        let [a, b, c] = t.map(|v| m.vertices[v as usize]);
                        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                        let nrm = [
                            u[1] * v[2] - u[2] * v[1],
                            u[2] * v[0] - u[0] * v[2],
                            u[0] * v[1] - u[1] * v[0],
                        ];
                        if nrm[0] * out[0] + nrm[1] * out[1] + nrm[2] * out[2] >= 0.0 {
                            m.triangles.push(t);
                        } else {
                            m.triangles.push([t[0], t[2], t[1]]);
                        }
                    }
                }
            }
        }
    }
    m
}

/// Scales each axis so the bounding box is `size`, centred at the origin.
pub fn fit_bbox(m: &mut TriMesh, size: [f64; 3]) {
    let (lo, hi) = m.bbox();
    for v in &mut m.vertices {
        for k in 0..3 {
            v[k] = (v[k] - (lo[k] + hi[k]) / 2.0) * size[k] / (hi[k] - lo[k]);
        }
    }
}

/// The rabbit toy (Table 5.1: 13.32 × 6.91 × 22.46, ≈32 k triangles): the
/// zero set of [`rabbit_field`] by marching tetrahedra, scaled to the table's box.
pub fn rabbit() -> TriMesh {
    let mut m = marching_tetrahedra(rabbit_field, [-7.5, -4.5, -1.0], [7.0, 4.5, 23.5], 0.375);
    fit_bbox(&mut m, [13.32, 6.91, 22.46]);
    m
}

/// All generated objects with their file names.
pub fn objects() -> Vec<(&'static str, TriMesh)> {
    vec![
        ("sphere.stl", sphere()),
        ("rook.stl", rook()),
        ("rabbit.stl", rabbit()),
        ("block.stl", block()),
    ]
}

// ---------------------------------------------------------------------------
// Hands
// ---------------------------------------------------------------------------

/// A finger's base pose in the palm frame: at `origin`, pointing along `dir` at
/// zero joint values, its flexion bending `dir` toward `inward`. `first_alpha`
/// is the first DH row's twist (0: planar finger, the first joint flexes;
/// ±π/2: universal joint, the first joint abducts about the remaining axis).
pub fn finger_base(origin: [f64; 3], dir: [f64; 3], inward: [f64; 3], first_alpha: f64) -> Pose {
    let flex = cross(dir, inward);
    let x = dir;
    let (y, z) = if first_alpha == 0.0 {
        (cross(flex, x), flex)
    } else {
        let y = if first_alpha > 0.0 {
            flex.map(|v| -v)
        } else {
            flex
        };
        (y, cross(x, y))
    };
    let m: Mat4 = [
        [x[0], y[0], z[0], origin[0]],
        [x[1], y[1], z[1], origin[1]],
        [x[2], y[2], z[2], origin[2]],
        [0.0, 0.0, 0.0, 1.0],
    ];
    Pose::from_matrix(&m)
}

/// A phalanx: a rounded box along the row's −x from `gap` after the proximal
/// joint to `gap` before the distal one (`width` across the flexion plane,
/// `thick` along the joint axis).
fn phalanx(a: f64, width: f64, thick: f64, radius: f64, segments: u32) -> Piece {
    let gap = 0.15;
    Piece {
        shape: Shape::RoundedBox {
            size: [a - 2.0 * gap, width, thick],
            radius,
            segments,
        },
        pose: Pose {
            xyz: [-a / 2.0, 0.0, 0.0],
            rpy: [0.0; 3],
        },
    }
}

fn flex_joint(a: f64, alpha: f64, geometry: Vec<Piece>) -> JointFile {
    JointFile {
        a,
        alpha,
        d: 0.0,
        theta: 0.0,
        kind: JointKind::Revolute,
        limits: (-0.35, 1.75),
        profile: Some(JointProfile {
            start: 0.0,
            end: 1.6,
            steps: 8,
        }),
        effort: None,
        geometry,
    }
}

fn universal_joint(alpha: f64, knuckle: f64, segments: u32) -> JointFile {
    JointFile {
        a: 0.0,
        alpha,
        d: 0.0,
        theta: 0.0,
        kind: JointKind::Revolute,
        limits: (-0.35, 0.35),
        profile: Some(JointProfile {
            start: -0.3,
            end: 0.3,
            steps: 2,
        }),
        effort: None,
        geometry: vec![Piece {
            shape: Shape::Sphere {
                radius: knuckle,
                segments,
            },
            pose: Pose::default(),
        }],
    }
}

fn piece(shape: Shape, xyz: [f64; 3]) -> Piece {
    Piece {
        shape,
        pose: Pose { xyz, rpy: [0.0; 3] },
    }
}

/// Table 5.2's Three Finger hand: a round palm (radius 6, 1.5 thick, top face
/// z = 0) and three identical planar fingers of three revolute links a = 5,
/// bases 120° apart on a circle of radius 5.2, 1 above the palm, fingers
/// pointing up (+z) and closing toward the palm axis.
pub fn three_finger() -> HandFile {
    let mut fingers = Vec::new();
    for k in 0..3 {
        let phi = 2.0 * PI * k as f64 / 3.0;
        let radial = [phi.cos(), phi.sin(), 0.0];
        let origin = [5.2 * radial[0], 5.2 * radial[1], 1.0];
        let joints = (0..3)
            .map(|_| {
                let mut j = flex_joint(5.0, 0.0, vec![phalanx(5.0, 1.4, 1.4, 0.3, 3)]);
                j.limits = (-0.6, 1.75);
                j
            })
            .collect();
        fingers.push(FingerFile {
            name: format!("finger{}", k + 1),
            base: finger_base(origin, [0.0, 0.0, 1.0], radial.map(|v| -v), 0.0),
            joints,
            palm_exclude: None,
        });
    }
    let mut palm = vec![piece(
        Shape::Cylinder {
            radius: 6.0,
            length: 1.5,
            segments: 160,
        },
        [0.0, 0.0, -0.75],
    )];
    // Finger mounts: posts under each base axis, just outside the finger's sweep.
    for k in 0..3 {
        let phi = 2.0 * PI * k as f64 / 3.0;
        palm.push(Piece {
            shape: Shape::Box {
                size: [0.6, 1.6, 1.0],
            },
            pose: Pose {
                xyz: [5.95 * phi.cos(), 5.95 * phi.sin(), 0.5],
                rpy: [0.0, 0.0, phi],
            },
        });
    }
    HandFile {
        name: "three_finger".into(),
        description: "Thesis Table 5.2 / Fig. 6.5: three identical planar 3-link fingers (a = 5) on a round palm. Generated by grasplab (model::generate::three_finger).".into(),
        palm,
        fingers,
        search_order: vec!["finger2".into(), "finger1".into(), "finger3".into()],
        contact: ContactDefaults::default(),
        length_unit: 100.0,
    }
}

/// Table 5.4's Rowdy hand: a flat palm 10 × 12 × 2 (top face z = 0); three
/// identical upper fingers (universal base a = 0, α = π/2; links 5, 4, 3) along
/// the +y end and a larger opposable thumb (universal base; links 6, 5, 4) at
/// the −y end, all pointing up and closing over the palm; 16 DOF.
pub fn rowdy() -> HandFile {
    let mut fingers = Vec::new();
    let upper = [("index", -3.3), ("middle", 0.0), ("ring", 3.3)];
    for (name, x) in upper {
        let mut joints = vec![universal_joint(FRAC_PI_2, 0.85, 24)];
        for a in [5.0, 4.0, 3.0] {
            joints.push(flex_joint(a, 0.0, vec![phalanx(a, 1.5, 1.5, 0.35, 6)]));
        }
        fingers.push(FingerFile {
            name: name.into(),
            base: finger_base([x, 5.0, 1.2], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0], FRAC_PI_2),
            joints,
            palm_exclude: None,
        });
    }
    let mut joints = vec![universal_joint(FRAC_PI_2, 1.05, 24)];
    for a in [6.0, 5.0, 4.0] {
        joints.push(flex_joint(a, 0.0, vec![phalanx(a, 1.9, 1.9, 0.45, 6)]));
    }
    fingers.push(FingerFile {
        name: "thumb".into(),
        base: finger_base(
            [0.0, -5.0, 1.4],
            [0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0],
            FRAC_PI_2,
        ),
        joints,
        palm_exclude: None,
    });
    HandFile {
        name: "rowdy".into(),
        description: "Thesis Table 5.4 / Fig. 6.6: three upper fingers (universal base, links 5, 4, 3) and an opposable thumb (universal base, links 6, 5, 4) on a flat palm; 16 DOF. Generated by grasplab (model::generate::rowdy).".into(),
        palm: vec![piece(
            Shape::RoundedBox {
                size: [10.0, 12.0, 2.0],
                radius: 0.5,
                segments: 5,
            },
            [0.0, 0.0, -1.0],
        )],
        fingers,
        search_order: vec!["thumb".into(), "middle".into(), "ring".into(), "index".into()],
        contact: ContactDefaults::default(),
        length_unit: 100.0,
    }
}

/// Table 5.6's Prototype1 hand: five 4-DOF fingers (universal base a = 0,
/// α = −π/2, then three flexion links); the four fingers extend along +y from
/// the ends of separate metacarpal bars (gaps between them) and curl toward
/// +z, the thumb sits in the palm's lower cavity pointing up and closes toward
/// +x; 20 DOF.
pub fn prototype1() -> HandFile {
    let a = -FRAC_PI_2;
    let spec: [(&str, f64, [f64; 3]); 4] = [
        ("index", -3.3, [3.81, 2.7, 2.26]),
        ("middle", -1.1, [4.45, 2.86, 2.26]),
        ("ring", 1.1, [3.81, 2.86, 2.26]),
        ("pinky", 3.3, [3.18, 2.22, 2.26]),
    ];
    let mut fingers = Vec::new();
    let mut palm = vec![piece(
        Shape::RoundedBox {
            size: [9.2, 5.0, 1.8],
            radius: 0.4,
            segments: 3,
        },
        [0.0, -2.5, -0.9],
    )];
    for (name, x, links) in spec {
        // Metacarpal bar from the palm block to the finger's cavity, with gaps between bars.
        palm.push(piece(
            Shape::RoundedBox {
                size: [1.6, 4.6, 1.6],
                radius: 0.4,
                segments: 3,
            },
            [x, 2.1, -0.8],
        ));
        let mut joints = vec![universal_joint(a, 0.8, 32)];
        for l in links {
            joints.push(flex_joint(l, 0.0, vec![phalanx(l, 1.3, 1.3, 0.3, 5)]));
        }
        fingers.push(FingerFile {
            name: name.into(),
            base: finger_base([x, 5.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], a),
            joints,
            palm_exclude: None,
        });
    }
    let mut joints = vec![universal_joint(a, 0.9, 32)];
    for l in [5.08, 3.33, 2.26] {
        joints.push(flex_joint(l, 0.0, vec![phalanx(l, 1.5, 1.5, 0.35, 5)]));
    }
    fingers.insert(
        4,
        FingerFile {
            name: "thumb".into(),
            base: finger_base([-5.4, -3.0, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], a),
            joints,
            palm_exclude: None,
        },
    );
    // Thumb cavity mount at the palm's lower side.
    palm.push(piece(
        Shape::RoundedBox {
            size: [1.6, 2.4, 1.8],
            radius: 0.4,
            segments: 3,
        },
        [-5.0, -3.0, -0.9],
    ));
    HandFile {
        name: "prototype1".into(),
        description: "Thesis Table 5.6 / Fig. 6.7: anthropomorphic, five fingers with a universal base (a = 0, alpha = -pi/2) and three flexion links each, gaps between the finger bases; 20 DOF. Generated by grasplab (model::generate::prototype1).".into(),
        palm,
        fingers,
        search_order: vec!["thumb".into(), "middle".into(), "index".into(), "ring".into(), "pinky".into()],
        contact: ContactDefaults::default(),
        length_unit: 100.0,
    }
}

/// All generated hands with their file names.
pub fn hands() -> Vec<(&'static str, HandFile)> {
    vec![
        ("three_finger.ron", three_finger()),
        ("rowdy.ron", rowdy()),
        ("prototype1.ron", prototype1()),
    ]
}

/// Writes the generated thesis objects ([`objects`]) as binary STL into `dir`;
/// returns each file with its triangle count.
pub fn write_objects(dir: &Path) -> Result<Vec<(PathBuf, usize)>, crate::error::IoError> {
    crate::error::create_dir(dir)?;
    let mut out = Vec::new();
    for (name, m) in objects() {
        let p = dir.join(name);
        m.write_stl(&p)
            .map_err(|e| crate::error::IoError::new(&p, e))?;
        out.push((p, m.triangles.len()));
    }
    Ok(out)
}

/// Writes the generated thesis hands ([`hands`]) as RON hand files into `dir`;
/// returns the files written.
pub fn write_hands(dir: &Path) -> Result<Vec<PathBuf>, crate::error::IoError> {
    crate::error::create_dir(dir)?;
    let mut out = Vec::new();
    for (name, h) in hands() {
        let p = dir.join(name);
        crate::error::write_file(&p, h.to_ron().as_bytes())?;
        out.push(p);
    }
    Ok(out)
}
