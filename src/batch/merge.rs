//! Merging: every record of a folder read back, coverage against the
//! manifest, the per object × hand summary and `summary.csv`.

use super::folder::read_record;
use super::ids::Batch;
use super::record::{Record, Status};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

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
                if r.status != Status::Ok {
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
        if r.status != Status::Ok {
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
