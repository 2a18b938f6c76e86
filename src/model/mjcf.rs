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
//!   distal joints) shares its length equally: `c2 · q2 = c1 · q1`; a
//!   two-joint fixed tendon held to a narrow `range` (the gymnasium Shadow's
//!   distal couplings: `limited` with a range that leaves the second joint
//!   at most [`NARROW_TENDON_PLAY`] of play) is held at the range's middle —
//!   read from the XML with `roxmltree`, as mjcf-rs keeps no tendon range;
//!   class defaults for tendons are not applied there. Other
//!   equalities (connect, weld, polynomials) are errors naming the element.
//! - Search profiles: from `ref` (MuJoCo's qpos0, the posture the file
//!   draws; clamped into the limits) to the limit farther from 0 (the upper
//!   one on a tie) in 8 steps, as for URDF; a slide closes towards the other
//!   fingers (see [`crate::model::urdf`]'s `default_profiles`).
//! - Angle unit: `<compiler angle>`, else [`LoadOptions::mjcf_angle`], else
//!   degrees (MuJoCo's default).
//! - Fingers whose geoms' `contype`/`conaffinity` never meet are
//!   [`Hand::apart`]: the planner does not test them against each other.

use crate::error::LoadError;
use crate::model::hand::{default_palm_rows, AngleUnit, Finger, Hand, LoadOptions};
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
    lines: Lines,
}

/// The text of the model file and of the files it includes, to give
/// elements their line numbers (mjcf-rs keeps none).
struct Lines {
    /// `(name for messages, text)`, the model file first.
    files: Vec<(String, String)>,
}

impl Lines {
    /// The model file at `path` and its `<include>` files (paths relative to
    /// the model file's folder, then to the including file's), each once.
    fn of(path: &Path) -> Lines {
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut files: Vec<(String, String)> = Vec::new();
        let mut seen: Vec<PathBuf> = Vec::new();
        let mut todo = vec![(path.to_path_buf(), path.display().to_string())];
        while let Some((p, label)) = todo.pop() {
            if seen.contains(&p) || files.len() >= 64 {
                continue;
            }
            seen.push(p.clone());
            let Ok(text) = std::fs::read_to_string(&p) else {
                continue;
            };
            let here = p.parent().unwrap_or(Path::new(".")).to_path_buf();
            for inc in attribute_values(&text, "include", "file") {
                let a = dir.join(&inc);
                let q = if a.exists() { a } else { here.join(&inc) };
                todo.push((q, inc));
            }
            files.push((label, text));
        }
        Lines { files }
    }

    /// `(file index, line)` of the first `<tag … attr="value"` element.
    fn find(&self, tag: &str, attr: &str, value: &str) -> Option<(usize, usize)> {
        for (fi, (_, text)) in self.files.iter().enumerate() {
            for q in ['"', '\''] {
                let needle = format!("{attr}={q}{value}{q}");
                for (pos, _) in text.match_indices(&needle) {
                    let before = &text[..pos];
                    let Some(lt) = before.rfind('<') else {
                        continue;
                    };
                    if before[lt..].contains('>') {
                        continue;
                    }
                    let after = &text[lt + 1..];
                    let is_tag = after.starts_with(tag)
                        && after[tag.len()..].starts_with(|c: char| c.is_whitespace());
                    // The attribute itself, not the tail of a longer one.
                    let own = before.chars().last().is_some_and(|c| c.is_whitespace());
                    if is_tag && own {
                        return Some((fi, text[..lt].matches('\n').count() + 1));
                    }
                }
            }
        }
        None
    }

    /// `" (line N)"`, `" (FILE line N)"` for an included file, or nothing.
    fn at(&self, tag: &str, attr: &str, value: &str) -> String {
        match self.find(tag, attr, value) {
            Some((0, l)) => format!(" (line {l})"),
            Some((f, l)) => format!(" ({} line {l})", self.files[f].0),
            None => String::new(),
        }
    }

    /// Whether the model file has `<body>` elements but no `<worldbody>`
    /// (an `<include>` fragment).
    fn has_bare_body(&self) -> bool {
        self.files
            .first()
            .is_some_and(|(_, t)| t.contains("<body") && !t.contains("<worldbody"))
    }
}

/// The values of `attr` on every `<tag …>` element of `text` (a plain scan:
/// enough for `<include file="…">`).
fn attribute_values(text: &str, tag: &str, attr: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (pos, _) in text.match_indices(&format!("<{tag}")) {
        let rest = &text[pos..];
        let end = rest.find('>').unwrap_or(rest.len());
        let el = &rest[..end];
        for q in ['"', '\''] {
            let key = format!("{attr}={q}");
            if let Some(i) = el.find(&key) {
                let v = &el[i + key.len()..];
                if let Some(j) = v.find(q) {
                    out.push(v[..j].to_string());
                }
            }
        }
    }
    out
}

