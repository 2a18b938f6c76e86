//! Batches: a manifest (objects × hands × seeds, what to do per item), the
//! item list derived from it deterministically, shards, one result file per
//! item written atomically (so a killed or requeued shard resumes where it
//! stopped), merging with a coverage check, and Slurm job-array scripts.
//!
//! **Item ids** come from the item's content, not its position: the SHA-256
//! of a canonical JSON of the object file's bytes (its SHA-256), its name and
//! scale, the hand file's bytes and its units, the plan and validation
//! settings and the seed; the first 16 hex digits. The hand's content
//! includes the mesh files it names (URDF visual and collision meshes, MJCF
//! mesh assets, hand-file `Mesh` pieces); a scene template's content is its
//! file's bytes (mesh files its *other* bodies name are not hashed). Editing
//! a mesh, a hand file, a template or a setting gives new ids (old result
//! files become *stale*); reordering or moving files does not.
//!
//! **Manifest hash**: the SHA-256 of the sorted item ids (one per line). An
//! output folder remembers it (`DIR/batch.json`); running a different
//! manifest into it is refused.
//!
//! **Shards**: the items sorted by id, item `k` in shard `k mod N` (balanced
//! to one item; a shard's items do not depend on the thread count).
//!
//! Units: every length in the object's units after scaling (`scale ×
//! object_scale`); `length_unit` (scene units per metre) converts the
//! validation protocol.

use crate::error::LoadError;
use crate::synthesis::planner::{LoadedPlan, PlanFile, PlanSettings};
use crate::synthesis::scene::ContactSpec;
use crate::validate::{auc, validate_all, Drive, GraspInput, Protocol, Validator};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub mod report;

fn one() -> f64 {
    1.0
}

fn seeds() -> Vec<u64> {
    vec![0]
}

/// A batch manifest (RON; paths relative to the manifest's folder).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// A name (job names, the report's title).
    #[serde(default)]
    pub name: String,
    /// Objects: files or glob patterns (`objects/*.stl`), each with a scale.
    pub objects: Vec<ObjectEntry>,
    /// Hands.
    pub hands: Vec<HandEntry>,
    /// Planner settings per item (`seed` is replaced by the item's seed).
    #[serde(default)]
    pub plan: PlanSettings,
    /// Validate the planned grasps in physics (default: plan only).
    #[serde(default)]
    pub validate: Option<ValidateSpec>,
    /// Seeds: one item per object × hand × seed.
    #[serde(default = "seeds")]
    pub seeds: Vec<u64>,
    /// Run a task scene per item: a template whose object body and hand
    /// each item fills in (see [`SceneTemplate`]); its automatic
    /// `Synthesize` is then the item's planning (with `plan`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<SceneTemplate>,
}

/// A task-scene template of a batch ([`crate::scene::template`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneTemplate {
    /// The task scene file (relative to the manifest), in the hands' units.
    pub file: String,
    /// The dynamic body each item's object replaces (a `Synthesize` task
    /// must plan on it).
    pub body: String,
    /// Set each object down with its lowest point at this world height, its
    /// bounding box centred on the body's x, y (default: the mesh's own
    /// origin at the body's pose).
    #[serde(default)]
    pub rest_z: Option<f64>,
    /// Write each item's frames into `DIR/scenes/<id>/frames/` (default: none).
    #[serde(default)]
    pub frames: bool,
}

/// One object entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectEntry {
    /// STL/OBJ file or glob pattern (matches sorted; none is an error).
    pub path: String,
    /// Uniform scale applied on load (file units → object units).
    #[serde(default = "one")]
    pub scale: f64,
}

/// One hand entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandEntry {
    /// Hand file: `.ron`, `.urdf` or MJCF `.xml`.
    pub path: String,
    /// Folder URDF `package://` paths resolve against.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub package_root: Option<String>,
    /// The hand's length units per metre (100: the thesis hands' cm; 1: m).
    #[serde(default = "one")]
    pub length_unit: f64,
    /// Extra object scale for this hand (0.01: the cm objects for a metre hand).
    #[serde(default = "one")]
    pub object_scale: f64,
    /// Contact model (default: the hand's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactSpec>,
}

fn kinematic() -> Drive {
    Drive::Kinematic
}

/// What validation does per item.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidateSpec {
    /// The protocol (`length_unit` is taken from the hand entry).
    #[serde(default)]
    pub protocol: Protocol,
    /// The drive.
    #[serde(default = "kinematic")]
    pub drive: Drive,
}

