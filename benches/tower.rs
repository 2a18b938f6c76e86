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
    let (wall, sim, steps, _) = measure_with(scene, n, warm, no_render, |_| {}, |_| {});
    (wall, sim, steps)
}

/// The tower with its trajectory written (`--states` as `ext`, or `--gltf`),
/// physics only: the median wall time and the file's size in bytes.
fn measure_output(n: usize, warm: usize, ext: &str) -> (f64, u64) {
    let file = std::env::temp_dir().join(format!("grasplab-bench-{}.{ext}", std::process::id()));
    let f = file.clone();
    let (wall, _, _, _) = measure_with(
        "scenes/tower.ron",
        n,
        warm,
        true,
        |_| {},
        move |o| {
            if ext == "glb" {
                o.gltf = Some(f.clone());
            } else {
                o.states = Some(f.clone());
            }
        },
    );
    let bytes = std::fs::metadata(&file).map_or(0, |m| m.len());
    let _ = std::fs::remove_file(&file);
    (wall, bytes)
}

/// As [`measure`], with the loaded scene changed by `edit` first; also
/// returns the result's checks (name → measured value).
fn measure_with(
    scene: &str,
    n: usize,
    warm: usize,
    no_render: bool,
    edit: impl Fn(&mut Scene),
    outputs: impl Fn(&mut RunOptions),
) -> (f64, f64, u64, Vec<(String, f64)>) {
    let out = std::env::temp_dir().join(format!("grasplab-bench-{}", std::process::id()));
    let mut opts = RunOptions {
        no_render,
        quiet: true,
        ..RunOptions::new(out.clone())
    };
    outputs(&mut opts);
    let mut times = Vec::new();
    let mut sim = 0.0;
    let mut steps = 0;
    let mut checks = Vec::new();
    for i in 0..warm + n {
        let t = Instant::now();
        let mut loaded = Scene::load(Path::new(scene)).expect("scene loads");
        edit(&mut loaded);
        let passed = run(&loaded, &opts).expect("scene runs");
        let dt = t.elapsed().as_secs_f64();
        assert!(passed, "{scene} failed its checks");
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap())
                .unwrap();
        sim = r["sim_time_s"].as_f64().unwrap();
        steps = r["steps"].as_u64().unwrap();
        checks = r["checks"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|c| {
                        (
                            c["name"].as_str().unwrap_or("?").to_string(),
                            c["value"].as_f64().unwrap_or(f64::NAN),
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        if i >= warm {
            times.push(dt);
        }
    }
    let _ = std::fs::remove_dir_all(&out);
    (median(times), sim, steps, checks)
}

/// Thesis Fig. 6.7 (scenes/falling_boxes.ron) with sleeping off and on,
/// here and in MuJoCo from PyPI (benches/py/mujoco_falling_boxes.py: the same
/// 500 boxes, sphere, floor, dt, friction and solver iterations), one process,
/// `n` runs each, medians; MuJoCo's time is measured inside Python around
/// `mj_step` (compile excluded). Skipped, saying so, without MuJoCo.
fn falling_boxes_peer(n: usize) {
    println!();
    println!(
        "| engine | sleeping | runs | median wall | lowest box centre | fastest body at the end |"
    );
    println!("|---|---|---|---|---|---|");
    for sleep in [false, true] {
        let (wall, _, _, checks) = measure_with(
            "scenes/falling_boxes.ron",
            n,
            1,
            true,
            |s| s.spec.world.sleep = sleep,
            |_| {},
        );
        let get = |k: &str| checks.iter().find(|c| c.0 == k).map_or(f64::NAN, |c| c.1);
        println!(
            "| rapier (simrun run) | {} | {n} | {wall:.3} s | {:.3} (during the run) | {:.3} |",
            if sleep { "on" } else { "off" },
            get("none_below"),
            get("all_at_rest")
        );
    }
    let python = bench_python();
    // MuJoCo's default (pyramidal) cones, then the settings under which it
    // holds a box on a slope as rapier and Coulomb do (`incline_peer`).
    for settings in ["pyramidal", "elliptic-noslip"] {
        let out = std::process::Command::new(&python)
            .args([
                "benches/py/mujoco_falling_boxes.py",
                &n.to_string(),
                settings,
            ])
            .output();
        match out {
            Ok(o) if o.status.success() => {
                let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("MuJoCo JSON");
                for r in v["rows"].as_array().into_iter().flatten() {
                    println!(
                        "| MuJoCo {} ({settings}) | {} | {n} | {:.3} s | {:.3} (at the end) | {:.3} |",
                        v["mujoco"].as_str().unwrap_or("?"),
                        if r["sleep"].as_bool() == Some(true) {
                            "on"
                        } else {
                            "off"
                        },
                        r["median_s"].as_f64().unwrap_or(f64::NAN),
                        r["lowest_z"].as_f64().unwrap_or(f64::NAN),
                        r["max_speed"].as_f64().unwrap_or(f64::NAN)
                    );
                    println!(
                        "|   boxes above z = −40 at 1, 2, …, 12 s | {} | | {} | | |",
                        if r["sleep"].as_bool() == Some(true) {
                            "on"
                        } else {
                            "off"
                        },
                        r["on_cap"]
                    );
                }
            }
            _ => println!(
                "grasplab: SKIPPED the MuJoCo falling boxes: {python} cannot run \
                 benches/py/mujoco_falling_boxes.py (python3 -m venv target/benchvenv && \
                 target/benchvenv/bin/pip install mujoco numpy)"
            ),
        }
    }
}

/// The Python with `mujoco` the peer rows run (`GRASPLAB_BENCH_PYTHON`, else
/// target/benchvenv).
fn bench_python() -> String {
    std::env::var("GRASPLAB_BENCH_PYTHON").unwrap_or_else(|_| "target/benchvenv/bin/python".into())
}

/// The known-answer case behind the falling boxes' difference
/// (`grasplab::physics::known::Incline`: a unit box on a slope, μ 0.5, the
/// falling boxes' world): rapier here, MuJoCo with both cone settings
/// (benches/py/mujoco_incline.py). Coulomb: held below 26.57°, sliding at
/// g (sin θ − μ cos θ) above.
fn incline_peer() {
    use grasplab::physics::known::Incline;
    println!();
    println!("| engine | slope | simulated | slid | speed at the end | acceleration (2nd half) | Coulomb |");
    println!("|---|---|---|---|---|---|---|");
    let angles = [
        (10.0, 5.0),
        (20.0, 5.0),
        (25.0, 5.0),
        (30.0, 1.0),
        (40.0, 1.0),
    ];
    for (angle_deg, duration) in angles {
        let r = Incline {
            angle_deg,
            duration,
            ..Incline::default()
        }
        .run()
        .expect("the incline runs");
        println!(
            "| rapier | {angle_deg}° | {duration} s | {:.4} cm | {:.4} cm/s | {:.3} cm/s² | {:.3} cm/s² |",
            r.displacement, r.speed, r.acceleration, r.expected_acceleration
        );
    }
    // MuJoCo's rows of both cases, one run of the script.
    let python = bench_python();
    let peer: Option<serde_json::Value> = match std::process::Command::new(&python)
        .arg("benches/py/mujoco_incline.py")
        .output()
    {
        Ok(o) if o.status.success() => {
            Some(serde_json::from_slice(&o.stdout).expect("MuJoCo JSON"))
        }
        _ => None,
    };
    match &peer {
        Some(v) => {
            for r in v["rows"].as_array().into_iter().flatten() {
                let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
                println!(
                    "| MuJoCo {} ({}) | {}° | {} s | {:.4} cm | {:.4} cm/s | {:.3} cm/s² | {:.3} cm/s² |",
                    v["mujoco"].as_str().unwrap_or("?"),
                    r["settings"].as_str().unwrap_or("?"),
                    f("angle_deg"),
                    f("duration_s"),
                    f("displacement"),
                    f("speed"),
                    f("acceleration"),
                    f("expected_acceleration")
                );
            }
        }
        _ => println!(
            "grasplab: SKIPPED the MuJoCo incline: {python} cannot run benches/py/mujoco_incline.py"
        ),
    }
    // A column of boxes dropped flat onto the floor (`Column`): by symmetry
    // it lands and stands (no sideways motion, no turn).
    use grasplab::physics::known::Column;
    println!();
    println!("| engine | column | largest sideways move | largest turn | top box centre (standing: n − ½) |");
    println!("|---|---|---|---|---|");
    for count in [1, 2, 5, 20] {
        let r = Column {
            count,
            ..Column::default()
        }
        .run()
        .expect("the column runs");
        println!(
            "| rapier | {count} boxes | {:.4} cm | {:.2}° | {:.2} cm |",
            r.moved_sideways, r.turned_deg, r.top
        );
    }
    if let Some(v) = &peer {
        for r in v["column"].as_array().into_iter().flatten() {
            let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
            println!(
                "| MuJoCo {} ({}) | {} boxes | {:.4} cm | {:.2}° | {:.2} cm |",
                v["mujoco"].as_str().unwrap_or("?"),
                r["settings"].as_str().unwrap_or("?"),
                f("count"),
                f("moved_sideways"),
                f("turned_deg"),
                f("top")
            );
        }
    }
    // The box resting on the sphere (`BoxOnCap`): Coulomb keeps it on the
    // cap; the angle of its centre from the top after each second.
    use grasplab::physics::known::BoxOnCap;
    println!();
    println!(
        "| engine | start | angle from the top at 1, 2, … 10 s (Coulomb: stays near the start) |"
    );
    println!("|---|---|---|");
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|a| format!("{a:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for angle_deg in [5.0, 10.0, 15.0, 20.0] {
        let a = BoxOnCap {
            angle_deg,
            ..BoxOnCap::default()
        }
        .run();
        println!("| rapier | {angle_deg}° | {} |", fmt(&a));
    }
    if let Some(v) = &peer {
        for r in v["cap"].as_array().into_iter().flatten() {
            let a: Vec<f64> = r["angles"]
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(|x| x.as_f64())
                .collect();
            println!(
                "| MuJoCo {} ({}) | {}° | {} |",
                v["mujoco"].as_str().unwrap_or("?"),
                r["settings"].as_str().unwrap_or("?"),
                r["angle_deg"].as_f64().unwrap_or(f64::NAN),
                fmt(&a)
            );
        }
    }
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
    if bench {
        // What writing the trajectory costs: the same tower, physics only,
        // with a states file (one sample per frame step) or an animated glTF.
        println!();
        println!("| tower, physics only, writing | runs | median wall | file size |");
        println!("|---|---|---|---|");
        for ext in ["jsonl", "npz", "glb"] {
            let (wall, bytes) = measure_output(n, warm, ext);
            println!(
                "| {} | {n} | {wall:.3} s | {:.1} MB |",
                if ext == "glb" {
                    "--gltf out.glb".to_string()
                } else {
                    format!("--states out.{ext}")
                },
                bytes as f64 / 1e6
            );
        }
        falling_boxes_peer(n);
        incline_peer();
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
