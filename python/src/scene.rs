//! `run_scene` and `Simulation`: task scenes run or stepped from Python.

use crate::convert::{dict_of_rows, load_err, mat_array, mat_of, rgb_array, to_py, vec3_array};
use numpy::ndarray::{Array1, Array3};
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Runs a task scene (`simrun run`): returns its result.json as a dict
/// (`passed`, `checks`, …); `out`: output folder (default `out/<scene>`);
/// frames only with `render=True`.
#[pyfunction]
#[pyo3(signature = (path, out=None, render=false))]
pub(crate) fn run_scene<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    render: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let scene = grasplab::scene::Scene::load(&path).map_err(|e| load_err(&path, e.to_string()))?;
    let out = out.unwrap_or_else(|| Path::new("out").join(scene.name()));
    let opts = grasplab::scene::RunOptions {
        no_render: !render,
        quiet: true,
        ..grasplab::scene::RunOptions::new(out.clone())
    };
    py.detach(|| grasplab::scene::run(&scene, &opts))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let text = std::fs::read_to_string(out.join("result.json")).map_err(|e| {
        PyValueError::new_err(format!("{}: {e}", out.join("result.json").display()))
    })?;
    let v: Value = serde_json::from_str(&text).map_err(|e| PyValueError::new_err(e.to_string()))?;
    to_py(py, &v)
}

/// A task scene stepped from Python: `Simulation(scene_path, tasks=False)`.
/// Without `tasks` the hand holds its initial state until `step` is given a
/// `palm` (4×4 world pose) or `joint_targets` (dict finger → values); with
/// `tasks=True` the scene's own task list drives it, as `simrun run` does.
/// The drive is the scene's `hand.drive` (kinematic, or actuated servos).
/// World frame, the scene's units; deterministic for the same calls.
#[pyclass(module = "grasplab", unsendable)]
pub(crate) struct Simulation {
    inner: grasplab::scene::Simulation,
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (scene_path, tasks=false))]
    fn new(scene_path: PathBuf, tasks: bool) -> PyResult<Self> {
        let scene = grasplab::scene::Scene::load(&scene_path)
            .map_err(|e| load_err(&scene_path, e.to_string()))?;
        let inner = grasplab::scene::Simulation::new(scene, tasks)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Simulation { inner })
    }

    /// Commands the hand (`palm`: 4×4 world pose, `joint_targets`: dict
    /// finger → values, each optional; what is not given keeps its last
    /// command), then advances `n` steps of the scene's dt. Raises
    /// `ValueError` for a bad command, `RuntimeError` once the watchdog has
    /// stopped the simulation.
    #[pyo3(signature = (n=1, palm=None, joint_targets=None))]
    fn step(
        &mut self,
        n: u64,
        palm: Option<Bound<'_, PyAny>>,
        joint_targets: Option<Bound<'_, PyDict>>,
    ) -> PyResult<()> {
        let palm = palm.map(|p| mat_of(&p, "palm")).transpose()?;
        let mut joints = Vec::new();
        if let Some(d) = joint_targets {
            for (k, v) in d.iter() {
                let name: String = k.extract().map_err(|_| {
                    PyValueError::new_err("joint_targets: keys must be finger names")
                })?;
                let q: Vec<f64> = v
                    .call_method0("tolist")
                    .and_then(|l| l.extract())
                    .or_else(|_| v.extract())
                    .or_else(|_| v.extract::<f64>().map(|x| vec![x]))
                    .map_err(|_| {
                        PyValueError::new_err(format!("joint_targets[{name:?}]: expected numbers"))
                    })?;
                joints.push((name, q));
            }
        }
        if palm.is_some() || !joints.is_empty() {
            self.inner
                .command(palm, &joints)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
        }
        self.inner
            .step(n)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }

    /// The state now: `time`; per body (id order) `names`, `poses` (N, 4, 4),
    /// `linear_velocity` and `angular_velocity` (N, 3); per finger `joints`
    /// (values now) and `joint_targets` (commanded); `palm` (4×4, commanded);
    /// per hand link with collision pieces `links` and `contact_forces`
    /// (L, 3): the normal contact force on the link from the bodies that
    /// are not the hand's, last step, world frame; `contacts`: the same by
    /// touching body, a list of (link, body name, force (3,)).
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let o = self.inner.observe();
        let d = PyDict::new(py);
        d.set_item("time", o.time)?;
        d.set_item("names", o.names.clone())?;
        let poses = Array3::from_shape_fn((o.poses.len(), 4, 4), |(b, i, j)| o.poses[b][i][j]);
        d.set_item("poses", poses.into_pyarray(py))?;
        d.set_item("linear_velocity", vec3_array(py, &o.linear_velocity))?;
        d.set_item("angular_velocity", vec3_array(py, &o.angular_velocity))?;
        d.set_item("joints", dict_of_rows(py, &o.joints)?)?;
        d.set_item("joint_targets", dict_of_rows(py, &o.joint_targets)?)?;
        match &o.palm {
            Some(p) => d.set_item("palm", mat_array(py, p))?,
            None => d.set_item("palm", py.None())?,
        }
        d.set_item("links", o.links.clone())?;
        d.set_item("contact_forces", vec3_array(py, &o.contact_forces))?;
        let pairs = PyList::empty(py);
        for (l, b, f) in &o.contacts {
            pairs.append((
                o.links[*l].clone(),
                o.names[*b].clone(),
                Array1::from_vec(f.to_vec()).into_pyarray(py),
            ))?;
        }
        d.set_item("contacts", pairs)?;
        Ok(d)
    }

    /// A picture from the scene's camera: (H, W, 3) uint8 RGB.
    #[pyo3(signature = (size=(640, 480)))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        size: (u32, u32),
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        if size.0 == 0 || size.1 == 0 {
            return Err(PyValueError::new_err("size: both sides must be > 0"));
        }
        let img = self
            .inner
            .render(size)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(rgb_array(py, &img))
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// The scene's time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.scene().spec.world.dt
    }

    /// `"kinematic"`, `"actuated"`, or None without a hand.
    #[getter]
    fn drive(&self) -> Option<&'static str> {
        self.inner.drive().map(|d| match d {
            grasplab::physics::hand::Drive::Kinematic => "kinematic",
            grasplab::physics::hand::Drive::Actuated => "actuated",
        })
    }

    /// Whether the scene's tasks are done (False when Python drives).
    #[getter]
    fn tasks_done(&self) -> bool {
        self.inner.tasks_done()
    }

    /// Body id by name (`poses[id]`), None when there is no such body.
    fn body(&self, name: &str) -> Option<usize> {
        self.inner.world().find(name)
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation({:?}, t={:.4} s, {} bodies)",
            self.inner.scene().name(),
            self.inner.time(),
            self.inner.world().bodies.len()
        )
    }
}
