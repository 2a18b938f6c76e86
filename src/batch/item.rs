//! Running one item: plan (and validate), or fill the task-scene template
//! in, plan, validate and simulate; the outcome is a [`Record`].

use super::ids::{Batch, Item};
use super::manifest::{HandEntry, ValidateSpec};
use super::record::{
    git_commit, host, PlanSummary, Provenance, Record, RecordGrasp, SceneSummary, Status,
    ValidationSummary,
};
use crate::synthesis::planner::{LoadedPlan, PlanFile, PlanReport, PlanSettings};
use crate::validate::{validate_all, Summary, Validator};
use std::path::Path;
use std::time::Instant;

impl Batch {
    /// Runs one item on `threads` threads: plan, then validate when asked.
    /// Never fails: an error becomes a `"failed"` record.
    /// A scene template writes the item's `result.json` (and frames when
    /// asked) into `out/scenes/<id>/`.
    pub fn run_item(&self, item: &Item, threads: usize, out: &Path) -> Record {
        let t0 = Instant::now();
        let h = &self.manifest.hands[item.hand];
        let mut rec = Record {
            id: item.id.clone(),
            object: item.object_label.clone(),
            scale: item.scale,
            hand: item.hand_label.clone(),
            hand_name: String::new(),
            seed: item.seed,
            status: Status::Ok,
            error: None,
            plan: None,
            validation: None,
            scene: None,
            provenance: Provenance {
                grasplab_version: env!("CARGO_PKG_VERSION").into(),
                git_commit: git_commit(),
                manifest_hash: self.hash.clone(),
                settings_hash: item.settings_hash.clone(),
                seed: item.seed,
                host: host(),
                wall_s: 0.0,
                threads,
            },
        };
        let done = match &self.template {
            Some((spec, tfile)) => self.run_scene(item, h, spec, tfile, threads, out, &mut rec),
            None => self.plan_and_validate(item, h, threads, &mut rec),
        };
        if let Err(e) = done {
            rec.status = Status::Failed;
            rec.error = Some(e.to_string());
        }
        rec.provenance.wall_s = t0.elapsed().as_secs_f64();
        rec
    }

    fn plan_and_validate(
        &self,
        item: &Item,
        h: &HandEntry,
        threads: usize,
        rec: &mut Record,
    ) -> Result<(), ItemError> {
        let pf = PlanFile {
            hand: item.hand_path.display().to_string(),
            object: item.object.display().to_string(),
            scale: item.scale,
            package_root: item.package_root.as_ref().map(|p| p.display().to_string()),
            root: h.root.clone(),
            palm: h.palm.clone(),
            mjcf_angle: h.mjcf_angle,
            contact: h.contact.clone(),
            torque_scale: Default::default(),
            floor: None,
            settings: PlanSettings {
                seed: item.seed,
                ..self.manifest.plan.clone()
            },
        };
        let lp = LoadedPlan::from_file(&pf, &self.file, Path::new(""))?;
        rec.hand_name = lp.hand.name.clone();
        let report = lp.planner().run(threads)?;
        let mut plan = plan_summary(&report);
        if let Some(vs) = &self.manifest.validate {
            rec.validation = Some(validate_grasps(
                vs, h, &lp.hand, &lp.object, lp.spec, &report, &mut plan, threads,
            ));
        }
        rec.plan = Some(plan);
        Ok(())
    }

