//! MJCF (MuJoCo XML) hands, parsed by dimforge's `mjcf-rs` (which inlines
//! `<include>`, bakes `<default>` classes in and turns every angle into
//! radians) and compiled into the same [`Hand`] model as hand files and URDF.
//!
//! Mapping:
//! - **Palm**: the world body must hold exactly one body (the hand's root).
//!   Going down from it, the palm is the first body with two or more child
//!   subtrees that contain joints (a single-chain model's root is its palm).
//!   Joints on the way down, the palm's own included (a wrist, a free joint),
//!   are held at 0 and reported as warnings, not counted as fingers. Bodies
//!   under the palm whose subtrees have no joint (markers, pads, sites) are
//!   part of the palm.
//! - **Fingers**: each child subtree of the palm with joints, a serial chain
//!   (a body with two jointed children inside a finger is an error). A body
//!   with no joint is a fixed row; with k hinge/slide joints, k rows about
//!   axes through each joint's `pos` (`origin = body pose · Trans(pos)`,
//!   `post = Trans(−pos)`). Jointless bodies below a finger link join that
//!   link's geometry. The finger is named after its first body.
//! - **Limits**: `range` where the joint is limited (`limited`, or
//!   `autolimits` with a range); an unlimited hinge gets (−π, π); an
//!   unlimited slide is an error.
//! - **Geometry**: geoms with `contype` or `conaffinity` set collide, the
//!   others (MuJoCo's visual class) are the render mesh; when one set is
//!   empty the other serves both. sphere, capsule, cylinder (`size` or
//!   `fromto`), box, ellipsoid (a 16 × 8 sphere mesh scaled, colliding as its
//!   hull) and mesh assets (STL/OBJ files, `scale`, `meshdir`/`assetdir`).
//!   Mesh vertices are used as written in the file (MuJoCo re-centres meshes
//!   on their inertial frame; models that rely on that place them offset).
//!   plane, hfield, sdf geoms and inline meshes are errors naming the geom.
//! - **Couplings**: `<equality joint>` with `polycoef` (c0, c1, 0, 0, 0) makes
//!   `joint1 = c0 + c1 · joint2` (a mimic inside a finger, else a coupling);
//!   a two-joint `<fixed>` tendon under `<equality tendon>` (one tendon, length
//!   c0) makes its second joint follow the first; a two-joint fixed tendon
//!   with no equality (a tendon an actuator pulls, as in the Shadow hand's
//!   distal joints) shares its length equally: `c2 · q2 = c1 · q1`. Other
//!   equalities (connect, weld, polynomials) are errors naming the element.
//! - Search profiles: from 0 (clamped into the limits) to the upper limit in
//!   8 steps, as for URDF.

use crate::error::LoadError;
use crate::model::hand::{default_palm_rows, Finger, Hand};
use crate::model::kinematics::{mul, translation, Chain, Joint, JointKind, Mat4, IDENTITY};
use crate::model::shape::{ConvexPiece, ConvexShape, LinkGeometry, Shape};
use crate::model::urdf::{compile_scaled, default_profiles, resolve_mimics, PendingMimic};
use crate::model::TriMesh;
use mjcf_rs::body::{Geom, GeomType, JointType};
use mjcf_rs::Model;
use std::path::{Path, PathBuf};

fn mat_of(p: &mjcf_rs::Pose) -> Mat4 {
    let q = p.rotation;
    let (x, y, z, w) = (q.x, q.y, q.z, q.w);
    let n = (x * x + y * y + z * z + w * w).sqrt().max(1e-300);
    let (x, y, z, w) = (x / n, y / n, z / n, w / n);
    let t = p.translation;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
            t.x,
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
            t.y,
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
            t.z,
        ],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// A frame whose z axis runs from `a` to `b`, centred between them.
fn segment_frame(a: [f64; 3], b: [f64; 3]) -> (Mat4, f64) {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let l = crate::geom::norm(d);
    let z = if l > 0.0 {
        d.map(|v| v / l)
    } else {
        [0.0, 0.0, 1.0]
    };
    let t = if z[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let x = crate::geom::normalize(crate::geom::cross(t, z));
    let y = crate::geom::cross(z, x);
    let c = [0, 1, 2].map(|k| (a[k] + b[k]) / 2.0);
    (
        [
            [x[0], y[0], z[0], c[0]],
            [x[1], y[1], z[1], c[1]],
            [x[2], y[2], z[2], c[2]],
            [0.0, 0.0, 0.0, 1.0],
        ],
        l / 2.0,
    )
}

struct Ctx<'a> {
    model: &'a Model,
    file: String,
    mesh_dir: PathBuf,
    warnings: Vec<String>,
}

