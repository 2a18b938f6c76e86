//! `quality` and `quality_batch`: force closure, ε and volume of contacts
//! given as numpy arrays (the computation of `simrun quality`).

use crate::convert::{rows3, to_py};
use grasplab::mechanics::json::{evaluate_request, parse_quality_request};
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{json, Value};

/// Why one grasp's quality could not be computed (raised as `ValueError`).
#[derive(Debug, thiserror::Error)]
pub(crate) enum QualityFailure {
    /// The request built from the arrays was refused.
    #[error(transparent)]
    Input(#[from] grasplab::mechanics::json::InputError),
    /// The evaluation failed (a contact frame, a hull).
    #[error(transparent)]
    Eval(#[from] grasplab::mechanics::json::EvalError),
}

/// The options every quality call shares.
#[derive(Clone)]
pub(crate) struct QualityArgs {
    mu: f64,
    model: String,
    cone_edges: usize,
    gamma: f64,
    q: usize,
    torque_scale: Value,
    center: [f64; 3],
    volume: bool,
}

impl QualityArgs {
    fn request(
        &self,
        p: &[[f64; 3]],
        n: &[[f64; 3]],
        t: Option<&[[f64; 3]]>,
    ) -> Result<grasplab::mechanics::json::QualityRequest, QualityFailure> {
        let cs: Vec<Value> = (0..p.len())
            .map(|i| match t {
                Some(t) => json!({"p": p[i], "n": n[i], "t": t[i]}),
                None => json!({"p": p[i], "n": n[i]}),
            })
            .collect();
        let text = json!({
            "contacts": cs, "mu": self.mu, "cone_edges": self.cone_edges, "model": self.model,
            "gamma": self.gamma, "Q": self.q, "torque_scale": self.torque_scale,
            "center": self.center, "volume": self.volume,
        })
        .to_string();
        Ok(parse_quality_request(&text)?)
    }

    fn eval(
        &self,
        p: &[[f64; 3]],
        n: &[[f64; 3]],
        t: Option<&[[f64; 3]]>,
    ) -> Result<Value, QualityFailure> {
        let req = self.request(p, n, t)?;
        Ok(evaluate_request(&req, self.volume)?.0)
    }
}

pub(crate) fn torque_scale_json(ts: Option<&Bound<'_, PyAny>>) -> PyResult<Value> {
    match ts {
        None => Ok(Value::Null),
        Some(o) if o.is_none() => Ok(Value::Null),
        Some(o) => {
            if let Ok(s) = o.extract::<String>() {
                return Ok(Value::String(s));
            }
            Ok(json!(o.extract::<f64>().map_err(|_| {
                PyValueError::new_err(
                    "torque_scale: expected None, a positive number or \"max_radius\"",
                )
            })?))
        }
    }
}

/// Force closure, ε and volume of one grasp: `points` and `normals` (k, 3)
/// float64 (object frame, normals pointing into the object), optional
/// `tangents` (k, 3). Returns the keys of `simrun quality` (`force_closure`,
/// `epsilon`, `volume`, `rank`, `n_wrenches`, `torque_scale_used`, …).
#[pyfunction]
#[pyo3(signature = (points, normals, *, tangents=None, mu=0.5, model="PF", cone_edges=8, gamma=0.0, Q=2, torque_scale=None, center=(0.0, 0.0, 0.0), volume=false))]
#[allow(clippy::too_many_arguments, non_snake_case)]
pub(crate) fn quality<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    tangents: Option<PyReadonlyArray2<'py, f64>>,
    mu: f64,
    model: &str,
    cone_edges: usize,
    gamma: f64,
    Q: usize,
    torque_scale: Option<Bound<'py, PyAny>>,
    center: (f64, f64, f64),
    volume: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let p = rows3(&points, "points")?;
    let n = rows3(&normals, "normals")?;
    if n.len() != p.len() {
        return Err(PyValueError::new_err(format!(
            "normals: {} rows for {} points",
            n.len(),
            p.len()
        )));
    }
    let t = match &tangents {
        Some(t) => {
            let t = rows3(t, "tangents")?;
            if t.len() != p.len() {
                return Err(PyValueError::new_err("tangents: one row per point"));
            }
            Some(t)
        }
        None => None,
    };
    let args = QualityArgs {
        mu,
        model: model.to_string(),
        cone_edges,
        gamma,
        q: Q,
        torque_scale: torque_scale_json(torque_scale.as_ref())?,
        center: [center.0, center.1, center.2],
        volume,
    };
    let v = py
        .detach(|| args.eval(&p, &n, t.as_deref()))
        .map_err(|e| PyValueError::new_err(format!("<arrays>: {e}")))?;
    to_py(py, &v)
}

/// [`quality`] for N grasps of k contacts: `points`, `normals` (N, k, 3).
/// Computed on `threads` threads (default: all cores) with the GIL
/// released. Returns a dict of arrays: `force_closure` (N,) bool, `epsilon`,
/// `volume`, `torque_scale_used` (N,) float64, `rank`, `n_wrenches` (N,) int.
#[pyfunction]
#[pyo3(signature = (points, normals, *, mu=0.5, model="PF", cone_edges=8, gamma=0.0, Q=2, torque_scale=None, center=(0.0, 0.0, 0.0), volume=false, threads=None))]
#[allow(clippy::too_many_arguments, non_snake_case)]
pub(crate) fn quality_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'py, f64>,
    normals: PyReadonlyArray3<'py, f64>,
    mu: f64,
    model: &str,
    cone_edges: usize,
    gamma: f64,
    Q: usize,
    torque_scale: Option<Bound<'py, PyAny>>,
    center: (f64, f64, f64),
    volume: bool,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (sp, sn) = (points.shape().to_vec(), normals.shape().to_vec());
    if sp.len() != 3 || sp[2] != 3 || sp != sn {
        return Err(PyValueError::new_err(format!(
            "points and normals: expected equal shapes (N, k, 3), got {sp:?} and {sn:?}"
        )));
    }
    let (pa, na) = (points.as_array(), normals.as_array());
    let mut grasps = Vec::with_capacity(sp[0]);
    for g in 0..sp[0] {
        let mut p = Vec::with_capacity(sp[1]);
        let mut n = Vec::with_capacity(sp[1]);
        for i in 0..sp[1] {
            let a = [pa[[g, i, 0]], pa[[g, i, 1]], pa[[g, i, 2]]];
            let b = [na[[g, i, 0]], na[[g, i, 1]], na[[g, i, 2]]];
            if !a.iter().chain(&b).all(|x| x.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "grasp {g}, contact {i}: a value is not finite"
                )));
            }
            p.push(a);
            n.push(b);
        }
        grasps.push((p, n));
    }
    let args = QualityArgs {
        mu,
        model: model.to_string(),
        cone_edges,
        gamma,
        q: Q,
        torque_scale: torque_scale_json(torque_scale.as_ref())?,
        center: [center.0, center.1, center.2],
        volume,
    };
    let threads = threads
        .unwrap_or_else(grasplab::util::default_threads)
        .max(1);
    let results: Vec<Result<Value, QualityFailure>> = py.detach(|| {
        grasplab::util::par_map(grasps.len(), threads, |k| {
            args.eval(&grasps[k].0, &grasps[k].1, None)
        })
    });
    let n = results.len();
    let (mut fc, mut eps, mut vol, mut tsu) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (mut rank, mut nw) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for (g, r) in results.into_iter().enumerate() {
        let v = r.map_err(|e| PyValueError::new_err(format!("<arrays>: grasp {g}: {e}")))?;
        fc.push(v["force_closure"].as_bool().unwrap_or(false));
        eps.push(v["epsilon"].as_f64().unwrap_or(f64::NAN));
        vol.push(v["volume"].as_f64().unwrap_or(f64::NAN));
        tsu.push(v["torque_scale_used"].as_f64().unwrap_or(f64::NAN));
        rank.push(v["rank"].as_i64().unwrap_or(0));
        nw.push(v["n_wrenches"].as_i64().unwrap_or(0));
    }
    let d = PyDict::new(py);
    d.set_item("force_closure", Array1::from(fc).into_pyarray(py))?;
    d.set_item("epsilon", Array1::from(eps).into_pyarray(py))?;
    d.set_item("volume", Array1::from(vol).into_pyarray(py))?;
    d.set_item("torque_scale_used", Array1::from(tsu).into_pyarray(py))?;
    d.set_item("rank", Array1::from(rank).into_pyarray(py))?;
    d.set_item("n_wrenches", Array1::from(nw).into_pyarray(py))?;
    Ok(d)
}
