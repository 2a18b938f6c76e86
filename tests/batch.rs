//! `simrun batch` and `simrun quality --jsonl`: shards merged equal one
//! process, a removed result is redone alone (resume), shards from the Slurm
//! and Kubernetes environment variables, provenance, the summary, the
//! self-contained report (checked in headless Chromium where installed), and
//! bad input refused with exit 2. The real-Slurm run is scripts/slurm-test.sh.

mod common;

use common::{repo, simrun, write};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// 1 object × 2 hands × 2 seeds = 4 items, planned (4 attempts) and validated
/// with short pushes.
fn tiny_manifest(dir: &Path) -> String {
    write(
        dir,
        "tiny.ron",
        &format!(
            r#"(name: "tiny",
  objects: [(path: "{}")],
  hands: [(path: "{}", length_unit: 100.0), (path: "{}", length_unit: 100.0)],
  plan: (grasps: 2, attempts: 4, steps: Some(4)),
  validate: Some((protocol: (duration: 0.25, settle: 0.1), drive: kinematic)),
  seeds: [0, 1])"#,
            repo("objects/sphere.stl"),
            repo("hands/rowdy.ron"),
            repo("hands/three_finger.ron")
        ),
    )
}

fn run_ok(args: &[&str]) -> String {
    common::simrun_ok(args)
}

/// records.jsonl without the fields that depend on time, host or threads.
fn records(dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("records.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut r: Value = serde_json::from_str(l).unwrap();
            for k in ["wall_s", "host", "threads"] {
                r["provenance"].as_object_mut().unwrap().remove(k);
            }
            for k in ["plan", "validation"] {
                if let Some(o) = r[k].as_object_mut() {
                    o.remove("time_s");
                }
            }
            if let Some(gs) = r["plan"]["grasps"].as_array_mut() {
                for g in gs {
                    g.as_object_mut().unwrap().remove("time_s");
                }
            }
            r
        })
        .collect()
}

fn items(dir: &Path) -> Vec<PathBuf> {
    common::files_in(&dir.join("items"))
}

