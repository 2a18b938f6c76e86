//! `grasplab._grasplab`: the Python face of the grasplab library (pyo3; the
//! core crate knows nothing of Python). Arrays are numpy float64 in and out,
//! frames and units as in the Rust docs (object frame, inward normals, the
//! hand's length units). Errors raise `ValueError` or `FileNotFoundError`
//! with the CLI's file-and-place message; a Rust panic raises
//! `pyo3_runtime.PanicException`.

use grasplab::mechanics::json::{evaluate_request, parse_quality_request};
use grasplab::model::hand::HandState;
use grasplab::model::kinematics::Mat4;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// A JSON value as Python objects (null → None, arrays → lists, objects → dicts).
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) if n.is_i64() || n.is_u64() => i.into_pyobject(py)?.into_any(),
            (_, Some(f)) => f.into_pyobject(py)?.into_any(),
            _ => py.None().into_bound(py),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(to_py(py, x)?)?;
            }
            l.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Python objects (dicts, lists, numbers, strings, numpy arrays via
/// `tolist()`) as JSON.
fn from_py(o: &Bound<'_, PyAny>) -> PyResult<Value> {
    if o.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = o.extract::<bool>() {
        if o.is_instance_of::<pyo3::types::PyBool>() {
            return Ok(Value::Bool(b));
        }
    }
    if o.is_instance_of::<pyo3::types::PyInt>() {
        return Ok(json!(o.extract::<i64>()?));
    }
    if let Ok(f) = o.extract::<f64>() {
        return Ok(json!(f));
    }
    if let Ok(s) = o.extract::<String>() {
        return Ok(Value::String(s));
    }
    if let Ok(d) = o.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, v) in d.iter() {
            m.insert(k.extract::<String>()?, from_py(&v)?);
        }
        return Ok(Value::Object(m));
    }
    if o.hasattr("tolist")? {
        return from_py(&o.call_method0("tolist")?);
    }
    if let Ok(it) = o.try_iter() {
        let mut a = Vec::new();
        for x in it {
            a.push(from_py(&x?)?);
        }
        return Ok(Value::Array(a));
    }
    Err(PyValueError::new_err(format!(
        "cannot convert {} to JSON",
        o.get_type().name()?
    )))
}

fn rows3(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<[f64; 3]>> {
    let s = a.shape();
    if s.len() != 2 || s[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{what}: expected shape (k, 3), got {s:?}"
        )));
    }
    let v = a.as_array();
    let mut out = Vec::with_capacity(s[0]);
    for i in 0..s[0] {
        let r = [v[[i, 0]], v[[i, 1]], v[[i, 2]]];
        if let Some(j) = r.iter().position(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "{what}[{i}][{j}] is not finite"
            )));
        }
        out.push(r);
    }
    Ok(out)
}

/// The options every quality call shares.
#[derive(Clone)]
struct QualityArgs {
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
    ) -> Result<grasplab::mechanics::json::QualityRequest, String> {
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
        parse_quality_request(&text).map_err(|e| e.to_string())
    }

    fn eval(
        &self,
        p: &[[f64; 3]],
        n: &[[f64; 3]],
        t: Option<&[[f64; 3]]>,
    ) -> Result<Value, String> {
        let req = self.request(p, n, t)?;
        evaluate_request(&req, self.volume).map(|x| x.0)
    }
}

fn torque_scale_json(ts: Option<&Bound<'_, PyAny>>) -> PyResult<Value> {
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
fn quality<'py>(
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
fn quality_batch<'py>(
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
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .max(1);
    let results: Vec<Result<Value, String>> = py.detach(|| {
        use std::sync::atomic::{AtomicUsize, Ordering};
        let next = AtomicUsize::new(0);
        let slots: Vec<std::sync::Mutex<Option<Result<Value, String>>>> =
            grasps.iter().map(|_| std::sync::Mutex::new(None)).collect();
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= grasps.len() {
                        break;
                    }
                    let r = args.eval(&grasps[k].0, &grasps[k].1, None);
                    *slots[k].lock().unwrap() = Some(r);
                });
            }
        });
        slots
            .into_iter()
            .map(|m| m.into_inner().unwrap().expect("every grasp evaluated"))
            .collect()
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

/// A file error as the right Python exception: a missing file →
/// `FileNotFoundError`, anything else → `ValueError`.
fn load_err(path: &Path, msg: String) -> PyErr {
    if !path.exists() {
        PyFileNotFoundError::new_err(msg)
    } else {
        PyValueError::new_err(msg)
    }
}

