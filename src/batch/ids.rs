//! Items and their content ids: a manifest expanded into objects × hands ×
//! seeds, each item's id the SHA-256 of its content (see the module docs of
//! [`crate::batch`]), and the manifest hash.

use super::manifest::Manifest;
use crate::error::LoadError;
use crate::synthesis::planner::PlanSettings;
use sha2::{Digest, Sha256};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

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
                .map_err(|e| e.under("validate.protocol").in_file(file))?;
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
                ("length_unit", h.length_unit.unwrap_or(1.0)),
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
            let opts = crate::model::LoadOptions {
                package_root: root.as_deref(),
                root: h.root.as_deref(),
                palm: h.palm.as_deref(),
                mjcf_angle: h.mjcf_angle,
            };
            let (sources, hand_unit) = crate::model::hand::Hand::load_with(&p, &opts)
                .map(|hand| (hand.sources, hand.length_unit))
                .unwrap_or((Vec::new(), 1.0));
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
            hands.push((p, sha, h.length_unit.unwrap_or(hand_unit)));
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
        // The validation settings as hashed before protocols left their
        // length_unit to the hand (then 1 unless written; the item always
        // took the hand entry's): ids of existing manifests stay as they were.
        let validate_hashed = manifest.validate.clone().map(|mut v| {
            v.protocol.length_unit.get_or_insert(1.0);
            v
        });
        let mut items = Vec::new();
        let mut seen = BTreeSet::new();
        for (label, path, scale, osha) in &objects {
            for (hi, (hpath, hsha, unit)) in hands.iter().enumerate() {
                let h = &manifest.hands[hi];
                for &seed in &manifest.seeds {
                    let mut settings = serde_json::json!({
                        "plan": PlanSettings { seed, ..manifest.plan.clone() },
                        "validate": validate_hashed,
                        "length_unit": unit,
                        "object_scale": h.object_scale,
                        "contact": h.contact,
                        "package_root": h.package_root,
                    });
                    // Only when given: ids of manifests without them stay as they were.
                    for (k, v) in [("root", &h.root), ("palm", &h.palm)] {
                        if let Some(v) = v {
                            settings[k] = serde_json::json!(v);
                        }
                    }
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
}