#[test]
fn shards_resume_and_merge_equal_one_process() {
    let d = common::fresh_dir("batch-shards");
    let m = tiny_manifest(&d);
    let (sharded, single) = (d.join("sharded"), d.join("single"));
    let (s, o) = (sharded.to_str().unwrap(), single.to_str().unwrap());
    run_ok(&[
        "batch",
        "run",
        "--manifest",
        &m,
        "--out",
        s,
        "--shard",
        "0/2",
    ]);
    // Half done: merge lists the missing items and their shard, exit 1.
    let (code, out, _) = simrun(&[
        "batch",
        "merge",
        "--manifest",
        &m,
        "--out",
        s,
        "--shards",
        "2",
    ]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("2 of 4 items"), "{out}");
    assert!(out.contains("missing shards: 1"), "{out}");
    run_ok(&[
        "batch",
        "run",
        "--manifest",
        &m,
        "--out",
        s,
        "--shard",
        "1/2",
    ]);
    run_ok(&["batch", "merge", "--manifest", &m, "--out", s]);
    run_ok(&[
        "batch",
        "run",
        "--manifest",
        &m,
        "--out",
        o,
        "--shard",
        "0/1",
        "--threads",
        "1",
    ]);
    run_ok(&["batch", "merge", "--manifest", &m, "--out", o]);
    let (a, b) = (records(&sharded), records(&single));
    assert_eq!(a.len(), 4);
    let ids: std::collections::BTreeSet<&str> =
        a.iter().map(|r| r["id"].as_str().unwrap()).collect();
    assert_eq!(ids.len(), 4, "one record per item");
    assert_eq!(a, b, "2 shards on 2 threads = one process on 1 thread");
    for r in &a {
        assert_eq!(r["status"], "ok", "{r}");
        assert!(r["plan"]["grasps_found"].as_u64().unwrap() >= 1, "{r}");
        assert!(r["validation"]["validated"].as_u64().unwrap() >= 1, "{r}");
    }
    // Provenance: the manifest hash of the folder, the build's commit, the host.
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(sharded.join("summary.json")).unwrap())
            .unwrap();
    let raw: Value = serde_json::from_str(
        std::fs::read_to_string(sharded.join("records.jsonl"))
            .unwrap()
            .lines()
            .next()
            .unwrap(),
    )
    .unwrap();
    let p = &raw["provenance"];
    assert_eq!(p["manifest_hash"], summary["manifest_hash"]);
    assert_eq!(p["grasplab_version"], env!("CARGO_PKG_VERSION"));
    if Path::new(env!("CARGO_MANIFEST_DIR")).join(".git").exists() {
        let c = p["git_commit"].as_str().unwrap_or("");
        assert!(
            c.len() == 40 && c.chars().all(|x| x.is_ascii_hexdigit()),
            "{p}"
        );
    }
    assert!(!p["host"].as_str().unwrap().is_empty());
    assert!(p["wall_s"].as_f64().unwrap() > 0.0);
    assert_eq!(p["settings_hash"].as_str().unwrap().len(), 16);
    // summary.csv: one row per object × hand.
    let csv = std::fs::read_to_string(sharded.join("summary.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("object,hand,items,failed,grasps_found,best_epsilon,success_rate"));
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(lines[1].contains(",2,0,"), "2 seeds, none failed: {csv}");
    // Resume: a removed result is redone, alone, and comes out the same.
    let files = items(&single);
    std::fs::remove_file(&files[2]).unwrap();
    let out = run_ok(&["batch", "run", "--manifest", &m, "--out", o]);
    assert!(out.contains("3 already done, 1 run"), "{out}");
    run_ok(&["batch", "merge", "--manifest", &m, "--out", o]);
    assert_eq!(records(&single), b, "the redone item is the same");
    // The shard from Slurm's and Kubernetes' variables.
    let envrun = |vars: &[(&str, &str)], extra: &[&str], dir: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_simrun"));
        c.args([
            "batch",
            "run",
            "--manifest",
            &m,
            "--out",
            dir.to_str().unwrap(),
        ])
        .args(extra)
        .env("XDG_RUNTIME_DIR", common::runtime_dir())
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX");
        for (k, v) in vars {
            c.env(k, v);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let (e1, e2) = (d.join("slurm-env"), d.join("k8s-env"));
    let out = envrun(
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ],
        &[],
        &e1,
    );
    assert!(out.starts_with("shard 1/2: 2 items"), "{out}");
    let out = envrun(
        &[("JOB_COMPLETION_INDEX", "0")],
        &["--shard-count", "2"],
        &e2,
    );
    assert!(out.starts_with("shard 0/2: 2 items"), "{out}");
    // The two environment shards hold exactly the sharded run's files.
    let names = |dir: &Path| -> Vec<String> {
        items(dir)
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect()
    };
    let mut both = names(&e1);
    both.extend(names(&e2));
    both.sort();
    assert_eq!(both, names(&sharded));
}

#[test]
fn a_manifest_without_a_drive_validates_each_hand_on_its_own() {
    // `validate` without `drive`: auto — the thesis hand kinematic, the URDF
    // robot (every joint rated) on its servos, as `simrun validate` would.
    let d = common::fresh_dir("batch-auto-drive");
    let m = write(
        &d,
        "auto.ron",
        &format!(
            r#"(name: "auto",
  objects: [(path: "{}")],
  hands: [(path: "{}", length_unit: 100.0),
          (path: "{}", length_unit: 1.0, object_scale: 0.009)],
  plan: (grasps: 1, attempts: 4, steps: Some(4)),
  validate: Some((protocol: (duration: 0.25, settle: 0.1))),
  seeds: [0])"#,
            repo("objects/sphere.stl"),
            repo("hands/rowdy.ron"),
            repo("hands/robot16/robot16.urdf")
        ),
    );
    let out = d.join("out");
    let o = out.to_str().unwrap();
    run_ok(&["batch", "run", "--manifest", &m, "--out", o]);
    run_ok(&["batch", "merge", "--manifest", &m, "--out", o]);
    let mut drives: Vec<(String, String)> = records(&out)
        .iter()
        .map(|r| {
            (
                r["hand_name"].as_str().unwrap_or_default().to_string(),
                r["validation"]["drive"]
                    .as_str()
                    .unwrap_or_default()
                    .to_string(),
            )
        })
        .collect();
    drives.sort();
    assert_eq!(
        drives,
        [
            ("robot16".to_string(), "actuated".to_string()),
            ("rowdy".to_string(), "kinematic".to_string())
        ],
        "{drives:?}"
    );
}