/// Whether body `a` is an ancestor of body `b`.
fn is_ancestor(m: &Model, a: usize, mut b: usize) -> bool {
    while let Some(p) = m.bodies[b].parent {
        if p == a {
            return true;
        }
        b = p;
    }
    false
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

    /// `body "NAME" (line N)`.
    fn body_place(&self, b: usize) -> String {
        let name = body_name(self.model, b);
        let at = self.lines.at("body", "name", &name);
        format!("body {name:?}{at}")
    }

    /// `"NAME" (line N)`.
    fn body_place_short(&self, b: usize) -> String {
        let name = body_name(self.model, b);
        let at = self.lines.at("body", "name", &name);
        format!("{name:?}{at}")
    }

    /// The bodies `bs` as `"A" (line N), "B" (line M)`.
    fn body_list(&self, bs: &[usize]) -> String {
        bs.iter()
            .map(|&b| self.body_place_short(b))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// One geom as `(pose in the body frame, convex shape, render mesh)`.
    fn geom(
        &mut self,
        b: usize,
        gi: usize,
        g: &Geom,
        role: GeomRole,
    ) -> Result<(Mat4, ConvexShape, TriMesh), LoadError> {
        let place = match &g.name {
            Some(n) => format!(
                "{} geom {n:?}{}",
                self.body_place(b),
                self.lines.at("geom", "name", n)
            ),
            None => format!("{} geom #{gi}", self.body_place(b)),
        };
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
        // A visual geom is only drawn: what its mesh would do in a collision
        // is no news (gymnasium's Shadow warned of every open visual mesh);
        // a geom read again as its body's visual was reported the first time.
        self.warnings.extend(
            w.into_iter()
                .filter(|w| match role {
                    GeomRole::Collision => true,
                    GeomRole::Visual => !w.contains("it collides as its convex hull"),
                    GeomRole::Again => false,
                })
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
            let (p, c, _) = self.geom(b, i, &geoms[i], GeomRole::Collision)?;
            out.collision.push(ConvexPiece {
                pose: mul(t, &p),
                shape: c,
            });
        }
        for &i in &vis {
            let role = if col.contains(&i) {
                GeomRole::Again
            } else {
                GeomRole::Visual
            };
            let (p, _, mut m) = self.geom(b, i, &geoms[i], role)?;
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

/// Why a geom is read (which of its warnings to give).
#[derive(Clone, Copy)]
enum GeomRole {
    /// Its body's collision geometry.
    Collision,
    /// Only drawn.
    Visual,
    /// Drawn, and read before as collision geometry.
    Again,
}

/// Compiles an MJCF file into a [`Hand`] (see the module docs); errors name
/// the file, the element and its line; `opts` may name the root and the palm.
pub fn hand_from_mjcf(path: &Path, opts: &LoadOptions) -> Result<Hand, LoadError> {
    let file = path.display().to_string();
    let dir = path.parent().unwrap_or(Path::new("."));
    // mjcf-rs merges an included file's top-level children into the model
    // (defaults, assets) but drops the bodies of an <include> inside
    // <worldbody> or a <body>: the includes are inlined here first.
    let mut stack = Vec::new();
    let expanded = expand_includes(path, dir, &mut stack)?;
    let (expanded, angle) = angle_default(expanded, opts.mjcf_angle, &file);
    let ranges = tendon_ranges(&expanded);
    let model = Model::from_str(&expanded, dir).map_err(|e| {
        // Positions in the file as written where the parser gives them.
        let e = Model::from_file(path)
            .err()
            .map_or(e.to_string(), |o| o.to_string());
        LoadError::new(&file, "", format!("invalid MJCF: {e}"))
    })?;
    let mesh_dir = match (&model.compiler.mesh_dir, &model.compiler.asset_dir) {
        (Some(m), _) => dir.join(m),
        (None, Some(a)) => dir.join(a),
        (None, None) => dir.to_path_buf(),
    };
    let n = model.bodies.len();
    let children = children_of(&model);
    // jointed[b]: b's subtree (b included) has a joint.
    let mut jointed = vec![false; n];
    for b in (0..n).rev() {
        jointed[b] =
            !model.bodies[b].body.joints.is_empty() || children[b].iter().any(|&c| jointed[c]);
    }
    // moving[b]: b's subtree (b included) has a hinge or slide joint.
    let mut moving = vec![false; n];
    for b in (0..n).rev() {
        moving[b] = model.bodies[b]
            .body
            .joints
            .iter()
            .any(|j| matches!(j.type_, JointType::Hinge | JointType::Slide))
            || children[b].iter().any(|&c| moving[c]);
    }
    let mut cx = Ctx {
        model: &model,
        file: file.clone(),
        mesh_dir,
        warnings: Vec::new(),
        lines: Lines::of(path),
    };
    cx.warnings.extend(angle);
    if !model.bodies[0].body.geoms.is_empty() {
        cx.warnings.push(format!(
            "{file}: worldbody: {} geoms outside the hand ignored",
            model.bodies[0].body.geoms.len()
        ));
    }
    if n == 1 {
        return Err(cx.err(
            "worldbody",
            if cx.lines.has_bare_body() {
                "no <worldbody> with bodies: the file looks like an <include> fragment (bodies at the top level); load the model file that includes it"
            } else {
                "no bodies: a hand model needs a body with joints"
            },
        ));
    }
    let named = |flag: &str, name: &str| -> Result<usize, LoadError> {
        model.body_id_by_name(name).ok_or_else(|| {
            let names: Vec<String> = (1..n).map(|b| body_name(&model, b)).collect();
            LoadError::new(
                &file,
                format!("{flag} {name:?}"),
                format!("no body of that name (bodies: {})", names.join(", ")),
            )
        })
    };
    // The hand's root: named, or the one top-level body that carries hinge
    // or slide joints; the other top-level bodies are scenery.
    let top = match opts.root {
        Some(r) => named("--root", r)?,
        None => {
            let cands: Vec<usize> = children[0].iter().copied().filter(|&b| moving[b]).collect();
            match cands[..] {
                [b] => b,
                [] => {
                    return Err(cx.err(
                        "worldbody",
                        format!(
                            "no body with hinge or slide joints: no hand (top-level bodies: {})",
                            cx.body_list(&children[0])
                        ),
                    ))
                }
                _ => {
                    return Err(cx.err(
                        "worldbody",
                        format!(
                            "{} top-level bodies carry joints: {}; name the hand's root with --root BODY",
                            cands.len(),
                            cx.body_list(&cands)
                        ),
                    ))
                }
            }
        }
    };
    // Everything outside the root's subtree is reported, not loaded.
    let mut inside = vec![false; n];
    inside[top] = true;
    for b in 1..n {
        if let Some(p) = model.bodies[b].parent {
            if inside[p] {
                inside[b] = true;
            }
        }
    }
    let beside: Vec<String> = children[0]
        .iter()
        .copied()
        .filter(|&b| !inside[b] && b != top && !is_ancestor(&model, b, top))
        .map(|b| {
            let body = &model.bodies[b].body;
            let what = if body.mocap {
                "mocap"
            } else if body.joints.iter().any(|j| j.type_ == JointType::Free) {
                "free body"
            } else if moving[b] {
                "jointed"
            } else {
                "jointless"
            };
            format!("{} ({what})", cx.body_place_short(b))
        })
        .collect();
    if !beside.is_empty() {
        cx.warnings.push(format!(
            "{file}: worldbody: {} bodies beside the hand ignored: {}",
            beside.len(),
            beside.join(", ")
        ));
    }
    // Down to the palm; joints on the way are a wrist, held at 0.
    let wrist = |cx: &mut Ctx, b: usize| {
        for (ji, j) in model.bodies[b].body.joints.iter().enumerate() {
            let w = format!(
                "{file}: {} joint {}: between the root and the palm (a wrist): held at 0, not a finger",
                cx.body_place(b),
                j.name.clone().unwrap_or_else(|| format!("#{ji}"))
            );
            cx.warnings.push(w);
        }
    };
    let palm = match opts.palm {
        Some(p) => {
            let b = named("--palm", p)?;
            wrist(&mut cx, b);
            if !inside[b] {
                return Err(cx.err(
                    format!("--palm {p:?}"),
                    format!(
                        "not in the hand's subtree (root {:?})",
                        body_name(&model, top)
                    ),
                ));
            }
            let mut a = b;
            while a != top {
                a = model.bodies[a].parent.expect("inside the root's subtree");
                wrist(&mut cx, a);
            }
            b
        }
        None => {
            let mut palm = top;
            loop {
                wrist(&mut cx, palm);
                let jc: Vec<usize> = children[palm]
                    .iter()
                    .copied()
                    .filter(|&c| jointed[c])
                    .collect();
                // One jointed subtree that branches further down: the palm is
                // below. (A single serial chain below: this body is the palm.)
                if jc.len() == 1 && !is_serial(&children, &jointed, jc[0]) {
                    palm = jc[0];
                    continue;
                }
                break;
            }
            palm
        }
    };
    let (efforts, gains, w) = actuator_efforts(&model, &file, &cx.lines);
    cx.warnings.extend(w);
    // The palm is the hand's frame: the bodies above it do not matter.
    let mut palm_geo = LinkGeometry::default();
    cx.body_geometry(palm, &IDENTITY, &children, &jointed, &mut palm_geo)?;
    let mut fingers = Vec::new();
    let mut pending: Vec<PendingMimic> = Vec::new();
    let mut joint_place: Vec<(String, usize, usize)> = Vec::new(); // name → (finger, row)
                                                                   // Which part of the hand each body is: (finger, row) of a finger body.
    let mut body_row: Vec<Option<(usize, usize)>> = vec![None; n];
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
                    servo_gains: None,
                    dynamics: Default::default(),
                });
                names.push(format!("{bname}/fixed"));
                links.push(LinkGeometry::default());
            }
            for (ji, j) in body.joints.iter().enumerate() {
                let jname = j.name.clone().unwrap_or_else(|| format!("{bname}#{ji}"));
                let place = format!(
                    "{} joint {jname:?}{}",
                    cx.body_place(b),
                    cx.lines.at("joint", "name", &jname)
                );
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
                    // The body is as written at q = ref (MuJoCo's qpos0).
                    offset: -j.ref_,
                    post: translation(-p[0], -p[1], -p[2]),
                    limits,
                    mimic: None,
                    effort: efforts.get(&jname).copied(),
                    // The joint's own damping adds to the servo's (MuJoCo
                    // applies both).
                    servo_gains: gains
                        .get(&jname)
                        .map(|&(kp, kv)| (kp, kv + j.damping.max(0.0))),
                    dynamics: crate::model::kinematics::JointDynamics {
                        armature: (j.armature.is_finite() && j.armature > 0.0)
                            .then_some(j.armature),
                        friction: (j.frictionloss.is_finite() && j.frictionloss > 0.0)
                            .then_some(j.frictionloss),
                    },
                });
                joint_place.push((jname.clone(), fingers.len(), joints.len() - 1));
                names.push(jname);
                links.push(LinkGeometry::default());
            }
            body_row[b] = Some((fingers.len(), joints.len() - 1));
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
                        cx.body_place(b),
                        "branches inside a finger; fingers must be serial chains from the palm (or name the palm with --palm BODY)",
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
    // Couplings (module docs). MuJoCo measures a coupled joint from its
    // reference (`ref`): `q1 − ref1 = p(q2 − ref2)`; rows keep MuJoCo's q.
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
    let ref_of = |name: &str| {
        model
            .joint_by_name(name)
            .map(|(b, j)| model.bodies[b].body.joints[j].ref_)
            .unwrap_or(0.0)
    };
    let mut followers: Vec<String> = Vec::new();
    let mut couple = |cx: &Ctx,
                      follower: &str,
                      leader: &str,
                      poly: [f64; 5],
                      place: String,
                      pending: &mut Vec<PendingMimic>|
     -> Result<(), LoadError> {
        let (f, row) = locate(follower)
            .ok_or_else(|| cx.err(&place, format!("{follower:?} is not a joint of any finger")))?;
        if followers.iter().any(|n| n == follower) {
            return Err(cx.err(
                place,
                format!(
                    "{follower:?} already follows another coupling (a joint follows one leader)"
                ),
            ));
        }
        followers.push(follower.to_string());
        pending.push((
            f,
            row,
            place,
            leader.to_string(),
            poly[1],
            poly[0],
            [poly[2], poly[3], poly[4]],
        ));
        Ok(())
    };
    let mut locked: Vec<(usize, usize, f64)> = Vec::new();
    let mut tendons_constrained = vec![false; model.tendons.len()];
    for (ei, eq) in model.equality.iter().enumerate() {
        use mjcf_rs::equality::Equality;
        let common = match eq {
            Equality::Joint(e) => &e.common,
            Equality::Tendon(e) => &e.common,
            Equality::Connect(e) => &e.common,
            Equality::Weld(e) => &e.common,
        };
        if !common.active {
            cx.warnings.push(format!(
                "{file}: equality[{ei}]: inactive (active=\"false\"): ignored"
            ));
            continue;
        }
        match eq {
            Equality::Joint(e) => {
                let place = format!(
                    "equality[{ei}] joint {:?}{}",
                    e.joint1,
                    cx.lines.at("joint", "joint1", &e.joint1)
                );
                let r1 = ref_of(&e.joint1);
                let Some(j2) = &e.joint2 else {
                    // joint1 held at ref1 + c0: a fixed row at that value.
                    let (f, row) = locate(&e.joint1)
                        .ok_or_else(|| cx.err(&place, "not a joint of any finger"))?;
                    locked.push((f, row, r1 + e.polycoef[0]));
                    continue;
                };
                let mut poly = shift_poly(e.polycoef, ref_of(j2));
                poly[0] += r1;
                couple(&cx, &e.joint1, j2, poly, place, &mut pending)?;
            }
            Equality::Tendon(e) => {
                let place = format!(
                    "equality[{ei}] tendon {:?}{}",
                    e.tendon1,
                    cx.lines.at("tendon", "tendon1", &e.tendon1)
                );
                let (t1i, t1) = tendon_of(&e.tendon1)
                    .ok_or_else(|| cx.err(&place, "no fixed tendon of that name"))?;
                tendons_constrained[t1i] = true;
                let terms = |t: &mjcf_rs::tendon::FixedTendon| -> Vec<(String, f64)> {
                    t.joints
                        .iter()
                        .filter(|j| j.coef != 0.0)
                        .map(|j| (j.joint.clone(), j.coef))
                        .collect()
                };
                let a = terms(t1);
                match &e.tendon2 {
                    // Σ aᵢ (qᵢ − refᵢ) held at c0 (MuJoCo ignores c1…c4 here).
                    None => match &a[..] {
                        [(j, c)] => {
                            let (f, row) = locate(j).ok_or_else(|| {
                                cx.err(&place, format!("{j:?} is not a joint of any finger"))
                            })?;
                            locked.push((f, row, ref_of(j) + e.polycoef[0] / c));
                        }
                        [(ja, ca), (jb, cb)] => {
                            // qb = refb + (c0 − ca (qa − refa)) / cb.
                            let (ra, rb) = (ref_of(ja), ref_of(jb));
                            let poly = [
                                rb + (e.polycoef[0] + ca * ra) / cb,
                                -ca / cb,
                                0.0,
                                0.0,
                                0.0,
                            ];
                            couple(&cx, jb, ja, poly, place, &mut pending)?;
                        }
                        _ => {
                            return Err(cx.err(
                                place,
                                format!(
                                    "a tendon of {} joints held at a length ties one joint to several leaders; grasplab couples a joint to one leader",
                                    a.len()
                                ),
                            ))
                        }
                    },
                    // L1 − L1ref = p(L2 − L2ref) (tendon1 follows, as
                    // joint1 does), one joint in each tendon.
                    Some(t2name) => {
                        let (t2i, t2) = tendon_of(t2name).ok_or_else(|| {
                            cx.err(&place, format!("no fixed tendon named {t2name:?}"))
                        })?;
                        tendons_constrained[t2i] = true;
                        let b = terms(t2);
                        let ([(j1, c1)], [(j2, c2)]) = (&a[..], &b[..]) else {
                            return Err(cx.err(
                                place,
                                "a tendon coupled to a tendon is supported with one joint in each (a joint follows one leader)",
                            ));
                        };
                        // c1 (q1 − r1) = p(c2 (q2 − r2)).
                        let mut p = e.polycoef;
                        for (k, v) in p.iter_mut().enumerate() {
                            *v *= c2.powi(k as i32) / c1;
                        }
                        let mut poly = shift_poly(p, ref_of(j2));
                        poly[0] += ref_of(j1);
                        couple(&cx, j1, j2, poly, place, &mut pending)?;
                    }
                }
            }
            Equality::Connect(_) | Equality::Weld(_) => {
                return Err(cx.err(
                    format!("equality[{ei}]"),
                    "connect and weld equalities are not supported in a hand",
                ))
            }
        }
    }
    // Fixed tendons an actuator pulls (and no equality holds) share their
    // length; the others (limits, springs, sensors: mjcf-rs keeps no tendon
    // range) couple nothing and are counted.
    let pulled = |name: &Option<String>| {
        name.is_some()
            && model
                .actuators
                .iter()
                .any(|a| a.tendon.is_some() && a.tendon == *name)
    };
    let mut unused = Vec::new();
    for (ti, t) in model.tendons.iter().enumerate() {
        if tendons_constrained[ti] {
            continue;
        }
        let name = t.name.clone().unwrap_or_else(|| format!("#{ti}"));
        let place = format!("tendon {name:?}{}", cx.lines.at("fixed", "name", &name));
        let terms: Vec<&mjcf_rs::tendon::TendonJoint> =
            t.joints.iter().filter(|j| j.coef != 0.0).collect();
        if terms.len() == 2 && !pulled(&t.name) {
            // A tendon held to a narrow range: a coupling at its middle,
            // c_a (q_a − ref_a) + c_b (q_b − ref_b) = m.
            let range = t
                .name
                .as_ref()
                .and_then(|n| ranges.named.get(n))
                .or_else(|| ranges.ordered.get(ti))
                .copied()
                .flatten();
            let (mut ja, mut ca, mut jb, mut cb) = (
                &terms[0].joint,
                terms[0].coef,
                &terms[1].joint,
                terms[1].coef,
            );
            // The joint nearer the base leads (a mimic follows an earlier
            // row of its finger; Shadow lists the distal joint first).
            if let (Some((fa, rowa)), Some((fb, rowb))) = (locate(ja), locate(jb)) {
                if fa == fb && rowb < rowa {
                    std::mem::swap(&mut ja, &mut jb);
                    std::mem::swap(&mut ca, &mut cb);
                }
            }
            if let Some((lo, hi)) = range {
                let play = (hi - lo).abs() / cb.abs();
                if play <= NARROW_TENDON_PLAY {
                    let m = 0.5 * (lo + hi);
                    let (ra, rb) = (ref_of(ja), ref_of(jb));
                    let poly = [rb + (m + ca * ra) / cb, -ca / cb, 0.0, 0.0, 0.0];
                    couple(&cx, jb, ja, poly, place.clone(), &mut pending)?;
                    cx.warnings.push(format!(
                        "{file}: {place}: a range of {lo}..{hi} couples {jb:?} to {ja:?} at its middle (±{:.3} rad of play not modelled)",
                        0.5 * play
                    ));
                    continue;
                }
            }
        }
        if terms.len() < 2 || !pulled(&t.name) {
            unused.push(format!("{name:?}"));
            continue;
        }
        // A tendon an actuator pulls: its length shared equally,
        // cₖ (qₖ − refₖ) = c₁ (q₁ − ref₁) for every later joint k.
        let (j1, c1, r1) = (&terms[0].joint, terms[0].coef, ref_of(&terms[0].joint));
        for tk in &terms[1..] {
            let m = c1 / tk.coef;
            let poly = [ref_of(&tk.joint) - m * r1, m, 0.0, 0.0, 0.0];
            couple(&cx, &tk.joint, j1, poly, place.clone(), &mut pending)?;
        }
    }
    if !unused.is_empty() {
        cx.warnings.push(format!(
            "{file}: tendon: {} fixed tendon(s) neither pulled by an actuator, held by an equality nor limited to a narrow range couple no joints: {}",
            unused.len(),
            unused.join(", ")
        ));
    }
    excludes(&mut cx, &mut fingers, &body_row, palm, &jointed);
    bitmask_filter(&mut cx, &mut fingers, &body_row, palm, &jointed);
    let apart = fingers_apart(&mut cx, &fingers, &body_row, &jointed);
    // Joints an equality holds at a value become fixed rows there.
    for (f, row, v) in locked {
        let j = &mut fingers[f].chain.joints[row];
        let m = j.transform(v);
        // transform = origin · M · post: keep post, fold the rest into origin.
        j.origin = mul(&m, &crate::model::kinematics::inverse(&j.post));
        j.kind = JointKind::Fixed;
        j.limits = (0.0, 0.0);
        j.offset = 0.0;
    }
    // What the file carries that a hand model does not use, counted.
    let hand_bodies: Vec<&mjcf_rs::body::Body> = (0..n)
        .filter(|&b| inside[b])
        .map(|b| &model.bodies[b].body)
        .collect();
    let count =
        |f: &dyn Fn(&mjcf_rs::body::Body) -> usize| hand_bodies.iter().map(|b| f(b)).sum::<usize>();
    let unused = [
        ("sensor(s)", model.sensors.len()),
        ("keyframe(s)", model.keyframes.len()),
        ("site(s) of the hand", count(&|b| b.sites.len())),
        (
            "inertial(s) (masses come from the protocol's density)",
            count(&|b| usize::from(b.inertial.is_some())),
        ),
        (
            "joint(s) with stiffness, damping, armature or friction loss (the actuated drive uses damping with file_servo_gains, armature and friction loss with file_joint_dynamics; stiffness never)",
            count(&|b| {
                b.joints
                    .iter()
                    .filter(|j| {
                        j.stiffness != 0.0
                            || j.damping != 0.0
                            || j.armature != 0.0
                            || j.frictionloss != 0.0
                    })
                    .count()
            }),
        ),
        ("contact pair(s)", model.contact.pairs.len()),
    ];
    let listed: Vec<String> = unused
        .iter()
        .filter(|(_, k)| *k > 0)
        .map(|(what, k)| format!("{k} {what}"))
        .collect();
    if !listed.is_empty() {
        cx.warnings.push(format!(
            "{file}: not used by grasplab: {}",
            listed.join(", ")
        ));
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
        apart,
        length_unit: 1.0,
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

/// The rated efforts (SI: N·m revolute, N prismatic) the actuators give
/// their joints, and warnings for the actuators that cannot be mapped.
///
/// An actuator's largest force is |`forcerange`| when it has one; else,
/// where the control is the force (`<motor>`, `<general>` without bias:
/// force = gain · ctrl), the largest |gain · ctrl| over `ctrlrange`. A
/// position-type servo (`<position>`, `<intvelocity>`, `<general>` with an
/// affine bias) without a force range is unlimited in MuJoCo: not rated
/// (the protocol's `default_effort` applies). The joint's effort is that
/// force × |gear| (× |coef| of each joint of a tendon transmission); several
/// actuators on one joint: the largest. Velocity servos, dampers, muscles,
/// cylinders, adhesion and site transmissions are reported, not mapped. The
/// servos' gains of a joint transmission (`<position>` `kp`, `kv`; a
/// `<general>` servo's `gainprm[0]` and `−biasprm[2]`; × gear²) are kept on
/// the joint; the actuated drive uses them only with the protocol's
/// `file_servo_gains` (by default it sets its stiffness from the effort and
/// `saturation_angle`).
#[allow(clippy::type_complexity)]
fn actuator_efforts(
    model: &Model,
    file: &str,
    lines: &Lines,
) -> (
    std::collections::HashMap<String, f64>,
    std::collections::HashMap<String, (f64, f64)>,
    Vec<String>,
) {
    use mjcf_rs::extras::ActuatorKind as K;
    let mut efforts: std::collections::HashMap<String, f64> = Default::default();
    let mut gain_of: std::collections::HashMap<String, (f64, f64)> = Default::default();
    let mut unmapped: Vec<String> = Vec::new();
    let mut unrated: Vec<String> = Vec::new();
    let mut gains = 0;
    for (i, a) in model.actuators.iter().enumerate() {
        let label = match &a.name {
            Some(n) => format!("{n:?}{}", lines.at(kind_tag(a.kind), "name", n)),
            None => format!("#{i}"),
        };
        let bias_affine = a.bias_type.as_deref() == Some("affine");
        let servo =
            matches!(a.kind, K::Position | K::IntVelocity) || (a.kind == K::General && bias_affine);
        let direct = matches!(a.kind, K::Motor) || (a.kind == K::General && !bias_affine);
        if !(servo || direct) || a.gain_type.as_deref().is_some_and(|g| g != "fixed") {
            unmapped.push(format!("{label} ({:?})", a.kind));
            continue;
        }
        // The joints it moves and the factor on each: gear, × tendon coefs.
        let g = a.gear[0].abs();
        let targets: Vec<(String, f64)> = match (&a.joint, &a.tendon) {
            (Some(j), _) => vec![(j.clone(), g)],
            (None, Some(t)) => match model.tendons.iter().find(|x| x.name.as_deref() == Some(t)) {
                Some(t) => t
                    .joints
                    .iter()
                    .map(|tj| (tj.joint.clone(), g * tj.coef.abs()))
                    .collect(),
                None => {
                    unmapped.push(format!("{label} (tendon {t:?} is not a fixed tendon)"));
                    continue;
                }
            },
            _ => {
                unmapped.push(format!("{label} (not a joint or tendon transmission)"));
                continue;
            }
        };
        let gain = if a.kind == K::General {
            a.gainprm.first().copied().unwrap_or(1.0)
        } else {
            1.0
        };
        let force = match (a.force_range, a.ctrl_range) {
            (Some(f), _) => Some(f[0].abs().max(f[1].abs())),
            (None, Some(c)) if direct => Some(gain.abs() * c[0].abs().max(c[1].abs())),
            _ => None,
        };
        gains += usize::from(servo);
        // Position-servo gains on a joint transmission: τ = g·(kp·(ctrl −
        // g·q) − kv·g·q̇), so the joint sees kp·g² and kv·g².
        if let (Some(j), true) = (
            &a.joint,
            matches!(a.kind, K::Position) || (a.kind == K::General && bias_affine),
        ) {
            let (kp, kv) = if a.kind == K::Position {
                (a.kp.unwrap_or(1.0), a.kv.unwrap_or(0.0))
            } else {
                (
                    a.gainprm.first().copied().unwrap_or(1.0),
                    -a.biasprm.get(2).copied().unwrap_or(0.0),
                )
            };
            let g2 = g * g;
            if kp.is_finite() && kp > 0.0 && kv.is_finite() && kv >= 0.0 {
                gain_of.insert(j.clone(), (kp * g2, kv * g2));
            }
        }
        let Some(force) = force.filter(|f| f.is_finite() && *f > 0.0) else {
            unrated.push(label);
            continue;
        };
        for (j, k) in targets {
            let e = force * k;
            if e.is_finite() && e > 0.0 {
                let v = efforts.entry(j).or_insert(e);
                *v = v.max(e);
            }
        }
    }
    let mut warnings = Vec::new();
    if !unmapped.is_empty() {
        warnings.push(format!(
            "{file}: actuator: {} actuator(s) not mapped to the actuated drive: {}",
            unmapped.len(),
            unmapped.join(", ")
        ));
    }
    if !unrated.is_empty() {
        warnings.push(format!(
            "{file}: actuator: {} actuator(s) without a force limit (forcerange, or ctrlrange of a direct actuator): their joints are not rated (the protocol's default_effort applies): {}",
            unrated.len(),
            unrated.join(", ")
        ));
    }
    if gains > 0 {
        warnings.push(format!(
            "{file}: actuator: {gains} servo(s): their gains (kp, kv, gainprm/biasprm) are used only with the protocol's file_servo_gains; by default the actuated drive's servos reach their effort at the protocol's saturation_angle"
        ));
    }
    (efforts, gain_of, warnings)
}

/// The MJCF element name of an actuator kind (for line numbers).
fn kind_tag(k: mjcf_rs::extras::ActuatorKind) -> &'static str {
    use mjcf_rs::extras::ActuatorKind as K;
    match k {
        K::Motor => "motor",
        K::Position => "position",
        K::Velocity => "velocity",
        K::IntVelocity => "intvelocity",
        K::Damper => "damper",
        K::General => "general",
        K::Other => "actuator",
    }
}