/// One item: an object × hand × seed, with its id.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// Content id (16 hex digits).
    pub id: String,
    /// Object file (resolved).
    pub object: PathBuf,
    /// Object file as the manifest's folder sees it (labels, reports).
    pub object_label: String,
    /// Scale applied on load.
    pub scale: f64,
    /// Index into the manifest's hands.
    pub hand: usize,
    /// Hand file (resolved).
    pub hand_path: PathBuf,
    /// Hand file as written in the manifest.
    pub hand_label: String,
    /// Package root (resolved).
    pub package_root: Option<PathBuf>,
    /// Seed.
    pub seed: u64,
    /// SHA-256 (16 hex) of the item's settings (plan, validation, units).
    pub settings_hash: String,
}

/// A manifest with its items.
#[derive(Debug, Clone)]
pub struct Batch {
    /// The manifest.
    pub manifest: Manifest,
    /// Its file (as given).
    pub file: String,
    /// Items sorted by id.
    pub items: Vec<Item>,
    /// Manifest hash (64 hex).
    pub hash: String,
    /// The scene template, parsed once (with its file), when the manifest has one.
    pub template: Option<(crate::scene::TaskScene, PathBuf)>,
}

fn sha_hex(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// Why a batch command could not go on (an item's own failure is a
/// `"failed"` record instead).
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// No such shard, or the shard variables cannot be read.
    #[error("{0}")]
    Shard(String),
    /// The output folder cannot be used: not creatable, unreadable, or
    /// holding another manifest's results.
    #[error("{0}")]
    Folder(String),
    /// A result could not be written.
    #[error(transparent)]
    Write(#[from] crate::error::Error),
}

/// Provenance written into every record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The crate version.
    pub grasplab_version: String,
    /// The git commit the binary was built from (when known).
    pub git_commit: Option<String>,
    /// Manifest hash.
    pub manifest_hash: String,
    /// The item's settings hash.
    pub settings_hash: String,
    /// Seed.
    pub seed: u64,
    /// Host name.
    pub host: String,
    /// Wall time of the item, s.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
}

/// One kept grasp in a record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspBrief {
    /// Rank (1 = best ε).
    pub rank: usize,
    /// Palm pose in the object frame.
    pub palm_in_object: crate::model::shape::Pose,
    /// Joint values per finger.
    pub joints: BTreeMap<String, Vec<f64>>,
    /// ε.
    pub epsilon: f64,
    /// Whether it held in validation (when validated).
    pub success: Option<bool>,
}

/// What planning found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    /// Attempts made.
    pub attempts: usize,
    /// Attempts that reached force closure.
    pub force_closure_attempts: usize,
    /// Distinct grasps kept.
    pub grasps_found: usize,
    /// Best ε.
    pub best_epsilon: Option<f64>,
    /// Planning time, s.
    pub time_s: f64,
    /// The kept grasps.
    pub grasps: Vec<GraspBrief>,
}

/// What validation found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationSummary {
    /// The drive.
    pub drive: Drive,
    /// Grasps validated (refused ones aside).
    pub validated: usize,
    /// Grasps that held in every direction.
    pub succeeded: usize,
    /// succeeded / validated.
    pub success_rate: Option<f64>,
    /// ROC AUC of ε predicting success.
    pub epsilon_auc: Option<f64>,
    /// Validation time, s.
    pub time_s: f64,
}

/// One item's result (`DIR/items/<id>.json`, a line of `records.jsonl`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Item id.
    pub id: String,
    /// Object file (manifest label).
    pub object: String,
    /// Object scale.
    pub scale: f64,
    /// Hand file (manifest label).
    pub hand: String,
    /// The hand's name.
    pub hand_name: String,
    /// Seed.
    pub seed: u64,
    /// `"ok"` or `"failed"`.
    pub status: String,
    /// Why the item failed.
    pub error: Option<String>,
    /// Planning.
    pub plan: Option<PlanSummary>,
    /// Validation.
    pub validation: Option<ValidationSummary>,
    /// The task scene's outcome (with a scene template).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<SceneSummary>,
    /// Provenance.
    pub provenance: Provenance,
}

/// One check of a scene run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckBrief {
    /// The check's name (`held`, `at_target_position`, …).
    pub name: String,
    /// Whether it passed.
    pub passed: bool,
    /// The measured value.
    pub value: serde_json::Value,
}

/// What the item's task scene did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneSummary {
    /// Every check passed.
    pub passed: bool,
    /// The checks.
    pub checks: Vec<CheckBrief>,
    /// Why the watchdog stopped the run, if it did.
    pub stopped: Option<String>,
    /// ε of the grasp the scene used (the planner's best that its
    /// `from_above_deg` allows).
    pub grasp_epsilon: Option<f64>,
    /// Rank of that grasp among the planner's.
    pub grasp_rank: Option<usize>,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Wall time of the simulation, s.
    pub time_s: f64,
    /// The full `result.json`, relative to the output folder.
    pub result: String,
}