#[test]
fn bad_batch_input_is_refused_with_exit_2_and_failed_items_do_not_stop_the_rest() {
    let d = common::fresh_dir("batch-bad");
    let m = tiny_manifest(&d);
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let refused = |args: &[&str], what: &str| {
        let (code, stdout, err) = simrun(args);
        assert_eq!(code, 2, "{args:?}: {stdout}\n{err}");
        assert!(err.contains(what), "{args:?}: {err:?} lacks {what:?}");
        assert_eq!(err.lines().count(), 1, "one line: {err}");
    };
    refused(
        &[
            "batch",
            "run",
            "--manifest",
            &m,
            "--out",
            o,
            "--shard",
            "5/4",
        ],
        "shard 5 of 4 does not exist",
    );
    refused(
        &["batch", "run", "--manifest", &m, "--out", o, "--shard", "x"],
        "expected I/N",
    );
    assert!(!out.exists(), "nothing written for a refused shard");
    // A manifest error names the file and the place.
    let bad = write(
        &d,
        "bad.ron",
        r#"(objects: [(path: "nothing/*.stl")], hands: [(path: "h.ron")])"#,
    );
    refused(
        &["batch", "run", "--manifest", &bad, "--out", o],
        "bad.ron: objects[0].path",
    );
    let typo = write(&d, "typo.ron", "(objects: [], hands: [], plann: ())");
    refused(
        &["batch", "run", "--manifest", &typo, "--out", o],
        "typo.ron",
    );
    // An unwritable folder (a path under a regular file).
    let file = write(&d, "plain.txt", "x");
    refused(
        &[
            "batch",
            "run",
            "--manifest",
            &m,
            "--out",
            &format!("{file}/out"),
        ],
        "cannot create",
    );
    // A folder written from one manifest refuses another.
    let corrupt_dir = d.join("objs");
    std::fs::create_dir_all(&corrupt_dir).unwrap();
    std::fs::copy(repo("objects/sphere.stl"), corrupt_dir.join("a_sphere.stl")).unwrap();
    std::fs::write(corrupt_dir.join("b_broken.stl"), b"solid x\nfacet oops\n").unwrap();
    let mixed = write(
        &d,
        "mixed.ron",
        &format!(
            r#"(objects: [(path: "objs/*.stl")], hands: [(path: "{}", length_unit: 100.0)],
  plan: (grasps: 1, attempts: 2, steps: Some(4)))"#,
            repo("hands/rowdy.ron")
        ),
    );
    run_ok(&["batch", "run", "--manifest", &mixed, "--out", o]);
    refused(
        &["batch", "run", "--manifest", &m, "--out", o],
        "different manifest",
    );
    refused(
        &["batch", "merge", "--manifest", &m, "--out", o],
        "different manifest",
    );
    // The broken mesh failed alone; merge lists it, the sphere is fine.
    let (code, stdout, _) = simrun(&["batch", "merge", "--manifest", &mixed, "--out", o]);
    assert_eq!(code, 0, "complete, with a failure: {stdout}");
    assert!(
        stdout.contains("2 of 2 items") && stdout.contains("1 failed"),
        "{stdout}"
    );
    let recs = records(&out);
    let broken = recs
        .iter()
        .find(|r| r["object"] == "objs/b_broken.stl")
        .unwrap();
    assert_eq!(broken["status"], "failed");
    assert!(
        broken["error"].as_str().unwrap().contains("b_broken.stl"),
        "{broken}"
    );
    let ok = recs
        .iter()
        .find(|r| r["object"] == "objs/a_sphere.stl")
        .unwrap();
    assert_eq!(ok["status"], "ok", "{ok}");
}

