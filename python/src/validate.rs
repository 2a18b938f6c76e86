//! `validate`: the six-direction disturbance test.

use crate::convert::{from_py, to_py};
use crate::model::{Hand, Mesh};
use crate::plan::Grasp;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::json;

/// The six-direction disturbance test of `simrun validate` on `grasps`
/// (Grasp objects or dicts `{"palm_in_object": {"xyz", "rpy"}, "joints":
/// {...}}`); `protocol`: a dict of protocol fields (default: the README's);
/// `drive`: "auto" (the hand's own: actuated for hands whose file rates or
/// servos their joints — URDF, MJCF — kinematic for the thesis's hand
/// files), "kinematic" or "actuated". Returns the `simrun validate` JSON as
/// a dict (`grasps`, `success_rate`, `epsilon_auc`, …).
#[pyfunction]
#[pyo3(signature = (hand, mesh, grasps, *, protocol=None, drive="auto", threads=None))]
pub(crate) fn validate<'py>(
    py: Python<'py>,
    hand: &Hand,
    mesh: &Mesh,
    grasps: Bound<'py, PyAny>,
    protocol: Option<Bound<'py, PyDict>>,
    drive: &str,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    use grasplab::validate::{validate_all, Summary, Validator};
    let choice = drive_of(drive)?;
    let protocol = protocol_of(protocol.as_ref())?.unwrap_or_default();
    let mut input = Vec::new();
    for (i, g) in grasps.try_iter()?.enumerate() {
        input.push(Grasp::extract(&g?, &format!("grasps[{i}]"))?);
    }
    let threads = threads
        .unwrap_or_else(grasplab::util::default_threads)
        .max(1);
    let (h, m) = (&hand.inner, &mesh.inner);
    let drive = choice.resolve(h);
    let (out, px, protocol) = py.detach(|| {
        let v = Validator::new(h, m).protocol(protocol.clone()).drive(drive);
        (
            validate_all(&v, &input, threads),
            v.proxy.clone(),
            v.protocol.clone(),
        )
    });
    let sum = Summary::of(&out);
    let unit = protocol.unit();
    let v = json!({
        "protocol": protocol,
        "object_proxy": grasplab::validate::proxy_report(&px, unit),
        "drive": drive,
        "drive_choice": choice,
        "grasps": out,
        "success_rate": sum.success_rate,
        "epsilon_auc": sum.epsilon_auc,
    });
    to_py(py, &v)
}

/// A `drive` argument: "auto", "kinematic" or "actuated".
pub(crate) fn drive_of(drive: &str) -> PyResult<grasplab::validate::DriveChoice> {
    grasplab::validate::DriveChoice::parse(drive).ok_or_else(|| {
        PyValueError::new_err(format!(
            "drive {drive:?}: expected auto, kinematic or actuated"
        ))
    })
}

/// A `protocol` argument (a dict of protocol fields), read and checked.
pub(crate) fn protocol_of(
    d: Option<&Bound<'_, PyDict>>,
) -> PyResult<Option<grasplab::validate::Protocol>> {
    let Some(d) = d else { return Ok(None) };
    let p: grasplab::validate::Protocol = serde_json::from_value(from_py(d.as_any())?)
        .map_err(|e| PyValueError::new_err(format!("protocol: {e}")))?;
    p.check()
        .map_err(|e| PyValueError::new_err(format!("protocol.{e}")))?;
    Ok(Some(p))
}