/// The coefficients in `x` of `Σ cᵢ (x − r)ⁱ` (a polynomial about `r`
/// re-expanded about 0; binomial expansion).
fn shift_poly(c: [f64; 5], r: f64) -> [f64; 5] {
    const BINOM: [[f64; 5]; 5] = [
        [1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 2.0, 1.0, 0.0, 0.0],
        [1.0, 3.0, 3.0, 1.0, 0.0],
        [1.0, 4.0, 6.0, 4.0, 1.0],
    ];
    let mut out = [0.0; 5];
    for (i, ci) in c.iter().enumerate() {
        for (k, o) in out.iter_mut().enumerate().take(i + 1) {
            *o += ci * BINOM[i][k] * (-r).powi((i - k) as i32);
        }
    }
    out
}

/// MJCF `<contact><exclude>` pairs. Hand links never collide with each other
/// in physics (the hand's mutual contacts are off), and the planner never
/// tests a finger against itself; a pair of the palm and finger row r
/// extends the finger's [`Finger::palm_rows`] to r + 1 (the rows before it
/// then skip the palm too: reported). A pair of two fingers is reported (the
/// planner still keeps fingers apart), a pair outside the hand ignored and
/// counted.
fn excludes(
    cx: &mut Ctx,
    fingers: &mut [Finger],
    body_row: &[Option<(usize, usize)>],
    palm: usize,
    jointed: &[bool],
) {
    let m = cx.model;
    // A jointless body below a finger body is part of its link; below the
    // palm, part of the palm.
    let part = |b: usize| -> Option<Result<(usize, usize), ()>> {
        let mut a = b;
        loop {
            if let Some(fr) = body_row[a] {
                return Some(Ok(fr));
            }
            if a == palm {
                return Some(Err(()));
            }
            if jointed[a] && a != b {
                return None;
            }
            a = m.bodies[a].parent?;
        }
    };
    let mut outside = Vec::new();
    for (i, e) in m.contact.excludes.iter().enumerate() {
        let (Some(b1), Some(b2)) = (m.body_id_by_name(&e.body1), m.body_id_by_name(&e.body2))
        else {
            outside.push(format!("#{i}"));
            continue;
        };
        let place = format!(
            "contact exclude {:?}–{:?}{}",
            e.body1,
            e.body2,
            cx.lines.at("exclude", "body1", &e.body1)
        );
        match (part(b1), part(b2)) {
            (Some(Err(())), Some(Ok((f, r)))) | (Some(Ok((f, r))), Some(Err(()))) => {
                let fin = &mut fingers[f];
                if r + 1 > fin.palm_rows {
                    if r > fin.palm_rows {
                        cx.warnings.push(format!(
                            "{}: {place}: finger {:?} rows {}..{} now skip the palm too (a finger's links attached to the palm are its first rows)",
                            cx.file,
                            fin.name,
                            fin.palm_rows,
                            r
                        ));
                    }
                    fin.palm_rows = r + 1;
                }
            }
            (Some(Ok((f1, _))), Some(Ok((f2, _)))) if f1 != f2 => cx.warnings.push(format!(
                "{}: {place}: links of fingers {:?} and {:?}: physics never collides hand links; the planner still keeps the two fingers apart",
                cx.file, fingers[f1].name, fingers[f2].name
            )),
            (Some(_), Some(_)) => {}
            _ => outside.push(format!("{:?}–{:?}", e.body1, e.body2)),
        }
    }
    if !outside.is_empty() {
        cx.warnings.push(format!(
            "{}: contact: {} exclude pair(s) not between parts of the hand ignored: {}",
            cx.file,
            outside.len(),
            outside.join(", ")
        ));
    }
}

