//! The one grasp type of grasplab ([`Grasp`]): the planner returns it, a plan
//! report serializes it (`simrun plan --json`), validation reads it (its JSON
//! and JSON Lines input is a serde view of it: a line from another tool needs
//! only `palm_in_object` and `joints`), batch records and the scenes' stored
//! grasps embed it, and the Python module wraps it.
//!
//! Frames and units: the palm pose is in the object frame (length units of
//! the object as loaded); joint values in radians (length units for
//! prismatic joints); contacts in the object frame with inward normals.

use super::planner::ApproachReport;
use super::{contacts_json, GraspContact, GraspResult, Source};
use crate::mechanics::ConeSpec;
use crate::model::hand::Hand;
use crate::model::kinematics::Mat4;
use crate::model::shape::Pose;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Which body made a contact: `{"body":"palm"}` or `{"body":FINGER,"link":L}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactSource {
    /// `"palm"` or the finger's name.
    pub body: String,
    /// Link index in the finger's chain (absent for the palm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link: Option<usize>,
}

impl ContactSource {
    /// The sources of `contacts` (finger names from `hand`).
    pub fn of(hand: &Hand, contacts: &[GraspContact]) -> Vec<ContactSource> {
        contacts
            .iter()
            .map(|c| match c.source {
                Source::Palm => ContactSource {
                    body: "palm".into(),
                    link: None,
                },
                Source::Finger(f, l) => ContactSource {
                    body: hand.fingers[f].name.clone(),
                    link: Some(l),
                },
            })
            .collect()
    }
}

/// The palm pose of a grasp in the object frame: the exact 4×4 the program
/// works with (`*palm` or [`PalmPose::matrix`]), written as `{xyz, rpy}`
/// ([`Pose`], radians). A pose read from a file remembers the numbers it was
/// read as and writes those back while the matrix is unchanged, so a grasp
/// read and written again (a batch merge) keeps its digits: roll-pitch-yaw →
/// matrix → roll-pitch-yaw is not exact in the last bit.
#[derive(Debug, Clone, Copy)]
pub struct PalmPose {
    m: Mat4,
    read_as: Option<Pose>,
}

impl PalmPose {
    /// The pose `m` (a rigid transform).
    pub fn new(m: Mat4) -> Self {
        PalmPose { m, read_as: None }
    }

    /// The pose `m` as it is written: the matrix rebuilt from `m`'s
    /// `{xyz, rpy}`, so that a reader of the file gets this very matrix
    /// (roll-pitch-yaw → matrix is not exact in the last bit, and physics
    /// can turn a last-bit difference into another verdict).
    pub fn as_written(m: Mat4) -> Self {
        let p = Pose::from_matrix(&m);
        PalmPose {
            m: p.matrix(),
            read_as: Some(p),
        }
    }

    /// The 4×4 matrix.
    pub fn matrix(&self) -> Mat4 {
        self.m
    }

    /// As `{xyz, rpy}`: the numbers it was read as, else from the matrix.
    pub fn pose(&self) -> Pose {
        match self.read_as {
            Some(p) => p,
            None => Pose::from_matrix(&self.m),
        }
    }
}

impl std::ops::Deref for PalmPose {
    type Target = Mat4;
    fn deref(&self) -> &Mat4 {
        &self.m
    }
}

impl PartialEq for PalmPose {
    /// Two palm poses are equal when their matrices are.
    fn eq(&self, other: &Self) -> bool {
        self.m == other.m
    }
}

impl Serialize for PalmPose {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.pose().serialize(s)
    }
}

impl<'de> Deserialize<'de> for PalmPose {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let p = Pose::deserialize(d)?;
        Ok(PalmPose {
            m: p.matrix(),
            read_as: Some(p),
        })
    }
}

/// One grasp: where the palm is and how the fingers stand, with what is known
/// of it (force closure, ε, contacts) and where it came from (rank,
/// approach). Fields after `joints` are optional in input; a planned grasp
/// has them all (`pregrasp` aside).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grasp {
    /// Rank among the grasps a planner run returned (1 = best ε).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank: Option<usize>,
    /// Palm pose in the object frame (written as `palm_in_object`: `xyz`,
    /// `rpy` radians).
    #[serde(rename = "palm_in_object")]
    pub palm: PalmPose,
    /// Joint values per finger name (a planned grasp names every finger:
    /// unused ones at their open posture; input may leave fingers out, they
    /// stay at their open posture).
    pub joints: BTreeMap<String, Vec<f64>>,
    /// Pre-grasp joint values per finger (default: the open posture).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pregrasp: Option<BTreeMap<String, Vec<f64>>>,
    /// Force closure of the contacts (re-evaluated, never assumed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_closure: Option<bool>,
    /// Largest-ball ε of the contacts (torque scale `contacts.torque_scale`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f64>,
    /// The contacts as a `simrun quality` request.
    #[serde(default, skip_serializing_if = "serde_json::Value::is_null")]
    pub contacts: serde_json::Value,
    /// Which body made each contact.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contact_sources: Vec<ContactSource>,
    /// Fingers whose candidates are in the grasp.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fingers_used: Vec<String>,
    /// Whether the closing path is clear.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closing_clear: Option<bool>,
    /// Planning time of the attempt that found it, seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
    /// The approach that produced it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub approach: Option<ApproachReport>,
    /// Robustness score from physics in the loop: 1 − the worst push's
    /// motion as a fraction of its limit (`validate::select`); absent when
    /// the grasp was not validated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robustness: Option<f64>,
    /// The two-stage result it came from (contacts, stages, joints in hand
    /// order); not written.
    #[serde(skip)]
    pub result: Option<Box<GraspResult>>,
}

impl Grasp {
    /// A bare grasp: a palm pose and joint values, nothing else known.
    pub fn new(palm: Mat4, joints: BTreeMap<String, Vec<f64>>) -> Self {
        Grasp {
            rank: None,
            palm: PalmPose::new(palm),
            joints,
            pregrasp: None,
            force_closure: None,
            epsilon: None,
            contacts: serde_json::Value::Null,
            contact_sources: Vec::new(),
            fingers_used: Vec::new(),
            closing_clear: None,
            time_s: None,
            approach: None,
            robustness: None,
            result: None,
        }
    }

    /// The grasp a two-stage result `r` describes with the palm at `palm`
    /// (object frame): joints of every finger by name, force closure and ε
    /// of the last stage, the final contacts (cone `spec`, friction `mu`),
    /// their sources, the fingers used and whether the closing path is clear.
    pub fn from_result(hand: &Hand, palm: Mat4, r: GraspResult, spec: ConeSpec, mu: f64) -> Self {
        let joints = hand
            .fingers
            .iter()
            .zip(&r.final_joints)
            .map(|(f, q)| (f.name.clone(), q.clone()))
            .collect();
        Grasp {
            force_closure: Some(r.force_closure()),
            epsilon: r.epsilon(),
            contacts: contacts_json(&r.contacts, spec, mu, r.torque_scale),
            contact_sources: ContactSource::of(hand, &r.contacts),
            fingers_used: r
                .fingers
                .iter()
                .zip(&hand.fingers)
                .filter(|(o, _)| o.joints.is_some())
                .map(|(_, f)| f.name.clone())
                .collect(),
            closing_clear: Some(r.closing_hit.is_none()),
            result: Some(Box::new(r)),
            ..Grasp::new(palm, joints)
        }
    }
}
