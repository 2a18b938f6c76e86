//! What a run leaves behind besides frames: states files (JSON Lines and
//! `.npz`), result.json's final body states and carry contacts, glTF scenes
//! (read back with the `gltf` crate and, where Chromium and three.js are
//! installed, drawn in headless Chromium), and the SVG plots. Each output is
//! checked against another way of computing the same numbers.

mod common;
use common::{fresh_dir, repo, result, simrun, simrun_ok, write};
use serde_json::Value;
use std::path::Path;

fn jsonl(path: &Path) -> (Value, Vec<Value>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap());
    let header = lines.next().expect("a header line");
    (header, lines.collect())
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn vec3(v: &Value) -> [f64; 3] {
    [f(&v[0]), f(&v[1]), f(&v[2])]
}

/// The `.npy` entries of an `.npz`: name → (descr, shape, raw bytes).
fn npz(path: &Path) -> std::collections::BTreeMap<String, (String, Vec<usize>, Vec<u8>)> {
    use std::io::Read;
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = std::collections::BTreeMap::new();
    for i in 0..z.len() {
        let mut e = z.by_index(i).unwrap();
        let name = e.name().unwrap().trim_end_matches(".npy").to_string();
        let mut b = Vec::new();
        e.read_to_end(&mut b).unwrap();
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00", "{name}: an .npy v1.0 file");
        let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
        let h = std::str::from_utf8(&b[10..10 + hl]).unwrap();
        let descr = h
            .split("'descr': '")
            .nth(1)
            .unwrap()
            .split('\'')
            .next()
            .unwrap()
            .to_string();
        let shape: Vec<usize> = h
            .split("'shape': (")
            .nth(1)
            .unwrap()
            .split(')')
            .next()
            .unwrap()
            .split(',')
            .filter_map(|s| s.trim().parse().ok())
            .collect();
        out.insert(name, (descr, shape, b[10 + hl..].to_vec()));
    }
    out
}

