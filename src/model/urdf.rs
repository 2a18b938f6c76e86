//! URDF hands (via `urdf-rs`) compiled into the same [`Hand`] model as hand files.
//!
//! Mapping: the root link and every link attached to it through fixed joints
//! form the palm; every movable joint leaving the palm starts a finger, which
//! must then be a serial chain to a leaf (fixed joints inside it are kept as
//! fixed rows). A joint's frame is its child link's frame, so
//! `frame_i = palm · base · origin_1·M_1 ⋯ origin_i·M_i`. Revolute, continuous
//! (limits taken as ±π), prismatic and fixed joints; `<mimic>` of an earlier
//! joint of the same finger. Geometry: `<collision>` elements give the convex
//! collision pieces, `<visual>` the render mesh (each falls back on the other);
//! box, cylinder, sphere, capsule and mesh (STL/OBJ, `scale`, `package://NAME/…`
//! resolved as `ROOT/NAME/…`, then `ROOT/…`; plain paths relative to the URDF).

use crate::error::LoadError;
use crate::model::hand::{Coupling, Finger, Hand, JointProfile};
use crate::model::kinematics::{mul, Chain, Joint, JointKind, Mat4, Mimic, IDENTITY};
use crate::model::shape::{ConvexPiece, ConvexShape, LinkGeometry, Pose, Shape};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn pose(p: &urdf_rs::Pose) -> Mat4 {
    Pose {
        xyz: *p.xyz,
        rpy: *p.rpy,
    }
    .matrix()
}

/// A mesh path of the URDF: `package://NAME/REST` resolves against the
/// package root (`ROOT/NAME/REST`, then `ROOT/REST`), then against each folder
/// of `ROS_PACKAGE_PATH` (`DIR/NAME/REST`, `DIR/REST`); the first that exists
/// wins (else the first candidate, which the mesh reader reports as missing).
/// `file://` paths are absolute; plain paths are relative to the URDF.
fn resolve(filename: &str, urdf_dir: &Path, root: &Path) -> PathBuf {
    if let Some(rest) = filename.strip_prefix("package://") {
        let mut roots = vec![root.to_path_buf()];
        if let Some(v) = std::env::var_os("ROS_PACKAGE_PATH") {
            roots.extend(std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()));
        }
        let mut candidates = Vec::new();
        for r in &roots {
            candidates.push(r.join(rest));
            // Without the package name.
            if let Some((_, tail)) = rest.split_once('/') {
                candidates.push(r.join(tail));
            }
        }
        candidates
            .iter()
            .find(|c| c.exists())
            .cloned()
            .unwrap_or_else(|| candidates[0].clone())
    } else if let Some(rest) = filename.strip_prefix("file://") {
        PathBuf::from(rest)
    } else {
        urdf_dir.join(filename)
    }
}

fn shape_of(g: &urdf_rs::Geometry, dirs: (&Path, &Path)) -> (Shape, [f64; 3]) {
    match g {
        urdf_rs::Geometry::Box { size } => (Shape::Box { size: **size }, [1.0; 3]),
        urdf_rs::Geometry::Cylinder { radius, length } => (
            Shape::Cylinder {
                radius: *radius,
                length: *length,
                segments: 24,
            },
            [1.0; 3],
        ),
        urdf_rs::Geometry::Capsule { radius, length } => (
            Shape::Capsule {
                radius: *radius,
                length: *length,
                segments: 24,
            },
            [1.0; 3],
        ),
        urdf_rs::Geometry::Sphere { radius } => (
            Shape::Sphere {
                radius: *radius,
                segments: 24,
            },
            [1.0; 3],
        ),
        urdf_rs::Geometry::Mesh { filename, scale } => (
            Shape::Mesh {
                file: resolve(filename, dirs.0, dirs.1).display().to_string(),
                scale: 1.0,
            },
            scale.as_ref().map(|s| **s).unwrap_or([1.0; 3]),
        ),
    }
}