fn body_name(m: &Model, b: usize) -> String {
    m.bodies[b]
        .body
        .name
        .clone()
        .unwrap_or_else(|| format!("body#{b}"))
}

impl Ctx<'_> {
    fn err(&self, place: impl Into<String>, msg: impl std::fmt::Display) -> LoadError {
        LoadError::new(&self.file, place, msg)
    }

    /// One geom as `(pose in the body frame, convex shape, render mesh)`.
    fn geom(
        &mut self,
        b: usize,
        gi: usize,
        g: &Geom,
    ) -> Result<(Mat4, ConvexShape, TriMesh), LoadError> {
        let place = format!(
            "body {:?} geom {}",
            body_name(self.model, b),
            g.name.clone().unwrap_or_else(|| format!("#{gi}"))
        );
        let along = |half: f64| -> (Mat4, f64) {
            match g.fromto {
                Some(f) => segment_frame([f[0], f[1], f[2]], [f[3], f[4], f[5]]),
                None => (mat_of(&g.pose), half),
            }
        };
        let (pose, shape, scale) = match g.type_ {
            GeomType::Sphere => (
                mat_of(&g.pose),
                Shape::Sphere {
                    radius: g.size[0],
                    segments: 24,
                },
                [1.0; 3],
            ),
            GeomType::Capsule | GeomType::Cylinder => {
                let (p, h) = along(g.size[1]);
                let (radius, length, segments) = (g.size[0], 2.0 * h, 24);
                let shape = if g.type_ == GeomType::Capsule {
                    Shape::Capsule {
                        radius,
                        length,
                        segments,
                    }
                } else {
                    Shape::Cylinder {
                        radius,
                        length,
                        segments,
                    }
                };
                (p, shape, [1.0; 3])
            }
            GeomType::Box => (
                mat_of(&g.pose),
                Shape::Box {
                    size: g.size.map(|v| 2.0 * v),
                },
                [1.0; 3],
            ),
            GeomType::Ellipsoid => {
                if !g.size.iter().all(|v| v.is_finite() && *v > 0.0) {
                    return Err(self.err(place, "ellipsoid sizes must be finite and positive"));
                }
                let mut m = TriMesh::uv_sphere(1.0, 16, 8);
                m.vertices = m
                    .vertices
                    .iter()
                    .map(|v| [v[0] * g.size[0], v[1] * g.size[1], v[2] * g.size[2]])
                    .collect();
                let points = m.vertices.clone();
                return Ok((mat_of(&g.pose), ConvexShape::Hull { points }, m));
            }
            GeomType::Mesh => {
                let name = g
                    .mesh
                    .as_deref()
                    .ok_or_else(|| self.err(&place, "mesh geom without a mesh"))?;
                let asset = self
                    .model
                    .assets
                    .mesh(name)
                    .ok_or_else(|| self.err(&place, format!("no mesh asset named {name:?}")))?;
                let Some(f) = &asset.file else {
                    return Err(self.err(
                        &place,
                        format!("mesh {name:?}: inline meshes are not supported (use a file)"),
                    ));
                };
                (
                    mat_of(&g.pose),
                    Shape::Mesh {
                        file: self.mesh_dir.join(f).display().to_string(),
                        scale: 1.0,
                    },
                    asset.scale,
                )
            }
            other => {
                return Err(self.err(
                    place,
                    format!("{other:?} geoms are not supported in a hand (sphere, capsule, cylinder, box, ellipsoid, mesh)"),
                ))
            }
        };
        let (c, m, w) = compile_scaled(&shape, scale).map_err(|e| self.err(&place, e))?;
        self.warnings.extend(
            w.into_iter()
                .map(|w| format!("{}: {place}: {w}", self.file)),
        );
        Ok((pose, c, m))
    }

    /// The geometry of body `b` (and of the jointless bodies below it when
    /// `absorb`), in `b`'s frame transformed by `t`.
    fn body_geometry(
        &mut self,
        b: usize,
        t: &Mat4,
        children: &[Vec<usize>],
        jointed: &[bool],
        out: &mut LinkGeometry,
    ) -> Result<(), LoadError> {
        let body = &self.model.bodies[b].body;
        let colliding: Vec<usize> = (0..body.geoms.len())
            .filter(|&i| body.geoms[i].contype != 0 || body.geoms[i].conaffinity != 0)
            .collect();
        let visual: Vec<usize> = (0..body.geoms.len())
            .filter(|i| !colliding.contains(i))
            .collect();
        let (col, vis) = match (colliding.is_empty(), visual.is_empty()) {
            (true, _) => (visual.clone(), visual),
            (false, true) => (colliding.clone(), colliding),
            (false, false) => (colliding, visual),
        };
        let geoms = body.geoms.clone();
        for &i in &col {
            let (p, c, _) = self.geom(b, i, &geoms[i])?;
            out.collision.push(ConvexPiece {
                pose: mul(t, &p),
                shape: c,
            });
        }
        for &i in &vis {
            let (p, _, mut m) = self.geom(b, i, &geoms[i])?;
            m.transform(&mul(t, &p));
            out.mesh.append(&m);
        }
        for &c in &children[b] {
            if !jointed[c] {
                let tc = mul(t, &mat_of(&self.model.bodies[c].body.pose));
                self.body_geometry(c, &tc, children, jointed, out)?;
            }
        }
        Ok(())
    }
}

