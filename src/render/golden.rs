//! The golden scenes of `tests/golden/` (read from the repository root):
//! Rowdy beside the sphere at fixed joint values, and the same with contact
//! overlays, 320×240. `simrun golden DIR` renders them (a deliberate refresh;
//! tests only compare).

use super::grasp::{grasp_scene, GraspMeshes, Overlay};
use super::RenderScene;
use crate::model::hand::Hand;
use crate::model::ModelError as Error;
use std::path::Path;

/// The golden scenes (`tests/golden/`): a hand and an object at fixed joint
/// values, and a grasp with overlays, 320×240.
pub fn scenes() -> Result<Vec<(&'static str, RenderScene)>, Error> {
    let hand = Hand::load(Path::new("hands/rowdy.ron"), None)?;
    let sphere = crate::model::TriMesh::load(Path::new("objects/sphere.stl"), 1.0)?;
    let meshes = GraspMeshes::new(&hand, &sphere);
    let mut state = hand.rest_state(crate::model::kinematics::IDENTITY);
    state.joints[3] = vec![0.0, 0.6, 0.5, 0.4];
    state.joints[1] = vec![0.2, 0.3, 0.3, 0.3];
    let obj = crate::model::kinematics::translation(0.0, 0.0, 4.0);
    let spec = crate::mechanics::ConeSpec::pf(8);
    let plain = grasp_scene(&hand, &meshes, &state, &obj, &[], spec, 0.5, 0, (320, 240));
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let overlays = [
        Overlay {
            p: [0.0, 0.0, -4.0],
            n: [0.0, 0.0, 1.0],
        },
        Overlay {
            p: [0.0, -4.0, 0.0],
            n: [0.0, 1.0, 0.0],
        },
        Overlay {
            p: [0.0, 4.0 * h, 4.0 * h],
            n: [0.0, -h, -h],
        },
    ];
    let grasp = grasp_scene(
        &hand,
        &meshes,
        &state,
        &obj,
        &overlays,
        spec,
        0.5,
        1,
        (320, 240),
    );
    Ok(vec![
        ("rowdy_sphere.png", plain),
        ("rowdy_sphere_contacts.png", grasp),
    ])
}
