//! The output folder: its stamp (which manifest it holds), the per-item
//! record files.

use super::ids::Batch;
use super::record::Record;
use super::BatchError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