fn f64s(b: &[u8]) -> Vec<f64> {
    b.chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn a_scene_run_writes_states_gltf_and_final_states_that_agree() {
    let d = fresh_dir("outputs-scene");
    let run = |tag: &str, states: &str| {
        let out = d.join(tag);
        let s = d.join(states);
        let g = d.join(format!("{tag}.glb"));
        simrun_ok(&[
            "run",
            "scenes/pick_place.ron",
            "--out",
            out.to_str().unwrap(),
            "--no-render",
            "--fps",
            "4",
            "--states",
            s.to_str().unwrap(),
            "--gltf",
            g.to_str().unwrap(),
            "-q",
        ]);
        (result(&out), s, g)
    };
    let (r, s, g) = run("a", "a.jsonl");
    let (r2, s2, g2) = run("b", "b.npz");
    let (_, s3, g3) = run("c", "c.jsonl");
    assert_eq!(r["passed"], true, "{r}");
    // The same run writes the same bytes.
    assert_eq!(std::fs::read(&s).unwrap(), std::fs::read(&s3).unwrap());
    assert_eq!(std::fs::read(&g).unwrap(), std::fs::read(&g2).unwrap());
    assert_eq!(std::fs::read(&g).unwrap(), std::fs::read(&g3).unwrap());
    assert_eq!(r["body_states"], r2["body_states"]);

    let (h, rows) = jsonl(&s);
    assert_eq!(h["format"], "grasplab-states");
    assert_eq!(h["quaternion"], "xyzw");
    let bodies: Vec<&str> = h["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_str().unwrap())
        .collect();
    let steps = r["steps"].as_u64().unwrap();
    let every = h["every"].as_u64().unwrap();
    // 4 samples per simulated second at the scene's dt.
    assert_eq!(every, (0.25 / f(&h["dt"])).round() as u64);
    assert_eq!(
        rows.len() as u64,
        steps / every + 1,
        "one sample per frame step, the start included"
    );
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row["step"].as_u64().unwrap(), k as u64 * every);
        assert_eq!(row["position"].as_array().unwrap().len(), bodies.len());
        for q in row["quaternion"].as_array().unwrap() {
            let q = [f(&q[0]), f(&q[1]), f(&q[2]), f(&q[3])];
            assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-9 && q[3] >= 0.0);
        }
    }
    // The hand: joints per finger, forces per link; the sphere is touched
    // while carried (some sample has a hand–sphere contact with force).
    let sphere = bodies
        .iter()
        .position(|b| *b == "sphere")
        .expect("a sphere body");
    let touched = rows.iter().any(|row| {
        row["contacts"].as_array().unwrap().iter().any(|c| {
            c[1].as_u64() == Some(sphere as u64)
                && vec3(&Value::from(vec![c[2].clone(), c[3].clone(), c[4].clone()]))
                    .iter()
                    .any(|v| v.abs() > 0.0)
        })
    });
    assert!(touched, "the carried sphere shows up in the contacts");
    assert!(!h["links"].as_array().unwrap().is_empty());

    // result.json's final states: the body's last sample when the run ends
    // on a sample step, else within what one frame interval can move it.
    let last = rows.last().unwrap();
    let fin = r["body_states"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["name"] == "sphere")
        .unwrap();
    let p_end = vec3(&fin["position"]);
    let p_last = vec3(&last["position"][sphere]);
    let p0 = vec3(&rows[0]["position"][sphere]);
    if steps % every == 0 {
        assert_eq!(p_end, p_last);
    }
    let moved = f(&fin["moved"]);
    let d0: f64 = (0..3)
        .map(|k| (p_end[k] - p0[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        (moved - d0).abs() < 1e-9,
        "moved {moved} = |end − start| {d0}"
    );
    assert!(moved > 5.0, "the sphere was carried somewhere: {moved}");
    assert_eq!(fin["resting"], true, "{fin}");
    // Carries count the links touching.
    let c = &r["carries"][0];
    assert!(f(&c["contacts_mean"]) >= 2.0, "{c}");
    assert!(c["contacts_min"].as_u64().unwrap() >= 2, "{c}");

    // The .npz holds the same numbers, bit for bit.
    let z = npz(&s2);
    let (descr, shape, pos) = &z["position"];
    assert_eq!(descr, "<f8");
    assert_eq!(shape, &vec![rows.len(), bodies.len(), 3]);
    let pos = f64s(pos);
    for (k, row) in rows.iter().enumerate() {
        for b in 0..bodies.len() {
            assert_eq!(
                vec3(&row["position"][b]),
                [0, 1, 2].map(|i| pos[(k * bodies.len() + b) * 3 + i])
            );
        }
    }
    let (descr, shape, _) = &z["body_names"];
    assert!(descr.starts_with("<U"));
    assert_eq!(shape, &vec![bodies.len()]);
    assert_eq!(z["time"].1, vec![rows.len()]);
    let jn = z["joints"].1.clone();
    assert_eq!(jn[0], rows.len());

    // The glTF: one node per drawn body, animated at the frame rate; a
    // node's sampled translation is the states file's position.
    let bytes = std::fs::read(&g).unwrap();
    let gl = gltf::Gltf::from_slice(&bytes).expect("a valid glTF 2.0 binary");
    let anim = gl.document.animations().next().expect("an animation");
    let blob = gl.blob.as_deref().unwrap();
    let mut checked = 0;
    for ch in anim.channels() {
        let name = ch.target().node().name().unwrap().to_string();
        let Some(b) = bodies.iter().position(|x| *x == name) else {
            panic!("node {name} is not a body");
        };
        let rd = ch.reader(|_| Some(blob));
        let times: Vec<f32> = rd.read_inputs().unwrap().collect();
        assert_eq!(times.len(), rows.len());
        if let gltf::animation::util::ReadOutputs::Translations(t) = rd.read_outputs().unwrap() {
            for (k, t) in t.enumerate() {
                let p = vec3(&rows[k]["position"][b]);
                for i in 0..3 {
                    assert!(
                        (t[i] as f64 - p[i]).abs() <= 1e-5 * p[i].abs().max(1.0),
                        "{name} sample {k}"
                    );
                }
                assert!((times[k] as f64 - f(&rows[k]["time"])).abs() < 1e-6);
            }
            checked += 1;
        }
    }
    assert!(
        checked >= 2,
        "the sphere and the hand move: {checked} animated nodes"
    );
    let root = gl
        .document
        .nodes()
        .find(|n| n.name() == Some("grasplab"))
        .unwrap();
    let (_, _, scale) = root.transform().decomposed();
    assert!(
        (scale[0] as f64 - 1.0 / f(&h["length_unit"])).abs() < 1e-9,
        "metres in the file"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn hand_and_plan_gltf_place_links_where_forward_kinematics_does() {
    let d = fresh_dir("outputs-hand");
    let g = d.join("rowdy.glb");
    simrun_ok(&["hand", "hands/rowdy.ron", "--gltf", g.to_str().unwrap()]);
    let gl = gltf::Gltf::from_slice(&std::fs::read(&g).unwrap()).unwrap();
    let names: Vec<String> = gl
        .document
        .nodes()
        .filter_map(|n| n.name().map(String::from))
        .collect();
    assert!(names.contains(&"hand/palm".to_string()), "{names:?}");
    let links = names.iter().filter(|n| n.matches('/').count() == 2).count();
    assert!(links >= 6, "every link a node: {names:?}");
    // A refused extension, and a .glb only where asked.
    let (code, _, err) = simrun(&[
        "hand",
        "hands/rowdy.ron",
        "--gltf",
        d.join("x.gltf").to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains(".glb"), "{err}");

    // plan --gltf: each grasp's link nodes at the frames `simrun hand
    // --json` computes for the grasp's joints.
    let plan = d.join("plan.json");
    let dir = d.join("glb");
    simrun_ok(&[
        "plan",
        "--hand",
        "hands/rowdy.ron",
        "--object",
        "objects/sphere.stl",
        "--grasps",
        "2",
        "--no-validate",
        "--json",
        plan.to_str().unwrap(),
        "--gltf",
        dir.to_str().unwrap(),
        "--gltf-cones",
    ]);
    let p: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let grasp = &p["grasps"][0];
    let rank = grasp["rank"].as_u64().unwrap();
    let glb = dir.join(format!("grasp_{rank:03}.glb"));
    let gl = gltf::Gltf::from_slice(&std::fs::read(&glb).unwrap()).unwrap();
    let node = |n: &str| gl.document.nodes().find(|x| x.name() == Some(n));
    assert!(node("object").is_some());
    let contacts = grasp["contacts"]["contacts"].as_array().unwrap().len();
    assert_eq!(
        gl.document
            .nodes()
            .filter(|n| n.name().is_some_and(|s| s.starts_with("contact/")))
            .count(),
        contacts
    );
    assert_eq!(
        gl.document
            .nodes()
            .filter(|n| n.name().is_some_and(|s| s.starts_with("cone/")))
            .count(),
        contacts
    );
    let mut args = vec![
        "hand".to_string(),
        "hands/rowdy.ron".into(),
        "--json".into(),
    ];
    let palm = &grasp["palm_in_object"];
    let xyz = vec3(&palm["xyz"]);
    let rpy = vec3(&palm["rpy"]);
    args.push(format!(
        "--palm={},{},{},{},{},{}",
        xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]
    ));
    for (fname, q) in grasp["joints"].as_object().unwrap() {
        let q: Vec<String> = q
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.to_string())
            .collect();
        args.push(format!("--joints={fname}={}", q.join(",")));
    }
    let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let fk: Value = serde_json::from_str(&simrun_ok(&a)).unwrap();
    let mut compared = 0;
    for fin in fk["fingers"].as_array().unwrap() {
        for (k, l) in fin["links"].as_array().unwrap().iter().enumerate() {
            let n = format!("hand/{}/{k}", fin["name"].as_str().unwrap());
            let Some(nd) = node(&n) else { continue };
            let (t, _, _) = nd.transform().decomposed();
            let m = &l["frame"];
            for i in 0..3 {
                assert!(
                    (t[i] as f64 - f(&m[i][3])).abs() < 1e-4,
                    "{n}: {t:?} vs {m}"
                );
            }
            compared += 1;
        }
    }
    assert!(compared >= 6, "{compared} links compared");
    let _ = std::fs::remove_dir_all(&d);
}

/// The 4 × 2 × 2 box pinched by two sphere tips (the validation controls'
/// point pinch, tests/validate.rs): pushed along z it swings free.
fn pinch(d: &Path) -> (String, String, String, String) {
    let boxm = d.join("box.stl");
    grasplab::model::TriMesh::cuboid(4.0, 2.0, 2.0)
        .write_stl(&boxm)
        .unwrap();
    let finger = |name: &str, y: f64, roll: f64| {
        format!(
            r#"(name: "{name}", base: (xyz: (0.0, {y:?}, 1.0), rpy: ({roll:?}, 0.0, 0.0)),
      joints: [(a: 0.0, alpha: 0.0, kind: Prismatic, limits: (0.0, 6.0), profile: (start: 0.0, end: 5.0, steps: 8),
                geometry: [(shape: Sphere(radius: 0.5, segments: 16))])])"#
        )
    };
    let hand = format!(
        r#"(name: "gripper", length_unit: 100.0, palm: [(shape: Box(size: (4.0, 12.0, 1.0)), pose: (xyz: (0.0, 0.0, -0.5)))],
  fingers: [{}, {}])"#,
        finger("left", 5.0, std::f64::consts::FRAC_PI_2),
        finger("right", -5.0, -std::f64::consts::FRAC_PI_2)
    );
    let h = write(d, "gripper.ron", &hand);
    let g = write(
        d,
        "g.jsonl",
        "{\"palm_in_object\":{\"xyz\":[1.5,0.0,-1.2],\"rpy\":[0.0,0.0,0.0]},\"joints\":{\"left\":[3.5],\"right\":[3.5]}}\n\
         {\"palm_in_object\":{\"xyz\":[0.0,0.0,-1.2],\"rpy\":[0.0,0.0,0.0]},\"joints\":{\"left\":[3.5],\"right\":[3.5]}}\n",
    );
    let p = write(d, "p.ron", "(mu: 0.5)");
    (boxm.display().to_string(), h, g, p)
}