/// This build's git commit (build script), if known.
pub fn git_commit() -> Option<String> {
    let c = env!("GRASPLAB_GIT_COMMIT");
    (!c.is_empty()).then(|| c.to_string())
}

/// The host name (Linux: `/proc/sys/kernel/hostname`; else `$HOSTNAME`).
pub fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

impl Batch {
    /// Loads a manifest and derives its items; errors name the file and the
    /// place (`objects[1]`, `hands[0].path`, …).
    pub fn load(path: &Path) -> Result<Batch, LoadError> {
        let file = path.display().to_string();
        let manifest: Manifest = crate::error::read_ron(path)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Batch::from_manifest(manifest, &file, dir)
    }

    /// Derives the items of `manifest` (paths relative to `dir`).
    pub fn from_manifest(manifest: Manifest, file: &str, dir: &Path) -> Result<Batch, LoadError> {
        let err = |place: String, m: String| LoadError::new(file, place, m);
        if let Some(place) = crate::finite::first_non_finite(&manifest) {
            return Err(err(place, "value is not finite (NaN or infinite)".into()));
        }
        if manifest.objects.is_empty() {
            return Err(err("objects".into(), "no objects".into()));
        }
        if manifest.hands.is_empty() {
            return Err(err("hands".into(), "no hands".into()));
        }
        if manifest.seeds.is_empty() {
            return Err(err("seeds".into(), "no seeds".into()));
        }
        if let Some(v) = &manifest.validate {
            v.protocol
                .check()
                .map_err(|(f, m)| err(format!("validate.protocol.{f}"), m))?;
        }
        let read = |place: String, p: &Path| -> Result<Vec<u8>, LoadError> {
            std::fs::read(p).map_err(|e| err(place, format!("{}: cannot read: {e}", p.display())))
        };
        // Objects: files or globs, sorted, each with its content hash.
        let mut objects: Vec<(String, PathBuf, f64, String)> = Vec::new();
        for (i, o) in manifest.objects.iter().enumerate() {
            if !(o.scale > 0.0) {
                return Err(err(format!("objects[{i}].scale"), "must be > 0".into()));
            }
            let pattern = dir.join(&o.path);
            let mut found: Vec<PathBuf> = if o.path.contains(['*', '?', '[']) {
                glob::glob(&pattern.to_string_lossy())
                    .map_err(|e| err(format!("objects[{i}].path"), format!("bad pattern: {e}")))?
                    .filter_map(|r| r.ok())
                    .filter(|p| p.is_file())
                    .collect()
            } else {
                vec![pattern.clone()]
            };
            found.sort();
            if found.is_empty() {
                return Err(err(
                    format!("objects[{i}].path"),
                    format!("{:?} matches no file", o.path),
                ));
            }
            for p in found {
                let bytes = read(format!("objects[{i}]"), &p)?;
                let label = p.strip_prefix(dir).unwrap_or(&p).display().to_string();
                objects.push((label, p, o.scale, sha_hex(&bytes)));
            }
        }
        let mut hands = Vec::new();
        for (i, h) in manifest.hands.iter().enumerate() {
            for (n, v) in [
                ("length_unit", h.length_unit),
                ("object_scale", h.object_scale),
            ] {
                if !(v > 0.0) {
                    return Err(err(format!("hands[{i}].{n}"), "must be > 0".into()));
                }
            }
            let p = dir.join(&h.path);
            let bytes = read(format!("hands[{i}].path"), &p)?;
            let mut sha = sha_hex(&bytes);
            // The mesh files the hand names are part of its content. A hand
            // that does not load is hashed by its file alone (its items fail
            // with the load error and the rest go on).
            let root = h.package_root.as_ref().map(|r| dir.join(r));
            let sources = crate::model::hand::Hand::load(&p, root.as_deref())
                .map(|hand| hand.sources)
                .unwrap_or_default();
            if !sources.is_empty() {
                let meshes: Vec<String> = sources
                    .iter()
                    .map(|m| std::fs::read(m).map(|b| sha_hex(&b)).unwrap_or_default())
                    .collect();
                sha = sha_hex(
                    serde_json::json!({"file": sha, "meshes": meshes})
                        .to_string()
                        .as_bytes(),
                );
            }
            hands.push((p, sha));
        }
        // The scene template: parsed and checked once, its bytes hashed.
        let mut template = None;
        let mut template_hash = None;
        if let Some(t) = &manifest.scene {
            let p = dir.join(&t.file);
            let bytes = read("scene.file".into(), &p)?;
            let label = p.display().to_string();
            let text = std::str::from_utf8(&bytes)
                .map_err(|_| err("scene.file".into(), format!("{label}: not UTF-8 text")))?;
            let spec: crate::scene::TaskScene = crate::error::parse_ron(&label, text)?;
            crate::scene::template::check(&spec, &label, &t.body)?;
            template_hash = Some(serde_json::json!({
                "sha256": sha_hex(&bytes),
                "body": t.body,
                "rest_z": t.rest_z,
                "frames": t.frames,
            }));
            template = Some((spec, p));
        }
        let mut items = Vec::new();
        let mut seen = BTreeSet::new();
        for (label, path, scale, osha) in &objects {
            for (hi, (hpath, hsha)) in hands.iter().enumerate() {
                let h = &manifest.hands[hi];
                for &seed in &manifest.seeds {
                    let mut settings = serde_json::json!({
                        "plan": PlanSettings { seed, ..manifest.plan.clone() },
                        "validate": manifest.validate,
                        "length_unit": h.length_unit,
                        "object_scale": h.object_scale,
                        "contact": h.contact,
                        "package_root": h.package_root,
                    });
                    if let Some(t) = &template_hash {
                        // Only with a template: ids of plain manifests stay as they were.
                        settings["scene"] = t.clone();
                    }
                    let settings_hash = sha_hex(settings.to_string().as_bytes())[..16].to_string();
                    let name = Path::new(label)
                        .file_name()
                        .map(|n| n.to_string_lossy().to_string())
                        .unwrap_or_default();
                    let hname = Path::new(&h.path)
                        .file_name()
                        .map(|n| n.to_string_lossy().to_string())
                        .unwrap_or_default();
                    let content = serde_json::json!({
                        "object": {"name": name, "sha256": osha, "scale": scale},
                        "hand": {"name": hname, "sha256": hsha},
                        "settings": settings,
                        "seed": seed,
                    });
                    let id = sha_hex(content.to_string().as_bytes())[..16].to_string();
                    if !seen.insert(id.clone()) {
                        // The same content twice (a file listed twice): one item.
                        continue;
                    }
                    items.push(Item {
                        id,
                        object: path.clone(),
                        object_label: label.clone(),
                        scale: scale * h.object_scale,
                        hand: hi,
                        hand_path: hpath.clone(),
                        hand_label: h.path.clone(),
                        package_root: h.package_root.as_ref().map(|r| dir.join(r)),
                        seed,
                        settings_hash,
                    });
                }
            }
        }
        items.sort_by(|a, b| a.id.cmp(&b.id));
        let ids: Vec<&str> = items.iter().map(|i| i.id.as_str()).collect();
        let hash = sha_hex(ids.join("\n").as_bytes());
        Ok(Batch {
            manifest,
            file: file.to_string(),
            items,
            hash,
            template,
        })
    }

