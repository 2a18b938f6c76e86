//! Plan files (RON, [`PlanFile`]): `simrun plan PLAN.ron`, batches and
//! scenes use the same fields; [`LoadedPlan`] is one with its hand and object
//! loaded and every value checked.

use super::{PlanSettings, Planner};
use crate::mechanics::{ConeSpec, TorqueScale};
use crate::model::hand::Hand;
use crate::model::TriMesh;
use crate::synthesis::scene::{cone_spec, floor_obstacle, TorqueScaleSpec};
use serde::{Deserialize, Serialize};

fn one() -> f64 {
    1.0
}

/// A plan file (RON): `simrun plan PLAN.ron` (flags override its values);
/// batches and scenes use the same fields. Paths relative to the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    /// Hand: `.ron` hand file or `.urdf`.
    pub hand: String,
    /// Object mesh: STL or OBJ.
    pub object: String,
    /// Uniform scale applied to the object on load.
    #[serde(default = "one")]
    pub scale: f64,
    /// Folder that URDF `package://` paths resolve against (then `ROS_PACKAGE_PATH`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub package_root: Option<String>,
    /// URDF/MJCF: the hand's root body or link ([`crate::model::LoadOptions`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root: Option<String>,
    /// URDF/MJCF: the palm body or link ([`crate::model::LoadOptions`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub palm: Option<String>,
    /// MJCF: the angle unit of a file whose `<compiler>` sets none
    /// ([`crate::model::LoadOptions::mjcf_angle`]; `radian` for robosuite's
    /// gripper fragments).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mjcf_angle: Option<crate::model::AngleUnit>,
    /// Contact model (default: the hand's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<crate::synthesis::scene::ContactSpec>,
    /// Torque scaling (default `MaxRadius`).
    #[serde(default)]
    pub torque_scale: TorqueScaleSpec,
    /// A floor (object-frame z of its top face) no link may reach below.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<f64>,
    /// Planner settings.
    #[serde(default)]
    pub settings: PlanSettings,
}

/// A plan with its hand and object loaded and every value checked.
pub struct LoadedPlan {
    /// The hand.
    pub hand: Hand,
    /// The object (scaled).
    pub object: TriMesh,
    /// Object file as given.
    pub object_name: String,
    /// Cone linearisation and μ.
    pub spec: ConeSpec,
    /// μ.
    pub mu: f64,
    /// Torque scale.
    pub torque_scale: TorqueScale,
    /// Floor height, if any.
    pub floor: Option<f64>,
    /// Settings.
    pub settings: PlanSettings,
    /// Load warnings.
    pub warnings: Vec<String>,
}

impl LoadedPlan {
    /// Loads a plan file; errors name the file and the field.
    pub fn load(path: &std::path::Path) -> Result<Self, crate::error::LoadError> {
        let plan: PlanFile = crate::error::read_ron(path)?;
        let dir = path.parent().unwrap_or(std::path::Path::new("."));
        LoadedPlan::from_file(&plan, &path.display().to_string(), dir)
    }

    /// Checks and loads `plan` (`file` names it in errors; paths relative to `dir`).
    pub fn from_file(
        plan: &PlanFile,
        file: &str,
        dir: &std::path::Path,
    ) -> Result<Self, crate::error::LoadError> {
        use crate::error::LoadError;
        let err = |place: &str, m: String| LoadError::new(file, place, m);
        if let Some(place) = crate::finite::first_non_finite(plan) {
            return Err(err(&place, "value is not finite (NaN or infinite)".into()));
        }
        plan.settings
            .check()
            .map_err(|e| e.under("settings").in_file(file))?;
        if !(plan.scale > 0.0) {
            return Err(err("scale", "must be finite and positive".into()));
        }
        let root = plan.package_root.as_ref().map(|r| dir.join(r));
        let hand = Hand::load_with(
            &dir.join(&plan.hand),
            &crate::model::LoadOptions {
                package_root: root.as_deref(),
                root: plan.root.as_deref(),
                palm: plan.palm.as_deref(),
                mjcf_angle: plan.mjcf_angle,
            },
        )
        .map_err(|e| err("hand", e.to_string()))?;
        if hand.fingers.is_empty() {
            return Err(err("hand", "the hand has no fingers".into()));
        }
        let object = TriMesh::load(&dir.join(&plan.object), plan.scale)
            .map_err(|e| err("object", e.to_string()))?;
        if object.triangles.is_empty() {
            return Err(err(
                "object",
                format!("{}: the mesh has no triangles", plan.object),
            ));
        }
        let (spec, mu) = cone_spec(&hand, plan.contact.as_ref()).map_err(|e| e.in_file(file))?;
        let torque_scale = match plan.torque_scale {
            TorqueScaleSpec::MaxRadius => TorqueScale::MaxRadius,
            TorqueScaleSpec::None => TorqueScale::None,
            TorqueScaleSpec::Value(v) if v > 0.0 => TorqueScale::Value(v),
            TorqueScaleSpec::Value(_) => {
                return Err(err("torque_scale", "must be positive".into()))
            }
        };
        let warnings = hand.warnings.clone();
        Ok(LoadedPlan {
            hand,
            object,
            object_name: plan.object.clone(),
            spec,
            mu,
            torque_scale,
            floor: plan.floor,
            settings: plan.settings.clone(),
            warnings,
        })
    }

    /// The planner over this plan.
    pub fn planner(&self) -> Planner<'_> {
        Planner::new(&self.hand, &self.object)
            .object_name(&self.object_name)
            .contact(self.spec, self.mu)
            .torque_scale(self.torque_scale)
            .obstacles(self.floor.map(floor_obstacle).into_iter().collect())
            .settings(self.settings.clone())
    }
}
