//! Grasp scenes (`scenes/experiments/*.ron`): which hand, which object where,
//! the palm pose, search order, joint profiles, contact model and torque scale
//! of one synthesis run. Paths are relative to the scene file.

use super::{plan, GraspResult, PlanError, PlanInput};
use crate::collision::search::SearchOptions;
use crate::error::{FieldError, LoadError};
use crate::mechanics::{ConeSpec, ContactModel, TorqueScale};
use crate::model::hand::{Hand, JointProfile, MAX_PROFILE_STEPS};
use crate::model::shape::Pose;
use crate::model::TriMesh;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn one() -> f64 {
    1.0
}

/// The object of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// STL or OBJ file, relative to the scene.
    pub file: String,
    /// Uniform scale on load.
    #[serde(default = "one")]
    pub scale: f64,
    /// Pose of the object frame in the world.
    #[serde(default)]
    pub pose: Pose,
}

/// Contact model of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// `"FPC"`, `"PF"`, `"SFCL"` or `"SFCE"`.
    pub model: String,
    /// Friction coefficient.
    pub mu: f64,
    /// Cone edges.
    pub edges: usize,
}

/// How torques are scaled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum TorqueScaleSpec {
    /// The object's largest vertex distance from its frame origin (GraspIt!'s choice).
    #[default]
    MaxRadius,
    /// No scaling (s = 1).
    None,
    /// A given length.
    Value(f64),
}

/// A thesis reference value (for the experiments table).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThesisStage {
    /// Reported grasp quality.
    pub quality: f64,
    /// Reported time, seconds.
    pub time_s: f64,
    /// Reported fingers searched.
    pub fingers: usize,
}

/// A grasp scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspScene {
    /// Display name.
    pub name: String,
    /// Hand file (`.ron` or `.urdf`), relative to the scene.
    pub hand: String,
    /// The object.
    pub object: ObjectSpec,
    /// Palm pose in the world.
    #[serde(default)]
    pub palm: Pose,
    /// Finger names in search order (default: the hand's).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub search_order: Vec<String>,
    /// Profile overrides per finger name (one per actuated joint).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub profiles: BTreeMap<String, Vec<JointProfile>>,
    /// Contact model (default: the hand's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactSpec>,
    /// Torque scaling (default `MaxRadius`).
    #[serde(default)]
    pub torque_scale: TorqueScaleSpec,
    /// Height of a floor (world z) that no link may reach below (an obstacle,
    /// not a contact source); none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<f64>,
    /// The thesis's values for this experiment, if it is one: stage 1 and 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thesis: Option<(ThesisStage, ThesisStage)>,
}

/// A loaded scene: parsed file plus the hand and object it names.
pub struct LoadedScene {
    /// The file.
    pub scene: GraspScene,
    /// Scene path.
    pub path: PathBuf,
    /// The hand.
    pub hand: Hand,
    /// The object mesh.
    pub object: TriMesh,
    /// Search order (indices).
    pub order: Vec<usize>,
    /// Profiles per finger.
    pub profiles: Vec<Vec<JointProfile>>,
    /// Cone spec and μ.
    pub spec: ConeSpec,
    /// μ.
    pub mu: f64,
}

fn err(file: &str, place: &str, msg: impl std::fmt::Display) -> LoadError {
    LoadError::new(file, place, msg)
}

/// Finger indices of `names` (the hand's default order when empty); an error
/// gives the place (`search_order[i]`) and what is wrong.
pub fn search_order(hand: &Hand, names: &[String]) -> Result<Vec<usize>, FieldError> {
    if names.is_empty() {
        return Ok(hand.search_order.clone());
    }
    let mut o = Vec::new();
    for (i, n) in names.iter().enumerate() {
        let place = format!("search_order[{i}]");
        let f = hand
            .finger(n)
            .ok_or_else(|| FieldError::new(&place, format!("no finger named {n:?}")))?;
        if o.contains(&f) {
            return Err(FieldError::new(place, format!("{n:?} listed twice")));
        }
        o.push(f);
    }
    Ok(o)
}

/// The cone linearisation and μ of `contact` (the hand's defaults when none);
/// an error gives the place and what is wrong.
pub fn cone_spec(
    hand: &Hand,
    contact: Option<&ContactSpec>,
) -> Result<(ConeSpec, f64), FieldError> {
    let (model, mu, edges) = match contact {
        Some(c) => (
            ContactModel::parse(&c.model).ok_or_else(|| {
                FieldError::new(
                    "contact.model",
                    format!("unknown contact model {:?}", c.model),
                )
            })?,
            c.mu,
            c.edges,
        ),
        None => (hand.contact_model, hand.mu, hand.edges),
    };
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(FieldError::new("contact.mu", "must be finite and ≥ 0"));
    }
    if model != ContactModel::Fpc && !(3..=1000).contains(&edges) {
        return Err(FieldError::new("contact.edges", "must be in 3..=1000"));
    }
    Ok((ConeSpec { model, edges, q: 2 }, mu))
}

