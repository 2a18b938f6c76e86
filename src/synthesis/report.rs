//! The one grasp result type of grasplab's outputs ([`GraspReport`]):
//! `simrun grasp --json` writes it, `simrun experiments --json` writes one
//! per run, and a task scene's `result.json` has one per synthesized grasp
//! under `"grasp"`, with the same keys. Its `contacts` and `stage1_contacts`
//! are exactly `simrun quality` inputs, so ε can be re-derived from the file.

use super::scene::ThesisStage;
use super::{contacts_json, ContactSource, GraspResult, StageReport};
use crate::mechanics::ConeSpec;
use crate::model::hand::Hand;
use crate::model::kinematics::Mat4;
use crate::model::shape::Pose;
use serde::Serialize;
use std::collections::BTreeMap;

/// A finger's part in the grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FingerReport {
    /// Finger name.
    pub name: String,
    /// Stage in which it was searched (0: never).
    pub stage: u32,
    /// Candidates found.
    pub candidates: usize,
    /// Whether its candidate is part of the grasp.
    pub used: bool,
    /// Why it was not used, if so.
    pub note: String,
}

/// A synthesized grasp, as every output writes it. Frames: contacts in the
/// object frame with inward normals, torques about the object origin scaled
/// by `torque_scale` (length units); joint values in radians (or length units
/// for prismatic joints); `palm_in_object` the palm pose in the object frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspReport {
    /// The grasp scene's name (a task scene: the grasp's name).
    pub scene: String,
    /// The hand's name.
    pub hand: String,
    /// The object (grasp scenes: its file; task scenes: the body's name).
    pub object: String,
    /// Triangles of the object mesh.
    pub triangles: usize,
    /// Palm pose in the object frame (`xyz`, `rpy` radians).
    pub palm_in_object: Pose,
    /// Finger names in search order.
    pub search_order: Vec<String>,
    /// Whether the final grasp is force closure (computed, never assumed).
    pub force_closure: bool,
    /// Why no force-closure grasp was found, if so.
    pub failure: Option<String>,
    /// ε of the last stage run (null when no stage ran).
    pub epsilon: Option<f64>,
    /// Stage 1 and (after force closure) stage 2.
    pub stages: Vec<StageReport>,
    /// Chosen joint values per finger name (null: unused, at its profile start).
    pub joints: BTreeMap<String, Option<Vec<f64>>>,
    /// Joint values of every finger at the end (hand order).
    pub final_joints: Vec<Vec<f64>>,
    /// Per finger (hand order).
    pub fingers: Vec<FingerReport>,
    /// Final contacts as a `simrun quality` request.
    pub contacts: serde_json::Value,
    /// Which body made each final contact.
    pub contact_sources: Vec<ContactSource>,
    /// Stage-1 contacts as a `simrun quality` request.
    pub stage1_contacts: serde_json::Value,
    /// Which body made each stage-1 contact.
    pub stage1_contact_sources: Vec<ContactSource>,
    /// Torque scale used (length units).
    pub torque_scale: f64,
    /// Whether the closing motion (joints interpolated linearly from the
    /// open posture) stays clear of the object and obstacles until it arrives.
    pub closing_clear: bool,
    /// Where it first collides, if it does.
    pub closing_hit: Option<super::ClosingHit>,
    /// The thesis's values for this experiment (grasp scenes that are one).
    pub thesis: Option<(ThesisStage, ThesisStage)>,
}

/// What a report needs besides the planner's result.
#[derive(Debug, Clone, Copy)]
pub struct ReportContext<'a> {
    /// Scene (or grasp) name.
    pub scene: &'a str,
    /// The hand.
    pub hand: &'a Hand,
    /// The object's name.
    pub object: &'a str,
    /// Triangles of the object mesh.
    pub triangles: usize,
    /// Palm pose in the object frame.
    pub palm_in_object: &'a Mat4,
    /// Search order (finger indices).
    pub order: &'a [usize],
    /// Cone linearisation.
    pub spec: ConeSpec,
    /// Friction coefficient.
    pub mu: f64,
    /// Thesis values, if any.
    pub thesis: Option<(ThesisStage, ThesisStage)>,
}

impl GraspReport {
    /// The report of result `r`.
    pub fn new(cx: &ReportContext, r: &GraspResult) -> Self {
        let hand = cx.hand;
        let sources = |cs| ContactSource::of(hand, cs);
        GraspReport {
            scene: cx.scene.to_string(),
            hand: hand.name.clone(),
            object: cx.object.to_string(),
            triangles: cx.triangles,
            palm_in_object: Pose::from_matrix(cx.palm_in_object),
            search_order: cx
                .order
                .iter()
                .map(|&i| hand.fingers[i].name.clone())
                .collect(),
            force_closure: r.force_closure(),
            failure: r.failure.clone(),
            epsilon: r.epsilon(),
            stages: r.stages.clone(),
            joints: hand
                .fingers
                .iter()
                .zip(&r.fingers)
                .map(|(f, o)| (f.name.clone(), o.joints.clone()))
                .collect(),
            final_joints: r.final_joints.clone(),
            fingers: hand
                .fingers
                .iter()
                .zip(&r.fingers)
                .map(|(f, o)| FingerReport {
                    name: f.name.clone(),
                    stage: o.stage,
                    candidates: o.candidates,
                    used: o.joints.is_some(),
                    note: o.note.clone(),
                })
                .collect(),
            contacts: contacts_json(&r.contacts, cx.spec, cx.mu, r.torque_scale),
            contact_sources: sources(&r.contacts),
            stage1_contacts: contacts_json(&r.stage1_contacts, cx.spec, cx.mu, r.torque_scale),
            stage1_contact_sources: sources(&r.stage1_contacts),
            torque_scale: r.torque_scale,
            closing_clear: r.closing_hit.is_none(),
            closing_hit: r.closing_hit.clone(),
            thesis: cx.thesis,
        }
    }
}