fn scale_m(s: [f64; 3]) -> Mat4 {
    [
        [s[0], 0.0, 0.0, 0.0],
        [0.0, s[1], 0.0, 0.0],
        [0.0, 0.0, s[2], 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// A shape compiled with a per-axis scale `s` (mesh files: their hull points
/// and render mesh scaled; URDF `<mesh scale>`, MJCF mesh assets).
pub(crate) fn compile_scaled(
    shape: &Shape,
    s: [f64; 3],
) -> Result<(ConvexShape, crate::model::TriMesh, Vec<String>), crate::model::shape::ShapeError> {
    let (c, mut m, w) = shape.compile(Path::new("."))?;
    let c = match c {
        ConvexShape::Hull { points } if s != [1.0; 3] => ConvexShape::Hull {
            points: points
                .iter()
                .map(|p| [p[0] * s[0], p[1] * s[1], p[2] * s[2]])
                .collect(),
        },
        c => c,
    };
    if s != [1.0; 3] {
        m.transform(&scale_m(s));
    }
    Ok((c, m, w))
}

/// Geometry of one URDF link in its own frame, transformed by `t`.
fn link_geometry(
    link: &urdf_rs::Link,
    t: &Mat4,
    dirs: (&Path, &Path),
    file: &str,
    warnings: &mut Vec<String>,
) -> Result<LinkGeometry, LoadError> {
    let col: Vec<(&urdf_rs::Pose, &urdf_rs::Geometry)> = if link.collision.is_empty() {
        link.visual
            .iter()
            .map(|v| (&v.origin, &v.geometry))
            .collect()
    } else {
        link.collision
            .iter()
            .map(|c| (&c.origin, &c.geometry))
            .collect()
    };
    let vis: Vec<(&urdf_rs::Pose, &urdf_rs::Geometry)> = if link.visual.is_empty() {
        col.clone()
    } else {
        link.visual
            .iter()
            .map(|v| (&v.origin, &v.geometry))
            .collect()
    };
    let mut g = LinkGeometry::default();
    let place = |kind: &str, i: usize| format!("link {:?} {kind}[{i}]", link.name);
    let compile = |o: &urdf_rs::Pose, geo: &urdf_rs::Geometry| {
        let (shape, s) = shape_of(geo, dirs);
        let (c, m, w) = compile_scaled(&shape, s)?;
        Ok::<_, crate::model::shape::ShapeError>((mul(t, &pose(o)), c, m, w))
    };
    for (i, (o, geo)) in col.iter().enumerate() {
        let (p, c, _, _) = compile(o, geo)
            .map_err(|e| LoadError::new(file, place("collision", i), e.to_string()))?;
        g.collision.push(ConvexPiece { pose: p, shape: c });
    }
    for (i, (o, geo)) in vis.iter().enumerate() {
        let (p, _, mut m, w) =
            compile(o, geo).map_err(|e| LoadError::new(file, place("visual", i), e.to_string()))?;
        warnings.extend(
            w.into_iter()
                .map(|w| format!("{file}: {}: {w}", place("visual", i))),
        );
        m.transform(&p);
        g.mesh.append(&m);
    }
    Ok(g)
}

/// Compiles URDF text into a [`Hand`]. `file` names it in errors; mesh paths
/// resolve against `urdf_dir` (plain) and `package_root` (`package://`).
pub fn hand_from_urdf(
    text: &str,
    file: &str,
    urdf_dir: &Path,
    package_root: &Path,
    opts: &crate::model::hand::LoadOptions,
) -> Result<Hand, LoadError> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| LoadError::new(file, "", format!("invalid URDF: {e}")))?;
    // NaN or infinite origins, axes, limits, mimic factors, geometry sizes.
    let non_finite = |kind: &str, name: &str, place: Option<String>| match place {
        Some(p) => Err(LoadError::new(
            file,
            format!(
                "{kind} {name:?}: {}",
                p.replace(".$text", "").replace('@', "")
            ),
            "value is not finite (NaN or infinite)",
        )),
        None => Ok(()),
    };
    for j in &robot.joints {
        non_finite("joint", &j.name, crate::finite::first_non_finite(j))?;
    }
    for l in &robot.links {
        non_finite("link", &l.name, crate::finite::first_non_finite(l))?;
    }
    let dirs = (urdf_dir, package_root);
    let mut warnings = Vec::new();
    let mut links: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if links.insert(&l.name, i).is_some() {
            return Err(LoadError::new(
                file,
                format!("link {:?}", l.name),
                "defined twice",
            ));
        }
    }
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let jp = format!("joint {:?}", j.name);
        let p = *links.get(j.parent.link.as_str()).ok_or_else(|| {
            LoadError::new(
                file,
                &jp,
                format!("parent link {:?} is not defined", j.parent.link),
            )
        })?;
        let c = *links.get(j.child.link.as_str()).ok_or_else(|| {
            LoadError::new(
                file,
                &jp,
                format!("child link {:?} is not defined", j.child.link),
            )
        })?;
        if let Some(other) = parent_joint[c] {
            return Err(LoadError::new(
                file,
                &jp,
                format!(
                    "link {:?} already has parent joint {:?} (not a tree)",
                    j.child.link, robot.joints[other].name
                ),
            ));
        }
        match j.joint_type {
            urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
            | urdf_rs::JointType::Fixed => {}
            ref t => {
                return Err(LoadError::new(
                    file,
                    &jp,
                    format!(
                        "unsupported joint type {t:?} (revolute, continuous, prismatic, fixed)"
                    ),
                ))
            }
        }
        parent_joint[c] = Some(ji);
        children[p].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let link_named = |flag: &str, name: &str| {
        links.get(name).copied().ok_or_else(|| {
            LoadError::new(
                file,
                format!("{flag} {name:?}"),
                format!(
                    "no link of that name (links: {})",
                    robot
                        .links
                        .iter()
                        .map(|l| l.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })
    };
    if roots.len() != 1 && opts.root.is_none() {
        let names: Vec<&str> = roots
            .iter()
            .map(|&l| robot.links[l].name.as_str())
            .collect();
        return Err(LoadError::new(
            file,
            "kinematic tree",
            if roots.is_empty() {
                "no root link (every link has a parent: the joints form a cycle)".to_string()
            } else {
                format!(
                    "{} root links {names:?}; a hand needs exactly one (the palm), or name it with --root",
                    roots.len()
                )
            },
        ));
    }
    let root = match opts.root {
        Some(r) => link_named("--root", r)?,
        None => roots[0],
    };
    // Reachability from the root (a cycle leaves links unreachable).
    let mut reached = vec![false; robot.links.len()];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        reached[l] = true;
        stack.extend(
            children[l]
                .iter()
                .map(|&j| links[robot.joints[j].child.link.as_str()]),
        );
    }
    if opts.root.is_none() {
        if let Some(l) = reached.iter().position(|r| !r) {
            return Err(LoadError::new(
                file,
                format!("link {:?}", robot.links[l].name),
                "not reachable from the root link (the joints form a cycle)",
            ));
        }
    } else {
        let outside = reached.iter().filter(|r| !**r).count();
        if outside > 0 {
            warnings.push(format!(
                "{file}: --root {:?}: {outside} links outside its subtree ignored",
                robot.links[root].name
            ));
        }
    }
    // The links attached to `l` through fixed joints (`l` included) and the
    // movable joints leaving that group.
    let group = |l: usize| {
        let (mut members, mut leaving, mut stack) = (Vec::new(), Vec::new(), vec![l]);
        while let Some(l) = stack.pop() {
            members.push(l);
            for &ji in &children[l] {
                let c = links[robot.joints[ji].child.link.as_str()];
                if robot.joints[ji].joint_type == urdf_rs::JointType::Fixed {
                    stack.push(c);
                } else {
                    leaving.push(ji);
                }
            }
        }
        (members, leaving)
    };
    // Whether the subtree from link `l` is one chain (no link with two children).
    let serial = |mut l: usize| loop {
        match children[l][..] {
            [] => return true,
            [j] => l = links[robot.joints[j].child.link.as_str()],
            _ => return false,
        }
    };
    let palm_link = match opts.palm {
        Some(p) => {
            let l = link_named("--palm", p)?;
            if !reached[l] {
                return Err(LoadError::new(
                    file,
                    format!("--palm {p:?}"),
                    format!("not below the root link {:?}", robot.links[root].name),
                ));
            }
            l
        }
        None => {
            // Down from the root while one movable joint leaves the group
            // and the hand branches below it (a wrist, held at 0).
            let mut l = root;
            loop {
                let (_, leaving) = group(l);
                let c = match leaving[..] {
                    [j] => links[robot.joints[j].child.link.as_str()],
                    _ => break,
                };
                if serial(c) {
                    break;
                }
                warnings.push(format!(
                    "{file}: joint {:?}: between the root and the palm (a wrist): held at 0, not a finger",
                    robot.joints[leaving[0]].name
                ));
                l = c;
            }
            l
        }
    };
    // Palm group: the root and links attached through fixed joints.
    let mut palm_t: HashMap<usize, Mat4> = HashMap::new();
    let mut stack = vec![(palm_link, IDENTITY)];
    let mut palm = LinkGeometry::default();
    let mut starts = Vec::new();
    while let Some((l, t)) = stack.pop() {
        let g = link_geometry(&robot.links[l], &t, dirs, file, &mut warnings)?;
        palm.collision.extend(g.collision);
        palm.mesh.append(&g.mesh);
        palm_t.insert(l, t);
        for &ji in children[l].iter().rev() {
            let j = &robot.joints[ji];
            if j.joint_type == urdf_rs::JointType::Fixed {
                stack.push((links[j.child.link.as_str()], mul(&t, &pose(&j.origin))));
            } else {
                starts.push((ji, t));
            }
        }
    }
    starts.sort_by_key(|s| s.0);
    let mut fingers: Vec<Finger> = Vec::new();
    // (finger, joint index, place, leader joint name, multiplier, offset)
    let mut pending = Vec::new();
    for (first, base) in starts {
        let mut joints = Vec::new();
        let mut names = Vec::new();
        let mut geo = Vec::new();
        let mut ji = first;
        loop {
            let j = &robot.joints[ji];
            let jp = format!("joint {:?}", j.name);
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    JointKind::Revolute
                }
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                _ => JointKind::Fixed,
            };
            let a = *j.axis.xyz;
            let n = crate::geom::norm(a);
            if kind != JointKind::Fixed && !(n.is_finite() && n > 1e-12) {
                return Err(LoadError::new(file, &jp, "axis is zero or not finite"));
            }
            let limits = match j.joint_type {
                urdf_rs::JointType::Continuous => (-std::f64::consts::PI, std::f64::consts::PI),
                urdf_rs::JointType::Fixed => (0.0, 0.0),
                _ => (j.limit.lower, j.limit.upper),
            };
            if kind != JointKind::Fixed
                && !(limits.0.is_finite() && limits.1.is_finite() && limits.0 <= limits.1)
            {
                return Err(LoadError::new(
                    file,
                    &jp,
                    format!(
                        "limits ({}, {}) must be finite with lower ≤ upper",
                        limits.0, limits.1
                    ),
                ));
            }
            if let (Some(m), true) = (&j.mimic, kind != JointKind::Fixed) {
                pending.push((
                    fingers.len(),
                    joints.len(),
                    jp.clone(),
                    m.joint.clone(),
                    m.multiplier.unwrap_or(1.0),
                    m.offset.unwrap_or(0.0),
                    [0.0; 3],
                ));
            }
            joints.push(Joint {
                kind,
                origin: pose(&j.origin),
                axis: if kind == JointKind::Fixed {
                    [0.0, 0.0, 1.0]
                } else {
                    [a[0] / n, a[1] / n, a[2] / n]
                },
                offset: 0.0,
                post: IDENTITY,
                limits,
                mimic: None,
                // urdf-rs reads a missing `effort` as 0: not rated.
                effort: (kind != JointKind::Fixed
                    && j.limit.effort.is_finite()
                    && j.limit.effort > 0.0)
                    .then_some(j.limit.effort),
                servo_gains: None,
                // `<dynamics friction>`: the joint's dry friction (its
                // `damping` is a viscous term the servos' damping stands for).
                dynamics: crate::model::kinematics::JointDynamics {
                    armature: None,
                    friction: j
                        .dynamics
                        .as_ref()
                        .map(|d| d.friction)
                        .filter(|f| kind != JointKind::Fixed && f.is_finite() && *f > 0.0),
                },
            });
            names.push(j.name.clone());
            let child = links[j.child.link.as_str()];
            geo.push(link_geometry(
                &robot.links[child],
                &IDENTITY,
                dirs,
                file,
                &mut warnings,
            )?);
            match children[child].len() {
                0 => break,
                1 => ji = children[child][0],
                _ => {
                    return Err(LoadError::new(
                        file,
                        format!("link {:?}", robot.links[child].name),
                        "branches inside a finger; fingers must be serial chains from the palm",
                    ))
                }
            }
        }
        let chain = Chain { base, joints };
        let first_child = &robot.joints[first].child.link;
        fingers.push(Finger {
            name: first_child.clone(),
            chain,
            joint_names: names,
            palm_rows: crate::model::hand::default_palm_rows(&geo),
            links: geo,
            profiles: Vec::new(),
        });
    }
    if fingers.is_empty() {
        return Err(LoadError::new(
            file,
            "kinematic tree",
            "no movable joint leaves the palm: no fingers",
        ));
    }
    let couplings = resolve_mimics(&mut fingers, pending, file)?;
    default_profiles(&mut fingers);
    let mut sources: Vec<std::path::PathBuf> = robot
        .links
        .iter()
        .flat_map(|l| {
            l.visual
                .iter()
                .map(|v| &v.geometry)
                .chain(l.collision.iter().map(|c| &c.geometry))
        })
        .filter_map(|g| match g {
            urdf_rs::Geometry::Mesh { filename, .. } => Some(resolve(filename, dirs.0, dirs.1)),
            _ => None,
        })
        .collect();
    sources.sort();
    sources.dedup();
    Ok(Hand {
        name: robot.name.clone(),
        palm,
        search_order: (0..fingers.len()).collect(),
        fingers,
        contact_model: crate::mechanics::ContactModel::Pf,
        mu: 0.5,
        edges: 8,
        couplings,
        apart: Vec::new(),
        length_unit: 1.0,
        warnings,
        sources,
    })
}