#[test]
fn validate_states_hold_the_motion_the_verdicts_report() {
    let d = fresh_dir("outputs-validate");
    let (boxm, h, g, p) = pinch(&d);
    let out = d.join("v.json");
    let states = d.join("states");
    let plots = d.join("plots");
    let base = [
        "validate",
        "--hand",
        &h,
        "--object",
        &boxm,
        "--grasps",
        &g,
        "--protocol",
        &p,
        "--json",
        out.to_str().unwrap(),
    ];
    let mut a = base.to_vec();
    a.extend([
        "--states",
        states.to_str().unwrap(),
        "--plots",
        plots.to_str().unwrap(),
        "--threads",
        "2",
    ]);
    simrun_ok(&a);
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    // Without --states the verdicts are the same (early decisions aside,
    // which --states turns off: the motions may only grow to the end).
    let out1 = d.join("v1.json");
    let mut b = base.to_vec();
    let last = b.len() - 1;
    b[last] = out1.to_str().unwrap();
    simrun_ok(&b);
    let v1: Value = serde_json::from_str(&std::fs::read_to_string(&out1).unwrap()).unwrap();
    let unit = f(&v["protocol"]["length_unit"]);
    let mut files = 0;
    for (gi, gr) in v["grasps"].as_array().unwrap().iter().enumerate() {
        assert_eq!(gr["success"], v1["grasps"][gi]["success"]);
        for t in gr["tests"].as_array().unwrap() {
            let dir = vec3(&t["direction"]);
            let k = (0..3).find(|&k| dir[k] != 0.0).unwrap();
            let label = format!(
                "{}{}",
                if dir[k] < 0.0 { '-' } else { '+' },
                ["x", "y", "z"][k]
            );
            let (hd, rows) = jsonl(&states.join(format!("grasp_{gi:04}_{label}.jsonl")));
            files += 1;
            assert_eq!(hd["every"], 1);
            let push = hd["events"]
                .as_array()
                .unwrap()
                .iter()
                .find(|e| e["name"] == "push")
                .unwrap()["step"]
                .as_u64()
                .unwrap() as usize;
            assert_eq!(rows[0]["step"], 0);
            assert_eq!(rows[push]["step"].as_u64().unwrap() as usize, push);
            let obj = hd["bodies"]
                .as_array()
                .unwrap()
                .iter()
                .position(|b| b == "object")
                .unwrap();
            // The palm stands still: the object's largest displacement from
            // the push's start over the push is the reported translation.
            let p0 = vec3(&rows[push]["position"][obj]);
            let most = rows[push..]
                .iter()
                .map(|r| {
                    let p = vec3(&r["position"][obj]);
                    (0..3).map(|i| (p[i] - p0[i]).powi(2)).sum::<f64>().sqrt() / unit
                })
                .fold(0.0, f64::max);
            let tr = f(&t["translation"]);
            assert!(
                (most - tr).abs() <= 1e-9 + 1e-9 * tr,
                "{label}: states {most} vs reported {tr}"
            );
            assert_eq!(t["decided_at"], Value::Null, "run to the end");
        }
    }
    assert_eq!(files, 12);
    // The off-centre pinch fails (+z swings it), the centred one holds.
    assert_eq!(v["grasps"][0]["success"], false);
    // Same states for any thread count: byte-identical JSON Lines, and the
    // .npz holds the same numbers.
    let at = base.iter().position(|x| x.ends_with("v.json")).unwrap();
    for (dir, npz_too) in [(d.join("states1"), false), (d.join("states1z"), true)] {
        let mut c = base.to_vec();
        c[at] = out1.to_str().unwrap();
        c.extend(["--states", dir.to_str().unwrap(), "--threads", "1"]);
        if npz_too {
            c.push("--states-npz");
        }
        simrun_ok(&c);
    }
    for gi in 0..2 {
        for l in ["+x", "-x", "+y", "-y", "+z", "-z"] {
            let f = format!("grasp_{gi:04}_{l}.jsonl");
            assert_eq!(
                std::fs::read(states.join(&f)).unwrap(),
                std::fs::read(d.join("states1").join(&f)).unwrap(),
                "{f} at 1 and 2 threads"
            );
        }
    }
    let z = npz(&d.join("states1z").join("grasp_0000_+z.npz"));
    let (_, rows) = jsonl(&states.join("grasp_0000_+z.jsonl"));
    let pos = f64s(&z["position"].2);
    let nb = z["position"].1[1];
    for (k, row) in rows.iter().enumerate() {
        for b in 0..nb {
            assert_eq!(
                vec3(&row["position"][b]),
                [0, 1, 2].map(|i| pos[(k * nb + b) * 3 + i])
            );
        }
    }
    // The plots name what they show.
    for name in ["directions.svg", "epsilon.svg", "robustness.svg"] {
        let svg = std::fs::read_to_string(plots.join(name)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("<text"), "{name}");
    }
    let dirs = std::fs::read_to_string(plots.join("directions.svg"))
        .unwrap()
        .replace('\n', "");
    assert!(
        dirs.contains("+z (n=2)") && dirs.contains("push direction"),
        "{dirs}"
    );
    assert!(std::fs::read_to_string(plots.join("epsilon.svg"))
        .unwrap()
        .contains("ROC AUC"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn quality_plots_the_wrench_space_with_epsilon_in_its_title() {
    let d = fresh_dir("outputs-quality");
    let svg = d.join("w.svg");
    let out = simrun_ok(&[
        "quality",
        &repo("tests/data/antipodal_sfce.json"),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let q: Value = serde_json::from_str(&out).unwrap();
    // plotters puts each text on its own lines: join them.
    let text = std::fs::read_to_string(&svg).unwrap().replace('\n', "");
    let eps = f(&q["epsilon"]);
    assert!(
        text.contains(&format!("ε = {eps:.4}")),
        "the title carries ε {eps}"
    );
    assert!(text.contains(if q["force_closure"] == true {
        ">grasp wrench space: ε"
    } else {
        "not force closure"
    }));
    assert!(text.contains("SFCE"));
    for a in ["fx", "fy", "fz", "τx", "τy", "τz"] {
        assert!(text.contains(&format!(">{a}<")), "axis {a}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// A minimal static file server on 127.0.0.1 (one thread per request) for
/// the viewer page: Chromium loads ES modules over HTTP, not from file://.
fn serve(dir: std::path::PathBuf) -> u16 {
    use std::io::{BufRead, BufReader, Write};
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = l.local_addr().unwrap().port();
    std::thread::spawn(move || {
        for s in l.incoming().flatten() {
            let dir = dir.clone();
            std::thread::spawn(move || {
                let mut r = BufReader::new(s.try_clone().unwrap());
                let mut line = String::new();
                if r.read_line(&mut line).is_err() {
                    return;
                }
                let path = line
                    .split_whitespace()
                    .nth(1)
                    .unwrap_or("/")
                    .split('?')
                    .next()
                    .unwrap()
                    .to_string();
                loop {
                    let mut h = String::new();
                    if r.read_line(&mut h).map_or(true, |n| n == 0) || h == "\r\n" {
                        break;
                    }
                }
                let rel = path.trim_start_matches('/');
                let file = dir.join(if rel.is_empty() { "index.html" } else { rel });
                let mut s = s;
                match std::fs::read(&file) {
                    Ok(body) if !rel.contains("..") => {
                        let ct = match file.extension().and_then(|e| e.to_str()) {
                            Some("html") => "text/html",
                            Some("js") => "text/javascript",
                            Some("glb") => "model/gltf-binary",
                            _ => "application/octet-stream",
                        };
                        let _ = write!(s, "HTTP/1.1 200 OK\r\nContent-Type: {ct}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n", body.len());
                        let _ = s.write_all(&body);
                    }
                    _ => {
                        let _ = write!(s, "HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
                    }
                }
            });
        }
    });
    port
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let t = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &t);
        } else {
            std::fs::copy(e.path(), t).unwrap();
        }
    }
}

#[test]
fn the_animated_gltf_draws_in_headless_chromium_and_moves() {
    let chromium = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            std::process::Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    let three = std::env::var("GRASPLAB_THREE")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("target/viewer/node_modules/three")
        });
    let (Some(chromium), true) = (chromium, three.join("build/three.module.js").exists()) else {
        eprintln!(
            "grasplab: SKIPPED the Chromium viewer test: it needs chromium and three.js ({}); \
             scripts/test.sh installs Debian's chromium (as root) and three from npm",
            three.display()
        );
        return;
    };
    let d = fresh_dir("outputs-viewer");
    let site = d.join("site");
    std::fs::create_dir_all(&site).unwrap();
    std::fs::copy(repo("tests/viewer/index.html"), site.join("index.html")).unwrap();
    for sub in ["build", "examples/jsm/loaders", "examples/jsm/utils"] {
        copy_dir(&three.join(sub), &site.join("three").join(sub));
    }
    let out = d.join("run");
    simrun_ok(&[
        "run",
        "scenes/pick_place.ron",
        "--out",
        out.to_str().unwrap(),
        "--no-render",
        "--fps",
        "4",
        "--gltf",
        site.join("scene.glb").to_str().unwrap(),
        "-q",
    ]);
    let port = serve(site.clone());
    let base = [
        "--headless",
        "--no-sandbox",
        "--disable-dev-shm-usage",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--window-size=640,480",
        "--virtual-time-budget=20000",
    ];
    let shot = |t: f64| {
        let url = format!("http://127.0.0.1:{port}/index.html?file=scene.glb&t={t}");
        let dom = std::process::Command::new(chromium)
            .args(base)
            .args(["--dump-dom", &url])
            .env("XDG_RUNTIME_DIR", common::runtime_dir())
            .output()
            .unwrap();
        let html = String::from_utf8_lossy(&dom.stdout).into_owned();
        let png = d.join(format!("shot_{t}.png"));
        let s = std::process::Command::new(chromium)
            .args(base)
            .args([&format!("--screenshot={}", png.display()), &url])
            .env("XDG_RUNTIME_DIR", common::runtime_dir())
            .output()
            .unwrap();
        assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
        (html, image::open(&png).unwrap().to_rgb8())
    };
    let (h0, a) = shot(0.0);
    assert!(
        h0.contains("data-state=\"ready\""),
        "the viewer loaded the file: {}",
        &h0[..h0.len().min(600)]
    );
    let attr = |h: &str, k: &str| -> f64 {
        h.split(&format!("data-{k}=\""))
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(attr(&h0, "animations"), 1.0);
    assert!(attr(&h0, "duration") > 5.0, "the run's length");
    let total = (a.width() * a.height()) as f64;
    assert!(
        attr(&h0, "drawn") > 0.01 * total,
        "the scene is drawn (WebGL pixels): {h0}"
    );
    let (h1, b) = shot(attr(&h0, "duration") * 0.5);
    assert!(h1.contains("data-state=\"ready\""));
    let drawn = |img: &image::RgbImage| {
        img.pixels()
            .filter(|p| p.0.iter().any(|&c| c < 245))
            .count() as f64
    };
    assert!(
        drawn(&a) > 0.01 * total,
        "the screenshot is not blank: {} pixels drawn",
        drawn(&a)
    );
    let changed = a.pixels().zip(b.pixels()).filter(|(x, y)| x != y).count() as f64;
    assert!(
        changed > 0.001 * total,
        "the picture changes over time: {changed} pixels"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_unwritable_states_or_gltf_place_is_refused_before_simulating() {
    let d = fresh_dir("outputs-bad");
    let file = write(&d, "plain.txt", "not a folder");
    let out = d.join("out");
    for flag in ["--states", "--gltf"] {
        let target = format!("{file}/sub/x.glb");
        let (code, _, err) = simrun(&[
            "run",
            "scenes/pick_place.ron",
            "--out",
            out.to_str().unwrap(),
            "--no-render",
            flag,
            &target,
        ]);
        assert_eq!(code, 2, "{flag}: {err}");
        assert!(
            err.contains("plain.txt"),
            "{flag}: the error names the place: {err}"
        );
        assert!(
            !out.join("result.json").exists(),
            "{flag}: nothing simulated"
        );
    }
    let (code, _, err) = simrun(&[
        "run",
        "scenes/pick_place.ron",
        "--no-render",
        "--gltf",
        d.join("x.gltf").to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("must end in .glb"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}
