//! The experiment scenes as a bench binary with medians (BENCHMARKS.md): each
//! of the ten runs is planned `N` times after 2 warm-up runs; reported are the
//! medians of each stage's wall time (`StageReport::time_s`, the planner's own
//! clock: search + selection + the stage's final ε, no volume), of the whole run
//! and of the sum over all ten, plus the work counts (CCD sweeps, CCD
//! iterations, candidates, hull and quality evaluations) of one run.
//! `cargo bench --bench experiments` measures (N = 15); `cargo test --benches`
//! runs each scene once.

use grasplab::synthesis::scene::LoadedScene;
use std::path::Path;
use std::time::Instant;

mod common;
use common::median;

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let (warm, n) = if bench { (2, 15) } else { (0, 1) };
    let scenes: Vec<LoadedScene> =
        grasplab::synthesis::experiments::scene_files(Path::new("scenes/experiments"))
            .unwrap()
            .iter()
            .map(|p| LoadedScene::load(p).unwrap())
            .collect();
    println!("| run | stage | ε | median time | thesis time | CCD sweeps | CCD iterations | candidates | hull evals | quality evals | fingers searched |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let mut totals = vec![0.0; n];
    for s in &scenes {
        for _ in 0..warm {
            s.run(false).unwrap();
        }
        let mut stage_t = [Vec::new(), Vec::new()];
        let mut last = None;
        for t in totals.iter_mut() {
            let t0 = Instant::now();
            let r = s.run(false).unwrap();
            *t += t0.elapsed().as_secs_f64();
            for (k, st) in r.stages.iter().enumerate() {
                stage_t[k].push(st.time_s);
            }
            last = Some(r);
        }
        let r = last.unwrap();
        for (k, st) in r.stages.iter().enumerate() {
            let th = s
                .scene
                .thesis
                .map(|t| if k == 0 { t.0.time_s } else { t.1.time_s });
            println!(
                "| {} | {} | {:.4} | {:.1} ms | {} | {} | {} | {} | {} | {} | {} |",
                s.scene.name,
                st.stage,
                st.epsilon,
                1e3 * median(stage_t[k].clone()),
                th.map(|t| format!("{t:.2} s"))
                    .unwrap_or_else(|| "–".into()),
                st.ccd_sweeps,
                st.ccd_iterations,
                st.candidates,
                st.hull_evaluations,
                st.quality_evaluations,
                st.fingers_searched
            );
        }
    }
    println!(
        "\nall ten runs (planning, scenes loaded): median {:.3} s over {n} repetitions",
        median(totals)
    );
}
