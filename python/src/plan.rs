//! `Grasp` (the library's one grasp type, wrapped) and `plan`.

use crate::convert::{from_py, mat_array, to_py};
use crate::model::{Hand, Mesh};
use numpy::ndarray::{Array1, Array2};
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::json;

/// One grasp (the library's `synthesis::Grasp`): a planned one, or one
/// given as a dict `{"palm_in_object": {"xyz", "rpy"}, "joints": {...}}`.
#[pyclass(module = "grasplab", frozen)]
pub(crate) struct Grasp {
    pub(crate) inner: grasplab::synthesis::Grasp,
}

#[pymethods]
impl Grasp {
    /// Palm pose in the object frame, 4×4 float64.
    #[getter]
    fn palm_in_object<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        mat_array(py, &self.inner.palm)
    }

    /// finger → joint values (float64 arrays).
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, q) in &self.inner.joints {
            d.set_item(k, Array1::from(q.clone()).into_pyarray(py))?;
        }
        Ok(d)
    }

    /// ε (0 when unknown).
    #[getter]
    fn epsilon(&self) -> f64 {
        self.inner.epsilon.unwrap_or(0.0)
    }

    /// Force closure (false when unknown).
    #[getter]
    fn force_closure(&self) -> bool {
        self.inner.force_closure.unwrap_or(false)
    }

    /// Rank among the planner's grasps (1 = best ε, or with physics in the
    /// loop the most robust; None for a given grasp).
    #[getter]
    fn rank(&self) -> Option<usize> {
        self.inner.rank
    }

    /// The robustness score of a grasp that held in physics (`plan(...,
    /// validate=True)`; docs/validate.md), None otherwise.
    #[getter]
    fn robustness(&self) -> Option<f64> {
        self.inner.robustness
    }

    /// Contact points (k, 3), object frame.
    #[getter]
    fn contact_points<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        self.contact_field(py, "p")
    }

    /// Inward contact normals (k, 3).
    #[getter]
    fn contact_normals<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        self.contact_field(py, "n")
    }

    /// The grasp as `simrun plan` writes it.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v =
            serde_json::to_value(&self.inner).map_err(|e| PyValueError::new_err(e.to_string()))?;
        to_py(py, &v)
    }

    fn __repr__(&self) -> String {
        format!(
            "Grasp(rank {}, ε {:.4}, force closure {})",
            self.inner.rank.map_or("–".to_string(), |r| r.to_string()),
            self.epsilon(),
            self.force_closure()
        )
    }
}

impl Grasp {
    /// A `Grasp` object, or a dict read as one (`what` names it in errors).
    pub(crate) fn extract(
        o: &Bound<'_, PyAny>,
        what: &str,
    ) -> PyResult<grasplab::synthesis::Grasp> {
        match o.cast::<Grasp>() {
            Ok(g) => Ok(g.get().inner.clone()),
            Err(_) => serde_json::from_value(from_py(o)?)
                .map_err(|e| PyValueError::new_err(format!("{what}: {e}"))),
        }
    }

    /// One field (`"p"` or `"n"`) of every contact of the grasp's
    /// `simrun quality` request (k, 3).
    fn contact_field<'py>(&self, py: Python<'py>, k: &str) -> Bound<'py, numpy::PyArray2<f64>> {
        let cs: Vec<[f64; 3]> = self.inner.contacts["contacts"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|c| {
                        let v = c[k].as_array()?;
                        Some([v[0].as_f64()?, v[1].as_f64()?, v[2].as_f64()?])
                    })
                    .collect()
            })
            .unwrap_or_default();
        Array2::from_shape_fn((cs.len(), 3), |(i, j)| cs[i][j]).into_pyarray(py)
    }
}

/// Plans up to `grasps` ranked, distinct force-closure grasps of `hand` on
/// `mesh` (the planner of `simrun plan`, same results for the same seed and
/// settings, any thread count). `settings`: further `simrun plan` settings
/// (`attempts`, `rolls`, `standoffs`, `steps`, `improve`, …). With
/// `validate=True`, physics in the loop as `simrun plan` without
/// `--no-validate`: the candidates are validated in ε order (`protocol`: a
/// dict of protocol fields, default the default protocol at the hand's
/// length unit; `drive`: "auto", "kinematic" or "actuated") and only those
/// that hold come back, ranked by robustness.
#[pyfunction]
#[pyo3(signature = (hand, mesh, *, grasps=10, seed=0, time_budget=None, threads=None, validate=false, protocol=None, drive="auto", **settings))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan<'py>(
    py: Python<'py>,
    hand: &Hand,
    mesh: &Mesh,
    grasps: usize,
    seed: u64,
    time_budget: Option<f64>,
    threads: Option<usize>,
    validate: bool,
    protocol: Option<Bound<'py, PyDict>>,
    drive: &str,
    settings: Option<Bound<'py, PyDict>>,
) -> PyResult<Vec<Grasp>> {
    let choice = crate::validate::drive_of(drive)?;
    if protocol.is_some() && !validate {
        return Err(PyValueError::new_err(
            "protocol is a setting of physics in the loop: give validate=True",
        ));
    }
    let protocol = crate::validate::protocol_of(protocol.as_ref())?;
    let mut s = json!({"grasps": grasps, "seed": seed, "time_budget_s": time_budget});
    if let Some(d) = &settings {
        for (k, v) in d.iter() {
            s[k.extract::<String>()?] = from_py(&v)?;
        }
    }
    let settings: grasplab::synthesis::planner::PlanSettings = serde_json::from_value(s)
        .map_err(|e| PyValueError::new_err(format!("plan settings: {e}")))?;
    let threads = threads
        .unwrap_or_else(grasplab::util::default_threads)
        .max(1);
    let h = &hand.inner;
    let m = &mesh.inner;
    let found = py.detach(|| {
        let report = grasplab::synthesis::planner::Planner::new(h, m)
            .settings(settings.clone())
            .run(threads)?;
        if !validate {
            return Ok(report.grasps);
        }
        let v = grasplab::validate::Validator::new(h, m)
            .protocol(protocol.clone().unwrap_or_default())
            .drive(choice.resolve(h));
        Ok::<_, grasplab::synthesis::PlanError>(
            grasplab::validate::select::keep_holding(&v, &report.grasps, grasps, threads).grasps,
        )
    });
    let found = found.map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(found.into_iter().map(|inner| Grasp { inner }).collect())
}
