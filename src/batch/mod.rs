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
//!
//! Files by concern: [`manifest`], [`ids`] (items, content ids), [`record`],
//! [`item`] (running one), [`shard`], [`folder`], [`merge`], [`slurm`],
//! [`report`] (the HTML report).

pub mod folder;
pub mod ids;
pub mod item;
pub mod manifest;
pub mod merge;
pub mod record;
pub mod report;
pub mod shard;
pub mod slurm;

pub use folder::{prepare, read_record, record_path, FolderStamp};
pub use ids::{Batch, Item};
pub use manifest::{HandEntry, Manifest, ObjectEntry, SceneTemplate, ValidateSpec};
pub use merge::{collect, summarize, summary_csv, Coverage, SummaryRow};
pub use record::{
    git_commit, host, PlanSummary, Provenance, Record, RecordGrasp, SceneSummary, Status,
    ValidationSummary,
};
pub use shard::{pending, resolve_shard, run_shard, ShardRun};
pub use slurm::{resubmit_script, sbatch_script};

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
    Write(#[from] crate::error::IoError),
}