    /// The items of shard `i` of `n` (0-based): every `n`-th item by id.
    pub fn shard(&self, i: usize, n: usize) -> Vec<&Item> {
        self.items
            .iter()
            .enumerate()
            .filter(|(k, _)| k % n == i)
            .map(|(_, it)| it)
            .collect()
    }

    /// The shard (0-based, of `n`) holding item `k` of the sorted list.
    pub fn shard_of(k: usize, n: usize) -> usize {
        k % n
    }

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
            status: "ok".into(),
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
            rec.status = "failed".into();
            rec.error = Some(e);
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
    ) -> Result<(), String> {
        let pf = PlanFile {
            hand: item.hand_path.display().to_string(),
            object: item.object.display().to_string(),
            scale: item.scale,
            package_root: item.package_root.as_ref().map(|p| p.display().to_string()),
            contact: h.contact.clone(),
            torque_scale: Default::default(),
            floor: None,
            settings: PlanSettings {
                seed: item.seed,
                ..self.manifest.plan.clone()
            },
        };
        let lp =
            LoadedPlan::from_file(&pf, &self.file, Path::new("")).map_err(|e| e.to_string())?;
        rec.hand_name = lp.hand.name.clone();
        let report = lp.planner().run(threads).map_err(|e| e.to_string())?;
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
    ) -> Result<(), String> {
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
        )
        .map_err(|e| e.to_string())?;
        let tdir = tfile.parent().unwrap_or(Path::new("."));
        let scene =
            crate::scene::Scene::from_spec(filled, &label, tdir).map_err(|e| e.to_string())?;
        let model = scene.hand.as_ref().expect("a template has a hand");
        rec.hand_name = model.name.clone();
        let t0 = Instant::now();
        let grasps =
            crate::scene::grasps::synthesize_on(&scene, threads).map_err(|e| e.to_string())?;
        // The template body's automatic synthesis is the item's planning.
        let g = grasps
            .iter()
            .find(|g| g.object == t.body && g.planned.is_some())
            .ok_or("the template's Synthesize on its body did not plan")?;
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
        let rank = report
            .grasps
            .iter()
            .position(|p| p.palm == g.palm_in_object)
            .map(|k| k + 1);
        let epsilon = g.report.epsilon;
        rec.plan = Some(plan);
        let dir = out.join("scenes").join(&item.id);
        let opts = crate::scene::RunOptions {
            out: dir,
            no_render: !t.frames,
            fps: None,
            size: None,
            backend: None,
            quiet: true,
        };
        let result =
            crate::scene::run::run_grasps(&scene, &opts, grasps, t0).map_err(|e| e.to_string())?;
        let checks = result["checks"]
            .as_array()
            .map(|cs| {
                cs.iter()
                    .map(|c| CheckBrief {
                        name: c["name"].as_str().unwrap_or("").to_string(),
                        passed: c["passed"] == true,
                        value: c["value"].clone(),
                    })
                    .collect()
            })
            .unwrap_or_default();
        rec.scene = Some(SceneSummary {
            passed: result["passed"] == true,
            checks,
            stopped: result["stopped"].as_str().map(String::from),
            grasp_epsilon: epsilon,
            grasp_rank: rank,
            sim_time_s: result["sim_time_s"].as_f64().unwrap_or(0.0),
            time_s: t0.elapsed().as_secs_f64(),
            result: format!("scenes/{}/result.json", item.id),
        });
        Ok(())
    }
}

