//! `render_grasp`: a picture of a grasp, rendered offscreen.

use crate::convert::rgb_array;
use crate::model::{Hand, Mesh};
use crate::plan::Grasp;
use grasplab::model::hand::HandState;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A picture of `grasp` (a Grasp or its dict) of `hand` on `mesh`: (H, W, 3)
/// uint8 RGB, rendered offscreen (software Vulkan/GL where no GPU).
#[pyfunction]
#[pyo3(signature = (hand, mesh, grasp, size=(640, 480)))]
pub(crate) fn render_grasp<'py>(
    py: Python<'py>,
    hand: &Hand,
    mesh: &Mesh,
    grasp: Bound<'py, PyAny>,
    size: (u32, u32),
) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
    let g = Grasp::extract(&grasp, "grasp")?;
    let h = &hand.inner;
    let joints = h.named_joints(&g.joints);
    let img = py
        .detach(
            || -> Result<grasplab::render::Image, grasplab::render::RenderError> {
                let r =
                    grasplab::render::Renderer::new(grasplab::render::Backend::from_env(None)?)?;
                let meshes = grasplab::render::grasp::GraspMeshes::new(h, &mesh.inner);
                let spec = h.cone_spec();
                let scene = grasplab::render::grasp::grasp_scene(
                    h,
                    &meshes,
                    &HandState {
                        palm: *g.palm,
                        joints,
                    },
                    &grasplab::model::kinematics::IDENTITY,
                    &[],
                    spec,
                    h.mu,
                    0,
                    size,
                );
                r.render(&scene)
            },
        )
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(rgb_array(py, &img))
}
