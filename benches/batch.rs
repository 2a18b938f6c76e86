//! Batches as a bench binary (BENCHMARKS.md): `tests/data/batch_small.ron`
//! (8 items: 2 objects × 2 thesis hands × 2 seeds, plan 2 grasps in 8
//! attempts, validate) run in-process through `grasplab::batch::run_shard`
//! into fresh folders: 1 shard on 1 and on 2 threads, 2 and 4 shards run one
//! after the other (2 threads each), and 2 shards at once (1 thread each, as
//! two 1-CPU array tasks on this 2-core machine). Reported: median wall time
//! of 3 runs, items/s, CPU use (process user + system time ÷ wall), and the
//! overhead of sharding (CPU time of all shards ÷ one shard's). The records
//! of every configuration are asserted equal (times, host, threads aside).
//! `cargo bench --bench batch` measures; `cargo test --benches` runs one item.

use grasplab::batch::{run_shard, Batch, Record};
use std::path::{Path, PathBuf};
use std::time::Instant;

mod common;
use common::median;

/// Process CPU time (user + system, all threads), s: `/proc/self/stat`.
fn cpu_s() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = s.rsplit_once(')').map(|x| x.1).unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    // Fields 14 and 15 of the file (utime, stime) are 12 and 13 after ")".
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn fresh(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grasplab-bench-batch-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn records(batch: &Batch, out: &Path) -> Vec<Record> {
    let (mut r, _) = grasplab::batch::collect(batch, out, None);
    for x in &mut r {
        x.provenance.wall_s = 0.0;
        x.provenance.threads = 0;
        if let Some(p) = &mut x.plan {
            p.time_s = 0.0;
            for g in &mut p.grasps {
                g.grasp.time_s = None;
            }
        }
        if let Some(v) = &mut x.validation {
            v.time_s = 0.0;
        }
    }
    r
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let batch = Batch::load(Path::new("tests/data/batch_small.ron")).unwrap();
    let reps = if bench { 3 } else { 1 };
    // (label, shards, threads per shard, shards at once)
    let configs: Vec<(&str, usize, usize, bool)> = if bench {
        vec![
            ("1 shard, 1 thread", 1, 1, false),
            ("1 shard, 2 threads", 1, 2, false),
            ("2 shards in turn, 2 threads", 2, 2, false),
            ("4 shards in turn, 2 threads", 4, 2, false),
            ("2 shards at once, 1 thread each", 2, 1, true),
        ]
    } else {
        vec![("1 of 8 shards, 1 thread", 8, 1, false)]
    };
    println!("| configuration | items | wall (median of {reps}) | items/s | CPU use | CPU s | CPU vs 1 shard on 2 threads |");
    println!("|---|---|---|---|---|---|---|");
    let mut reference: Option<Vec<Record>> = None;
    let mut base_cpu = None;
    for (label, shards, threads, parallel) in configs {
        let (mut walls, mut cpus) = (Vec::new(), Vec::new());
        let mut items = 0;
        for rep in 0..reps {
            let out = fresh(&format!("{shards}-{threads}-{parallel}-{rep}"));
            let (t0, c0) = (Instant::now(), cpu_s());
            let only = if bench { shards } else { 1 };
            if parallel {
                std::thread::scope(|s| {
                    for i in 0..shards {
                        let (b, o) = (&batch, &out);
                        s.spawn(move || {
                            run_shard(b, o, i, shards, threads, &mut |_, _| {}).unwrap()
                        });
                    }
                });
            } else {
                for i in 0..only {
                    run_shard(&batch, &out, i, shards, threads, &mut |_, _| {}).unwrap();
                }
            }
            walls.push(t0.elapsed().as_secs_f64());
            cpus.push(cpu_s() - c0);
            let r = records(&batch, &out);
            items = r.len();
            if bench {
                assert_eq!(items, batch.items.len(), "{label}: every item");
                match &reference {
                    None => reference = Some(r),
                    Some(x) => assert_eq!(&r, x, "{label}: the same records"),
                }
            }
            let _ = std::fs::remove_dir_all(&out);
        }
        let (w, c) = (median(walls), median(cpus));
        if label == "1 shard, 2 threads" {
            base_cpu = Some(c);
        }
        println!(
            "| {label} | {items} | {w:.2} s | {:.3} | {:.2} | {c:.2} | {} |",
            items as f64 / w,
            c / w,
            base_cpu
                .map(|b| format!("{:+.1} %", 100.0 * (c / b - 1.0)))
                .unwrap_or_else(|| "–".into())
        );
    }
}
