//! Offscreen rendering: goldens, determinism across processes, the diff
//! metric's two promises (backend differences pass, a one-pixel move fails),
//! `simrun diff` exit codes, and `simrun grasp --frames`.

use grasplab::render::diff::{diff, Tolerance};
use grasplab::render::{Backend, Image, Renderer};
use std::path::Path;

mod common;
use common::{runtime_dir, simrun};

fn renderer(b: Backend) -> Option<Renderer> {
    std::env::set_var("XDG_RUNTIME_DIR", runtime_dir());
    Renderer::new(b).ok()
}

fn tmp(tag: &str) -> std::path::PathBuf {
    common::fresh_dir(&format!("render-{tag}"))
}

#[test]
fn goldens_match_within_the_documented_tolerance() {
    let r =
        renderer(Backend::Auto).expect("a software adapter (scripts/ensure-deps.sh installs one)");
    for (name, scene) in grasplab::render::golden::scenes().unwrap() {
        let img = r.render(&scene).unwrap();
        let golden = Image::load(&Path::new("tests/golden").join(name)).unwrap();
        let d = diff(&img, &golden, Tolerance::default()).unwrap();
        assert!(
            d.within,
            "{name} on {}: {} pixels differ (max delta {}); refresh deliberately with scripts/refresh-goldens.sh",
            r.adapter_info, d.differing, d.max_delta
        );
    }
}