/// A two-joint fixed tendon limited to a range that leaves its second joint
/// at most this much play (rad, for unit coefficients: range width ÷ |c₂|)
/// is a coupling held at the range's middle (the gymnasium Shadow's distal
/// tendons: 0.002 ÷ 0.00705 = 0.28 rad for the distal joint).
pub const NARROW_TENDON_PLAY: f64 = 0.35;

/// `range` of the `<fixed>` tendons of `text` (include-expanded), by name
/// and in document order: `Some((lo, hi))` where the tendon is limited
/// (`limited="true"`, or a range with `limited` left out or `auto`).
struct TendonRanges {
    named: std::collections::HashMap<String, Option<(f64, f64)>>,
    ordered: Vec<Option<(f64, f64)>>,
}

fn tendon_ranges(text: &str) -> TendonRanges {
    let mut out = TendonRanges {
        named: std::collections::HashMap::new(),
        ordered: Vec::new(),
    };
    let Ok(doc) = roxmltree::Document::parse(text) else {
        return out;
    };
    for n in doc.descendants().filter(|n| {
        n.tag_name().name() == "fixed"
            && n.parent_element()
                .is_some_and(|p| p.tag_name().name() == "tendon")
    }) {
        let range = n.attribute("range").and_then(|r| {
            let v: Vec<f64> = r
                .split_ascii_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect();
            (v.len() == 2 && v.iter().all(|x| x.is_finite())).then(|| (v[0], v[1]))
        });
        let limited = match n.attribute("limited") {
            Some("true") => true,
            None | Some("auto") => range.is_some(),
            _ => false,
        };
        let r = range.filter(|_| limited);
        if let Some(name) = n.attribute("name") {
            out.named.insert(name.to_string(), r);
        }
        out.ordered.push(r);
    }
    out
}

