//! Conversions between Python objects and the library's values: JSON values
//! ↔ Python objects, numpy arrays ↔ rows and 4×4 poses, images, and file
//! errors as the right Python exception.

use grasplab::model::kinematics::Mat4;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::{json, Value};
use std::path::Path;

/// A JSON value as Python objects (null → None, arrays → lists, objects → dicts).
pub(crate) fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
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
pub(crate) fn from_py(o: &Bound<'_, PyAny>) -> PyResult<Value> {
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

pub(crate) fn rows3(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<[f64; 3]>> {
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

/// A file error as the right Python exception: a missing file →
/// `FileNotFoundError`, anything else → `ValueError`.
pub(crate) fn load_err(path: &Path, msg: String) -> PyErr {
    if !path.exists() {
        PyFileNotFoundError::new_err(msg)
    } else {
        PyValueError::new_err(msg)
    }
}

/// An RGBA8 image as a (H, W, 3) uint8 array (alpha dropped).
pub(crate) fn rgb_array<'py>(
    py: Python<'py>,
    img: &grasplab::render::Image,
) -> Bound<'py, numpy::PyArray3<u8>> {
    let (w, h) = (img.width as usize, img.height as usize);
    Array3::from_shape_fn((h, w, 3), |(y, x, c)| img.rgba[(y * w + x) * 4 + c]).into_pyarray(py)
}

pub(crate) fn mat_array<'py>(py: Python<'py>, m: &Mat4) -> Bound<'py, numpy::PyArray2<f64>> {
    Array2::from_shape_fn((4, 4), |(i, j)| m[i][j]).into_pyarray(py)
}

pub(crate) fn mat_of(o: &Bound<'_, PyAny>, what: &str) -> PyResult<Mat4> {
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

pub(crate) fn dict_of_rows<'py>(
    py: Python<'py>,
    rows: &[(String, Vec<f64>)],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (n, q) in rows {
        d.set_item(n, Array1::from_vec(q.clone()).into_pyarray(py))?;
    }
    Ok(d)
}

pub(crate) fn vec3_array<'py>(py: Python<'py>, v: &[[f64; 3]]) -> Bound<'py, numpy::PyArray2<f64>> {
    Array2::from_shape_fn((v.len(), 3), |(i, j)| v[i][j]).into_pyarray(py)
}