#[test]
fn the_report_is_self_contained_and_loads_in_headless_chromium() {
    let d = common::fresh_dir("batch-report");
    let m = tiny_manifest(&d);
    let out = d.join("out");
    let o = out.to_str().unwrap();
    run_ok(&["batch", "run", "--manifest", &m, "--out", o]);
    run_ok(&["batch", "merge", "--manifest", &m, "--out", o]);
    let stdout = run_ok(&["batch", "report", "--out", o, "--size", "320x240"]);
    assert!(stdout.contains("2 rows"), "{stdout}");
    // Up to 3 best grasps per object × hand, over both seeds.
    let recs = records(&out);
    let mut expected = 0;
    for hand in ["rowdy.ron", "three_finger.ron"] {
        let n: u64 = recs
            .iter()
            .filter(|r| r["hand"].as_str().unwrap().ends_with(hand))
            .map(|r| r["plan"]["grasps_found"].as_u64().unwrap())
            .sum();
        expected += n.min(3) as usize;
    }
    assert!(expected >= 2, "grasps to show");
    assert!(stdout.contains(&format!("{expected} pictures")), "{stdout}");
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("<table id=\"summary\">"));
    // The plots of ε against validated success, inline SVG with axes.
    assert!(page.contains("<div id=\"plots\">"), "a plots section");
    assert!(page.matches("<svg").count() >= 1 && page.contains("ROC AUC"));
    let joined = page.replace('\n', "");
    assert!(joined.contains("ε vs validated success") && joined.contains(">held<"));
    assert!(joined.contains("grasps held per push direction") && joined.contains("+z (n="));
    let images = page.matches("src=\"data:image/png;base64,").count();
    assert_eq!(images, expected);
    assert!(
        !page.contains("src=\"http") && !page.contains("href=\"http"),
        "nothing fetched"
    );
    let chromium = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    let Some(chromium) = chromium else {
        eprintln!(
            "grasplab: SKIPPED the Chromium half of the report test: no chromium installed \
             (scripts/test.sh installs Debian's chromium when run as root)"
        );
        return;
    };
    let url = format!("file://{}", out.join("report.html").display());
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("batch-report.png");
    let base = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--allow-file-access-from-files",
    ];
    let dom = Command::new(chromium)
        .args(base)
        .args(["--virtual-time-budget=3000", "--dump-dom", &url])
        .env("XDG_RUNTIME_DIR", common::runtime_dir())
        .output()
        .unwrap();
    let html = String::from_utf8_lossy(&dom.stdout);
    assert!(
        html.contains("<table id=\"summary\">"),
        "the rendered DOM has the table: {}",
        String::from_utf8_lossy(&dom.stderr)
    );
    // The page's own script counts the images that decoded (naturalWidth > 0).
    assert!(
        html.contains(&format!("data-images-ok=\"{expected}\"")),
        "{expected} images decoded: {}",
        &html[..html.len().min(400)]
    );
    let s = Command::new(chromium)
        .args(base)
        .args([
            "--window-size=1200,900",
            &format!("--screenshot={}", shot.display()),
            &url,
        ])
        .env("XDG_RUNTIME_DIR", common::runtime_dir())
        .output()
        .unwrap();
    assert!(
        shot.exists(),
        "screenshot: {}",
        String::from_utf8_lossy(&s.stderr)
    );
    eprintln!("batch report screenshot: {}", shot.display());
}

