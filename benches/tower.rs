//! The tower (scenes/tower.ron) as a bench binary with medians (BENCHMARKS.md).
//! Physics only (`--no-render`): the whole scene (in-process synthesis,
//! 16 pick-and-place carries, 2 s standing) run `N` times after one warm-up;
//! reported are the median wall time, the simulated time, their ratio
//! (× real time, one thread: rapier is built without its parallel feature)
//! and steps/s, and the falling-boxes scene the same way as a baseline.
//! With frames: one run at the scene's 640×480, 30 fps, shadows, when
//! `GRASPLAB_BENCH_FRAMES=1` (it takes minutes). Peak memory is the process's
//! VmHWM after the runs. `cargo bench --bench tower` measures (N = 5);
//! `cargo test --benches` runs the tower once, physics only.

use grasplab::scene::{run, RunOptions, Scene};
use std::path::Path;
use std::time::Instant;

mod common;
use common::median;

fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let l = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = l.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn measure(scene: &str, n: usize, warm: usize, no_render: bool) -> (f64, f64, u64) {
    let out = std::env::temp_dir().join(format!("grasplab-bench-{}", std::process::id()));
    let opts = RunOptions {
        out: out.clone(),
        no_render,
        fps: None,
        size: None,
        backend: None,
        quiet: true,
    };
    let mut times = Vec::new();
    let mut sim = 0.0;
    let mut steps = 0;
    for i in 0..warm + n {
        let t = Instant::now();
        let loaded = Scene::load(Path::new(scene)).expect("scene loads");
        let passed = run(&loaded, &opts).expect("scene runs");
        let dt = t.elapsed().as_secs_f64();
        assert!(passed, "{scene} failed its checks");
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap())
                .unwrap();
        sim = r["sim_time_s"].as_f64().unwrap();
        steps = r["steps"].as_u64().unwrap();
        if i >= warm {
            times.push(dt);
        }
    }
    let _ = std::fs::remove_dir_all(&out);
    (median(times), sim, steps)
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let (warm, n) = if bench { (1, 5) } else { (0, 1) };
    println!("| scene | mode | runs | median wall | simulated | × real time | steps/s |");
    println!("|---|---|---|---|---|---|---|");
    let mut rows = vec![("scenes/tower.ron", true)];
    if bench {
        rows.push(("scenes/falling_boxes.ron", true));
        rows.push(("scenes/pick_place.ron", true));
    }
    for (scene, no_render) in rows {
        let (wall, sim, steps) = measure(scene, n, warm, no_render);
        println!(
            "| {scene} | physics only | {n} | {wall:.3} s | {sim:.2} s | {:.1} | {:.0} |",
            sim / wall,
            steps as f64 / wall
        );
    }
    if std::env::var("GRASPLAB_BENCH_FRAMES").is_ok_and(|v| v == "1") {
        let (wall, sim, _) = measure("scenes/tower.ron", 1, 0, false);
        println!(
            "| scenes/tower.ron | 640×480 shadowed frames, 30 fps | 1 | {wall:.1} s | {sim:.2} s | {:.2} | |",
            sim / wall
        );
    }
    if let Some(mb) = peak_rss_mb() {
        println!("\npeak resident memory of this process: {mb:.0} MB");
    }
}
