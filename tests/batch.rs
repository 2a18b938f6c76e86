//! `simrun batch` and `simrun quality --jsonl`: shards merged equal one
//! process, a removed result is redone alone (resume), shards from the Slurm
//! and Kubernetes environment variables, provenance, the summary, the
//! self-contained report (checked in headless Chromium where installed), and
//! bad input refused with exit 2. The real-Slurm run is scripts/slurm-test.sh.

mod common;

use common::{simrun, write};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(p)
        .display()
        .to_string()
}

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
    let (code, out, err) = simrun(args);
    assert_eq!(code, 0, "simrun {args:?}\n{out}\n{err}");
    out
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
            r
        })
        .collect()
}

fn items(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir.join("items"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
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

/// A manifest over the pick-and-place template (a copy in `dir`, so tests
/// can edit it): the sphere and the rook × Rowdy and the Three Finger hand.
fn template_manifest(dir: &Path, template: &str) -> String {
    write(dir, "template.ron", template);
    write(
        dir,
        "scenes.ron",
        &format!(
            r#"(name: "scenes",
  objects: [(path: "{}"), (path: "{}")],
  hands: [(path: "{}", length_unit: 100.0), (path: "{}", length_unit: 100.0)],
  plan: (grasps: 5, attempts: 64),
  scene: Some((file: "template.ron", body: "object", rest_z: Some(12.0))))"#,
            repo("objects/sphere.stl"),
            repo("objects/rook.stl"),
            repo("hands/rowdy.ron"),
            repo("hands/three_finger.ron")
        ),
    )
}

#[test]
fn a_scene_template_runs_every_item_as_a_task_scene_and_records_its_verdict() {
    let d = common::fresh_dir("batch-template");
    let template = std::fs::read_to_string(repo("scenes/batch/pick_place_template.ron")).unwrap();
    let m = template_manifest(&d, &template);
    let out = d.join("out");
    let o = out.to_str().unwrap();
    run_ok(&["batch", "run", "--manifest", &m, "--out", o]);
    run_ok(&["batch", "merge", "--manifest", &m, "--out", o]);
    let recs: Vec<Value> = std::fs::read_to_string(out.join("records.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(recs.len(), 4);
    let mut verdicts = Vec::new();
    for r in &recs {
        assert_eq!(r["status"], "ok", "{r}");
        let sc = &r["scene"];
        // The record's verdict is the scene's own result.json, check by check.
        let res: Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(sc["result"].as_str().unwrap())).unwrap(),
        )
        .unwrap();
        assert_eq!(sc["passed"], res["passed"]);
        let checks = sc["checks"].as_array().unwrap();
        assert_eq!(checks.len(), res["checks"].as_array().unwrap().len());
        for c in checks {
            let rc = common::check(&res, c["name"].as_str().unwrap());
            assert_eq!(c["passed"], rc["passed"]);
            assert_eq!(c["value"], rc["value"]);
        }
        let all = checks.iter().all(|c| c["passed"] == true);
        assert_eq!(sc["passed"], all);
        // The scene grasped with one of the planner's ranked grasps (the
        // item's planning), the best one within 20° of straight down.
        let rank = sc["grasp_rank"].as_u64().unwrap() as usize;
        let g = &r["plan"]["grasps"][rank - 1];
        assert_eq!(sc["grasp_epsilon"], g["epsilon"], "{r}");
        let eps = res["grasp"]["grasp"]["epsilon"].as_f64().unwrap();
        assert_eq!(Some(eps), g["epsilon"].as_f64());
        for k in 0..3 {
            let a = res["grasp"]["grasp"]["palm_in_object"]["xyz"][k]
                .as_f64()
                .unwrap();
            let b = g["palm_in_object"]["xyz"][k].as_f64().unwrap();
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        assert!(r["plan"]["grasps_found"].as_u64().unwrap() >= rank as u64);
        verdicts.push(all);
    }
    // The verdict discriminates: some items hold, some do not.
    assert!(
        verdicts.contains(&true) && verdicts.contains(&false),
        "{verdicts:?}"
    );
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(
        csv.lines().next().unwrap().ends_with(",scene_pass_rate"),
        "{csv}"
    );
    for l in csv.lines().skip(1) {
        let rate: f64 = l.rsplit(',').next().unwrap().parse().unwrap();
        assert!(rate == 0.0 || rate == 1.0, "{l}");
    }
    // Editing the template gives new ids: the old results are stale.
    let m2 = template_manifest(
        &d,
        &template.replace("Wait(duration: 1.0)", "Wait(duration: 0.5)"),
    );
    let (code, stdout, err) = simrun(&["batch", "merge", "--manifest", &m2, "--out", o]);
    assert_eq!(code, 2, "{stdout}\n{err}");
    assert!(err.contains("different manifest"), "{err}");
    // A template without the named body is refused at load, naming the template.
    let m3 = template_manifest(&d, &template.replace("name: \"object\"", "name: \"thing\""));
    let (code, _, err) = simrun(&["batch", "run", "--manifest", &m3, "--out", o]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("template.ron") && err.contains("no body named \"object\""),
        "{err}"
    );
}

#[test]
fn a_template_sets_each_object_down_on_its_lowest_point() {
    use grasplab::scene::template::{fill, Fill};
    let text = std::fs::read_to_string(repo("scenes/batch/pick_place_template.ron")).unwrap();
    let spec: grasplab::scene::TaskScene = grasplab::error::parse_ron("t.ron", &text).unwrap();
    let rook = PathBuf::from(repo("objects/rook.stl"));
    let hand = PathBuf::from(repo("hands/rowdy.ron"));
    let plan = grasplab::synthesis::planner::PlanSettings::default();
    let f = |rest_z| Fill {
        object: &rook,
        scale: 2.0,
        hand: &hand,
        package_root: None,
        contact: None,
        plan: &plan,
        rest_z,
    };
    let s = fill(&spec, "t.ron", "object", &f(Some(12.0))).unwrap();
    let b = s.bodies.iter().find(|b| b.name == "object").unwrap();
    // The rook spans z ±5.25 (×2): its centre 10.5 above the pedestal top.
    assert!((b.pose.xyz[2] - 22.5).abs() < 0.01, "{:?}", b.pose);
    assert!(b.pose.xyz[0] == -20.0 && b.pose.xyz[1].abs() < 1e-9);
    let t = b.target.unwrap();
    assert!((t.xyz[2] - 22.5).abs() < 0.01 && t.xyz[0] == 20.0, "{t:?}");
    assert_eq!(s.hand.as_ref().unwrap().file, hand.display().to_string());
    let grasplab::scene::task::Action::Synthesize { palm, planner, .. } = &s.tasks[0] else {
        panic!("the first task synthesizes");
    };
    assert!(palm.is_none() && planner.as_deref() == Some(&plan));
    // Without rest_z the mesh's origin stays at the body's pose.
    let s = fill(&spec, "t.ron", "object", &f(None)).unwrap();
    let b = s.bodies.iter().find(|b| b.name == "object").unwrap();
    assert_eq!(b.pose.xyz, [-20.0, 0.0, 16.0]);
}

#[test]
fn item_ids_follow_the_mesh_files_a_urdf_hand_names() {
    let d = common::fresh_dir("batch-meshes");
    let copy = |to: &Path| {
        std::fs::create_dir_all(to.join("meshes")).unwrap();
        for f in ["robot16.urdf", "meshes/palm.stl"] {
            std::fs::copy(repo(&format!("hands/robot16/{f}")), to.join(f)).unwrap();
        }
        std::fs::copy(repo("objects/sphere.stl"), to.join("sphere.stl")).unwrap();
        write(
            to,
            "m.ron",
            r#"(objects: [(path: "sphere.stl", scale: 0.01)],
  hands: [(path: "robot16.urdf", package_root: ".", length_unit: 1.0)])"#,
        )
    };
    let ids = |m: &str| -> Vec<String> {
        grasplab::batch::Batch::load(Path::new(m))
            .unwrap()
            .items
            .iter()
            .map(|i| i.id.clone())
            .collect()
    };
    let (a, b) = (d.join("a"), d.join("b"));
    let (ma, mb) = (copy(&a), copy(&b));
    let hand = grasplab::model::hand::Hand::load(&a.join("robot16.urdf"), Some(&a)).unwrap();
    assert_eq!(
        hand.sources,
        vec![a.join("meshes/palm.stl")],
        "{:?}",
        hand.sources
    );
    // The same content in another folder: the same ids.
    assert_eq!(ids(&ma), ids(&mb));
    // One float of the palm mesh changed (still a valid STL): new ids.
    let stl = b.join("meshes/palm.stl");
    let mut bytes = std::fs::read(&stl).unwrap();
    bytes[84 + 12] ^= 1; // lowest mantissa byte of the first vertex's x
    std::fs::write(&stl, &bytes).unwrap();
    grasplab::model::hand::Hand::load(&b.join("robot16.urdf"), Some(&b)).unwrap();
    assert_ne!(ids(&ma), ids(&mb));
}

#[test]
fn a_template_with_frames_writes_each_items_frames_beside_its_result() {
    let d = common::fresh_dir("batch-template-frames");
    let template = std::fs::read_to_string(repo("scenes/batch/pick_place_template.ron"))
        .unwrap()
        .replace(
            "frames: (fps: 30.0, size: (640, 480))",
            "frames: (fps: 1.0, size: (64, 48))",
        );
    write(&d, "template.ron", &template);
    let m = write(
        &d,
        "m.ron",
        &format!(
            r#"(objects: [(path: "{}")], hands: [(path: "{}", length_unit: 100.0)],
  plan: (grasps: 2, attempts: 32),
  scene: Some((file: "template.ron", body: "object", rest_z: Some(12.0), frames: true)))"#,
            repo("objects/sphere.stl"),
            repo("hands/rowdy.ron")
        ),
    );
    let out = d.join("out");
    run_ok(&[
        "batch",
        "run",
        "--manifest",
        &m,
        "--out",
        out.to_str().unwrap(),
    ]);
    let items = items(&out);
    assert_eq!(items.len(), 1);
    let rec: Value = serde_json::from_str(&std::fs::read_to_string(&items[0]).unwrap()).unwrap();
    let res_path = out.join(rec["scene"]["result"].as_str().unwrap());
    let res: Value = serde_json::from_str(&std::fs::read_to_string(&res_path).unwrap()).unwrap();
    let frames = std::fs::read_dir(res_path.parent().unwrap().join("frames"))
        .unwrap()
        .count() as u64;
    // One frame per simulated second (120 steps) plus the first, as result.json counts them.
    assert!(frames >= 2, "{frames}");
    assert_eq!(Some(frames), res["frames"].as_u64());
    assert_eq!(frames, res["steps"].as_u64().unwrap() / 120 + 1);
}