/// An RGBA8 image as a (H, W, 3) uint8 array (alpha dropped).
fn rgb_array<'py>(
    py: Python<'py>,
    img: &grasplab::render::Image,
) -> Bound<'py, numpy::PyArray3<u8>> {
    let (w, h) = (img.width as usize, img.height as usize);
    Array3::from_shape_fn((h, w, 3), |(y, x, c)| img.rgba[(y * w + x) * 4 + c]).into_pyarray(py)
}

fn mat_array<'py>(py: Python<'py>, m: &Mat4) -> Bound<'py, numpy::PyArray2<f64>> {
    Array2::from_shape_fn((4, 4), |(i, j)| m[i][j]).into_pyarray(py)
}

fn mat_of(o: &Bound<'_, PyAny>, what: &str) -> PyResult<Mat4> {
    let v: Vec<Vec<f64>> = o
        .call_method0("tolist")
        .and_then(|l| l.extract())
        .or_else(|_| o.extract())
        .map_err(|_| PyValueError::new_err(format!("{what}: expected a 4×4 array")))?;
    if v.len() != 4 || v.iter().any(|r| r.len() != 4) {
        return Err(PyValueError::new_err(format!(
            "{what}: expected a 4×4 array"
        )));
    }
    let mut m = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            if !v[i][j].is_finite() {
                return Err(PyValueError::new_err(format!(
                    "{what}[{i}][{j}] is not finite"
                )));
            }
            m[i][j] = v[i][j];
        }
    }
    Ok(m)
}

/// A hand (RON hand file, URDF, or MJCF), compiled once.
#[pyclass(module = "grasplab", frozen)]
struct Hand {
    inner: grasplab::model::hand::Hand,
    path: PathBuf,
}

#[pymethods]
impl Hand {
    /// Loads `.ron`, `.urdf` or MJCF `.xml`; `package_root` resolves URDF
    /// `package://` paths (default: the file's folder, then `ROS_PACKAGE_PATH`).
    #[staticmethod]
    #[pyo3(signature = (path, package_root=None))]
    fn load(path: PathBuf, package_root: Option<PathBuf>) -> PyResult<Hand> {
        let h = grasplab::model::hand::Hand::load(&path, package_root.as_deref())
            .map_err(|e| load_err(&path, e.to_string()))?;
        Ok(Hand { inner: h, path })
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
struct Mesh {
    inner: grasplab::model::TriMesh,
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

/// One planned grasp.
#[pyclass(module = "grasplab", frozen)]
struct Grasp {
    json: Value,
}

#[pymethods]
impl Grasp {
    /// Palm pose in the object frame, 4×4 float64.
    #[getter]
    fn palm_in_object<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let p: grasplab::model::shape::Pose =
            serde_json::from_value(self.json["palm_in_object"].clone())
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(mat_array(py, &p.matrix()))
    }

    /// finger → joint values (float64 arrays).
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Some(o) = self.json["joints"].as_object() {
            for (k, v) in o {
                let q: Vec<f64> = v
                    .as_array()
                    .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                    .unwrap_or_default();
                d.set_item(k, Array1::from(q).into_pyarray(py))?;
            }
        }
        Ok(d)
    }

    /// ε.
    #[getter]
    fn epsilon(&self) -> f64 {
        self.json["epsilon"].as_f64().unwrap_or(0.0)
    }

    /// Force closure.
    #[getter]
    fn force_closure(&self) -> bool {
        self.json["force_closure"].as_bool().unwrap_or(false)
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
        to_py(py, &self.json)
    }

    fn __repr__(&self) -> String {
        format!(
            "Grasp(rank {}, ε {:.4}, force closure {})",
            self.json["rank"],
            self.epsilon(),
            self.force_closure()
        )
    }
}

impl Grasp {
    fn contact_field<'py>(&self, py: Python<'py>, k: &str) -> Bound<'py, numpy::PyArray2<f64>> {
        let cs: Vec<[f64; 3]> = self.json["contacts"]["contacts"]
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
/// (`attempts`, `rolls`, `standoffs`, `steps`, `improve`, …).
#[pyfunction]
#[pyo3(signature = (hand, mesh, *, grasps=10, seed=0, time_budget=None, threads=None, **settings))]
#[allow(clippy::too_many_arguments)]
fn plan<'py>(
    py: Python<'py>,
    hand: &Hand,
    mesh: &Mesh,
    grasps: usize,
    seed: u64,
    time_budget: Option<f64>,
    threads: Option<usize>,
    settings: Option<Bound<'py, PyDict>>,
) -> PyResult<Vec<Grasp>> {
    let mut s = json!({"grasps": grasps, "seed": seed, "time_budget_s": time_budget});
    if let Some(d) = &settings {
        for (k, v) in d.iter() {
            s[k.extract::<String>()?] = from_py(&v)?;
        }
    }
    let settings: grasplab::synthesis::planner::PlanSettings = serde_json::from_value(s)
        .map_err(|e| PyValueError::new_err(format!("plan settings: {e}")))?;
    let threads = threads
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .max(1);
    let h = &hand.inner;
    let m = &mesh.inner;
    let report = py
        .detach(|| -> Result<_, String> {
            let (spec, mu) = grasplab::synthesis::scene::cone_spec(h, None)
                .map_err(|(p, e)| format!("{p}: {e}"))?;
            let planner = grasplab::synthesis::planner::Planner {
                hand: h,
                object: m,
                object_name: String::new(),
                spec,
                mu,
                torque_scale: grasplab::mechanics::TorqueScale::MaxRadius,
                obstacles: Vec::new(),
                settings: settings.clone(),
            };
            planner.run(threads).map_err(|e| e.to_string())
        })
        .map_err(PyValueError::new_err)?;
    let v = serde_json::to_value(&report).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(v["grasps"]
        .as_array()
        .cloned()
        .unwrap_or_default()
        .into_iter()
        .map(|json| Grasp { json })
        .collect())
}