/// The record's planning summary of a planner run.
fn plan_summary(report: &crate::synthesis::planner::PlanReport) -> PlanSummary {
    PlanSummary {
        attempts: report.attempts,
        force_closure_attempts: report.force_closure_attempts,
        grasps_found: report.grasps.len(),
        best_epsilon: report.grasps.first().map(|g| g.epsilon),
        time_s: report.time_s,
        grasps: report
            .grasps
            .iter()
            .map(|g| GraspBrief {
                rank: g.rank,
                palm_in_object: g.palm_in_object,
                joints: g.joints.clone(),
                epsilon: g.epsilon,
                success: None,
            })
            .collect(),
    }
}

/// Validates the planned grasps (marking each brief's `success`).
#[allow(clippy::too_many_arguments)]
fn validate_grasps(
    vs: &ValidateSpec,
    h: &HandEntry,
    hand: &crate::model::hand::Hand,
    object: &crate::model::TriMesh,
    spec: crate::mechanics::ConeSpec,
    report: &crate::synthesis::planner::PlanReport,
    plan: &mut PlanSummary,
    threads: usize,
) -> ValidationSummary {
    let t0 = Instant::now();
    let v = Validator {
        hand,
        object,
        protocol: Protocol {
            length_unit: h.length_unit,
            ..vs.protocol.clone()
        },
        spec,
        convex: crate::validate::is_convex(object),
        drive: vs.drive,
        frames_per_test: 0,
    };
    let input: Vec<GraspInput> = report.grasps.iter().map(GraspInput::from).collect();
    let out = validate_all(&v, &input, threads);
    let valid: Vec<_> = out.iter().filter(|o| o.error.is_none()).collect();
    for (g, o) in plan.grasps.iter_mut().zip(&out) {
        g.success = o.error.is_none().then_some(o.success);
    }
    let ok = valid.iter().filter(|o| o.success).count();
    let pairs: Vec<(f64, bool)> = valid
        .iter()
        .filter_map(|o| o.epsilon.map(|e| (e, o.success)))
        .collect();
    ValidationSummary {
        drive: vs.drive,
        validated: valid.len(),
        succeeded: ok,
        success_rate: (!valid.is_empty()).then(|| ok as f64 / valid.len() as f64),
        epsilon_auc: auc(&pairs),
        time_s: t0.elapsed().as_secs_f64(),
    }
}

