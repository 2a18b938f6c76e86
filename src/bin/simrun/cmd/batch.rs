//! `simrun batch run|merge|slurm|report`: batches over a manifest (library:
//! `grasplab::batch`). Exit 2 for refused input (a manifest error, a bad
//! shard, a folder of another manifest, an unwritable folder); `merge` exits
//! 1 while items are missing.

use anyhow::{anyhow, bail, Result};
use grasplab::batch::report::{best_grasps, html, Picture};
use grasplab::batch::{
    collect, prepare, resolve_shard, resubmit_script, run_shard, sbatch_script, summarize,
    summary_csv, Batch, FolderStamp,
};
use grasplab::error::{write_file, write_json};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn load(manifest: &Path) -> Result<Batch> {
    let mut b = Batch::load(manifest)?;
    // The folder stamp names the manifest absolutely (report finds it).
    if let Ok(p) = std::fs::canonicalize(manifest) {
        b.file = p.display().to_string();
    }
    Ok(b)
}

/// `batch run`: this shard's items not yet done, each written atomically.
pub fn run(
    manifest: &Path,
    out: &Path,
    shard: Option<&str>,
    shard_count: Option<usize>,
    threads: Option<usize>,
) -> Result<u8> {
    let batch = load(manifest)?;
    let (i, n) = resolve_shard(shard, shard_count, &|k| std::env::var(k).ok())?;
    let threads = super::threads(threads)?;
    prepare(&batch, out)?;
    let todo = grasplab::batch::pending(&batch, out, i, n).len();
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(todo as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos}/{len} items  {per_sec}  ETA {eta}  {msg}",
            )
            .expect("a valid template"),
        );
        Some(b)
    } else {
        None
    };
    let t0 = Instant::now();
    let r = run_shard(&batch, out, i, n, threads, &mut |it, rec| {
        if rec.status != grasplab::batch::Status::Ok {
            let msg = format!(
                "simrun: item {} ({} × {}) failed: {}",
                rec.id,
                rec.object,
                rec.hand,
                rec.error.as_deref().unwrap_or("")
            );
            match &bar {
                Some(b) => b.println(msg),
                None => eprintln!("{msg}"),
            }
        }
        if let Some(b) = &bar {
            b.set_message(format!("{} × {}", it.object_label, it.hand_label));
            b.inc(1);
        }
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "shard {i}/{n}: {} items, {} already done, {} run ({} failed) in {dt:.1} s ({:.3} items/s) on {threads} threads",
        r.items,
        r.already_done,
        r.run,
        r.failed,
        if dt > 0.0 { r.run as f64 / dt } else { 0.0 }
    );
    Ok(0)
}

fn check_stamp(batch: &Batch, out: &Path) -> Result<()> {
    let stamp = out.join("batch.json");
    let text = std::fs::read_to_string(&stamp)
        .map_err(|e| anyhow!("{}: cannot read ({e}): not a batch folder", stamp.display()))?;
    let s: FolderStamp =
        serde_json::from_str(&text).map_err(|e| anyhow!("{}: {e}", stamp.display()))?;
    if s.manifest_hash != batch.hash {
        bail!(
            "{}: this folder holds results of a different manifest ({}): hash {}… ≠ {}…",
            out.display(),
            s.manifest,
            &s.manifest_hash[..12],
            &batch.hash[..12]
        );
    }
    Ok(())
}

fn shard_count(out: &Path, flag: Option<usize>) -> Option<usize> {
    flag.or_else(|| {
        std::fs::read_to_string(out.join("slurm").join("shards.txt"))
            .ok()?
            .trim()
            .parse()
            .ok()
    })
}