/// A mimic relation waiting for every finger to exist: `(finger, joint index
/// in its chain, place for errors, leader joint name, multiplier, offset,
/// coefficients of x², x³, x⁴)`.
pub(crate) type PendingMimic = (usize, usize, String, String, f64, f64, [f64; 3]);

/// Mimic joints: inside one finger they become chain mimics (no variable of
/// their own, the leader earlier in the chain); across fingers, hand-level
/// couplings of two actuated joints (URDF `<mimic>`, MJCF `<equality joint>`
/// and two-joint fixed tendons).
pub(crate) fn resolve_mimics(
    fingers: &mut [Finger],
    pending: Vec<PendingMimic>,
    file: &str,
) -> Result<Vec<Coupling>, LoadError> {
    let find = |fingers: &[Finger], name: &str| {
        fingers.iter().enumerate().find_map(|(fi, f)| {
            f.joint_names
                .iter()
                .position(|n| n == name)
                .map(|ji| (fi, ji))
        })
    };
    let pending = compose_mimic_chains(fingers, pending, file)?;
    let mut cross = Vec::new();
    for (fi, ji, place, leader, multiplier, offset, higher) in pending {
        let (lf, lj) = find(fingers, &leader).ok_or_else(|| {
            LoadError::new(
                file,
                &place,
                format!("mimics {leader:?}, which is not a joint of any finger"),
            )
        })?;
        if !fingers[lf].chain.joints[lj].actuated()
            || fingers[lf].chain.joints[lj].kind == JointKind::Fixed
        {
            return Err(LoadError::new(
                file,
                &place,
                format!("mimics {leader:?}, which is not actuated"),
            ));
        }
        if lf == fi && lj < ji {
            fingers[fi].chain.joints[ji].mimic = Some(Mimic {
                joint: lj,
                multiplier,
                offset,
                higher,
            });
        } else {
            cross.push((fi, ji, lf, lj, (multiplier, offset, higher), place));
        }
    }
    // Actuated indices are known once the chain mimics are set.
    let act = |f: &Finger, j: usize| f.chain.actuated().iter().position(|&k| k == j);
    let mut couplings = Vec::new();
    for (fi, ji, lf, lj, (multiplier, offset, higher), place) in cross {
        match (act(&fingers[fi], ji), act(&fingers[lf], lj)) {
            (Some(joint), Some(leader_joint)) => couplings.push(Coupling {
                finger: fi,
                joint,
                leader_finger: lf,
                leader_joint,
                multiplier,
                offset,
                higher,
            }),
            // The leader has a variable (composed above) and the follower is
            // not fixed: only a fixed follower is left here.
            _ => {
                return Err(LoadError::new(
                    file,
                    &place,
                    "a fixed joint cannot follow a coupling",
                ))
            }
        }
    }
    Ok(couplings)
}

