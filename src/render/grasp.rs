//! Pictures of grasps (thesis Figs 3.2–3.5, 5.3–5.11): the hand at a state,
//! the object, and overlays for the contacts — a dot at each contact, its
//! normal and its friction-cone edges drawn outside the object.

use super::Camera;
use super::{Item, RenderScene};
use crate::mechanics::{cone_edges, ConeSpec, ContactFrame};
use crate::model::hand::{Hand, HandState};
use crate::model::kinematics::{mul, Mat4, IDENTITY};
use crate::model::TriMesh;
use std::sync::Arc;

/// Colours (linear RGB).
pub const HAND: [f32; 3] = [0.62, 0.66, 0.74];
/// Object colour.
pub const OBJECT: [f32; 3] = [0.85, 0.55, 0.25];
/// Ground colour.
pub const GROUND: [f32; 3] = [0.78, 0.78, 0.76];
/// Contact dots.
pub const CONTACT: [f32; 3] = [0.85, 0.05, 0.05];
/// Contact normals.
pub const NORMAL: [f32; 3] = [0.95, 0.85, 0.1];
/// Friction-cone edges.
pub const CONE: [f32; 3] = [0.15, 0.45, 0.95];

/// Meshes of a hand and an object, shared between frames.
pub struct GraspMeshes {
    palm: Arc<TriMesh>,
    links: Vec<Vec<Arc<TriMesh>>>,
    object: Arc<TriMesh>,
    dot: Arc<TriMesh>,
    rod: Arc<TriMesh>,
}

impl GraspMeshes {
    /// Shares the hand's render meshes and the object's.
    pub fn new(hand: &Hand, object: &TriMesh) -> Self {
        GraspMeshes {
            palm: Arc::new(hand.palm.mesh.clone()),
            links: hand
                .fingers
                .iter()
                .map(|f| f.links.iter().map(|l| Arc::new(l.mesh.clone())).collect())
                .collect(),
            object: Arc::new(object.clone()),
            dot: Arc::new(TriMesh::uv_sphere(1.0, 12, 6)),
            rod: Arc::new(TriMesh::cuboid(1.0, 1.0, 1.0)),
        }
    }
}

/// A contact to overlay: point and inward normal in object coordinates.
#[derive(Debug, Clone, Copy)]
pub struct Overlay {
    /// Point.
    pub p: [f64; 3],
    /// Inward normal.
    pub n: [f64; 3],
}