/// `batch merge`: coverage, `records.jsonl`, `summary.csv`, `summary.json`.
pub fn merge(manifest: &Path, out: &Path, shards: Option<usize>) -> Result<u8> {
    let batch = load(manifest)?;
    check_stamp(&batch, out)?;
    if shards == Some(0) {
        bail!("--shards: must be ≥ 1");
    }
    let (records, cov) = collect(&batch, out, shard_count(out, shards));
    let mut lines = String::new();
    for r in &records {
        lines += &serde_json::to_string(r)?;
        lines.push('\n');
    }
    write_file(&out.join("records.jsonl"), lines.as_bytes())?;
    let rows = summarize(&records);
    write_file(&out.join("summary.csv"), summary_csv(&rows).as_bytes())?;
    write_json(
        &out.join("summary.json"),
        &serde_json::json!({
            "manifest": batch.file,
            "manifest_hash": batch.hash,
            "coverage": cov,
            "rows": rows,
        }),
    )?;
    let list: Vec<String> = cov.missing_shards.iter().map(|s| s.to_string()).collect();
    write_file(
        &out.join("missing_shards.txt"),
        format!("{}\n", list.join(",")).as_bytes(),
    )?;
    println!(
        "{} of {} items merged into {}: {} failed, {} missing, {} stale",
        cov.done,
        cov.expected,
        out.join("records.jsonl").display(),
        cov.failed.len(),
        cov.missing.len(),
        cov.stale.len()
    );
    for (what, ids) in [
        ("failed", &cov.failed),
        ("missing", &cov.missing),
        ("stale", &cov.stale),
    ] {
        if !ids.is_empty() {
            println!("{what}: {}", ids.join(" "));
        }
    }
    if !cov.missing_shards.is_empty() {
        println!("missing shards: {}", list.join(","));
    }
    Ok(if cov.missing.is_empty() { 0 } else { 1 })
}

/// Options of `batch slurm`.
pub struct SlurmArgs<'a> {
    /// Shards (array tasks).
    pub shards: usize,
    /// `--partition`.
    pub partition: Option<&'a str>,
    /// `--time`.
    pub time: Option<&'a str>,
    /// CPUs per task (and `--threads`).
    pub cpus: usize,
    /// `--mem`.
    pub mem: Option<&'a str>,
    /// Run `sbatch`.
    pub submit: bool,
}