/// Applies [`LoadOptions::mjcf_angle`] to the expanded text: a
/// `<compiler angle="…"/>` as the first child of `<mujoco>` (on the same line,
/// so errors keep their line numbers; first, so defaults read after it) when
/// no `<compiler>` sets `angle`. Returns the warning when the option was
/// ignored because the file sets its own.
fn angle_default(text: String, unit: Option<AngleUnit>, file: &str) -> (String, Option<String>) {
    let Ok(doc) = roxmltree::Document::parse(&text) else {
        // The parser reports the error with its position.
        return (text, None);
    };
    let root = doc.root_element();
    let set = root
        .descendants()
        .filter(|n| n.has_tag_name("compiler"))
        .find_map(|n| n.attribute("angle"));
    let Some(unit) = unit else {
        let w = set.is_none().then(|| radian_ranges(&doc, file)).flatten();
        drop(doc);
        return (text, w);
    };
    if let Some(set) = set {
        let w = (set != unit.name()).then(|| {
            format!(
                "{file}: compiler: the file sets angle=\"{set}\"; the angle unit asked for ({}) is not applied",
                unit.name()
            )
        });
        return (text, w);
    }
    let Some(at) = root.first_child().map(|c| c.range().start) else {
        return (text, None);
    };
    drop(doc);
    let mut out = String::with_capacity(text.len() + 32);
    out.push_str(&text[..at]);
    out.push_str(&format!("<compiler angle=\"{}\"/>", unit.name()));
    out.push_str(&text[at..]);
    (out, None)
}

