//! Hands (thesis §5.2 a, §6.4–6.6): a palm and fingers, each finger a base pose
//! in the palm frame plus a serial chain of joints with link geometry, a
//! default finger search order, joint profiles and contact-model defaults.
//!
//! Model apart from state: a [`Hand`] is an immutable description compiled once
//! from a file (`hands/*.ron` or URDF); joint values and the palm pose are a
//! [`HandState`] passed in. Frames: the palm pose places the palm frame in the
//! world; finger bases are in the palm frame; link geometry is in its joint's
//! frame (for DH rows the frame at the end of the row). Units are the file's
//! (the thesis hands use centimetre-like units); angles are radians.

use crate::error::LoadError;
use crate::mechanics::ContactModel;
use crate::model::kinematics::{Chain, DhRow, JointKind, Mat4, IDENTITY};

use crate::model::shape::{compile_pieces, LinkGeometry, Piece, Pose};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A joint profile (thesis §5.2 f): the range searched for a grasp and the
/// number of steps it is divided into.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointProfile {
    /// Start value (radians or length units).
    pub start: f64,
    /// End value.
    pub end: f64,
    /// Number of steps between start and end (≥ 1).
    pub steps: u32,
}

/// Contact-model defaults of a hand (what a grasp scene uses unless it says otherwise).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactDefaults {
    /// `"FPC"`, `"PF"`, `"SFCL"` or `"SFCE"`.
    pub model: String,
    /// Coulomb friction coefficient μ.
    pub mu: f64,
    /// Friction-cone edges (m, or K for SFCE).
    pub edges: usize,
}

impl Default for ContactDefaults {
    /// PF, μ = 0.5, 8 edges: the setting of the thesis experiments (§5.4).
    fn default() -> Self {
        Self {
            model: "PF".into(),
            mu: 0.5,
            edges: 8,
        }
    }
}

fn revolute() -> JointKind {
    JointKind::Revolute
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_revolute(k: &JointKind) -> bool {
    *k == JointKind::Revolute
}

/// One DH row of a hand file, with its link's geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointFile {
    /// Link length `a`.
    pub a: f64,
    /// Link twist `α` (radians).
    pub alpha: f64,
    /// Link offset `d` (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub d: f64,
    /// Joint angle offset `θ` (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub theta: f64,
    /// `Revolute` (default), `Prismatic` or `Fixed`.
    #[serde(default = "revolute", skip_serializing_if = "is_revolute")]
    pub kind: JointKind,
    /// `(min, max)` of the joint variable.
    pub limits: (f64, f64),
    /// Search profile; default: from 0 (clamped into the limits) to max in 8 steps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<JointProfile>,
    /// Rated actuator effort (SI: N·m revolute, N prismatic) for the
    /// actuated drive; default: the validation protocol's `default_effort`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort: Option<f64>,
    /// Link geometry in this row's frame.
    #[serde(default)]
    pub geometry: Vec<Piece>,
}

/// One finger of a hand file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingerFile {
    /// Unique name.
    pub name: String,
    /// Base pose in the palm frame.
    pub base: Pose,
    /// DH rows, base to tip.
    pub joints: Vec<JointFile>,
    /// How many rows from the base are not tested against the palm (the
    /// links a real hand's palm touches at their joints); default
    /// [`default_palm_rows`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub palm_exclude: Option<usize>,
}

/// A hand file (`hands/*.ron`); see docs/hands-and-objects.md.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandFile {
    /// Hand name.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Palm geometry in the palm frame.
    pub palm: Vec<Piece>,
    /// Fingers.
    pub fingers: Vec<FingerFile>,
    /// Default finger search order by name; empty means file order.
    #[serde(default)]
    pub search_order: Vec<String>,
    /// Contact-model defaults.
    #[serde(default)]
    pub contact: ContactDefaults,
    /// The file's length units per metre (default 100: centimetres, the
    /// thesis hands' unit; 1000 for millimetres, 1 for metres). Validation
    /// and `simrun plan` take their protocol's `length_unit` from it.
    #[serde(default = "d_hand_unit")]
    pub length_unit: f64,
}

