//! The contacts JSON of `simrun quality` (input) and its result (output).
//!
//! Input: `{"contacts":[{"p":[x,y,z],"n":[nx,ny,nz],"t":[..]?,"mu":..?,"gamma":..?}],
//! "mu":0.5, "cone_edges":8, "model":"PF"|"FPC"|"SFCL"|"SFCE", "gamma":0.0, "Q":2,
//! "torque_scale":null|number|"max_radius", "center":[0,0,0]}` with those defaults.
//! `"max_radius"` means the largest `|p − center|` over the contacts.

use super::contact::{ConeSpec, Contact, ContactFrame, ContactModel};
use super::quality::Quality;
use super::wrench::TorqueScale;
use serde_json::{json, Map, Value};

/// Largest accepted `cone_edges` (K for SFCe).
pub const MAX_CONE_EDGES: usize = 1000;
/// Largest accepted `Q`.
pub const MAX_Q: usize = 100;
/// Largest accepted total wrench count.
pub const MAX_WRENCHES: usize = 100_000;

/// A parsed and validated `simrun quality` request.
#[derive(Debug, Clone, PartialEq)]
pub struct QualityRequest {
    /// Contacts in object coordinates.
    pub contacts: Vec<Contact>,
    /// Cone linearisation.
    pub spec: ConeSpec,
    /// Torque scale setting.
    pub torque_scale: TorqueScale,
    /// Torque reference point.
    pub center: [f64; 3],
    /// Whether to compute the volume of `W` (`"volume": false` skips the full hull).
    pub volume: bool,
    /// Keys that were not understood (reported as warnings).
    pub unknown_keys: Vec<String>,
}

/// A bad request: `where_` names the place (`line 3, column 7` or `contacts[2].n`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{where_}: {message}")]
pub struct InputError {
    /// Place in the input.
    pub where_: String,
    /// What is wrong.
    pub message: String,
}

/// Why a parsed request could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// A contact whose frame cannot be built (e.g. a zero normal).
    #[error("contacts[{index}]: {source}")]
    Contact {
        /// Index of the contact.
        index: usize,
        /// Why.
        source: super::FrameError,
    },
    /// A hull computation failed.
    #[error(transparent)]
    Hull(#[from] crate::convex::hull::HullError),
}

fn err(where_: impl Into<String>, message: impl Into<String>) -> InputError {
    InputError {
        where_: where_.into(),
        message: message.into(),
    }
}