/// A file read in degrees (no `<compiler angle>`) whose every hinge range as
/// written lies within ±2π looks written for radians: a warning says so.
fn radian_ranges(doc: &roxmltree::Document, file: &str) -> Option<String> {
    let ranges: Vec<(f64, f64)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("joint") && n.attribute("type").is_none_or(|t| t == "hinge"))
        .filter_map(|n| {
            let v: Vec<f64> = n
                .attribute("range")?
                .split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect();
            (v.len() == 2).then(|| (v[0], v[1]))
        })
        .collect();
    let tau = 2.0 * std::f64::consts::PI;
    (!ranges.is_empty() && ranges.iter().all(|r| r.0.abs() <= tau && r.1.abs() <= tau)).then(|| {
        format!(
            "{file}: compiler: no angle unit set, so angles are degrees (MuJoCo's default), yet every hinge range as written lies within ±2π ({} ranges, e.g. {} {}): a fragment written for a file with <compiler angle=\"radian\"> (robosuite's grippers)? --mjcf-angle radian reads it in radians",
            ranges.len(),
            ranges[0].0,
            ranges[0].1
        )
    })
}

/// The text of the MJCF file at `path` with every `<include file="…"/>`
/// replaced by the children of the included file's `<mujoco>` (or `<mujocoinclude>`) element,
/// recursively (MuJoCo's semantics: paths relative to the main file's
/// folder `dir`, else to the including file's). Cycles and missing files are
/// errors naming the include.
fn expand_includes(path: &Path, dir: &Path, stack: &mut Vec<PathBuf>) -> Result<String, LoadError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| LoadError::new(&file, "", format!("cannot read: {e}")))?;
    let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    if stack.contains(&canonical) || stack.len() > 32 {
        return Err(LoadError::new(
            &file,
            "include",
            "include cycle (a file includes itself, directly or not)",
        ));
    }
    stack.push(canonical);
    let comments: Vec<(usize, usize)> = text
        .match_indices("<!--")
        .map(|(a, _)| (a, text[a..].find("-->").map_or(text.len(), |e| a + e + 3)))
        .collect();
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    let mut search = 0;
    while let Some(i) = text[search..].find("<include").map(|i| search + i) {
        search = i + 8;
        if comments.iter().any(|&(a, b)| i > a && i < b)
            || !text[i + 8..].starts_with(|c: char| c.is_whitespace() || c == '/')
        {
            continue;
        }
        let Some(close) = text[i..].find('>').map(|e| i + e + 1) else {
            break;
        };
        let tag = &text[i..close];
        // `<include …/>` or `<include …></include>`.
        let end = if tag.ends_with("/>") {
            close
        } else {
            text[close..]
                .find("</include>")
                .map_or(close, |e| close + e + "</include>".len())
        };
        let line = text[..i].matches('\n').count() + 1;
        let place = format!("include (line {line})");
        let name = attribute_values(tag, "include", "file")
            .into_iter()
            .next()
            .ok_or_else(|| LoadError::new(&file, &place, "no file attribute"))?;
        let here = path.parent().unwrap_or(Path::new("."));
        let target = [dir.join(&name), here.join(&name)]
            .into_iter()
            .find(|p| p.exists())
            .ok_or_else(|| LoadError::new(&file, &place, format!("{name:?}: no such file")))?;
        let inner = expand_includes(&target, dir, stack)?;
        let body = mujoco_children(&inner).ok_or_else(|| {
            LoadError::new(
                &file,
                &place,
                format!("{name:?}: an included file must have a <mujoco> (or <mujocoinclude>) root element"),
            )
        })?;
        out.push_str(&text[at..i]);
        out.push_str(body);
        at = end;
        search = end;
    }
    out.push_str(&text[at..]);
    stack.pop();
    Ok(out)
}

