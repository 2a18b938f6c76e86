//! `simrun quality --jsonl` as a bench binary (BENCHMARKS.md): N grasps of 20
//! PF contacts (μ 0.5, 8 cone edges, no volume) at seeded random points of
//! the unit sphere with inward normals, one per line; the binary on 1 and on
//! 2 threads (median of 3 wall times, process start included), grasps/s per
//! core; and the baseline the field uses — scipy's Qhull ε per grasp
//! (benches/py/qhull_epsilon.py, single-threaded) — on the first M grasps of
//! the same file, with the largest |ε − ε_scipy| over them. Without python3
//! + numpy + scipy the baseline says SKIPPED. `cargo bench --bench
//! quality_jsonl` measures; `cargo test --benches` runs 20 grasps once.

use grasplab::util::SplitMix64;
use std::process::Command;
use std::time::Instant;

mod common;
use common::median;

fn unit(r: &mut SplitMix64) -> [f64; 3] {
    loop {
        let v = [0, 1, 2].map(|_| 2.0 * r.next_f64() - 1.0);
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.1 && n <= 1.0 {
            return v.map(|x| x / n);
        }
    }
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let (n, m, reps) = if bench { (5000, 500, 3) } else { (20, 20, 1) };
    let mut rng = SplitMix64::new(7);
    let mut text = String::new();
    for _ in 0..n {
        let cs: Vec<serde_json::Value> = (0..20)
            .map(|_| {
                let p = unit(&mut rng);
                // A tangent: any vector across the normal.
                let a = if p[0].abs() < 0.9 {
                    [1.0, 0.0, 0.0]
                } else {
                    [0.0, 1.0, 0.0]
                };
                let t = [
                    a[1] * p[2] - a[2] * p[1],
                    a[2] * p[0] - a[0] * p[2],
                    a[0] * p[1] - a[1] * p[0],
                ];
                serde_json::json!({"p": p, "n": p.map(|x| -x), "t": t})
            })
            .collect();
        text += &serde_json::json!({"contacts": cs, "model": "PF", "mu": 0.5, "cone_edges": 8, "volume": false})
            .to_string();
        text.push('\n');
    }
    let file = std::env::temp_dir().join(format!(
        "grasplab-bench-quality-{}.jsonl",
        std::process::id()
    ));
    std::fs::write(&file, &text).unwrap();
    let exe = env!("CARGO_BIN_EXE_simrun");
    let mut ours: Vec<f64> = Vec::new();
    println!("| run | grasps | wall (median of {reps}) | grasps/s | grasps/s per core |");
    println!("|---|---|---|---|---|");
    let mut per_core_1 = 0.0;
    for threads in [1usize, 2] {
        let mut t = Vec::new();
        for _ in 0..reps {
            let t0 = Instant::now();
            let o = Command::new(exe)
                .args([
                    "quality",
                    "--jsonl",
                    file.to_str().unwrap(),
                    "--threads",
                    &threads.to_string(),
                ])
                .output()
                .unwrap();
            t.push(t0.elapsed().as_secs_f64());
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            ours = String::from_utf8_lossy(&o.stdout)
                .lines()
                .map(|l| {
                    serde_json::from_str::<serde_json::Value>(l).unwrap()["epsilon"]
                        .as_f64()
                        .unwrap()
                })
                .collect();
            assert_eq!(ours.len(), n);
        }
        let w = median(t);
        let rate = n as f64 / w;
        if threads == 1 {
            per_core_1 = rate;
        }
        println!(
            "| simrun quality --jsonl, {threads} thread(s) | {n} | {w:.3} s | {rate:.0} | {:.0} |",
            rate / threads as f64
        );
    }
    let python = std::env::var("GRASPLAB_PYTHON").unwrap_or_else(|_| "python3".into());
    let py = Command::new(&python)
        .args([
            "benches/py/qhull_epsilon.py",
            file.to_str().unwrap(),
            &m.to_string(),
        ])
        .output();
    match py {
        Ok(o) if o.status.success() => {
            let v: serde_json::Value =
                serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
            let secs = v["seconds"].as_f64().unwrap();
            let eps: Vec<f64> = v["epsilons"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let worst = eps
                .iter()
                .zip(&ours)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let fc = eps.iter().filter(|e| **e > 0.0).count();
            let rate = m as f64 / secs;
            println!("| scipy ConvexHull ε (Qhull), 1 thread | {m} | {secs:.3} s (in-process) | {rate:.0} | {rate:.0} |");
            println!();
            println!(
                "per core: simrun {per_core_1:.0} grasps/s vs scipy {rate:.0} → **{:.0}×**; largest |ε − ε_scipy| over {m} grasps ({fc} force closure): {worst:.2e}",
                per_core_1 / rate
            );
            assert!(worst < 1e-9, "ε agrees with Qhull's");
        }
        Ok(o) => println!(
            "grasplab: SKIPPED the scipy baseline: {}",
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or("python3 failed")
        ),
        Err(e) => println!("grasplab: SKIPPED the scipy baseline: python3 not runnable ({e})"),
    }
    let _ = std::fs::remove_file(&file);
}