/// A shard `I/N` from `--shard`, else `SLURM_ARRAY_TASK_ID` (with
/// `count`, else `SLURM_ARRAY_TASK_COUNT`), else `JOB_COMPLETION_INDEX`
/// (Kubernetes indexed jobs; needs `count`); `(0, 1)` when none is set.
pub fn resolve_shard(
    flag: Option<&str>,
    count: Option<usize>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(usize, usize), BatchError> {
    shard_from(flag, count, env).map_err(BatchError::Shard)
}

fn shard_from(
    flag: Option<&str>,
    count: Option<usize>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(usize, usize), String> {
    let parse = |what: &str, s: &str| -> Result<usize, String> {
        s.trim()
            .parse::<usize>()
            .map_err(|_| format!("{what}: {s:?} is not a whole number"))
    };
    let (i, n, what) = if let Some(f) = flag {
        let (a, b) = f
            .split_once('/')
            .ok_or_else(|| format!("--shard {f:?}: expected I/N (0-based I)"))?;
        (parse("--shard", a)?, parse("--shard", b)?, "--shard")
    } else if let Some(id) = env("SLURM_ARRAY_TASK_ID") {
        let n = match count {
            Some(n) => n,
            None => parse(
                "SLURM_ARRAY_TASK_COUNT",
                &env("SLURM_ARRAY_TASK_COUNT").ok_or(
                    "SLURM_ARRAY_TASK_ID is set but not SLURM_ARRAY_TASK_COUNT: give --shard-count",
                )?,
            )?,
        };
        (parse("SLURM_ARRAY_TASK_ID", &id)?, n, "SLURM_ARRAY_TASK_ID")
    } else if let Some(id) = env("JOB_COMPLETION_INDEX") {
        let n = count.ok_or("JOB_COMPLETION_INDEX is set: give the shard count (--shard-count)")?;
        (
            parse("JOB_COMPLETION_INDEX", &id)?,
            n,
            "JOB_COMPLETION_INDEX",
        )
    } else {
        (0, count.unwrap_or(1), "--shard-count")
    };
    if n == 0 {
        return Err(format!("{what}: the shard count must be ≥ 1"));
    }
    if i >= n {
        return Err(format!(
            "{what}: shard {i} of {n} does not exist (shards are 0..{})",
            n - 1
        ));
    }
    Ok((i, n))
}

/// The folder's identity (`DIR/batch.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FolderStamp {
    /// Manifest hash.
    pub manifest_hash: String,
    /// The manifest file (as given when first run).
    pub manifest: String,
    /// Items in the manifest.
    pub items: usize,
}

/// Prepares `out` for `batch`: creates it and `out/items`, writes the stamp
/// or checks it (a folder from a different manifest is refused).
pub fn prepare(batch: &Batch, out: &Path) -> Result<(), BatchError> {
    let folder = BatchError::Folder;
    let items = out.join("items");
    std::fs::create_dir_all(&items)
        .map_err(|e| folder(format!("{}: cannot create: {e}", items.display())))?;
    let stamp = out.join("batch.json");
    if stamp.exists() {
        let text = std::fs::read_to_string(&stamp)
            .map_err(|e| folder(format!("{}: cannot read: {e}", stamp.display())))?;
        let s: FolderStamp = serde_json::from_str(&text)
            .map_err(|e| folder(format!("{}: not a batch stamp: {e}", stamp.display())))?;
        if s.manifest_hash != batch.hash {
            return Err(folder(format!(
                "{}: this folder holds results of a different manifest ({}, hash {}…; {} has hash {}…): use another --out",
                out.display(),
                s.manifest,
                &s.manifest_hash[..12],
                batch.file,
                &batch.hash[..12]
            )));
        }
        return Ok(());
    }
    crate::error::write_json(
        &stamp,
        &FolderStamp {
            manifest_hash: batch.hash.clone(),
            manifest: batch.file.clone(),
            items: batch.items.len(),
        },
    )?;
    Ok(())
}

/// The result file of item `id` in `out`.
pub fn record_path(out: &Path, id: &str) -> PathBuf {
    out.join("items").join(format!("{id}.json"))
}

/// Reads a record file; `None` when absent or unreadable (rerun it).
pub fn read_record(path: &Path) -> Option<Record> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

/// Coverage of an output folder against its manifest.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coverage {
    /// Items in the manifest.
    pub expected: usize,
    /// Items with a record (ok or failed).
    pub done: usize,
    /// Ids of failed items.
    pub failed: Vec<String>,
    /// Ids without a record.
    pub missing: Vec<String>,
    /// Record files whose id is not in the manifest, or written for another
    /// manifest hash.
    pub stale: Vec<String>,
    /// Shards (of `shards`) that hold missing items.
    pub missing_shards: Vec<usize>,
    /// The shard count used for `missing_shards` (when known).
    pub shards: Option<usize>,
}