/// The text between `<mujoco …>` and its `</mujoco>` (empty for
/// `<mujoco/>`), or between `<mujocoinclude>` and `</mujocoinclude>` — the
/// root MuJoCo 2 asked of included files, which MuJoCo still reads
/// (gymnasium-robotics' Adroit hand includes `adroit_model.xml` so).
fn mujoco_children(text: &str) -> Option<&str> {
    root_children(text, "mujoco").or_else(|| root_children(text, "mujocoinclude"))
}

fn root_children<'t>(text: &'t str, tag: &str) -> Option<&'t str> {
    let open = format!("<{tag}");
    let mut from = 0;
    let start = loop {
        let i = from + text[from..].find(&open)?;
        let next = text[i + open.len()..].chars().next()?;
        if next.is_whitespace() || next == '>' || next == '/' {
            break i;
        }
        from = i + open.len();
    };
    let open_end = start + text[start..].find('>')? + 1;
    if text[..open_end].ends_with("/>") {
        return Some("");
    }
    let close = text.rfind(&format!("</{tag}>"))?;
    (close >= open_end).then(|| &text[open_end..close])
}

/// Each body's child bodies (indices into `m.bodies`).
fn children_of(m: &Model) -> Vec<Vec<usize>> {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); m.bodies.len()];
    for (i, e) in m.bodies.iter().enumerate() {
        if let Some(p) = e.parent {
            children[p].push(i);
        }
    }
    children
}