/// Compiles an MJCF file into a [`Hand`] (see the module docs); errors name
/// the file and the element.
pub fn hand_from_mjcf(path: &Path) -> Result<Hand, LoadError> {
    let file = path.display().to_string();
    let model = Model::from_file(path)
        .map_err(|e| LoadError::new(&file, "", format!("invalid MJCF: {e}")))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mesh_dir = match (&model.compiler.mesh_dir, &model.compiler.asset_dir) {
        (Some(m), _) => dir.join(m),
        (None, Some(a)) => dir.join(a),
        (None, None) => dir.to_path_buf(),
    };
    let n = model.bodies.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, e) in model.bodies.iter().enumerate() {
        if let Some(p) = e.parent {
            children[p].push(i);
        }
    }
    // jointed[b]: b's subtree (b included) has a joint.
    let mut jointed = vec![false; n];
    for b in (0..n).rev() {
        jointed[b] =
            !model.bodies[b].body.joints.is_empty() || children[b].iter().any(|&c| jointed[c]);
    }
    let mut cx = Ctx {
        model: &model,
        file: file.clone(),
        mesh_dir,
        warnings: Vec::new(),
    };
    if !model.bodies[0].body.geoms.is_empty() {
        cx.warnings.push(format!(
            "{file}: worldbody: {} geoms outside the hand ignored",
            model.bodies[0].body.geoms.len()
        ));
    }
    let [top] = children[0][..] else {
        return Err(cx.err(
            "worldbody",
            format!(
                "{} top-level bodies; a hand model needs exactly one (its root)",
                children[0].len()
            ),
        ));
    };
    // Down to the palm; joints on the way are a wrist, held at 0.
    let mut palm = top;
    loop {
        for (ji, j) in model.bodies[palm].body.joints.iter().enumerate() {
            cx.warnings.push(format!(
                "{file}: body {:?} joint {}: between the root and the palm (a wrist): held at 0, not a finger",
                body_name(&model, palm),
                j.name.clone().unwrap_or_else(|| format!("#{ji}"))
            ));
        }
        let jc: Vec<usize> = children[palm]
            .iter()
            .copied()
            .filter(|&c| jointed[c])
            .collect();
        // One jointed subtree that branches further down: the palm is below.
        // (A single serial chain below: this body is the palm.)
        if jc.len() == 1 && !is_serial(&children, &jointed, jc[0]) {
            palm = jc[0];
            continue;
        }
        break;
    }
    // The palm is the hand's frame: the bodies above it do not matter.
    let mut palm_geo = LinkGeometry::default();
    cx.body_geometry(palm, &IDENTITY, &children, &jointed, &mut palm_geo)?;
    let mut fingers = Vec::new();
    let mut pending: Vec<PendingMimic> = Vec::new();
    let mut joint_place: Vec<(String, usize, usize)> = Vec::new(); // name → (finger, row)
    for &first in children[palm].iter().filter(|&&c| jointed[c]) {
        let mut joints: Vec<Joint> = Vec::new();
        let mut names: Vec<String> = Vec::new();
        let mut links: Vec<LinkGeometry> = Vec::new();
        let mut b = first;
        loop {
            let body = &model.bodies[b].body;
            let bname = body_name(&model, b);
            // Each joint's post Trans(−pos) returns to the body frame, so the
            // next body's pose is relative to the frame after the last row.
            let bp = mat_of(&body.pose);
            if body.joints.is_empty() {
                joints.push(Joint {
                    kind: JointKind::Fixed,
                    origin: bp,
                    axis: [0.0, 0.0, 1.0],
                    offset: 0.0,
                    post: IDENTITY,
                    limits: (0.0, 0.0),
                    mimic: None,
                    effort: None,
                });
                names.push(format!("{bname}/fixed"));
                links.push(LinkGeometry::default());
            }
            for (ji, j) in body.joints.iter().enumerate() {
                let jname = j.name.clone().unwrap_or_else(|| format!("{bname}#{ji}"));
                let place = format!("body {bname:?} joint {jname:?}");
                let kind = match j.type_ {
                    JointType::Hinge => JointKind::Revolute,
                    JointType::Slide => JointKind::Prismatic,
                    other => {
                        return Err(cx.err(
                            place,
                            format!(
                                "{other:?} joints inside a finger are not supported (hinge, slide)"
                            ),
                        ))
                    }
                };
                let a = j.axis;
                let an = crate::geom::norm(a);
                if !(an.is_finite() && an > 1e-12) {
                    return Err(cx.err(place, "axis is zero or not finite"));
                }
                let limited = j
                    .limited
                    .resolve(model.compiler.autolimits, j.range.is_some());
                let limits = match (limited, j.range, kind) {
                    (true, Some(r), _) => (r[0], r[1]),
                    (_, _, JointKind::Revolute) => (-std::f64::consts::PI, std::f64::consts::PI),
                    _ => return Err(cx.err(place, "a slide joint needs a range")),
                };
                if !(limits.0.is_finite() && limits.1.is_finite() && limits.0 <= limits.1) {
                    return Err(cx.err(
                        place,
                        format!(
                            "range ({}, {}) must be finite with min ≤ max",
                            limits.0, limits.1
                        ),
                    ));
                }
                let p = j.pos;
                let origin = if ji == 0 {
                    mul(&bp, &translation(p[0], p[1], p[2]))
                } else {
                    translation(p[0], p[1], p[2])
                };
                joints.push(Joint {
                    kind,
                    origin,
                    axis: a.map(|v| v / an),
                    offset: 0.0,
                    post: translation(-p[0], -p[1], -p[2]),
                    limits,
                    mimic: None,
                    effort: actuator_effort(&model.actuators, &jname),
                });
                joint_place.push((jname.clone(), fingers.len(), joints.len() - 1));
                names.push(jname);
                links.push(LinkGeometry::default());
            }
            // The body's geometry (and its jointless children's) on its last row.
            let mut g = LinkGeometry::default();
            cx.body_geometry(b, &IDENTITY, &children, &jointed, &mut g)?;
            *links.last_mut().expect("a row per body") = g;
            let next: Vec<usize> = children[b]
                .iter()
                .copied()
                .filter(|&c| jointed[c])
                .collect();
            match next[..] {
                [] => break,
                [c] => b = c,
                _ => {
                    return Err(cx.err(
                        format!("body {bname:?}"),
                        "branches inside a finger; fingers must be serial chains from the palm",
                    ))
                }
            }
        }
        fingers.push(Finger {
            name: body_name(&model, first),
            chain: Chain {
                base: IDENTITY,
                joints,
            },
            joint_names: names,
            palm_rows: default_palm_rows(&links),
            links,
            profiles: Vec::new(),
        });
    }
    if fingers.is_empty() {
        return Err(cx.err("worldbody", "no joint below the palm: no fingers"));
    }
    // Couplings.
    let tendon_of = |name: &str| {
        model
            .tendons
            .iter()
            .enumerate()
            .find(|(_, t)| t.name.as_deref() == Some(name))
    };
    // (finger, row) of a finger joint by name.
    let locate = |name: &str| {
        joint_place
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, f, r)| (*f, *r))
    };
    let mut tendons_constrained = vec![false; model.tendons.len()];
    for (ei, eq) in model.equality.iter().enumerate() {
        use mjcf_rs::equality::Equality;
        match eq {
            Equality::Joint(e) => {
                let place = format!("equality[{ei}] joint {:?}", e.joint1);
                let c = e.polycoef;
                if c[2] != 0.0 || c[3] != 0.0 || c[4] != 0.0 {
                    return Err(
                        cx.err(place, "only linear polycoef (c0, c1, 0, 0, 0) is supported")
                    );
                }
                let Some(j2) = &e.joint2 else {
                    return Err(cx.err(place, "an equality fixing one joint is not supported"));
                };
                let (f, row) =
                    locate(&e.joint1).ok_or_else(|| cx.err(&place, "not a joint of any finger"))?;
                pending.push((f, row, place, j2.clone(), c[1], c[0]));
            }
            Equality::Tendon(e) => {
                let place = format!("equality[{ei}] tendon {:?}", e.tendon1);
                if e.tendon2.is_some() || e.polycoef[1..].iter().any(|v| *v != 0.0) {
                    return Err(cx.err(
                        place,
                        "only a single tendon held at a length (polycoef c0) is supported",
                    ));
                }
                let (ti, t) = tendon_of(&e.tendon1)
                    .ok_or_else(|| cx.err(&place, "no fixed tendon of that name"))?;
                tendons_constrained[ti] = true;
                let [a, b] = &t.joints[..] else {
                    return Err(cx.err(place, "only two-joint fixed tendons are supported"));
                };
                // c0 = a·qa + b·qb  →  qb = −(a/b)·qa + c0/b.
                let (f, row) = locate(&b.joint).ok_or_else(|| {
                    cx.err(
                        &place,
                        format!("{:?} is not a joint of any finger", b.joint),
                    )
                })?;
                if b.coef == 0.0 {
                    return Err(cx.err(place, "zero tendon coefficient"));
                }
                pending.push((
                    f,
                    row,
                    place,
                    a.joint.clone(),
                    -a.coef / b.coef,
                    e.polycoef[0] / b.coef,
                ));
            }
            Equality::Connect(_) | Equality::Weld(_) => {
                return Err(cx.err(
                    format!("equality[{ei}]"),
                    "connect and weld equalities are not supported in a hand",
                ))
            }
        }
    }
    for (ti, t) in model.tendons.iter().enumerate() {
        if tendons_constrained[ti] {
            continue;
        }
        let place = format!(
            "tendon {}",
            t.name.clone().unwrap_or_else(|| format!("#{ti}"))
        );
        match &t.joints[..] {
            [a, b] if a.coef != 0.0 && b.coef != 0.0 => {
                let (f, row) = locate(&b.joint).ok_or_else(|| {
                    cx.err(
                        &place,
                        format!("{:?} is not a joint of any finger", b.joint),
                    )
                })?;
                // Length shared equally: b·qb = a·qa.
                pending.push((f, row, place, a.joint.clone(), a.coef / b.coef, 0.0));
            }
            _ => cx.warnings.push(format!(
                "{file}: {place}: only two-joint fixed tendons become couplings; ignored"
            )),
        }
    }
    let couplings = resolve_mimics(&mut fingers, pending, &file)?;
    default_profiles(&mut fingers);
    let mut sources: Vec<PathBuf> = model
        .assets
        .meshes
        .iter()
        .filter_map(|m| m.file.as_ref().map(|f| cx.mesh_dir.join(f)))
        .collect();
    sources.sort();
    sources.dedup();
    Ok(Hand {
        name: model.name.clone().unwrap_or_else(|| body_name(&model, top)),
        palm: palm_geo,
        search_order: (0..fingers.len()).collect(),
        fingers,
        contact_model: crate::mechanics::ContactModel::Pf,
        mu: 0.5,
        edges: 8,
        couplings,
        warnings: cx.warnings,
        sources,
    })
}