fn d_hand_unit() -> f64 {
    100.0
}

/// A compiled finger: a chain and one link geometry per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Finger {
    /// Name (unique within the hand).
    pub name: String,
    /// Kinematic chain; `chain.base` is the base pose in the palm frame.
    pub chain: Chain,
    /// Joint names (`"<finger>/<i>"` for hand files, the URDF names otherwise).
    pub joint_names: Vec<String>,
    /// Link geometry per joint, in that joint's frame.
    pub links: Vec<LinkGeometry>,
    /// Search profile per actuated joint.
    pub profiles: Vec<JointProfile>,
    /// Rows `0..palm_rows` (the links attached to the palm) are not tested
    /// against the palm in the search and the closing-path check (MuJoCo's
    /// parent–child rule); their collisions with the object still count.
    pub palm_rows: usize,
}

/// The default [`Finger::palm_rows`]: the rows up to and including the first
/// row that has geometry — the palm's child link (with a universal joint's
/// zero-length rows before it). For the thesis hands that is the knuckle,
/// which never reaches the palm, so their searches are unchanged.
pub fn default_palm_rows(links: &[LinkGeometry]) -> usize {
    links
        .iter()
        .position(|l| !l.collision.is_empty())
        .map(|i| i + 1)
        .unwrap_or(0)
}

impl Finger {
    /// Number of actuated joints.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// World frame of every joint for palm pose `palm` and actuated values `q`.
    pub fn frames(&self, palm: &Mat4, q: &[f64]) -> Vec<Mat4> {
        self.chain.frames(palm, q)
    }

    /// Limits of the actuated joints, in order.
    pub fn limits(&self) -> Vec<(f64, f64)> {
        self.chain
            .actuated()
            .iter()
            .map(|&i| self.chain.joints[i].limits)
            .collect()
    }
}

/// A compiled hand (immutable model).
#[derive(Debug, Clone, PartialEq)]
pub struct Hand {
    /// Name.
    pub name: String,
    /// Palm geometry in the palm frame.
    pub palm: LinkGeometry,
    /// Fingers.
    pub fingers: Vec<Finger>,
    /// Default search order (finger indices).
    pub search_order: Vec<usize>,
    /// Contact model defaults.
    pub contact_model: ContactModel,
    /// Default μ.
    pub mu: f64,
    /// Default cone edges.
    pub edges: usize,
    /// Joints that copy a joint of another finger (URDF `<mimic>` across fingers).
    pub couplings: Vec<Coupling>,
    /// Pairs of fingers `(a, b)`, `a < b`, whose links never touch each other
    /// (MJCF: no `contype` bit of one finger's geoms meets a `conaffinity` bit
    /// of the other's, and no `<contact><pair>` joins them — MuJoCo never
    /// collides them): the planner's sweeps do not test them against each
    /// other. Physics never collides a hand's own links.
    pub apart: Vec<(usize, usize)>,
    /// Load warnings, each naming file and element (dropped degenerate triangles,
    /// open meshes).
    pub warnings: Vec<String>,
    /// Length units of the hand's geometry per metre: a hand file's
    /// `length_unit` (default 100, centimetres), 1 for URDF and MJCF
    /// (metres by their specifications).
    pub length_unit: f64,
    /// The mesh files the hand file names (sorted, each once; URDF: every
    /// link's visual and collision meshes, MJCF: every mesh asset) — what
    /// besides the hand file itself its geometry depends on.
    pub sources: Vec<std::path::PathBuf>,
}