/// `(contype, conaffinity)` OR-ed over the colliding geoms of body `b` and
/// of the jointless bodies below it (the geometry one row or the palm owns).
fn masks(m: &Model, b: usize, children: &[Vec<usize>], jointed: &[bool]) -> (u32, u32) {
    let mut out = m.bodies[b]
        .body
        .geoms
        .iter()
        .fold((0, 0), |(t, a), g| (t | g.contype, a | g.conaffinity));
    for &c in &children[b] {
        if !jointed[c] {
            let (t, a) = masks(m, c, children, jointed);
            out = (out.0 | t, out.1 | a);
        }
    }
    out
}

/// The finger pairs MuJoCo never collides ([`Hand::apart`]): no `contype`
/// bit of either finger's geoms (its bodies and the jointless ones welded to
/// them) meets a `conaffinity` bit of the other's, and no `<contact><pair>`
/// names a geom of each. A finger whose geoms all have both masks 0 (its
/// visual geoms stand in for collision) is never apart. Reported when any
/// pair is.
fn fingers_apart(
    cx: &mut Ctx,
    fingers: &[Finger],
    body_row: &[Option<(usize, usize)>],
    jointed: &[bool],
) -> Vec<(usize, usize)> {
    let m = cx.model;
    let children = children_of(m);
    let nf = fingers.len();
    let mut mask = vec![(0u32, 0u32); nf];
    let mut names: Vec<Vec<&str>> = vec![Vec::new(); nf];
    for (b, fr) in body_row.iter().enumerate() {
        if let Some((f, _)) = *fr {
            let (t, a) = masks(m, b, &children, jointed);
            mask[f] = (mask[f].0 | t, mask[f].1 | a);
            weld_geom_names(m, b, &children, jointed, &mut names[f]);
        }
    }
    let paired = |a: usize, b: usize| {
        m.contact.pairs.iter().any(|p| {
            let (g1, g2) = (p.geom1.as_str(), p.geom2.as_str());
            (names[a].contains(&g1) && names[b].contains(&g2))
                || (names[a].contains(&g2) && names[b].contains(&g1))
        })
    };
    let mut out = Vec::new();
    for a in 0..nf {
        for b in a + 1..nf {
            let some = |f: usize| mask[f] != (0, 0);
            let meet = (mask[a].0 & mask[b].1) != 0 || (mask[b].0 & mask[a].1) != 0;
            if some(a) && some(b) && !meet && !paired(a, b) {
                out.push((a, b));
            }
        }
    }
    if !out.is_empty() {
        let list: Vec<String> = out
            .iter()
            .map(|&(a, b)| format!("{:?}–{:?}", fingers[a].name, fingers[b].name))
            .collect();
        cx.warnings.push(format!(
            "{}: contype/conaffinity: these fingers never collide with each other in MuJoCo, so the planner's sweeps do not test them against each other: {}",
            cx.file,
            list.join(", ")
        ));
    }
    out
}

/// The names of the geoms of body `b` and of the jointless bodies below it.
fn weld_geom_names<'m>(
    m: &'m Model,
    b: usize,
    children: &[Vec<usize>],
    jointed: &[bool],
    out: &mut Vec<&'m str>,
) {
    out.extend(
        m.bodies[b]
            .body
            .geoms
            .iter()
            .filter_map(|g| g.name.as_deref()),
    );
    for &c in &children[b] {
        if !jointed[c] {
            weld_geom_names(m, c, children, jointed, out);
        }
    }
}

/// MuJoCo's filters between the palm and the fingers: two geoms collide
/// only when `contype` of one and `conaffinity` of the other share a bit,
/// never when their bodies are parent and child (MuJoCo's default
/// `filterparent`: a finger's first body on the palm, the bodies welded to
/// either counted with them), and always when a `<contact><pair>` names
/// them. A finger's first rows that can never collide with the palm (all
/// of them, in hands whose geoms are `contype 1 conaffinity 0`, as
/// gymnasium's Shadow hand; its thumb's first four, whose base carries a
/// default-class marker box on the palm and whose tip is paired with the
/// palm) skip the palm in the search, as [`Finger::palm_rows`] does;
/// reported when it changes a finger.
fn bitmask_filter(
    cx: &mut Ctx,
    fingers: &mut [Finger],
    body_row: &[Option<(usize, usize)>],
    palm: usize,
    jointed: &[bool],
) {
    let m = cx.model;
    let n = m.bodies.len();
    let children = children_of(m);
    let (pt, pa) = masks(m, palm, &children, jointed);
    // The palm's weld: the palm and the jointless bodies below it.
    let mut palm_weld = vec![false; n];
    let mut stack = vec![palm];
    while let Some(b) = stack.pop() {
        palm_weld[b] = true;
        stack.extend(children[b].iter().filter(|&&c| !jointed[c]));
    }
    let mut palm_geoms = Vec::new();
    weld_geom_names(m, palm, &children, jointed, &mut palm_geoms);
    let paired: Vec<&str> = m
        .contact
        .pairs
        .iter()
        .filter_map(|p| {
            if palm_geoms.contains(&p.geom1.as_str()) {
                Some(p.geom2.as_str())
            } else if palm_geoms.contains(&p.geom2.as_str()) {
                Some(p.geom1.as_str())
            } else {
                None
            }
        })
        .collect();
    // Per finger and row: whether that row's bodies can collide with the palm.
    let mut rows: Vec<Vec<bool>> = fingers
        .iter()
        .map(|f| vec![false; f.chain.joints.len()])
        .collect();
    for (b, fr) in body_row.iter().enumerate() {
        if let Some((f, r)) = *fr {
            let (t, a) = masks(m, b, &children, jointed);
            let parent_is_palm = m.bodies[b].parent.is_some_and(|p| palm_weld[p]);
            let mut names = Vec::new();
            weld_geom_names(m, b, &children, jointed, &mut names);
            let pair = names.iter().any(|g| paired.contains(g));
            let bits = (t & pa) != 0 || (pt & a) != 0;
            rows[f][r] |= pair || (bits && !parent_is_palm);
        }
    }
    let mut changed = Vec::new();
    for (f, fin) in fingers.iter_mut().enumerate() {
        let k = rows[f].iter().take_while(|&&c| !c).count();
        if k > fin.palm_rows {
            changed.push(format!("{:?} ({} of {} rows)", fin.name, k, rows[f].len()));
            fin.palm_rows = k;
        }
    }
    if !changed.is_empty() {
        cx.warnings.push(format!(
            "{}: contype/conaffinity: the palm and these fingers' links never collide in MuJoCo, so the search does not test them against the palm: {}",
            cx.file,
            changed.join(", ")
        ));
    }
}