impl LoadedScene {
    /// Loads a scene file and everything it names; errors name the file and place.
    pub fn load(path: &Path) -> Result<Self, LoadError> {
        let file = path.display().to_string();
        let scene: GraspScene = crate::error::read_ron(path)?;
        if let Some(place) = crate::finite::first_non_finite(&scene) {
            return Err(err(&file, &place, "value is not finite (NaN or infinite)"));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let hand = Hand::load(&dir.join(&scene.hand), None).map_err(|e| err(&file, "hand", e))?;
        if !(scene.object.scale.is_finite() && scene.object.scale > 0.0) {
            return Err(err(&file, "object.scale", "must be finite and positive"));
        }
        let object = TriMesh::load(&dir.join(&scene.object.file), scene.object.scale)
            .map_err(|e| err(&file, "object", e))?;
        if !object.is_closed() {
            return Err(err(
                &file,
                "object",
                format!(
                    "{} is not closed: inside tests would be unreliable",
                    scene.object.file
                ),
            ));
        }
        let order = search_order(&hand, &scene.search_order).map_err(|e| e.in_file(&file))?;
        let profiles = resolve_profiles(&hand, &scene.profiles).map_err(|e| e.in_file(&file))?;
        let (spec, mu) = cone_spec(&hand, scene.contact.as_ref()).map_err(|e| e.in_file(&file))?;
        if let TorqueScaleSpec::Value(v) = scene.torque_scale {
            if !(v.is_finite() && v > 0.0) {
                return Err(err(&file, "torque_scale", "must be finite and positive"));
            }
        }
        Ok(LoadedScene {
            spec,
            mu,
            scene,
            path: path.to_path_buf(),
            hand,
            object,
            order,
            profiles,
        })
    }

    /// Runs the synthesis on this scene.
    pub fn run(&self, volume: bool) -> Result<GraspResult, PlanError> {
        let input = PlanInput {
            hand: &self.hand,
            object: &self.object,
            object_pose: self.scene.object.pose.matrix(),
            palm: self.scene.palm.matrix(),
            order: self.order.clone(),
            profiles: self.profiles.clone(),
            spec: self.spec,
            mu: self.mu,
            torque_scale: match self.scene.torque_scale {
                TorqueScaleSpec::MaxRadius => TorqueScale::MaxRadius,
                TorqueScaleSpec::None => TorqueScale::None,
                TorqueScaleSpec::Value(v) => TorqueScale::Value(v),
            },
            search: SearchOptions::default(),
            volume,
            obstacles: self.scene.floor.map(floor_obstacle).into_iter().collect(),
            clear_closing: false,
        };
        plan(&input)
    }

    /// The result as `simrun grasp --json` writes it (the one grasp report).
    pub fn report(&self, r: &GraspResult) -> super::report::GraspReport {
        let palm_in_object = crate::model::kinematics::mul(
            &crate::model::kinematics::inverse(&self.scene.object.pose.matrix()),
            &self.scene.palm.matrix(),
        );
        super::report::GraspReport::new(
            &super::report::ReportContext {
                scene: &self.scene.name,
                hand: &self.hand,
                object: &self.scene.object.file,
                triangles: self.object.triangles.len(),
                palm_in_object: &palm_in_object,
                order: &self.order,
                spec: self.spec,
                mu: self.mu,
                thesis: self.scene.thesis,
            },
            r,
        )
    }
}

/// The hand's joint profiles with the per-finger `overrides` applied (one
/// per actuated joint, inside the limits, 1..=10000 steps); their starts are
/// the search's pre-shape (open posture). Errors name the place.
pub fn resolve_profiles(
    hand: &Hand,
    overrides: &BTreeMap<String, Vec<JointProfile>>,
) -> Result<Vec<Vec<JointProfile>>, FieldError> {
    let mut profiles: Vec<Vec<JointProfile>> =
        hand.fingers.iter().map(|f| f.profiles.clone()).collect();
    for (name, ps) in overrides {
        let f = hand
            .finger(name)
            .ok_or_else(|| FieldError::new(format!("profiles[{name:?}]"), "no such finger"))?;
        let fin = &hand.fingers[f];
        if ps.len() != fin.dof() {
            return Err(FieldError::new(
                format!("profiles[{name:?}]"),
                format!("{} profiles for {} actuated joints", ps.len(), fin.dof()),
            ));
        }
        for (k, (p, l)) in ps.iter().zip(fin.limits()).enumerate() {
            let inside = |v: f64| v.is_finite() && v >= l.0 - 1e-12 && v <= l.1 + 1e-12;
            if !inside(p.start) || !inside(p.end) || p.steps == 0 || p.steps > MAX_PROFILE_STEPS {
                return Err(FieldError::new(
                    format!("profiles[{name:?}][{k}]"),
                    format!(
                        "({}, {}, {} steps) must lie in the limits ({}, {}) with 1..=10000 steps",
                        p.start, p.end, p.steps, l.0, l.1
                    ),
                ));
            }
        }
        profiles[f] = ps.clone();
    }
    Ok(profiles)
}

/// A floor slab whose top face is the plane z = `z` (world): 2,000 × 2,000 × 10.
pub fn floor_obstacle(
    z: f64,
) -> (
    crate::model::kinematics::Mat4,
    crate::model::shape::LinkGeometry,
) {
    use crate::model::shape::{ConvexPiece, ConvexShape, LinkGeometry};
    let g = LinkGeometry {
        collision: vec![ConvexPiece {
            pose: crate::model::kinematics::translation(0.0, 0.0, -5.0),
            shape: ConvexShape::Cuboid {
                half: [1000.0, 1000.0, 5.0],
            },
        }],
        mesh: TriMesh::default(),
    };
    (crate::model::kinematics::translation(0.0, 0.0, z), g)
}