/// How a URDF or MJCF file becomes a hand ([`Hand::load_with`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct LoadOptions<'a> {
    /// Folder URDF `package://` paths resolve against (default: the URDF's
    /// folder), then `ROS_PACKAGE_PATH`.
    pub package_root: Option<&'a Path>,
    /// The hand's root body (MJCF) or link (URDF): the hand is its subtree.
    /// Default: the one top-level body whose subtree has hinge or slide
    /// joints (MJCF), the URDF's root link.
    pub root: Option<&'a str>,
    /// The palm body/link (the hand's frame; the fingers are the jointed
    /// subtrees below it). Default: going down from the root, the first body
    /// with two or more jointed child subtrees.
    pub palm: Option<&'a str>,
    /// MJCF: the angle unit of a file whose `<compiler>` sets none. MuJoCo's
    /// default is degrees; fragments written to be merged under another
    /// file's `<compiler angle="radian">` (robosuite's grippers, which its
    /// robot files include) need [`AngleUnit::Radian`]. A file that sets
    /// `angle` itself keeps it (and a warning says this was ignored).
    pub mjcf_angle: Option<AngleUnit>,
}

/// An MJCF file's angle unit (`<compiler angle>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AngleUnit {
    /// Degrees (MuJoCo's default).
    Degree,
    /// Radians.
    Radian,
}

impl AngleUnit {
    /// `"degree"` or `"radian"`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "degree" => Some(Self::Degree),
            "radian" => Some(Self::Radian),
            _ => None,
        }
    }

    /// The MJCF attribute value.
    pub fn name(self) -> &'static str {
        match self {
            Self::Degree => "degree",
            Self::Radian => "radian",
        }
    }
}

impl LoadOptions<'_> {
    /// The first body choice given, as `(flag, name)`.
    pub fn choice(&self) -> Option<(&'static str, &str)> {
        self.root
            .map(|r| ("--root", r))
            .or(self.palm.map(|p| ("--palm", p)))
    }
}

/// A joint that follows a joint of another finger: `q[finger][joint] =
/// offset + multiplier · x + higher · (x², x³, x⁴)` with `x =
/// q[leader_finger][leader_joint]` (indices count the fingers' actuated
/// joints; linear unless an MJCF `polycoef` says otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// Follower finger.
    pub finger: usize,
    /// Follower's actuated-joint index.
    pub joint: usize,
    /// Leader finger.
    pub leader_finger: usize,
    /// Leader's actuated-joint index.
    pub leader_joint: usize,
    /// Multiplier.
    pub multiplier: f64,
    /// Offset.
    pub offset: f64,
    /// Coefficients of x², x³ and x⁴ (0 for a linear coupling).
    pub higher: [f64; 3],
}

impl Coupling {
    /// The follower's value when the leader is at `x`.
    pub fn value(&self, x: f64) -> f64 {
        crate::model::kinematics::poly_value(self.offset, self.multiplier, self.higher, x)
    }
}

/// The state of a hand: palm pose (world) and actuated joint values per finger.
#[derive(Debug, Clone, PartialEq)]
pub struct HandState {
    /// Palm pose in the world.
    pub palm: Mat4,
    /// Actuated joint values, one vector per finger.
    pub joints: Vec<Vec<f64>>,
}

impl Hand {
    /// Loads a hand from `.ron` (hand file), `.urdf` or MJCF `.xml` (root
    /// element `<mujoco>`); URDF `package://` paths resolve against
    /// `package_root` (default: the URDF's folder), then `ROS_PACKAGE_PATH`.
    pub fn load(path: &Path, package_root: Option<&Path>) -> Result<Hand, LoadError> {
        Hand::load_with(
            path,
            &LoadOptions {
                package_root,
                ..LoadOptions::default()
            },
        )
    }