/// Mimics of mimics (robosuite's Robotiq 140 and three-finger grippers tie
/// the inner knuckle to the inner finger, which follows the driver) become
/// mimics of the joint at the head of their chain: the polynomials are
/// composed (`q_f = p_f(p_l(x))`), so every follower names a joint with a
/// variable of its own. A composition above the fourth degree (two nonlinear
/// couplings in a row) and a cycle are errors naming the coupling.
fn compose_mimic_chains(
    fingers: &[Finger],
    pending: Vec<PendingMimic>,
    file: &str,
) -> Result<Vec<PendingMimic>, LoadError> {
    let name_of = |fi: usize, ji: usize| fingers[fi].joint_names[ji].clone();
    let by_follower: HashMap<String, usize> = pending
        .iter()
        .enumerate()
        .map(|(k, p)| (name_of(p.0, p.1), k))
        .collect();
    let poly = |p: &PendingMimic| [p.5, p.4, p.6[0], p.6[1], p.6[2]];
    let mut out = Vec::with_capacity(pending.len());
    for p in &pending {
        let (mut leader, mut c) = (p.3.clone(), poly(p));
        let mut seen = vec![name_of(p.0, p.1)];
        while let Some(&k) = by_follower.get(&leader) {
            if seen.contains(&leader) {
                return Err(LoadError::new(
                    file,
                    &p.2,
                    format!("couplings form a cycle: {} -> {leader}", seen.join(" -> ")),
                ));
            }
            seen.push(leader.clone());
            let q = &pending[k];
            c = compose_poly(c, poly(q)).ok_or_else(|| {
                LoadError::new(
                    file,
                    &p.2,
                    format!(
                        "follows {leader:?}, which follows {:?} through a nonlinear coupling as well: the composition is above the fourth degree",
                        q.3
                    ),
                )
            })?;
            leader = q.3.clone();
        }
        out.push((
            p.0,
            p.1,
            p.2.clone(),
            leader,
            c[1],
            c[0],
            [c[2], c[3], c[4]],
        ));
    }
    Ok(out)
}