    /// The item through the scene template: filled in, planned by the
    /// scene's automatic `Synthesize`, validated when asked, simulated.
    #[allow(clippy::too_many_arguments)]
    fn run_scene(
        &self,
        item: &Item,
        h: &HandEntry,
        spec: &crate::scene::TaskScene,
        tfile: &Path,
        threads: usize,
        out: &Path,
        rec: &mut Record,
    ) -> Result<(), ItemError> {
        use crate::scene::template::{fill, Fill};
        let t = self
            .manifest
            .scene
            .as_ref()
            .expect("a template has its entry");
        let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        let (object, hand) = (abs(&item.object), abs(&item.hand_path));
        let root = item.package_root.as_deref().map(abs);
        let plan = PlanSettings {
            seed: item.seed,
            ..self.manifest.plan.clone()
        };
        let label = tfile.display().to_string();
        let filled = fill(
            spec,
            &label,
            &t.body,
            &Fill {
                object: &object,
                scale: item.scale,
                hand: &hand,
                package_root: root.as_deref(),
                contact: h.contact.as_ref(),
                plan: &plan,
                rest_z: t.rest_z,
            },
        )?;
        let tdir = tfile.parent().unwrap_or(Path::new("."));
        let scene = crate::scene::Scene::from_spec(filled, &label, tdir)?;
        let model = scene.hand.as_ref().expect("a template has a hand");
        rec.hand_name = model.name.clone();
        let t0 = Instant::now();
        let grasps = crate::scene::grasps::synthesize_on(&scene, threads)?;
        // The template body's automatic synthesis is the item's planning.
        let g = grasps
            .iter()
            .find(|g| g.object == t.body && g.planned.is_some())
            .ok_or(ItemError::NotPlanned)?;
        let report = g.planned.as_ref().expect("found with a planner run");
        let mut plan = plan_summary(report);
        if let Some(vs) = &self.manifest.validate {
            let body = scene
                .bodies
                .iter()
                .find(|b| b.spec.name == t.body)
                .expect("the template's body");
            rec.validation = Some(validate_grasps(
                vs,
                h,
                model,
                &body.shape.mesh,
                g.spec,
                report,
                &mut plan,
                threads,
            ));
        }
        let rank = g.grasp.rank;
        let epsilon = g.report.epsilon;
        rec.plan = Some(plan);
        let dir = out.join("scenes").join(&item.id);
        let opts = crate::scene::RunOptions {
            no_render: !t.frames,
            quiet: true,
            ..crate::scene::RunOptions::new(dir)
        };
        let result = crate::scene::run::run_grasps(&scene, &opts, grasps, t0)?;
        rec.scene = Some(SceneSummary {
            passed: result.passed,
            checks: result.checks,
            stopped: result.stopped,
            grasp_epsilon: epsilon,
            grasp_rank: rank,
            sim_time_s: result.sim_time_s,
            time_s: t0.elapsed().as_secs_f64(),
            result: format!("scenes/{}/result.json", item.id),
        });
        Ok(())
    }
}

/// The record's planning summary of a planner run.
fn plan_summary(report: &PlanReport) -> PlanSummary {
    PlanSummary {
        attempts: report.attempts,
        force_closure_attempts: report.force_closure_attempts,
        grasps_found: report.grasps.len(),
        best_epsilon: report.grasps.first().and_then(|g| g.epsilon),
        time_s: report.time_s,
        grasps: report
            .grasps
            .iter()
            .map(|g| RecordGrasp {
                grasp: g.clone(),
                success: None,
            })
            .collect(),
    }
}

/// Validates the planned grasps (marking each record grasp's `success`).
#[allow(clippy::too_many_arguments)]
fn validate_grasps(
    vs: &ValidateSpec,
    h: &HandEntry,
    hand: &crate::model::hand::Hand,
    object: &crate::model::TriMesh,
    spec: crate::mechanics::ConeSpec,
    report: &PlanReport,
    plan: &mut PlanSummary,
    threads: usize,
) -> ValidationSummary {
    let t0 = Instant::now();
    let v = Validator::new(hand, object)
        .protocol(crate::validate::Protocol {
            length_unit: Some(h.length_unit.unwrap_or(hand.length_unit)),
            ..vs.protocol.clone()
        })
        .spec(spec)
        .drive(vs.drive.resolve(hand));
    let out = validate_all(&v, &report.grasps, threads);
    for (g, o) in plan.grasps.iter_mut().zip(&out) {
        g.success = o.error.is_none().then_some(o.success);
    }
    let sum = Summary::of(&out);
    ValidationSummary {
        drive: v.drive,
        validated: sum.validated,
        succeeded: sum.succeeded,
        success_rate: sum.success_rate,
        epsilon_auc: sum.epsilon_auc,
        held_per_direction: sum.held_per_direction,
        time_s: t0.elapsed().as_secs_f64(),
    }
}

/// Why an item failed (its record's `error`).
#[derive(Debug, thiserror::Error)]
pub enum ItemError {
    /// Refused input (the hand, the object, the filled-in template).
    #[error(transparent)]
    Load(#[from] crate::error::LoadError),
    /// Planning failed on valid input.
    #[error(transparent)]
    Plan(#[from] crate::synthesis::PlanError),
    /// The task scene could not run.
    #[error(transparent)]
    Scene(#[from] crate::scene::Error),
    /// The template's `Synthesize` on its body did not run the automatic planner.
    #[error("the template's Synthesize on its body did not plan")]
    NotPlanned,
}