    /// [`Hand::load`] with the choices a URDF/MJCF file may need: which body
    /// is the hand's root and which its palm ([`LoadOptions`]; hand files
    /// refuse them).
    pub fn load_with(path: &Path, opts: &LoadOptions) -> Result<Hand, LoadError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| LoadError::new(&file, "", format!("cannot read: {e}")))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let package_root = opts.package_root;
        match ext.as_str() {
            "ron" => {
                if let Some((flag, _)) = opts.choice() {
                    return Err(LoadError::new(
                        &file,
                        "",
                        format!("{flag} is for URDF and MJCF hands (a hand file names its palm and fingers)"),
                    ));
                }
                Hand::from_ron(&text, &file, dir)
            }
            // An .xml file is MJCF when its root element is <mujoco>.
            "xml" if text.contains("<mujoco") => crate::model::mjcf::hand_from_mjcf(path, opts),
            "urdf" | "xml" => crate::model::urdf::hand_from_urdf(
                &text,
                &file,
                dir,
                package_root.unwrap_or(dir),
                opts,
            ),
            _ => Err(LoadError::new(
                &file,
                "",
                format!("unknown hand file extension {ext:?} (expected .ron, .urdf or MJCF .xml)"),
            )),
        }
    }

    /// Parses and compiles a RON hand file; `file` names it in errors, `dir`
    /// resolves mesh files.
    pub fn from_ron(text: &str, file: &str, dir: &Path) -> Result<Hand, LoadError> {
        let hf: HandFile = crate::error::parse_ron(file, text)?;
        hf.compile(file, dir)
    }

    /// Independent degrees of freedom (actuated joints less coupled ones).
    pub fn dof(&self) -> usize {
        self.fingers.iter().map(|f| f.dof()).sum::<usize>() - self.couplings.len()
    }

    /// Overwrites every coupled joint of `state` from its leader.
    pub fn apply_couplings(&self, state: &mut HandState) {
        for c in &self.couplings {
            state.joints[c.finger][c.joint] =
                c.value(state.joints[c.leader_finger][c.leader_joint]);
        }
    }

    /// Render triangles of palm and all links.
    pub fn triangle_count(&self) -> usize {
        self.palm.mesh.triangles.len()
            + self
                .fingers
                .iter()
                .flat_map(|f| &f.links)
                .map(|l| l.mesh.triangles.len())
                .sum::<usize>()
    }

    /// Finger index by name.
    pub fn finger(&self, name: &str) -> Option<usize> {
        self.fingers.iter().position(|f| f.name == name)
    }

    /// The hand's own contact model as a cone linearisation (its model and
    /// edge count; 2 latitude rings for SFCE).
    pub fn cone_spec(&self) -> crate::mechanics::ConeSpec {
        crate::mechanics::ConeSpec {
            model: self.contact_model,
            edges: self.edges,
            q: 2,
        }
    }

    /// Every finger's open posture: the starts of its joint profiles (the
    /// search's pre-shape), hand order.
    pub fn profile_starts(&self) -> Vec<Vec<f64>> {
        self.fingers
            .iter()
            .map(|f| f.profiles.iter().map(|p| p.start).collect())
            .collect()
    }

    /// Joint vectors in finger order from values by finger name: the named
    /// fingers' values as given (not checked: for pictures), the others at
    /// their open posture ([`Hand::profile_starts`]).
    pub fn named_joints(
        &self,
        named: &std::collections::BTreeMap<String, Vec<f64>>,
    ) -> Vec<Vec<f64>> {
        self.fingers
            .iter()
            .zip(self.profile_starts())
            .map(|(f, open)| named.get(&f.name).cloned().unwrap_or(open))
            .collect()
    }

    /// The state with the palm at `palm` and every joint at 0 clamped into its limits.
    pub fn rest_state(&self, palm: Mat4) -> HandState {
        let mut s = HandState {
            palm,
            joints: self
                .fingers
                .iter()
                .map(|f| f.limits().iter().map(|l| 0f64.clamp(l.0, l.1)).collect())
                .collect(),
        };
        self.apply_couplings(&mut s);
        s
    }

    /// World frames of every joint of every finger for `state`.
    pub fn frames(&self, state: &HandState) -> Vec<Vec<Mat4>> {
        self.fingers
            .iter()
            .zip(&state.joints)
            .map(|(f, q)| f.frames(&state.palm, q))
            .collect()
    }
}

/// Most steps a joint profile may have (a sweep per step per candidate).
pub const MAX_PROFILE_STEPS: u32 = 10_000;