/// The six-direction disturbance test of `simrun validate` on `grasps`
/// (Grasp objects or dicts `{"palm_in_object": {"xyz", "rpy"}, "joints":
/// {...}}`); `protocol`: a dict of protocol fields (default: the README's);
/// `drive`: "kinematic" or "actuated". Returns the `simrun validate` JSON as
/// a dict (`grasps`, `success_rate`, `epsilon_auc`, …).
#[pyfunction]
#[pyo3(signature = (hand, mesh, grasps, *, protocol=None, drive="kinematic", threads=None))]
fn validate<'py>(
    py: Python<'py>,
    hand: &Hand,
    mesh: &Mesh,
    grasps: Bound<'py, PyAny>,
    protocol: Option<Bound<'py, PyDict>>,
    drive: &str,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    use grasplab::validate::{auc, validate_all, Drive, GraspInput, Protocol, Validator};
    let drive = Drive::parse(drive).ok_or_else(|| {
        PyValueError::new_err(format!("drive {drive:?}: expected kinematic or actuated"))
    })?;
    let protocol: Protocol = match &protocol {
        Some(d) => serde_json::from_value(from_py(d.as_any())?)
            .map_err(|e| PyValueError::new_err(format!("protocol: {e}")))?,
        None => Protocol::default(),
    };
    protocol
        .check()
        .map_err(|(f, m)| PyValueError::new_err(format!("protocol.{f}: {m}")))?;
    let mut input = Vec::new();
    for (i, g) in grasps.try_iter()?.enumerate() {
        let g = g?;
        let v = match g.cast::<Grasp>() {
            Ok(gr) => gr.get().json.clone(),
            Err(_) => from_py(&g)?,
        };
        let gi: GraspInput = serde_json::from_value(v)
            .map_err(|e| PyValueError::new_err(format!("grasps[{i}]: {e}")))?;
        input.push(gi);
    }
    let threads = threads
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .max(1);
    let h = &hand.inner;
    let m = &mesh.inner;
    let out = py.detach(|| {
        let v = Validator {
            hand: h,
            object: m,
            protocol: protocol.clone(),
            spec: grasplab::mechanics::ConeSpec {
                model: h.contact_model,
                edges: h.edges,
                q: 2,
            },
            convex: grasplab::validate::is_convex(m),
            drive,
            frames_per_test: 0,
        };
        validate_all(&v, &input, threads)
    });
    let valid: Vec<_> = out.iter().filter(|o| o.error.is_none()).collect();
    let ok = valid.iter().filter(|o| o.success).count();
    let pairs: Vec<(f64, bool)> = valid
        .iter()
        .filter_map(|o| o.epsilon.map(|e| (e, o.success)))
        .collect();
    let v = json!({
        "protocol": protocol,
        "drive": drive,
        "grasps": out,
        "success_rate": (!valid.is_empty()).then(|| ok as f64 / valid.len() as f64),
        "epsilon_auc": auc(&pairs),
    });
    to_py(py, &v)
}