/// `outer(inner(x))` for polynomials of degree ≤ 4 (coefficients from x⁰);
/// `None` when the result is above the fourth degree.
pub(crate) fn compose_poly(outer: [f64; 5], inner: [f64; 5]) -> Option<[f64; 5]> {
    let mut out = [0.0; 17];
    let mut power = [0.0; 17];
    power[0] = 1.0;
    for (k, ck) in outer.iter().enumerate() {
        if k > 0 {
            let mut next = [0.0; 17];
            for (i, a) in power.iter().enumerate().filter(|(_, a)| **a != 0.0) {
                for (j, b) in inner.iter().enumerate() {
                    if i + j < next.len() {
                        next[i + j] += a * b;
                    }
                }
            }
            power = next;
        }
        for (o, pk) in out.iter_mut().zip(power.iter()) {
            *o += ck * pk;
        }
    }
    if out[5..].iter().any(|&v| v != 0.0) {
        return None;
    }
    Some([out[0], out[1], out[2], out[3], out[4]])
}

/// The default search profile of every actuated joint: from the drawn
/// posture (URDF 0, MJCF `ref`; clamped into the limits) to the limit farther
/// from 0 (the upper one on a tie) in 8
/// steps. URDF and MJCF say nothing of which way a joint closes; a range that
/// lies mostly below 0 is taken to close downwards (the gymnasium Shadow's
/// thumb tip flexes over −90°..0°: towards the upper limit it would never
/// move).
///
/// A slide closes towards the other fingers: its end is the limit at which
/// the finger's last frame stands nearer the mean of the other fingers' last
/// frames (each at its start). A parallel jaw whose coordinate 0 is shut (the
/// Franka/Panda and Rethink grippers: 0 … 4 cm apart) would otherwise
/// "close" by opening. A tie, or a hand of one finger, keeps the rule above.
pub(crate) fn default_profiles(fingers: &mut [Finger]) {
    // The posture the file draws: URDF's 0, MJCF's `ref` (qpos0), where
    // the body poses are as written (robosuite's Robotiq S: at 0 its
    // scissor joints put fingers 1 and 2 into each other, at ref 0.29 apart).
    let start_of = |f: &Finger| -> Vec<f64> {
        f.chain
            .actuated()
            .iter()
            .map(|&i| {
                let j = &f.chain.joints[i];
                (-j.offset).clamp(j.limits.0, j.limits.1)
            })
            .collect()
    };
    let tip = |f: &Finger, q: &[f64]| {
        f.frames(&IDENTITY, q)
            .last()
            .map(crate::model::kinematics::origin)
            .unwrap_or_default()
    };
    let tips: Vec<[f64; 3]> = fingers.iter().map(|f| tip(f, &start_of(f))).collect();
    let n = fingers.len();
    for (fi, f) in fingers.iter_mut().enumerate() {
        let others = (n > 1).then(|| {
            let mut c = [0.0; 3];
            for (_, t) in tips.iter().enumerate().filter(|&(k, _)| k != fi) {
                for (ca, ta) in c.iter_mut().zip(t) {
                    *ca += ta / (n - 1) as f64;
                }
            }
            c
        });
        let start = start_of(f);
        let acts = f.chain.actuated();
        f.profiles = acts
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                let l = f.chain.joints[i].limits;
                let mut p = JointProfile {
                    start: start[k],
                    end: if -l.0 > l.1 { l.0 } else { l.1 },
                    steps: 8,
                };
                if let (JointKind::Prismatic, Some(c)) = (f.chain.joints[i].kind, others) {
                    let dist = |v: f64| {
                        let mut q = start.clone();
                        q[k] = v;
                        crate::geom::norm(crate::geom::sub(tip(f, &q), c))
                    };
                    let (dlo, dhi) = (dist(l.0), dist(l.1));
                    if dlo < dhi {
                        (p.start, p.end) = (l.1, l.0);
                    } else if dhi < dlo {
                        (p.start, p.end) = (l.0, l.1);
                    }
                }
                p
            })
            .collect();
    }
}