fn number(v: &Value, at: &str) -> Result<f64, InputError> {
    let x = v
        .as_f64()
        .ok_or_else(|| err(at, format!("expected a number, found {}", kind(v))))?;
    if !x.is_finite() {
        return Err(err(at, "number is not finite"));
    }
    Ok(x)
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn vec3(v: &Value, at: &str) -> Result<[f64; 3], InputError> {
    let a = v.as_array().ok_or_else(|| {
        err(
            at,
            format!("expected an array of 3 numbers, found {}", kind(v)),
        )
    })?;
    if a.len() != 3 {
        return Err(err(at, format!("expected 3 numbers, found {}", a.len())));
    }
    let mut out = [0.0; 3];
    for (i, x) in a.iter().enumerate() {
        out[i] = number(x, &format!("{at}[{i}]"))?;
    }
    Ok(out)
}

fn count(v: &Value, at: &str, min: usize, max: usize) -> Result<usize, InputError> {
    let x = number(v, at)?;
    if x.fract() != 0.0 {
        return Err(err(at, format!("expected an integer, found {x}")));
    }
    if x < min as f64 {
        return Err(err(at, format!("must be at least {min}, found {x}")));
    }
    if x > max as f64 {
        return Err(err(at, format!("must be at most {max}, found {x}")));
    }
    Ok(x as usize)
}

fn coefficient(v: &Value, at: &str) -> Result<f64, InputError> {
    let x = number(v, at)?;
    if x < 0.0 {
        return Err(err(at, format!("must be ≥ 0, found {x}")));
    }
    Ok(x)
}

/// Parses and validates a request. Syntax errors carry line and column.
pub fn parse_quality_request(text: &str) -> Result<QualityRequest, InputError> {
    let root: Value = serde_json::from_str(text).map_err(|e| {
        err(
            format!("line {}, column {}", e.line(), e.column()),
            e.to_string(),
        )
    })?;
    let obj: &Map<String, Value> = root.as_object().ok_or_else(|| {
        err(
            "top level",
            format!("expected an object, found {}", kind(&root)),
        )
    })?;
    const KEYS: [&str; 9] = [
        "contacts",
        "mu",
        "cone_edges",
        "model",
        "gamma",
        "Q",
        "torque_scale",
        "center",
        "volume",
    ];
    let unknown_keys = obj
        .keys()
        .filter(|k| !KEYS.contains(&k.as_str()))
        .cloned()
        .collect();
    let mu = obj
        .get("mu")
        .map(|v| coefficient(v, "mu"))
        .transpose()?
        .unwrap_or(0.5);
    let gamma = obj
        .get("gamma")
        .map(|v| coefficient(v, "gamma"))
        .transpose()?
        .unwrap_or(0.0);
    let edges = obj
        .get("cone_edges")
        .map(|v| count(v, "cone_edges", 3, MAX_CONE_EDGES))
        .transpose()?
        .unwrap_or(8);
    let q = obj
        .get("Q")
        .map(|v| count(v, "Q", 1, MAX_Q))
        .transpose()?
        .unwrap_or(2);
    let model = match obj.get("model") {
        None => ContactModel::Pf,
        Some(Value::String(s)) => ContactModel::parse(s).ok_or_else(|| {
            err(
                "model",
                format!("unknown contact model {s:?} (expected FPC, PF, SFCL or SFCE)"),
            )
        })?,
        Some(v) => {
            return Err(err(
                "model",
                format!("expected a string, found {}", kind(v)),
            ))
        }
    };
    let torque_scale = match obj.get("torque_scale") {
        None | Some(Value::Null) => TorqueScale::None,
        Some(Value::String(s)) if s == "max_radius" => TorqueScale::MaxRadius,
        Some(Value::String(s)) => {
            return Err(err(
                "torque_scale",
                format!("unknown value {s:?} (expected null, a positive number or \"max_radius\")"),
            ))
        }
        Some(v @ Value::Number(_)) => {
            let s = number(v, "torque_scale")?;
            if s <= 0.0 {
                return Err(err("torque_scale", format!("must be > 0, found {s}")));
            }
            TorqueScale::Value(s)
        }
        Some(v) => {
            return Err(err(
                "torque_scale",
                format!(
                    "expected null, a number or \"max_radius\", found {}",
                    kind(v)
                ),
            ))
        }
    };
    let center = obj
        .get("center")
        .map(|v| vec3(v, "center"))
        .transpose()?
        .unwrap_or([0.0; 3]);
    let spec = ConeSpec { model, edges, q };
    let list = obj
        .get("contacts")
        .ok_or_else(|| err("top level", "missing field \"contacts\""))?;
    let list = list.as_array().ok_or_else(|| {
        err(
            "contacts",
            format!("expected an array, found {}", kind(list)),
        )
    })?;
    let per = spec.edge_count();
    if list.len().saturating_mul(per) > MAX_WRENCHES {
        return Err(err(
            "contacts",
            format!(
                "{} contacts × {per} edges = {} wrenches exceeds the limit of {MAX_WRENCHES}",
                list.len(),
                list.len() * per
            ),
        ));
    }
    let mut contacts = Vec::with_capacity(list.len());
    for (i, c) in list.iter().enumerate() {
        let at = format!("contacts[{i}]");
        let co = c
            .as_object()
            .ok_or_else(|| err(&at, format!("expected an object, found {}", kind(c))))?;
        for k in co.keys() {
            if !["p", "n", "t", "mu", "gamma"].contains(&k.as_str()) {
                return Err(err(
                    format!("{at}.{k}"),
                    "unknown field (expected p, n, t, mu, gamma)",
                ));
            }
        }
        let p = vec3(
            co.get("p").ok_or_else(|| err(&at, "missing field \"p\""))?,
            &format!("{at}.p"),
        )?;
        let n = vec3(
            co.get("n").ok_or_else(|| err(&at, "missing field \"n\""))?,
            &format!("{at}.n"),
        )?;
        let t = match co.get("t") {
            None | Some(Value::Null) => None,
            Some(v) => Some(vec3(v, &format!("{at}.t"))?),
        };
        let cmu = co
            .get("mu")
            .map(|v| coefficient(v, &format!("{at}.mu")))
            .transpose()?
            .unwrap_or(mu);
        let cg = co
            .get("gamma")
            .map(|v| coefficient(v, &format!("{at}.gamma")))
            .transpose()?
            .unwrap_or(gamma);
        let contact = Contact {
            p,
            n,
            t,
            mu: cmu,
            gamma: cg,
        };
        ContactFrame::new(n, t).map_err(|e| err(format!("{at}.n"), e.to_string()))?;
        contacts.push(contact);
    }
    let volume = match obj.get("volume") {
        None | Some(Value::Null) => true,
        Some(Value::Bool(b)) => *b,
        Some(v) => {
            return Err(err(
                "volume",
                format!("expected a boolean, found {}", kind(v)),
            ))
        }
    };
    Ok(QualityRequest {
        contacts,
        spec,
        torque_scale,
        center,
        volume,
        unknown_keys,
    })
}

/// Writes contacts in exactly the request schema, with each contact's `t`, μ and γ
/// written out, so a result can be fed back to `simrun quality`.
pub fn request_json(
    contacts: &[Contact],
    spec: ConeSpec,
    torque_scale: f64,
    center: [f64; 3],
) -> Value {
    let cs: Vec<Value> = contacts
        .iter()
        .map(|c| {
            let t = ContactFrame::new(c.n, c.t)
                .map(|f| f.t1)
                .unwrap_or([0.0; 3]);
            json!({"p": c.p, "n": c.n, "t": t, "mu": c.mu, "gamma": c.gamma})
        })
        .collect();
    json!({
        "contacts": cs,
        "model": spec.model.name(),
        "cone_edges": spec.edges,
        "Q": spec.q,
        "torque_scale": torque_scale,
        "center": center,
    })
}

/// The output object of `simrun quality`.
pub fn quality_json(req: &QualityRequest, q: &Quality) -> Value {
    json!({
        "force_closure": q.force_closure,
        "epsilon": q.epsilon,
        "volume": q.volume,
        "rank": q.rank,
        "n_wrenches": q.n_wrenches,
        "torque_scale_used": q.torque_scale_used,
        "n_contacts": req.contacts.len(),
        "model": req.spec.model.name(),
        "cone_edges": req.spec.edges,
        "Q": req.spec.q,
        "center": req.center,
        "method": {
            "force_closure": "ray shooting from the wrench centroid (GJK), rank-6 check",
            "epsilon": "incremental largest ball (expanding polytope, exact)",
            "volume": "full convex hull (quickhull)",
        },
        "stats": {
            "converged": q.closure.converged,
            "ray_iterations": q.closure.ray_iterations,
            "gjk_iterations": q.closure.gjk_iterations,
            "ball_points_added": q.ball.points_added,
            "ball_support_queries": q.ball.support_queries,
            "ball_facets": q.ball.facets,
        }
    })
}

/// Evaluates a parsed request as `simrun quality` does (the volume only when
/// asked and `volume`): `(output JSON, ray shooting converged)`; the error
/// names the contact (`contacts[i]: …`) or the hull failure.
pub fn evaluate_request(req: &QualityRequest, volume: bool) -> Result<(Value, bool), EvalError> {
    let ws = super::WrenchSpace::new(&req.contacts, req.spec, req.center, req.torque_scale, None)
        .map_err(|(index, source)| EvalError::Contact { index, source })?;
    let opts = super::QualityOptions {
        volume: req.volume && volume,
        ..Default::default()
    };
    let q = super::evaluate(&ws, opts)?;
    Ok((quality_json(req, &q), q.closure.converged))
}