/// One row of `summary.csv`: an object × hand over its seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryRow {
    /// Object label.
    pub object: String,
    /// Hand label.
    pub hand: String,
    /// Items (seeds) with a record.
    pub items: usize,
    /// Failed items.
    pub failed: usize,
    /// Distinct force-closure grasps found (sum over seeds).
    pub grasps_found: usize,
    /// Best ε over seeds.
    pub best_epsilon: Option<f64>,
    /// Validated successes ÷ validated grasps (over seeds).
    pub success_rate: Option<f64>,
    /// Planning time, s (sum).
    pub plan_time_s: f64,
    /// Validation time, s (sum).
    pub validate_time_s: f64,
    /// Task scenes passed ÷ task scenes run (scene templates only).
    pub scene_pass_rate: Option<f64>,
}

/// Reads every record of `out` and checks coverage: `(records in item
/// order, coverage)`; records of stale files are left out.
pub fn collect(batch: &Batch, out: &Path, shards: Option<usize>) -> (Vec<Record>, Coverage) {
    let expected: BTreeMap<&str, usize> = batch
        .items
        .iter()
        .enumerate()
        .map(|(k, it)| (it.id.as_str(), k))
        .collect();
    let mut records = Vec::new();
    let mut cov = Coverage {
        expected: batch.items.len(),
        done: 0,
        failed: Vec::new(),
        missing: Vec::new(),
        stale: Vec::new(),
        missing_shards: Vec::new(),
        shards,
    };
    let mut found = BTreeSet::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(out.join("items"))
        .map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.sort();
    for f in files {
        if f.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let stem = f
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        match (expected.get(stem.as_str()), read_record(&f)) {
            (Some(_), Some(r)) if r.provenance.manifest_hash == batch.hash && r.id == stem => {
                found.insert(stem);
                if r.status != "ok" {
                    cov.failed.push(r.id.clone());
                }
                records.push(r);
            }
            _ => cov.stale.push(stem),
        }
    }
    for (k, it) in batch.items.iter().enumerate() {
        if !found.contains(&it.id) {
            cov.missing.push(it.id.clone());
            if let Some(n) = shards {
                let s = Batch::shard_of(k, n);
                if !cov.missing_shards.contains(&s) {
                    cov.missing_shards.push(s);
                }
            }
        }
    }
    cov.missing_shards.sort();
    cov.done = records.len();
    records.sort_by_key(|r| expected[r.id.as_str()]);
    (records, cov)
}

/// The summary rows, per object × hand in manifest order.
pub fn summarize(records: &[Record]) -> Vec<SummaryRow> {
    let mut rows: Vec<SummaryRow> = Vec::new();
    let mut counts: Vec<(usize, usize)> = Vec::new(); // validated, succeeded
    let mut scenes: Vec<(usize, usize)> = Vec::new(); // run, passed
    for r in records {
        let k = match rows
            .iter()
            .position(|x| x.object == r.object && x.hand == r.hand)
        {
            Some(k) => k,
            None => {
                rows.push(SummaryRow {
                    object: r.object.clone(),
                    hand: r.hand.clone(),
                    items: 0,
                    failed: 0,
                    grasps_found: 0,
                    best_epsilon: None,
                    success_rate: None,
                    plan_time_s: 0.0,
                    validate_time_s: 0.0,
                    scene_pass_rate: None,
                });
                counts.push((0, 0));
                scenes.push((0, 0));
                rows.len() - 1
            }
        };
        let row = &mut rows[k];
        row.items += 1;
        if r.status != "ok" {
            row.failed += 1;
        }
        if let Some(p) = &r.plan {
            row.grasps_found += p.grasps_found;
            row.plan_time_s += p.time_s;
            if let Some(e) = p.best_epsilon {
                row.best_epsilon = Some(row.best_epsilon.map_or(e, |b: f64| b.max(e)));
            }
        }
        if let Some(v) = &r.validation {
            counts[k].0 += v.validated;
            counts[k].1 += v.succeeded;
            row.validate_time_s += v.time_s;
        }
        if let Some(sc) = &r.scene {
            scenes[k].0 += 1;
            scenes[k].1 += sc.passed as usize;
        }
    }
    for ((row, (n, ok)), (ns, passed)) in rows.iter_mut().zip(counts).zip(scenes) {
        row.success_rate = (n > 0).then(|| ok as f64 / n as f64);
        row.scene_pass_rate = (ns > 0).then(|| passed as f64 / ns as f64);
    }
    let mut sorted = rows;
    sorted.sort_by(|a, b| (&a.object, &a.hand).cmp(&(&b.object, &b.hand)));
    sorted
}