#[test]
fn quality_jsonl_answers_each_line_in_order_like_single_calls() {
    let d = common::fresh_dir("quality-jsonl");
    let files = [
        "tests/data/tetra_pf.json",
        "tests/data/antipodal_pf.json",
        "tests/data/antipodal_sfce.json",
        "tests/data/cube7_fpc.json",
    ];
    let mut lines = Vec::new();
    for f in files {
        let v: Value = serde_json::from_str(&std::fs::read_to_string(repo(f)).unwrap()).unwrap();
        lines.push(v.to_string());
    }
    // Line 3 is broken, line 4 blank (skipped); the rest go on in order.
    lines.insert(2, "{\"contacts\": [".into());
    lines.insert(3, String::new());
    let input = write(&d, "in.jsonl", &(lines.join("\n") + "\n"));
    let out = run_ok(&["quality", "--jsonl", &input, "--threads", "2"]);
    let rows: Vec<Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 5);
    assert_eq!(rows[2]["line"], 3);
    assert!(
        rows[2]["error"]
            .as_str()
            .unwrap()
            .contains("in.jsonl: line 3"),
        "{}",
        rows[2]
    );
    let expect_lines = [1, 2, 5, 6];
    for (k, f) in [0, 1, 3, 4].into_iter().zip(files) {
        let one: Value = serde_json::from_str(&run_ok(&["quality", &repo(f)])).unwrap();
        let r = &rows[k];
        assert_eq!(
            r["line"],
            expect_lines[[0, 1, 3, 4].iter().position(|x| *x == k).unwrap()]
        );
        for key in ["force_closure", "epsilon", "volume", "rank", "n_wrenches"] {
            assert_eq!(r[key], one[key], "{f}: {key}");
        }
    }
}

#[test]
fn a_task_scene_writes_an_animated_preview() {
    let d = common::fresh_dir("video");
    let out = d.join("pp");
    let gif = d.join("preview.gif");
    let o = out.to_str().unwrap();
    let g = gif.to_str().unwrap();
    let scene = repo("scenes/pick_place.ron");
    let stdout = run_ok(&[
        "run", &scene, "--out", o, "--size", "160x120", "--fps", "10", "-q", "--video", g,
    ]);
    let frames = std::fs::read_dir(out.join("frames")).unwrap().count();
    assert!(
        stdout.contains(&format!("preview.gif: {frames} frames")),
        "{stdout}"
    );
    // A GIF of every frame (fewer than 300), 160 × 120, decodable.
    use image::AnimationDecoder;
    let dec = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap();
    let all: Vec<image::Frame> = dec.into_frames().collect::<Result<_, _>>().unwrap();
    assert_eq!(all.len(), frames);
    assert_eq!(all[0].buffer().dimensions(), (160, 120));
    assert_ne!(
        all[0].buffer().as_raw(),
        all[all.len() - 1].buffer().as_raw(),
        "the scene moves"
    );
    let (code, _, err) = simrun(&["run", &scene, "--out", o, "--no-render", "--video", g]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--video needs frames"), "{err}");
    let (code, _, err) = simrun(&["run", &scene, "--out", o, "--video", "x.avi"]);
    assert_eq!(code, 2, "{err}");
    if Command::new("ffmpeg").arg("-version").output().is_ok() {
        let mp4 = d.join("preview.mp4");
        run_ok(&[
            "run",
            &scene,
            "--out",
            o,
            "--size",
            "160x120",
            "--fps",
            "10",
            "-q",
            "--video",
            mp4.to_str().unwrap(),
        ]);
        assert!(std::fs::metadata(&mp4).unwrap().len() > 1000);
    } else {
        eprintln!("grasplab: SKIPPED the MP4 half of the video test: ffmpeg is not installed");
    }
}
