//! The batch manifest (RON): objects × hands × seeds and what to do per item.

use crate::synthesis::planner::PlanSettings;
use crate::synthesis::scene::ContactSpec;
use crate::validate::{DriveChoice, Protocol};
use serde::{Deserialize, Serialize};

fn one() -> f64 {
    1.0
}

fn seeds() -> Vec<u64> {
    vec![0]
}

/// A batch manifest (RON; paths relative to the manifest's folder).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// A name (job names, the report's title).
    #[serde(default)]
    pub name: String,
    /// Objects: files or glob patterns (`objects/*.stl`), each with a scale.
    pub objects: Vec<ObjectEntry>,
    /// Hands.
    pub hands: Vec<HandEntry>,
    /// Planner settings per item (`seed` is replaced by the item's seed).
    #[serde(default)]
    pub plan: PlanSettings,
    /// Validate the planned grasps in physics (default: plan only).
    #[serde(default)]
    pub validate: Option<ValidateSpec>,
    /// Seeds: one item per object × hand × seed.
    #[serde(default = "seeds")]
    pub seeds: Vec<u64>,
    /// Run a task scene per item: a template whose object body and hand
    /// each item fills in (see [`SceneTemplate`]); its automatic
    /// `Synthesize` is then the item's planning (with `plan`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<SceneTemplate>,
}

/// A task-scene template of a batch ([`crate::scene::template`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneTemplate {
    /// The task scene file (relative to the manifest), in the hands' units.
    pub file: String,
    /// The dynamic body each item's object replaces (a `Synthesize` task
    /// must plan on it).
    pub body: String,
    /// Set each object down with its lowest point at this world height, its
    /// bounding box centred on the body's x, y (default: the mesh's own
    /// origin at the body's pose).
    #[serde(default)]
    pub rest_z: Option<f64>,
    /// Write each item's frames into `DIR/scenes/<id>/frames/` (default: none).
    #[serde(default)]
    pub frames: bool,
}

/// One object entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectEntry {
    /// STL/OBJ file or glob pattern (matches sorted; none is an error).
    pub path: String,
    /// Uniform scale applied on load (file units → object units).
    #[serde(default = "one")]
    pub scale: f64,
}

/// One hand entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandEntry {
    /// Hand file: `.ron`, `.urdf` or MJCF `.xml`.
    pub path: String,
    /// Folder URDF `package://` paths resolve against.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub package_root: Option<String>,
    /// The hand's length units per metre (100: the thesis hands' cm; 1: m);
    /// left out: the hand file's own ([`crate::model::Hand::length_unit`]).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "crate::util::plain_some"
    )]
    pub length_unit: Option<f64>,
    /// URDF/MJCF: the hand's root body or link ([`crate::model::LoadOptions`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root: Option<String>,
    /// URDF/MJCF: the palm body or link ([`crate::model::LoadOptions`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub palm: Option<String>,
    /// MJCF: the angle unit of a file whose `<compiler>` sets none
    /// ([`crate::model::LoadOptions::mjcf_angle`]; `radian` for robosuite's
    /// gripper fragments).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mjcf_angle: Option<crate::model::AngleUnit>,
    /// Extra object scale for this hand (0.01: the cm objects for a metre hand).
    #[serde(default = "one")]
    pub object_scale: f64,
    /// Contact model (default: the hand's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactSpec>,
}

/// What validation does per item.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidateSpec {
    /// The protocol (`length_unit` is taken from the hand entry).
    #[serde(default)]
    pub protocol: Protocol,
    /// The drive: `auto` (default: the hand's own,
    /// [`crate::validate::Drive::of_hand`]), `kinematic` or `actuated`.
    #[serde(default)]
    pub drive: DriveChoice,
}