/// `summary.csv` text (header + one line per row; empty cells for none).
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let q = |s: &str| {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let o = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
    let mut s = String::from(
        "object,hand,items,failed,grasps_found,best_epsilon,success_rate,plan_time_s,validate_time_s,scene_pass_rate\n",
    );
    for r in rows {
        s += &format!(
            "{},{},{},{},{},{},{},{:.3},{:.3},{}\n",
            q(&r.object),
            q(&r.hand),
            r.items,
            r.failed,
            r.grasps_found,
            o(r.best_epsilon),
            o(r.success_rate),
            r.plan_time_s,
            r.validate_time_s,
            o(r.scene_pass_rate)
        );
    }
    s
}

/// The sbatch script for a job array over `shards` shards.
#[allow(clippy::too_many_arguments)]
pub fn sbatch_script(
    simrun: &Path,
    manifest: &Path,
    out: &Path,
    name: &str,
    shards: usize,
    partition: Option<&str>,
    time: Option<&str>,
    cpus: usize,
    mem: Option<&str>,
) -> String {
    let mut s = String::from("#!/usr/bin/env bash\n");
    s += &format!("#SBATCH --job-name=grasplab-{name}\n");
    s += &format!("#SBATCH --array=0-{}\n", shards - 1);
    s += &format!("#SBATCH --cpus-per-task={cpus}\n");
    s += &format!("#SBATCH --output={}/slurm/logs/%A_%a.out\n", out.display());
    if let Some(p) = partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    if let Some(t) = time {
        s += &format!("#SBATCH --time={t}\n");
    }
    if let Some(m) = mem {
        s += &format!("#SBATCH --mem={m}\n");
    }
    s += "# The shard count is passed explicitly: a resubmitted single index sees\n";
    s += "# SLURM_ARRAY_TASK_COUNT=1.\n";
    s += "set -euo pipefail\n";
    s += &format!(
        "exec '{}' batch run --manifest '{}' --out '{}' --shard \"${{SLURM_ARRAY_TASK_ID}}/{shards}\" --threads \"${{SLURM_CPUS_PER_TASK:-{cpus}}}\"\n",
        simrun.display(),
        manifest.display(),
        out.display()
    );
    s
}

/// The resubmit script: merges (which lists the missing shards) and submits
/// those indices of the array again.
pub fn resubmit_script(simrun: &Path, manifest: &Path, out: &Path, shards: usize) -> String {
    format!(
        "#!/usr/bin/env bash\n# Resubmits the shards that `simrun batch merge` lists as missing.\nset -euo pipefail\n'{s}' batch merge --manifest '{m}' --out '{o}' --shards {shards} >/dev/null || true\nlist=$(cat '{o}/missing_shards.txt')\nif [ -z \"$list\" ]; then echo 'grasplab: no shard is missing'; exit 0; fi\nexec sbatch --parsable --array=\"$list\" '{o}/slurm/array.sbatch'\n",
        s = simrun.display(),
        m = manifest.display(),
        o = out.display()
    )
}

/// What [`run_shard`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardRun {
    /// Items in the shard.
    pub items: usize,
    /// Items that already had a result (skipped).
    pub already_done: usize,
    /// Items run now.
    pub run: usize,
    /// Of those, failed.
    pub failed: usize,
}

/// Runs shard `i` of `n` of `batch` into `out` ([`prepare`]d first): every
/// item without a result, in id order, each record written atomically as
/// soon as it is done; `each(item, record)` is called after each.
pub fn run_shard(
    batch: &Batch,
    out: &Path,
    i: usize,
    n: usize,
    threads: usize,
    each: &mut dyn FnMut(&Item, &Record),
) -> Result<ShardRun, BatchError> {
    prepare(batch, out)?;
    let mine = batch.shard(i, n);
    let todo: Vec<&&Item> = mine
        .iter()
        .filter(|it| read_record(&record_path(out, &it.id)).is_none())
        .collect();
    let mut failed = 0;
    for it in &todo {
        let rec = batch.run_item(it, threads, out);
        if rec.status != "ok" {
            failed += 1;
        }
        crate::error::write_json(&record_path(out, &it.id), &rec)?;
        each(it, &rec);
    }
    Ok(ShardRun {
        items: mine.len(),
        already_done: mine.len() - todo.len(),
        run: todo.len(),
        failed,
    })
}

/// The items of shard `i` of `n` that have no result in `out` yet.
pub fn pending<'a>(batch: &'a Batch, out: &Path, i: usize, n: usize) -> Vec<&'a Item> {
    batch
        .shard(i, n)
        .into_iter()
        .filter(|it| read_record(&record_path(out, &it.id)).is_none())
        .collect()
}