/// `batch slurm`: `DIR/slurm/array.sbatch`, `resubmit.sh`, `shards.txt`.
pub fn slurm(manifest: &Path, out: &Path, a: &SlurmArgs) -> Result<u8> {
    if a.shards == 0 {
        bail!("--shards: must be ≥ 1");
    }
    if a.cpus == 0 {
        bail!("--cpus: must be ≥ 1");
    }
    let batch = load(manifest)?;
    prepare(&batch, out)?;
    let sdir = out.join("slurm");
    std::fs::create_dir_all(sdir.join("logs"))
        .map_err(|e| anyhow!("{}: cannot create: {e}", sdir.display()))?;
    let abs = |p: &Path| -> Result<PathBuf> {
        std::fs::canonicalize(p).map_err(|e| anyhow!("{}: {e}", p.display()))
    };
    let simrun = abs(&std::env::current_exe()?)?;
    let (m, o) = (abs(manifest)?, abs(out)?);
    let name = if batch.manifest.name.is_empty() {
        "batch".to_string()
    } else {
        batch.manifest.name.clone()
    };
    let script = sdir.join("array.sbatch");
    write_file(
        &script,
        sbatch_script(
            &simrun,
            &m,
            &o,
            &name,
            a.shards,
            a.partition,
            a.time,
            a.cpus,
            a.mem,
        )
        .as_bytes(),
    )?;
    let resubmit = sdir.join("resubmit.sh");
    write_file(
        &resubmit,
        resubmit_script(&simrun, &m, &o, a.shards).as_bytes(),
    )?;
    {
        use std::os::unix::fs::PermissionsExt;
        for f in [&script, &resubmit] {
            std::fs::set_permissions(f, std::fs::Permissions::from_mode(0o755))
                .map_err(|e| anyhow!("{}: {e}", f.display()))?;
        }
    }
    write_file(
        &sdir.join("shards.txt"),
        format!("{}\n", a.shards).as_bytes(),
    )?;
    println!(
        "{} items in {} shards: {} (resubmit missing shards: {})",
        batch.items.len(),
        a.shards,
        script.display(),
        resubmit.display()
    );
    if a.submit {
        let o = std::process::Command::new("sbatch")
            .arg("--parsable")
            .arg(&script)
            .output()
            .map_err(|e| anyhow!("sbatch: cannot run ({e}); is Slurm installed?"))?;
        if !o.status.success() {
            bail!(
                "sbatch failed: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            );
        }
        println!(
            "submitted job {}",
            String::from_utf8_lossy(&o.stdout).trim()
        );
    }
    Ok(0)
}

/// `batch report`: `DIR/report.html`, self-contained.
pub fn report(
    out: &Path,
    manifest: Option<&Path>,
    pictures: usize,
    view: super::grasp::View,
) -> Result<u8> {
    let manifest: PathBuf = match manifest {
        Some(m) => m.to_path_buf(),
        None => {
            let stamp = out.join("batch.json");
            let text = std::fs::read_to_string(&stamp).map_err(|e| {
                anyhow!("{}: cannot read ({e}): not a batch folder", stamp.display())
            })?;
            let s: FolderStamp =
                serde_json::from_str(&text).map_err(|e| anyhow!("{}: {e}", stamp.display()))?;
            PathBuf::from(s.manifest)
        }
    };
    let batch = load(&manifest)?;
    check_stamp(&batch, out)?;
    let (records, cov) = collect(&batch, out, shard_count(out, None));
    let rows = summarize(&records);
    let mut pics = Vec::new();
    let best = best_grasps(&records, pictures);
    if !best.is_empty() {
        use grasplab::model::hand::{Hand, HandState};
        use grasplab::render::grasp::{grasp_scene, GraspMeshes};
        let r =
            grasplab::render::Renderer::new(grasplab::render::Backend::from_env(view.backend)?)?;
        eprintln!("simrun: rendering with {}", r.adapter_info);
        let mut last: Option<(String, String, Hand, grasplab::model::TriMesh)> = None;
        for (object, hand, seed, g) in &best {
            let Some(item) = batch
                .items
                .iter()
                .find(|it| &it.object_label == object && &it.hand_label == hand)
            else {
                continue;
            };
            if last.as_ref().is_none_or(|l| &l.0 != object || &l.1 != hand) {
                let entry = &batch.manifest.hands[item.hand];
                let h = Hand::load_with(
                    &item.hand_path,
                    &grasplab::model::LoadOptions {
                        package_root: item.package_root.as_deref(),
                        root: entry.root.as_deref(),
                        palm: entry.palm.as_deref(),
                        mjcf_angle: entry.mjcf_angle,
                    },
                )?;
                let m = grasplab::model::TriMesh::load(&item.object, item.scale)?;
                last = Some((object.clone(), hand.clone(), h, m));
            }
            let (_, _, h, m) = last.as_ref().expect("loaded");
            let meshes = GraspMeshes::new(h, m);
            let joints = h.named_joints(&g.grasp.joints);
            let spec = h.cone_spec();
            let mut scene = grasp_scene(
                h,
                &meshes,
                &HandState {
                    palm: *g.grasp.palm,
                    joints,
                },
                &grasplab::model::kinematics::IDENTITY,
                &[],
                spec,
                h.mu,
                0,
                view.size,
            );
            scene.msaa = view.msaa;
            let img = r.render(&scene)?;
            pics.push(Picture {
                object: object.clone(),
                hand: hand.clone(),
                caption: format!(
                    "rank {} (seed {seed}): ε {:.4}{}",
                    g.grasp.rank.unwrap_or(0),
                    g.grasp.epsilon.unwrap_or(0.0),
                    match g.success {
                        Some(true) => ", held",
                        Some(false) => ", dropped",
                        None => "",
                    }
                ),
                png: img.png()?,
            });
        }
    }
    let title = if batch.manifest.name.is_empty() {
        batch.file.clone()
    } else {
        batch.manifest.name.clone()
    };
    let page = html(&title, &rows, &records, &cov, &pics);
    let path = out.join("report.html");
    write_file(&path, page.as_bytes())?;
    println!(
        "{}: {} rows, {} pictures, {} failed, {} missing",
        path.display(),
        rows.len(),
        pics.len(),
        cov.failed.len(),
        cov.missing.len()
    );
    Ok(0)
}

/// Runs one shard's items not yet done (each result written atomically
/// to DIR/items/<id>.json).
#[derive(clap::Args)]
pub struct RunArgs {
    /// Batch manifest (RON).
    #[arg(long)]
    pub manifest: PathBuf,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Shard I/N (0-based I); default: $SLURM_ARRAY_TASK_ID of
    /// $SLURM_ARRAY_TASK_COUNT, or $JOB_COMPLETION_INDEX of --shard-count.
    #[arg(long)]
    pub shard: Option<String>,
    /// The shard count where the environment gives only the index.
    #[arg(long)]
    pub shard_count: Option<usize>,
    /// Worker threads per item (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Checks coverage and writes records.jsonl, summary.csv, summary.json
/// (exit 1 while items are missing).
#[derive(clap::Args)]
pub struct MergeArgs {
    /// Batch manifest (RON).
    #[arg(long)]
    pub manifest: PathBuf,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Shard count for listing missing shards (default: DIR/slurm/shards.txt).
    #[arg(long)]
    pub shards: Option<usize>,
}

/// Writes the sbatch script of a job array over the shards and a
/// resubmit script for missing shards; submits with --submit.
#[derive(clap::Args)]
pub struct SlurmCmd {
    /// Batch manifest (RON).
    #[arg(long)]
    pub manifest: PathBuf,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Array tasks.
    #[arg(long)]
    pub shards: usize,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task (Slurm syntax, e.g. 01:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per task (= threads).
    #[arg(long, default_value_t = 1)]
    pub cpus: usize,
    /// Memory per task (Slurm syntax, e.g. 4G).
    #[arg(long)]
    pub mem: Option<String>,
    /// Run sbatch.
    #[arg(long)]
    pub submit: bool,
}

/// Writes DIR/report.html: summary table, best grasps' pictures, failures.
#[derive(clap::Args)]
pub struct ReportArgs {
    /// Output folder of a batch.
    #[arg(long)]
    pub out: PathBuf,
    /// Manifest (default: the one recorded in DIR/batch.json).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    /// Pictures per object × hand.
    #[arg(long, default_value_t = 3)]
    pub pictures: usize,
    #[command(flatten)]
    pub view: super::FrameArgs,
}

/// Batches over a manifest: run a shard, merge, Slurm scripts, report
/// (docs/batches.md).
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    Run(RunArgs),
    Merge(MergeArgs),
    Slurm(SlurmCmd),
    Report(ReportArgs),
}

/// `simrun batch run|merge|slurm|report`.
pub fn exec(a: Args) -> Result<u8> {
    match a.action {
        Action::Run(a) => run(
            &a.manifest,
            &a.out,
            a.shard.as_deref(),
            a.shard_count,
            a.threads,
        ),
        Action::Merge(a) => merge(&a.manifest, &a.out, a.shards),
        Action::Slurm(a) => slurm(
            &a.manifest,
            &a.out,
            &SlurmArgs {
                shards: a.shards,
                partition: a.partition.as_deref(),
                time: a.time.as_deref(),
                cpus: a.cpus,
                mem: a.mem.as_deref(),
                submit: a.submit,
            },
        ),
        Action::Report(a) => report(&a.out, a.manifest.as_deref(), a.pictures, a.view.into()),
    }
}
