//! The grasp's contacts handed to the mechanics directly: the same contacts,
//! wrench space and ε that `simrun quality` computes from the written
//! contacts JSON (no JSON round trip inside the planner).

use super::{GraspContact, PlanError};
use crate::mechanics::json::request_json;
use crate::mechanics::{
    evaluate, ConeSpec, Contact, ContactFrame, QualityOptions, TorqueScale, WrenchSpace,
};

/// The grasp's contacts as mechanics contacts, exactly as the `simrun quality`
/// schema carries them: μ per contact, γ 0, and each contact's tangent `t`
/// written out (the first tangent of [`ContactFrame::new`] without a hint), so
/// that `simrun quality` on [`contacts_json`] reproduces every number.
pub fn mechanics_contacts(cs: &[GraspContact], mu: f64) -> Vec<Contact> {
    cs.iter()
        .map(|c| Contact {
            p: c.p,
            n: c.n,
            t: Some(
                ContactFrame::new(c.n, None)
                    .map(|f| f.t1)
                    .unwrap_or([0.0; 3]),
            ),
            mu,
            gamma: 0.0,
        })
        .collect()
}

/// Contacts in the `simrun quality` request schema (each contact's `t`
/// written out, the torque scale `s` as a number, centre the object origin).
pub fn contacts_json(cs: &[GraspContact], spec: ConeSpec, mu: f64, s: f64) -> serde_json::Value {
    let mut contacts = mechanics_contacts(cs, mu);
    // request_json writes each frame's t1; built from no hint it is the t
    // mechanics_contacts carries (one orthogonalisation, not two).
    for c in &mut contacts {
        c.t = None;
    }
    request_json(&contacts, spec, s, [0.0; 3])
}

/// The wrench space of the grasp's contacts: torques about the object origin,
/// scaled by `s` (the same space `simrun quality` builds from [`contacts_json`]).
pub fn wrench_space(
    cs: &[GraspContact],
    spec: ConeSpec,
    mu: f64,
    s: f64,
) -> Result<WrenchSpace, PlanError> {
    WrenchSpace::new(
        &mechanics_contacts(cs, mu),
        spec,
        [0.0; 3],
        TorqueScale::Value(s),
        None,
    )
    .map_err(|(index, source)| PlanError::Contact { index, source })
}

/// ε, FC and (optionally) the volume of the grasp, computed by the mechanics
/// directly on [`wrench_space`] (what `simrun quality` computes on [`contacts_json`]).
pub fn quality_of(
    cs: &[GraspContact],
    spec: ConeSpec,
    mu: f64,
    s: f64,
    volume: bool,
) -> Result<(bool, f64, Option<f64>), PlanError> {
    let ws = wrench_space(cs, spec, mu, s)?;
    let q = evaluate(
        &ws,
        QualityOptions {
            volume,
            ..Default::default()
        },
    )
    .map_err(|source| PlanError::Hull {
        of: "the wrench space",
        source,
    })?;
    Ok((q.force_closure, q.epsilon, q.volume))
}