/// Runs a task scene (`simrun run`): returns its result.json as a dict
/// (`passed`, `checks`, …); `out`: output folder (default `out/<scene>`);
/// frames only with `render=True`.
#[pyfunction]
#[pyo3(signature = (path, out=None, render=false))]
fn run_scene<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    render: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let scene = grasplab::scene::Scene::load(&path).map_err(|e| load_err(&path, e.to_string()))?;
    let out = out.unwrap_or_else(|| Path::new("out").join(scene.name()));
    let opts = grasplab::scene::RunOptions {
        out: out.clone(),
        no_render: !render,
        fps: None,
        size: None,
        backend: None,
        quiet: true,
    };
    py.detach(|| grasplab::scene::run(&scene, &opts))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let text = std::fs::read_to_string(out.join("result.json")).map_err(|e| {
        PyValueError::new_err(format!("{}: {e}", out.join("result.json").display()))
    })?;
    let v: Value = serde_json::from_str(&text).map_err(|e| PyValueError::new_err(e.to_string()))?;
    to_py(py, &v)
}

/// A picture of `grasp` (a Grasp or its dict) of `hand` on `mesh`: (H, W, 3)
/// uint8 RGB, rendered offscreen (software Vulkan/GL where no GPU).
#[pyfunction]
#[pyo3(signature = (hand, mesh, grasp, size=(640, 480)))]
fn render_grasp<'py>(
    py: Python<'py>,
    hand: &Hand,
    mesh: &Mesh,
    grasp: Bound<'py, PyAny>,
    size: (u32, u32),
) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
    let v = match grasp.cast::<Grasp>() {
        Ok(g) => g.get().json.clone(),
        Err(_) => from_py(&grasp)?,
    };
    let g: grasplab::validate::GraspInput =
        serde_json::from_value(v).map_err(|e| PyValueError::new_err(format!("grasp: {e}")))?;
    let h = &hand.inner;
    let joints = h.named_joints(&g.joints);
    let img = py
        .detach(|| -> Result<grasplab::render::Image, String> {
            let r = grasplab::render::Renderer::new(
                grasplab::render::Backend::from_env(None).map_err(|e| e.to_string())?,
            )
            .map_err(|e| e.to_string())?;
            let meshes = grasplab::render::grasp::GraspMeshes::new(h, &mesh.inner);
            let spec = grasplab::mechanics::ConeSpec {
                model: h.contact_model,
                edges: h.edges,
                q: 2,
            };
            let scene = grasplab::render::grasp::grasp_scene(
                h,
                &meshes,
                &HandState {
                    palm: g.palm_in_object.matrix(),
                    joints,
                },
                &grasplab::model::kinematics::IDENTITY,
                &[],
                spec,
                h.mu,
                0,
                size,
            );
            r.render(&scene).map_err(|e| e.to_string())
        })
        .map_err(PyValueError::new_err)?;
    Ok(rgb_array(py, &img))
}

/// A task scene stepped from Python: `Simulation(scene_path, tasks=False)`.
/// Without `tasks` the hand holds its initial state until `step` is given a
/// `palm` (4×4 world pose) or `joint_targets` (dict finger → values); with
/// `tasks=True` the scene's own task list drives it, as `simrun run` does.
/// The drive is the scene's `hand.drive` (kinematic, or actuated servos).
/// World frame, the scene's units; deterministic for the same calls.
#[pyclass(module = "grasplab", unsendable)]
struct Simulation {
    inner: grasplab::scene::Simulation,
}

fn dict_of_rows<'py>(py: Python<'py>, rows: &[(String, Vec<f64>)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (n, q) in rows {
        d.set_item(n, Array1::from_vec(q.clone()).into_pyarray(py))?;
    }
    Ok(d)
}

fn vec3_array<'py>(py: Python<'py>, v: &[[f64; 3]]) -> Bound<'py, numpy::PyArray2<f64>> {
    Array2::from_shape_fn((v.len(), 3), |(i, j)| v[i][j]).into_pyarray(py)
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
                .map_err(PyValueError::new_err)?;
        }
        self.inner
            .step(n)
            .map_err(pyo3::exceptions::PyRuntimeError::new_err)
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

/// The grasplab Python module.
#[pymodule]
fn _grasplab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(quality, m)?)?;
    m.add_function(wrap_pyfunction!(quality_batch, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(run_scene, m)?)?;
    m.add_function(wrap_pyfunction!(render_grasp, m)?)?;
    m.add_class::<Hand>()?;
    m.add_class::<Mesh>()?;
    m.add_class::<Grasp>()?;
    m.add_class::<Simulation>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
