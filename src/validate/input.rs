//! Validation input: grasps read from `simrun plan`'s JSON or JSON Lines
//! (serde views of [`Grasp`]), joint values by finger name turned into the
//! hand's joint vectors, and the reasons a grasp is refused ([`Refusal`]).

use crate::error::LoadError;
use crate::model::hand::Hand;
use crate::synthesis::Grasp;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Why a grasp could not be validated (it becomes the outcome's `error`;
/// the other grasps go on).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refusal {
    /// A finger name the hand does not have.
    #[error("{what}: no finger named {name:?}")]
    UnknownFinger {
        /// `"joints"` or `"pregrasp"`.
        what: &'static str,
        /// The name given.
        name: String,
    },
    /// A joint list whose length is not the finger's actuated joint count.
    #[error("{what}[{name:?}]: {given} values for {dof} actuated joints")]
    JointCount {
        /// `"joints"` or `"pregrasp"`.
        what: &'static str,
        /// Finger.
        name: String,
        /// Values given.
        given: usize,
        /// Actuated joints.
        dof: usize,
    },
    /// A joint value outside its limits (or not finite).
    #[error("{what}[{name:?}][{joint}] = {value} is outside the limits ({lo}, {hi})")]
    OutsideLimits {
        /// `"joints"` or `"pregrasp"`.
        what: &'static str,
        /// Finger.
        name: String,
        /// Actuated joint index.
        joint: usize,
        /// The value.
        value: f64,
        /// Lower limit.
        lo: f64,
        /// Upper limit.
        hi: f64,
    },
    /// A palm pose with a NaN or infinite entry.
    #[error("palm_in_object is not finite")]
    PalmNotFinite,
    /// The hand could not be built in the physics world.
    #[error("hand: {0}")]
    Hand(crate::physics::PhysicsError),
    /// The object could not be built in the physics world.
    #[error("object: {0}")]
    Object(crate::physics::PhysicsError),
    /// The hand starts too deep inside the object.
    #[error("the hand starts {depth:.4} m inside the object (limit {limit} m)")]
    DeepStart {
        /// Deepest penetration, m.
        depth: f64,
        /// The protocol's limit, m.
        limit: f64,
    },
}

/// Joint vectors (hand order) from values by finger name, the fingers not
/// named at their open posture; unknown fingers, wrong counts and values
/// outside the limits are refused (`what` names the field).
pub fn joint_vectors(
    hand: &Hand,
    named: &BTreeMap<String, Vec<f64>>,
    what: &'static str,
) -> Result<Vec<Vec<f64>>, Refusal> {
    let mut q = hand.profile_starts();
    for (name, v) in named {
        let f = hand.finger(name).ok_or_else(|| Refusal::UnknownFinger {
            what,
            name: name.clone(),
        })?;
        let fin = &hand.fingers[f];
        if v.len() != fin.dof() {
            return Err(Refusal::JointCount {
                what,
                name: name.clone(),
                given: v.len(),
                dof: fin.dof(),
            });
        }
        for (k, (x, l)) in v.iter().zip(fin.limits()).enumerate() {
            // A joint copied from another finger's (a cross-finger coupling)
            // takes its leader's value whatever is given, unclamped, as the
            // physics applies it: only its finiteness is checked.
            let coupled = hand.couplings.iter().any(|c| c.finger == f && c.joint == k);
            let inside = *x >= l.0 - 1e-9 && *x <= l.1 + 1e-9;
            if !(x.is_finite() && (inside || coupled)) {
                return Err(Refusal::OutsideLimits {
                    what,
                    name: name.clone(),
                    joint: k,
                    value: *x,
                    lo: l.0,
                    hi: l.1,
                });
            }
        }
        q[f] = v.clone();
    }
    Ok(q)
}

/// Grasps from `simrun plan`'s JSON (`{"grasps":[..]}`) or JSON Lines (one
/// grasp per line, at least `palm_in_object` and `joints`); errors name the
/// file and the grasp or line.
pub fn read_grasps(path: &Path) -> Result<Vec<Grasp>, LoadError> {
    let file = path.display().to_string();
    let text = crate::error::read_text(path)?;
    parse_grasps(&file, &text)
}

/// [`read_grasps`] on text already read (`file` names it in errors).
pub fn parse_grasps(file: &str, text: &str) -> Result<Vec<Grasp>, LoadError> {
    if text.trim().is_empty() {
        return Err(LoadError::new(file, "", "no grasps (the file is empty)"));
    }
    if text.trim_start().starts_with('{') {
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(text) {
            if let Some(gs) = v.get("grasps").and_then(|g| g.as_array()) {
                let mut out = Vec::new();
                for (i, g) in gs.iter().enumerate() {
                    out.push(
                        Grasp::deserialize(g)
                            .map_err(|e| LoadError::new(file, format!("grasps[{i}]"), e))?,
                    );
                }
                if out.is_empty() {
                    return Err(LoadError::new(file, "grasps", "no grasps"));
                }
                return Ok(out);
            }
        }
    }
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        out.push(
            serde_json::from_str(line)
                .map_err(|e| LoadError::new(file, format!("line {}", i + 1), e))?,
        );
    }
    Ok(out)
}
