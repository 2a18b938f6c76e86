//! Shards: which items a shard runs, which shard a process is (flag, Slurm,
//! Kubernetes variables), and running a shard with resume.

use super::folder::{prepare, read_record, record_path};
use super::ids::{Batch, Item};
use super::record::{Record, Status};
use super::BatchError;
use std::path::Path;

impl Batch {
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
}

/// A shard `I/N` from `--shard`, else `SLURM_ARRAY_TASK_ID` (with
/// `count`, else `SLURM_ARRAY_TASK_COUNT`), else `JOB_COMPLETION_INDEX`
/// (Kubernetes indexed jobs; needs `count`); `(0, 1)` when none is set.
pub fn resolve_shard(
    flag: Option<&str>,
    count: Option<usize>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(usize, usize), BatchError> {
    shard_from(flag, count, env)
}

fn shard_from(
    flag: Option<&str>,
    count: Option<usize>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(usize, usize), BatchError> {
    let bad = |m: String| BatchError::Shard(m);
    let parse = |what: &str, s: &str| -> Result<usize, BatchError> {
        s.trim()
            .parse::<usize>()
            .map_err(|_| bad(format!("{what}: {s:?} is not a whole number")))
    };
    let (i, n, what) = if let Some(f) = flag {
        let (a, b) = f
            .split_once('/')
            .ok_or_else(|| bad(format!("--shard {f:?}: expected I/N (0-based I)")))?;
        (parse("--shard", a)?, parse("--shard", b)?, "--shard")
    } else if let Some(id) = env("SLURM_ARRAY_TASK_ID") {
        let n = match count {
            Some(n) => n,
            None => parse(
                "SLURM_ARRAY_TASK_COUNT",
                &env("SLURM_ARRAY_TASK_COUNT").ok_or_else(|| {
                    bad("SLURM_ARRAY_TASK_ID is set but not SLURM_ARRAY_TASK_COUNT: give --shard-count".into())
                })?,
            )?,
        };
        (parse("SLURM_ARRAY_TASK_ID", &id)?, n, "SLURM_ARRAY_TASK_ID")
    } else if let Some(id) = env("JOB_COMPLETION_INDEX") {
        let n = count.ok_or_else(|| {
            bad("JOB_COMPLETION_INDEX is set: give the shard count (--shard-count)".into())
        })?;
        (
            parse("JOB_COMPLETION_INDEX", &id)?,
            n,
            "JOB_COMPLETION_INDEX",
        )
    } else {
        (0, count.unwrap_or(1), "--shard-count")
    };
    if n == 0 {
        return Err(bad(format!("{what}: the shard count must be ≥ 1")));
    }
    if i >= n {
        return Err(bad(format!(
            "{what}: shard {i} of {n} does not exist (shards are 0..{})",
            n - 1
        )));
    }
    Ok((i, n))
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
        if rec.status != Status::Ok {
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