/// Whether the subtree from `b` is one serial chain of jointed bodies.
fn is_serial(children: &[Vec<usize>], jointed: &[bool], mut b: usize) -> bool {
    loop {
        let next: Vec<usize> = children[b]
            .iter()
            .copied()
            .filter(|&c| jointed[c])
            .collect();
        match next[..] {
            [] => return true,
            [c] => b = c,
            _ => return false,
        }
    }
}

/// The rated effort of joint `joint` from the actuators that drive it (SI):
/// the largest |`forcerange`| × |gear|, or for a `<motor>` without a force
/// range its largest |`ctrlrange`| × |gear| (the control is the force);
/// `None` when no actuator rates it.
fn actuator_effort(actuators: &[mjcf_rs::extras::Actuator], joint: &str) -> Option<f64> {
    let mut best: Option<f64> = None;
    for a in actuators
        .iter()
        .filter(|a| a.joint.as_deref() == Some(joint))
    {
        let g = a.gear[0].abs();
        let r = match (a.force_range, a.kind, a.ctrl_range) {
            (Some(f), _, _) => Some(f[0].abs().max(f[1].abs())),
            (None, mjcf_rs::extras::ActuatorKind::Motor, Some(c)) => {
                Some(c[0].abs().max(c[1].abs()))
            }
            _ => None,
        };
        if let Some(e) = r.map(|r| r * g).filter(|e| e.is_finite() && *e > 0.0) {
            best = Some(best.map_or(e, |b: f64| b.max(e)));
        }
    }
    best
}