fn finite(place: &str, file: &str, vals: &[f64]) -> Result<(), LoadError> {
    if vals.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(LoadError::new(file, place, "value is not finite"))
    }
}

impl HandFile {
    /// Validates and compiles into a [`Hand`]; errors name the element.
    pub fn compile(&self, file: &str, dir: &Path) -> Result<Hand, LoadError> {
        if let Some(place) = crate::finite::first_non_finite(self) {
            return Err(LoadError::new(
                file,
                place,
                "value is not finite (NaN or infinite)",
            ));
        }
        if !(self.length_unit > 0.0) {
            return Err(LoadError::new(
                file,
                "length_unit",
                "must be > 0 (length units per metre: 100 for centimetres)",
            ));
        }
        let contact_model = ContactModel::parse(&self.contact.model).ok_or_else(|| {
            LoadError::new(
                file,
                "contact.model",
                format!(
                    "unknown contact model {:?} (expected FPC, PF, SFCL or SFCE)",
                    self.contact.model
                ),
            )
        })?;
        if !(self.contact.mu.is_finite() && self.contact.mu >= 0.0) {
            return Err(LoadError::new(file, "contact.mu", "must be finite and ≥ 0"));
        }
        if contact_model != ContactModel::Fpc && self.contact.edges < 3 {
            return Err(LoadError::new(file, "contact.edges", "must be ≥ 3"));
        }
        if self.fingers.is_empty() {
            return Err(LoadError::new(
                file,
                "fingers",
                "a hand needs at least one finger",
            ));
        }
        let mut warnings = Vec::new();
        let (palm, w) = compile_pieces(&self.palm, dir)
            .map_err(|(i, e)| LoadError::new(file, format!("palm[{i}]"), e.to_string()))?;
        warnings.extend(w.into_iter().map(|w| format!("{file}: palm{w}")));
        let mut fingers = Vec::with_capacity(self.fingers.len());
        for (fi, f) in self.fingers.iter().enumerate() {
            let fp = format!("fingers[{fi}] {:?}", f.name);
            if f.name.is_empty() {
                return Err(LoadError::new(file, fp, "empty finger name"));
            }
            if self.fingers[..fi].iter().any(|g| g.name == f.name) {
                return Err(LoadError::new(file, fp, "duplicate finger name"));
            }
            finite(
                &format!("{fp}.base"),
                file,
                &[f.base.xyz, f.base.rpy].concat(),
            )?;
            if f.joints.is_empty() {
                return Err(LoadError::new(
                    file,
                    fp,
                    "a finger needs at least one joint",
                ));
            }
            let mut rows = Vec::new();
            let mut links = Vec::new();
            let mut profiles = Vec::new();
            for (ji, j) in f.joints.iter().enumerate() {
                let jp = format!("{fp}.joints[{ji}]");
                finite(
                    &jp,
                    file,
                    &[j.a, j.alpha, j.d, j.theta, j.limits.0, j.limits.1],
                )?;
                if j.kind != JointKind::Fixed {
                    if j.limits.0 > j.limits.1 {
                        return Err(LoadError::new(
                            file,
                            &jp,
                            format!("limits ({}, {}): min > max", j.limits.0, j.limits.1),
                        ));
                    }
                    let p = j.profile.unwrap_or(JointProfile {
                        start: 0f64.clamp(j.limits.0, j.limits.1),
                        end: j.limits.1,
                        steps: 8,
                    });
                    let inside = |v: f64| v >= j.limits.0 - 1e-12 && v <= j.limits.1 + 1e-12;
                    finite(&format!("{jp}.profile"), file, &[p.start, p.end])?;
                    if !inside(p.start) || !inside(p.end) {
                        return Err(LoadError::new(
                            file,
                            format!("{jp}.profile"),
                            format!(
                                "({}, {}) lies outside the limits ({}, {})",
                                p.start, p.end, j.limits.0, j.limits.1
                            ),
                        ));
                    }
                    if p.steps == 0 || p.steps > MAX_PROFILE_STEPS {
                        return Err(LoadError::new(
                            file,
                            format!("{jp}.profile"),
                            format!("steps must be in 1..={MAX_PROFILE_STEPS}"),
                        ));
                    }
                    profiles.push(p);
                }
                let (g, w) = compile_pieces(&j.geometry, dir).map_err(|(i, e)| {
                    LoadError::new(file, format!("{jp}.geometry[{i}]"), e.to_string())
                })?;
                warnings.extend(w.into_iter().map(|w| format!("{file}: {jp}.geometry{w}")));
                links.push(g);
                rows.push(DhRow {
                    a: j.a,
                    alpha: j.alpha,
                    d: j.d,
                    theta: j.theta,
                    kind: j.kind,
                    limits: j.limits,
                });
            }
            if let Some(k) = f.palm_exclude {
                if k > rows.len() {
                    return Err(LoadError::new(
                        file,
                        format!("{fp}.palm_exclude"),
                        format!("{k} rows excluded but the finger has {}", rows.len()),
                    ));
                }
            }
            let mut chain = Chain::from_dh(f.base.matrix(), &rows);
            for (ji, j) in f.joints.iter().enumerate() {
                if let Some(e) = j.effort {
                    if !(e.is_finite() && e > 0.0) {
                        return Err(LoadError::new(
                            file,
                            format!("{fp}.joints[{ji}].effort"),
                            "must be finite and > 0",
                        ));
                    }
                }
                chain.joints[ji].effort = j.effort;
            }
            fingers.push(Finger {
                name: f.name.clone(),
                chain,
                joint_names: (0..rows.len()).map(|i| format!("{}/{i}", f.name)).collect(),
                palm_rows: f.palm_exclude.unwrap_or_else(|| default_palm_rows(&links)),
                links,
                profiles,
            });
        }
        let search_order = if self.search_order.is_empty() {
            (0..fingers.len()).collect()
        } else {
            let mut order = Vec::new();
            for (i, n) in self.search_order.iter().enumerate() {
                let k = fingers.iter().position(|f| &f.name == n).ok_or_else(|| {
                    LoadError::new(
                        file,
                        format!("search_order[{i}]"),
                        format!("no finger named {n:?}"),
                    )
                })?;
                if order.contains(&k) {
                    return Err(LoadError::new(
                        file,
                        format!("search_order[{i}]"),
                        format!("finger {n:?} listed twice"),
                    ));
                }
                order.push(k);
            }
            order
        };
        let mut sources: Vec<std::path::PathBuf> = self
            .palm
            .iter()
            .chain(
                self.fingers
                    .iter()
                    .flat_map(|f| f.joints.iter().flat_map(|j| &j.geometry)),
            )
            .filter_map(|p| match &p.shape {
                crate::model::shape::Shape::Mesh { file, .. } => Some(dir.join(file)),
                _ => None,
            })
            .collect();
        sources.sort();
        sources.dedup();
        Ok(Hand {
            name: self.name.clone(),
            palm,
            fingers,
            search_order,
            contact_model,
            mu: self.contact.mu,
            edges: self.contact.edges,
            couplings: Vec::new(),
            apart: Vec::new(),
            warnings,
            length_unit: self.length_unit,
            sources,
        })
    }

    /// The file as RON text (what the generator commits).
    pub fn to_ron(&self) -> String {
        let cfg = ron::ser::PrettyConfig::new()
            .struct_names(false)
            .indentor("  ")
            .extensions(ron::extensions::Extensions::IMPLICIT_SOME);
        let mut s = ron::ser::to_string_pretty(self, cfg).expect("hand files serialise");
        s.push('\n');
        s
    }
}

/// The palm's world pose from `x, y, z, roll, pitch, yaw`.
pub fn palm_pose(v: [f64; 6]) -> Mat4 {
    Pose {
        xyz: [v[0], v[1], v[2]],
        rpy: [v[3], v[4], v[5]],
    }
    .matrix()
}

/// The identity pose (palm at the world origin).
pub const PALM_AT_ORIGIN: Mat4 = IDENTITY;