fn scale(s: [f64; 3]) -> Mat4 {
    [
        [s[0], 0.0, 0.0, 0.0],
        [0.0, s[1], 0.0, 0.0],
        [0.0, 0.0, s[2], 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// A pose taking the unit cube's z axis (centred) to the segment `a → b` with thickness `w`.
fn rod_pose(a: [f64; 3], b: [f64; 3], w: f64) -> Mat4 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let l = crate::geom::norm(d).max(1e-9);
    let z = d.map(|x| x / l);
    let f = ContactFrame::new(z, None).expect("unit direction");
    let m = [
        [f.t1[0], f.t2[0], z[0], (a[0] + b[0]) / 2.0],
        [f.t1[1], f.t2[1], z[1], (a[1] + b[1]) / 2.0],
        [f.t1[2], f.t2[2], z[2], (a[2] + b[2]) / 2.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    mul(&m, &scale([w, w, l]))
}

/// One of the standard viewpoints around a scene centred at `c` with radius `r`:
/// 0 front-left-above, 1 back-right-above, 2 side, 3 top.
pub fn viewpoint(k: usize, c: [f64; 3], r: f64, width: u32, height: u32) -> Camera {
    let dirs: [[f64; 3]; 4] = [
        [1.0, -1.2, 0.8],
        [-1.0, 1.2, 0.8],
        [0.0, -1.5, 0.3],
        [0.2, -0.3, 1.5],
    ];
    let d = dirs[k % dirs.len()];
    let l = crate::geom::norm(d);
    let dist = 2.6 * r;
    Camera {
        eye: [0, 1, 2].map(|i| c[i] + d[i] / l * dist),
        target: c,
        up: [0.0, 0.0, 1.0],
        fov_y_deg: 45.0,
        width,
        height,
    }
}

/// The scene of a hand at `state`, the object at `object_pose`, and contact
/// overlays (`spec`, `mu` for the cone edges), seen from viewpoint `view`.
#[allow(clippy::too_many_arguments)]
pub fn grasp_scene(
    hand: &Hand,
    meshes: &GraspMeshes,
    state: &HandState,
    object_pose: &Mat4,
    overlays: &[Overlay],
    spec: ConeSpec,
    mu: f64,
    view: usize,
    size: (u32, u32),
) -> RenderScene {
    let mut items = vec![
        Item {
            mesh: meshes.palm.clone(),
            pose: state.palm,
            color: HAND,
            unlit: false,
        },
        Item {
            mesh: meshes.object.clone(),
            pose: *object_pose,
            color: OBJECT,
            unlit: false,
        },
    ];
    for (f, (fin, q)) in hand.fingers.iter().zip(&state.joints).enumerate() {
        for (k, fr) in fin.frames(&state.palm, q).iter().enumerate() {
            items.push(Item {
                mesh: meshes.links[f][k].clone(),
                pose: *fr,
                color: HAND,
                unlit: false,
            });
        }
    }
    // Scene size for overlay scale and the camera.
    let (lo, hi) = bounds(&items);
    let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
    let r = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt() / 2.0;
    let dot_r = 0.025 * r;
    let len = 0.2 * r;
    let w = 0.006 * r;
    let tp = |m: &Mat4, v: [f64; 3]| {
        [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] + m[i][3])
    };
    let tv =
        |m: &Mat4, v: [f64; 3]| [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2]);
    for o in overlays {
        let p = tp(object_pose, o.p);
        let n = tv(object_pose, o.n);
        items.push(Item {
            mesh: meshes.dot.clone(),
            pose: mul(
                &crate::model::kinematics::translation(p[0], p[1], p[2]),
                &scale([dot_r; 3]),
            ),
            color: CONTACT,
            unlit: true,
        });
        // Outside the object: along −n.
        let tip = [0, 1, 2].map(|i| p[i] - n[i] * len);
        items.push(Item {
            mesh: meshes.rod.clone(),
            pose: rod_pose(p, tip, 1.5 * w),
            color: NORMAL,
            unlit: true,
        });
        if let Ok(frame) = ContactFrame::new(n, None) {
            for e in cone_edges(spec, mu, 0.0) {
                let f = frame.force(e[0], e[1], e[2]);
                let fl = crate::geom::norm(f).max(1e-12);
                let end = [0, 1, 2].map(|i| p[i] - f[i] / fl * len * 0.8);
                items.push(Item {
                    mesh: meshes.rod.clone(),
                    pose: rod_pose(p, end, w),
                    color: CONE,
                    unlit: true,
                });
            }
        }
    }
    RenderScene {
        items,
        camera: viewpoint(view, c, r, size.0, size.1),
        light_dir: [-0.4, 0.3, -1.0],
        ground: Some((lo[2] - 0.02 * r, GROUND)),
        grid: grid_spacing(r),
        background: [0.93, 0.94, 0.96],
        shadows: true,
        msaa: false,
    }
}

/// Finger colours of [`hand_scene`] (linear RGB), cycled.
pub const FINGER_COLORS: [[f32; 3]; 6] = [
    [0.80, 0.25, 0.20],
    [0.20, 0.55, 0.85],
    [0.25, 0.70, 0.30],
    [0.85, 0.60, 0.15],
    [0.60, 0.35, 0.75],
    [0.15, 0.65, 0.65],
];
/// Joint axes in [`hand_scene`].
pub const AXIS: [f32; 3] = [0.05, 0.05, 0.05];

/// The hand alone at `state`: palm grey, each finger in its own colour
/// ([`FINGER_COLORS`], in finger order), every actuated joint's axis drawn as
/// a dark rod through the joint (unlit; length ¼ of the hand's size, both
/// ways), seen from viewpoint `view` (see [`viewpoint`]).
pub fn hand_scene(hand: &Hand, state: &HandState, view: usize, size: (u32, u32)) -> RenderScene {
    let mut items = vec![Item {
        mesh: Arc::new(hand.palm.mesh.clone()),
        pose: state.palm,
        color: HAND,
        unlit: false,
    }];
    for (f, (fin, q)) in hand.fingers.iter().zip(&state.joints).enumerate() {
        let color = FINGER_COLORS[f % FINGER_COLORS.len()];
        for (k, fr) in fin.frames(&state.palm, q).iter().enumerate() {
            items.push(Item {
                mesh: Arc::new(fin.links[k].mesh.clone()),
                pose: *fr,
                color,
                unlit: false,
            });
        }
    }
    let (lo, hi) = bounds(&items);
    let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
    let r = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt() / 2.0;
    let rod = Arc::new(TriMesh::cuboid(1.0, 1.0, 1.0));
    for (fin, q) in hand.fingers.iter().zip(&state.joints) {
        for k in fin.chain.actuated() {
            let (p, d) = fin.chain.joint_axis(&state.palm, q, k);
            let l = crate::geom::norm(d).max(1e-12);
            let h = 0.125 * r;
            let a = [0, 1, 2].map(|i| p[i] - d[i] / l * h);
            let b = [0, 1, 2].map(|i| p[i] + d[i] / l * h);
            items.push(Item {
                mesh: rod.clone(),
                pose: rod_pose(a, b, 0.012 * r),
                color: AXIS,
                unlit: true,
            });
        }
    }
    RenderScene {
        items,
        camera: viewpoint(view, c, r, size.0, size.1),
        light_dir: [-0.4, 0.3, -1.0],
        ground: Some((lo[2] - 0.02 * r, GROUND)),
        grid: grid_spacing(r),
        background: [0.93, 0.94, 0.96],
        shadows: true,
        msaa: false,
    }
}

fn grid_spacing(r: f64) -> f64 {
    let raw = r / 4.0;
    let p = 10f64.powf(raw.log10().floor());
    if raw / p >= 5.0 {
        5.0 * p
    } else if raw / p >= 2.0 {
        2.0 * p
    } else {
        p
    }
}

fn bounds(items: &[Item]) -> ([f64; 3], [f64; 3]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for it in items {
        let m = &it.pose;
        for v in &it.mesh.vertices {
            let p = [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] + m[i][3]);
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    if lo[0] > hi[0] {
        return ([-1.0; 3], [1.0; 3]);
    }
    (lo, hi)
}

/// The identity pose (object at the world origin).
pub const AT_ORIGIN: Mat4 = IDENTITY;

/// A closed, outward mesh of the convex hull of 3-D points (empty when flat).
pub fn hull_mesh(points: &[[f64; 3]]) -> TriMesh {
    use crate::convex::{convex_hull, HullOptions, PointSet};
    let set = PointSet::from_rows(points);
    let Ok(h) = convex_hull(&set, HullOptions::default()) else {
        return TriMesh::default();
    };
    let mut m = TriMesh {
        vertices: points.to_vec(),
        triangles: Vec::new(),
    };
    for f in &h.facets {
        let [a, b, c] = [f.vertices[0], f.vertices[1], f.vertices[2]];
        let (pa, pb, pc) = (points[a], points[b], points[c]);
        let u = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
        let v = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let out = n[0] * f.normal[0] + n[1] * f.normal[1] + n[2] * f.normal[2] > 0.0;
        m.triangles.push(if out {
            [a as u32, b as u32, c as u32]
        } else {
            [a as u32, c as u32, b as u32]
        });
    }
    m
}

/// The grasp wrench space picture (GraspIt!'s view): the 3-D projections of W
/// onto its force (left) and torque (right) subspaces as shaded hulls, each
/// with the origin (black) and the largest ball's projection, a ball of radius
/// ε (green), drawn over the hull.
pub fn wrench_scene(wrenches: &[[f64; 6]], epsilon: f64, size: (u32, u32)) -> RenderScene {
    let force: Vec<[f64; 3]> = wrenches.iter().map(|w| [w[0], w[1], w[2]]).collect();
    let torque: Vec<[f64; 3]> = wrenches.iter().map(|w| [w[3], w[4], w[5]]).collect();
    let ext = |p: &[[f64; 3]]| {
        p.iter()
            .flat_map(|v| v.iter())
            .fold(0f64, |a, x| a.max(x.abs()))
            .max(1e-9)
    };
    let (ef, et) = (ext(&force), ext(&torque));
    let gap = 1.3 * (ef + et);
    let dot = Arc::new(TriMesh::uv_sphere(1.0, 16, 8));
    let mut items = Vec::new();
    for (pts, e, x, color) in [
        (&force, ef, -gap / 2.0, [0.35f32, 0.55, 0.85]),
        (&torque, et, gap / 2.0, [0.85f32, 0.45, 0.35]),
    ] {
        let t = crate::model::kinematics::translation(x, 0.0, 0.0);
        items.push(Item {
            mesh: Arc::new(hull_mesh(pts)),
            pose: t,
            color,
            unlit: false,
        });
        items.push(Item {
            mesh: dot.clone(),
            pose: mul(&t, &scale([0.03 * e; 3])),
            color: [0.0, 0.0, 0.0],
            unlit: true,
        });
        if epsilon > 0.0 {
            items.push(Item {
                mesh: dot.clone(),
                pose: mul(&t, &scale([epsilon; 3])),
                color: [0.2, 0.75, 0.3],
                unlit: true,
            });
        }
    }
    let r = gap / 2.0 + ef.max(et);
    RenderScene {
        items,
        camera: Camera {
            eye: [0.3 * r, -2.4 * r, 1.2 * r],
            target: [0.0; 3],
            up: [0.0, 0.0, 1.0],
            fov_y_deg: 40.0,
            width: size.0,
            height: size.1,
        },
        light_dir: [-0.4, 0.6, -1.0],
        ground: None,
        grid: 1.0,
        background: [0.97, 0.97, 0.97],
        shadows: false,
        msaa: false,
    }
}

/// A contact sheet: the images (all of one size) as half-size tiles, 4 per
/// row, white where a row is short. Panics on an empty list.
pub fn contact_sheet(imgs: &[super::Image]) -> super::Image {
    let (w, h) = (imgs[0].width / 2, imgs[0].height / 2);
    let cols = imgs.len().min(4) as u32;
    let rows = (imgs.len() as u32).div_ceil(4);
    let (sw, sh) = (cols * w, rows * h);
    let mut rgba = vec![255u8; (sw * sh * 4) as usize];
    for (i, img) in imgs.iter().enumerate() {
        let (ox, oy) = ((i as u32 % 4) * w, (i as u32 / 4) * h);
        for y in 0..h {
            for x in 0..w {
                // 2×2 box filter.
                let mut acc = [0u32; 4];
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let s = (((2 * y + dy) * img.width + 2 * x + dx) * 4) as usize;
                    for (c, a) in acc.iter_mut().enumerate() {
                        *a += img.rgba[s + c] as u32;
                    }
                }
                let d = (((oy + y) * sw + ox + x) * 4) as usize;
                rgba[d..d + 4].copy_from_slice(&acc.map(|v| (v / 4) as u8));
            }
        }
    }
    super::Image {
        width: sw,
        height: sh,
        rgba,
    }
}
