//! `grasplab._grasplab`: the Python face of the grasplab library (pyo3; the
//! core crate knows nothing of Python). Arrays are numpy float64 in and out,
//! frames and units as in the Rust docs (object frame, inward normals, the
//! hand's length units). Errors raise `ValueError` or `FileNotFoundError`
//! with the CLI's file-and-place message; a Rust panic raises
//! `pyo3_runtime.PanicException`.
//!
//! Files by concern: `convert` (Python ↔ library values), `quality`,
//! `model` (Hand, Mesh), `plan` (Grasp, plan), `validate`, `scene`
//! (run_scene, Simulation), `render` (render_grasp); this file holds the
//! module.

mod convert;
mod model;
mod plan;
mod quality;
mod render;
mod scene;
mod validate;

use pyo3::prelude::*;

/// The grasplab Python module.
#[pymodule]
fn _grasplab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(quality::quality, m)?)?;
    m.add_function(wrap_pyfunction!(quality::quality_batch, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(validate::validate, m)?)?;
    m.add_function(wrap_pyfunction!(scene::run_scene, m)?)?;
    m.add_function(wrap_pyfunction!(render::render_grasp, m)?)?;
    m.add_class::<model::Hand>()?;
    m.add_class::<model::Mesh>()?;
    m.add_class::<plan::Grasp>()?;
    m.add_class::<scene::Simulation>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
