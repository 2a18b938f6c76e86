//! `Hand` and `Mesh`: models loaded once, read from Python.

use crate::convert::{load_err, mat_of};
use numpy::ndarray::{Array2, Array3};
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A hand (RON hand file, URDF, or MJCF), compiled once.
#[pyclass(module = "grasplab", frozen)]
pub(crate) struct Hand {
    pub(crate) inner: grasplab::model::hand::Hand,
    path: PathBuf,
}

#[pymethods]
impl Hand {
    /// Loads `.ron`, `.urdf` or MJCF `.xml`; `package_root` resolves URDF
    /// `package://` paths (default: the file's folder, then `ROS_PACKAGE_PATH`);
    /// `root` and `palm` name the hand's root and palm body (link) in a URDF
    /// or MJCF file (default: inferred; see docs/hands-and-objects.md);
    /// `mjcf_angle` (`"degree"` or `"radian"`) is the angle unit of an MJCF
    /// file whose `<compiler>` sets none (robosuite's gripper fragments:
    /// `"radian"`).
    #[staticmethod]
    #[pyo3(signature = (path, package_root=None, root=None, palm=None, mjcf_angle=None))]
    fn load(
        path: PathBuf,
        package_root: Option<PathBuf>,
        root: Option<String>,
        palm: Option<String>,
        mjcf_angle: Option<String>,
    ) -> PyResult<Hand> {
        let mjcf_angle = match mjcf_angle.as_deref() {
            None => None,
            Some(u) => Some(grasplab::model::AngleUnit::parse(u).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "mjcf_angle {u:?}: expected \"degree\" or \"radian\""
                ))
            })?),
        };
        let opts = grasplab::model::LoadOptions {
            package_root: package_root.as_deref(),
            root: root.as_deref(),
            palm: palm.as_deref(),
            mjcf_angle,
        };
        let h = grasplab::model::hand::Hand::load_with(&path, &opts)
            .map_err(|e| load_err(&path, e.to_string()))?;
        Ok(Hand { inner: h, path })
    }

    /// Length units of the hand's geometry per metre (a hand file's
    /// `length_unit`, 1 for URDF and MJCF).
    #[getter]
    fn length_unit(&self) -> f64 {
        self.inner.length_unit
    }

    /// The hand's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Finger names, in hand order.
    #[getter]
    fn fingers(&self) -> Vec<String> {
        self.inner.fingers.iter().map(|f| f.name.clone()).collect()
    }

    /// Actuated joints in all.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// finger → (n, 2) float64 array of (min, max) per actuated joint.
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for f in &self.inner.fingers {
            let l = f.limits();
            let a =
                Array2::from_shape_fn((l.len(), 2), |(i, j)| if j == 0 { l[i].0 } else { l[i].1 });
            d.set_item(&f.name, a.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// World frame of every joint row: finger → (n, 4, 4) float64, the frames
    /// of `simrun hand --json`. `joints`: finger → actuated values (missing
    /// fingers at their default, 0 clamped into the limits); `palm`: 4×4
    /// palm pose (default identity). Values outside the limits raise.
    #[pyo3(signature = (joints=None, palm=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        joints: Option<Bound<'py, PyDict>>,
        palm: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let h = &self.inner;
        let pose = match &palm {
            Some(p) => mat_of(p, "palm")?,
            None => grasplab::model::kinematics::IDENTITY,
        };
        let mut state = h.rest_state(pose);
        if let Some(j) = &joints {
            for (k, v) in j.iter() {
                let name: String = k.extract()?;
                let fi = h.finger(&name).ok_or_else(|| {
                    PyValueError::new_err(format!("joints: no finger named {name:?}"))
                })?;
                let vals: Vec<f64> = v
                    .call_method0("tolist")
                    .and_then(|l| l.extract())
                    .or_else(|_| v.extract())
                    .map_err(|_| {
                        PyValueError::new_err(format!("joints[{name:?}]: expected numbers"))
                    })?;
                let f = &h.fingers[fi];
                if vals.len() != f.dof() {
                    return Err(PyValueError::new_err(format!(
                        "joints[{name:?}]: {} values for {} actuated joints",
                        vals.len(),
                        f.dof()
                    )));
                }
                for (i, (x, l)) in vals.iter().zip(f.limits()).enumerate() {
                    if !(x.is_finite() && *x >= l.0 - 1e-12 && *x <= l.1 + 1e-12) {
                        return Err(PyValueError::new_err(format!(
                            "joints[{name:?}][{i}] = {x} is outside the limits ({}, {})",
                            l.0, l.1
                        )));
                    }
                }
                state.joints[fi] = vals;
            }
        }
        h.apply_couplings(&mut state);
        let frames = h.frames(&state);
        let d = PyDict::new(py);
        for (f, fr) in h.fingers.iter().zip(&frames) {
            let a = Array3::from_shape_fn((fr.len(), 4, 4), |(k, i, j)| fr[k][i][j]);
            d.set_item(&f.name, a.into_pyarray(py))?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Hand({:?}, {} fingers, {} DOF, from {:?})",
            self.inner.name,
            self.inner.fingers.len(),
            self.inner.dof(),
            self.path.display().to_string()
        )
    }
}

/// A triangle mesh (STL or OBJ), in its file units × scale.
#[pyclass(module = "grasplab", frozen)]
pub(crate) struct Mesh {
    pub(crate) inner: grasplab::model::TriMesh,
}

#[pymethods]
impl Mesh {
    /// Loads an STL (binary or ASCII) or OBJ file, scaled uniformly.
    #[staticmethod]
    #[pyo3(signature = (path, scale=1.0))]
    fn load(path: PathBuf, scale: f64) -> PyResult<Mesh> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(PyValueError::new_err("scale: must be finite and positive"));
        }
        let m = grasplab::model::TriMesh::load(&path, scale)
            .map_err(|e| load_err(&path, e.to_string()))?;
        Ok(Mesh { inner: m })
    }

    /// (n, 3) float64 vertex positions.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let v = &self.inner.vertices;
        Array2::from_shape_fn((v.len(), 3), |(i, j)| v[i][j]).into_pyarray(py)
    }

    /// (m, 3) int64 vertex indices, counter-clockwise seen from outside.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<i64>> {
        let t = &self.inner.triangles;
        Array2::from_shape_fn((t.len(), 3), |(i, j)| t[i][j] as i64).into_pyarray(py)
    }

    /// Whether every edge is shared by exactly two triangles.
    #[getter]
    fn closed(&self) -> bool {
        self.inner.is_closed()
    }

    fn __repr__(&self) -> String {
        format!(
            "Mesh({} vertices, {} triangles)",
            self.inner.vertices.len(),
            self.inner.triangles.len()
        )
    }
}