#[test]
fn two_processes_write_byte_identical_pngs() {
    let (a, b) = (tmp("det-a"), tmp("det-b"));
    for d in [&a, &b] {
        let (code, _, err) = simrun(&["golden", d.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
    }
    for name in ["rowdy_sphere.png", "rowdy_sphere_contacts.png"] {
        assert_eq!(
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
            "{name}"
        );
    }
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn a_body_moved_by_one_pixel_fails_and_backends_pass() {
    let r = renderer(Backend::Auto).expect("a software adapter");
    let (_, scene) = grasplab::render::golden::scenes().unwrap().remove(0);
    let base = r.render(&scene).unwrap();
    let again = r.render(&scene).unwrap();
    assert_eq!(base, again, "the same render twice differs");
    // One pixel at the object's distance, perpendicular to the view direction.
    let cam = scene.camera;
    let obj = scene.items[1].pose;
    let c = [obj[0][3], obj[1][3], obj[2][3]];
    let d = [c[0] - cam.eye[0], c[1] - cam.eye[1], c[2] - cam.eye[2]];
    let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let px = 2.0 * dist * (cam.fov_y_deg.to_radians() / 2.0).tan() / cam.height as f64;
    let side = [d[1], -d[0], 0.0];
    let sl = (side[0] * side[0] + side[1] * side[1]).sqrt();
    let mut moved = scene.clone();
    moved.items[1].pose[0][3] += side[0] / sl * px;
    moved.items[1].pose[1][3] += side[1] / sl * px;
    let m = r.render(&moved).unwrap();
    let dm = diff(&base, &m, Tolerance::default()).unwrap();
    assert!(
        !dm.within,
        "a one-pixel move passed: {} pixels differ",
        dm.differing
    );
    // Vulkan vs GL, when both are present, pass.
    if let (Some(vk), Some(gl)) = (renderer(Backend::Vulkan), renderer(Backend::Gl)) {
        for (name, s) in grasplab::render::golden::scenes().unwrap() {
            let a = vk.render(&s).unwrap();
            let b = gl.render(&s).unwrap();
            let d = diff(&a, &b, Tolerance::default()).unwrap();
            assert!(
                d.within,
                "{name}: Vulkan vs GL: {} pixels differ",
                d.differing
            );
            eprintln!(
                "{name}: Vulkan vs GL {} pixels over the threshold, max delta {}",
                d.differing, d.max_delta
            );
        }
    }
}

#[test]
fn simrun_diff_exit_codes() {
    let dir = tmp("diff");
    let r = renderer(Backend::Auto).expect("a software adapter");
    let (_, scene) = grasplab::render::golden::scenes().unwrap().remove(0);
    let base = r.render(&scene).unwrap();
    base.save(&dir.join("a.png")).unwrap();
    base.save(&dir.join("b.png")).unwrap();
    let mut moved = scene.clone();
    moved.items[1].pose[2][3] += 0.5;
    r.render(&moved).unwrap().save(&dir.join("c.png")).unwrap();
    let mut small = scene.clone();
    small.camera.width = 160;
    small.camera.height = 120;
    r.render(&small)
        .unwrap()
        .save(&dir.join("small.png"))
        .unwrap();
    std::fs::write(dir.join("bad.png"), b"not a png").unwrap();
    let p = |n: &str| dir.join(n).display().to_string();
    let (code, out, _) = simrun(&["diff", &p("a.png"), &p("b.png")]);
    assert_eq!(code, 0);
    assert!(out.contains("\"differing_pixels\":0"));
    let (code, _, _) = simrun(&["diff", &p("a.png"), &p("c.png"), "--out", &p("d.png")]);
    assert_eq!(code, 1);
    let d = Image::load(&dir.join("d.png")).unwrap();
    assert!(d.rgba.chunks(4).any(|px| px == [255, 0, 0, 255]));
    let (code, _, err) = simrun(&["diff", &p("a.png"), &p("small.png")]);
    assert!(code == 2 && err.contains("sizes differ"), "{err}");
    let (code, _, err) = simrun(&["diff", &p("a.png"), &p("bad.png")]);
    assert!(code == 2 && err.contains("bad.png"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn grasp_frames_show_the_three_postures_from_two_viewpoints() {
    let dir = tmp("frames");
    let (code, out, err) = simrun(&[
        "grasp",
        "scenes/experiments/10_rowdy_block.ron",
        "--frames",
        dir.to_str().unwrap(),
        "--size",
        "160x120",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("8 images"), "{out}");
    for st in [1, 2] {
        let w = Image::load(&dir.join(format!("wrench_stage{st}.png"))).unwrap();
        assert_eq!((w.width, w.height), (160, 120));
        // The plot beside it: ε and the stage in the title, axes named.
        let svg = std::fs::read_to_string(dir.join(format!("wrench_stage{st}.svg")))
            .unwrap()
            .replace('\n', "");
        assert!(
            svg.contains("ε = ") && svg.contains(&format!("stage {st}, ")),
            "stage {st}"
        );
        assert!(svg.contains(">fx<") && svg.contains(">τz<"));
    }
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("frames/index.json")).unwrap())
            .unwrap();
    let frames = index["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 6);
    for (k, f) in frames.iter().enumerate() {
        let img = Image::load(&dir.join("frames").join(f["file"].as_str().unwrap())).unwrap();
        assert_eq!((img.width, img.height), (160, 120));
        assert_eq!(f["file"], format!("frame_{k:06}.png"));
    }
    // The grasp differs from the start posture.
    let a = Image::load(&dir.join("frames/frame_000000.png")).unwrap();
    let b = Image::load(&dir.join("frames/frame_000004.png")).unwrap();
    assert!(!diff(&a, &b, Tolerance::default()).unwrap().within);
    assert!(
        err.contains("rendering with"),
        "the adapter is logged: {err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_backend_is_a_clear_error() {
    let (code, _, err) = simrun(&["golden", "/tmp/x", "--backend", "metal2"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown backend"), "{err}");
}

/// `simrun diff A_DIR B_DIR`: 0 when every frame matches, 1 with a missing,
/// extra or differing frame (the first and the worst named, diff images of the
/// worst written), 2 for a file against a folder.
#[test]
fn frame_folders_are_compared_frame_by_frame() {
    let dir = tmp("folders");
    let golden = Path::new("tests/golden/tower_run");
    let copy = dir.join("copy");
    std::fs::create_dir_all(&copy).unwrap();
    let mut names: Vec<_> = std::fs::read_dir(golden)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert!(names.len() >= 15);
    for n in &names {
        std::fs::copy(golden.join(n), copy.join(n)).unwrap();
    }
    let run = |a: &Path, extra: &[&str]| {
        let mut args = vec!["diff", a.to_str().unwrap(), golden.to_str().unwrap()];
        args.extend_from_slice(extra);
        let (code, out, err) = simrun(&args);
        let v: serde_json::Value = serde_json::from_str(&out).unwrap_or_default();
        (code, v, err)
    };
    let (code, v, err) = run(&copy, &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["compared"].as_u64().unwrap() as usize, names.len());
    // One frame replaced by another (a moved scene), one missing.
    let (x, y) = (
        names[3].to_str().unwrap(),
        names[names.len() - 1].to_str().unwrap(),
    );
    std::fs::copy(golden.join(y), copy.join(x)).unwrap();
    std::fs::remove_file(copy.join(names[5].to_str().unwrap())).unwrap();
    let out = dir.join("diffs");
    let (code, v, _) = run(&copy, &["--out", out.to_str().unwrap(), "--worst", "1"]);
    assert_eq!(code, 1);
    assert_eq!(v["within"], false);
    assert_eq!(v["failing"], 1);
    assert_eq!(v["first_failing"], x);
    assert_eq!(v["worst"][0], x);
    assert_eq!(v["extra"][0], names[5].to_str().unwrap());
    assert!(out.join(format!("diff_{x}")).exists());
    let (code, _, err) = run(&copy.join(x), &[]);
    assert_eq!(code, 2, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_hand_picture_shows_each_finger_in_its_colour_and_the_joint_axes() {
    std::env::set_var("XDG_RUNTIME_DIR", runtime_dir());
    let d = tmp("hand-picture");
    let out = d.join("robot16.png");
    let (code, _, err) = simrun(&[
        "hand",
        "hands/robot16/robot16.xml",
        "--picture",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let img = Image::load(&out).unwrap();
    let px = |pred: &dyn Fn(i32, i32, i32) -> bool| {
        img.rgba
            .chunks(4)
            .filter(|p| pred(p[0] as i32, p[1] as i32, p[2] as i32))
            .count()
    };
    // robot16's four fingers: red, blue, green, orange (FINGER_COLORS).
    let red = px(&|r, g, b| r > g + 60 && r > b + 60 && g < 150);
    let blue = px(&|r, g, b| b > r + 60 && b > g + 20);
    let green = px(&|r, g, b| g > r + 50 && g > b + 30);
    let orange = px(&|r, g, b| r > 150 && g > 90 && b < 80 && r > g + 30);
    // Joint axes: near-black rods.
    let dark = px(&|r, g, b| r < 45 && g < 45 && b < 45);
    for (name, n) in [
        ("red", red),
        ("blue", blue),
        ("green", green),
        ("orange", orange),
        ("axes", dark),
    ] {
        assert!(n > 20, "{name}: {n} pixels (red {red}, blue {blue}, green {green}, orange {orange}, dark {dark})");
    }
}
