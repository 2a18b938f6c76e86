//! Task-scene templates (batches): one scene file whose object body and hand
//! are filled in per item — the item's mesh becomes the body's shape, the
//! item's hand the scene's hand — and whose `Synthesize` tasks on that body
//! are handed to the automatic planner (no fixed palm: it depends on the
//! object). Everything else (world, other bodies, motions, checks) stays as
//! the template says.

use super::actions::Action;
use super::spec::TaskScene;
use crate::error::LoadError;
use crate::model::shape::{Pose, Shape};
use crate::model::TriMesh;
use crate::physics::BodyKind;
use crate::synthesis::planner::PlanSettings;
use crate::synthesis::scene::ContactSpec;
use std::path::Path;

/// What one item puts into a template.
#[derive(Debug, Clone)]
pub struct Fill<'a> {
    /// The object mesh (STL/OBJ; an absolute path, or relative to the
    /// template's folder).
    pub object: &'a Path,
    /// Its scale on load (mesh units → scene units).
    pub scale: f64,
    /// The hand file (absolute, or relative to the template's folder).
    pub hand: &'a Path,
    /// The hand's URDF package root.
    pub package_root: Option<&'a Path>,
    /// Contact model replacing the template's (None: keep the template's).
    pub contact: Option<&'a ContactSpec>,
    /// Settings of the automatic planner (the item's seed in them).
    pub plan: &'a PlanSettings,
    /// Set the object down with its lowest point at this world height (see
    /// [`fill`]).
    pub rest_z: Option<f64>,
}

/// Checks that `spec` can serve as a template for `body` (a dynamic body
/// of `bodies` that a `Synthesize` task plans on; the scene has a hand).
pub fn check(spec: &TaskScene, file: &str, body: &str) -> Result<(), LoadError> {
    let b = spec.bodies.iter().find(|b| b.name == body).ok_or_else(|| {
        LoadError::new(
            file,
            "bodies",
            format!("no body named {body:?} (the template's object body)"),
        )
    })?;
    if b.kind != BodyKind::Dynamic {
        return Err(LoadError::new(
            file,
            format!("body {body:?}"),
            "the template's object body must be Dynamic",
        ));
    }
    if spec.hand.is_none() {
        return Err(LoadError::new(
            file,
            "hand",
            "a template needs a hand (each item's hand replaces it)",
        ));
    }
    let plans = spec
        .tasks
        .iter()
        .any(|a| matches!(a, Action::Synthesize { object, .. } if object == body));
    if !plans {
        return Err(LoadError::new(
            file,
            "tasks",
            format!("no Synthesize task plans on {body:?}: nothing would grasp the item's object"),
        ));
    }
    Ok(())
}

/// The template `spec` filled in for one item: body `body`'s shape becomes
/// the item's mesh; with `rest_z`, its pose is moved so that the mesh's
/// lowest point (at the body's orientation) lies at world height `rest_z`
/// and its bounding box is centred on the body's x, y — its target, if any,
/// moved the same way to the target's x, y and height `rest_z + (target z −
/// body z)`; the hand file, package root and (when given) contact model
/// replace the template's, its fixed joint values are dropped (they name
/// the template hand's fingers); every `Synthesize` on the body plans with
/// the automatic planner and `plan` (its `palm`, `search_order` and
/// `profiles` dropped, its `from_above_deg`, `floor` and `avoid` kept).
pub fn fill(spec: &TaskScene, file: &str, body: &str, item: &Fill) -> Result<TaskScene, LoadError> {
    check(spec, file, body)?;
    let mut s = spec.clone();
    let b = s
        .bodies
        .iter_mut()
        .find(|b| b.name == body)
        .expect("checked above");
    let object = item.object.display().to_string();
    b.shape = Shape::Mesh {
        file: object.clone(),
        scale: item.scale,
    };
    if let Some(z) = item.rest_z {
        let mesh = TriMesh::load(item.object, item.scale)
            .map_err(|e| LoadError::new(file, format!("body {body:?}"), e))?;
        if mesh.vertices.is_empty() {
            return Err(LoadError::new(
                file,
                format!("body {body:?}"),
                format!("{object}: the mesh has no vertices"),
            ));
        }
        b.pose = rest(&mesh, &b.pose, z);
        if let Some(t) = &b.target {
            let tz = z + (t.xyz[2] - spec_z(spec, body));
            b.target = Some(rest(&mesh, t, tz));
        }
    }
    let h = s.hand.as_mut().expect("checked above");
    h.file = item.hand.display().to_string();
    h.package_root = item.package_root.map(|p| p.display().to_string());
    h.joints.clear();
    for a in &mut s.tasks {
        if let Action::Synthesize {
            object,
            palm,
            planner,
            search_order,
            contact,
            profiles,
            ..
        } = a
        {
            if object != body {
                continue;
            }
            *palm = None;
            *planner = Some(Box::new(item.plan.clone()));
            search_order.clear();
            profiles.clear();
            if let Some(c) = item.contact {
                *contact = Some(c.clone());
            }
        }
    }
    Ok(s)
}

fn spec_z(spec: &TaskScene, body: &str) -> f64 {
    spec.bodies
        .iter()
        .find(|b| b.name == body)
        .map(|b| b.pose.xyz[2])
        .unwrap_or(0.0)
}

/// `pose` moved so that `mesh` (body frame) at its orientation has its
/// lowest point at height `z` and its bounding box centred on `pose`'s x, y.
fn rest(mesh: &TriMesh, pose: &Pose, z: f64) -> Pose {
    let m = pose.matrix();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in &mesh.vertices {
        for k in 0..3 {
            let w = m[k][0] * v[0] + m[k][1] * v[1] + m[k][2] * v[2];
            lo[k] = lo[k].min(w);
            hi[k] = hi[k].max(w);
        }
    }
    Pose {
        xyz: [
            pose.xyz[0] - 0.5 * (lo[0] + hi[0]),
            pose.xyz[1] - 0.5 * (lo[1] + hi[1]),
            z - lo[2],
        ],
        rpy: pose.rpy,
    }
}
