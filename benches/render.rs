//! Rendering speed (BENCHMARKS.md): 640×480, the Rowdy hand (27.9 k triangles)
//! holding the rabbit (32 k) with contact overlays — ≈ 60 k triangles, shadowed.
//! Per backend (Vulkan, GL) and MSAA off/on: the first frame (adapter, device,
//! pipelines, shader compile, first render) and the median of 20 frames end to
//! end (render + readback + PNG encoding). `cargo bench --bench render`;
//! `cargo test --benches` renders one frame per configuration.

use grasplab::model::hand::Hand;
use grasplab::render::grasp::{grasp_scene, GraspMeshes, Overlay};
use grasplab::render::{Backend, Renderer};
use std::path::Path;
use std::time::Instant;

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let n = if bench { 20 } else { 1 };
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let d = std::env::temp_dir().join("grasplab-xdg-bench");
        std::fs::create_dir_all(&d).unwrap();
        std::env::set_var("XDG_RUNTIME_DIR", d);
    }
    let hand = Hand::load(Path::new("hands/rowdy.ron"), None).unwrap();
    let rabbit = grasplab::model::TriMesh::load(Path::new("objects/rabbit.stl"), 1.0).unwrap();
    let meshes = GraspMeshes::new(&hand, &rabbit);
    let state = hand.rest_state(grasplab::model::kinematics::IDENTITY);
    let obj = grasplab::model::kinematics::translation(0.0, 0.0, 11.23);
    let ov = [Overlay {
        p: [0.0, -3.4, 0.0],
        n: [0.0, 1.0, 0.0],
    }];
    let tris = hand.triangle_count() + rabbit.triangles.len();
    println!("scene: {tris} triangles, 640×480, shadow map 1024² (4 bilinear PCF taps)");
    println!(
        "| backend | MSAA | first frame | median frame (render + readback + PNG) | of which PNG |"
    );
    println!("|---|---|---|---|---|");
    for (name, b) in [("Vulkan", Backend::Vulkan), ("GL", Backend::Gl)] {
        for msaa in [false, true] {
            let t0 = Instant::now();
            let Ok(r) = Renderer::new(b) else {
                println!("| {name} | {msaa} | no adapter | – |");
                continue;
            };
            let mut scene = grasp_scene(
                &hand,
                &meshes,
                &state,
                &obj,
                &ov,
                grasplab::mechanics::ConeSpec::pf(8),
                0.5,
                0,
                (640, 480),
            );
            scene.msaa = msaa;
            if std::env::var_os("GRASPLAB_BENCH_NO_SHADOW").is_some() {
                scene.shadows = false;
            }
            let img = r.render(&scene).unwrap();
            let _ = img.png().unwrap();
            let first = t0.elapsed().as_secs_f64();
            let mut ts: Vec<f64> = (0..n)
                .map(|_| {
                    let t = Instant::now();
                    let img = r.render(&scene).unwrap();
                    let _ = img.png().unwrap();
                    t.elapsed().as_secs_f64()
                })
                .collect();
            ts.sort_by(|a, b| a.total_cmp(b));
            let mut png: Vec<f64> = (0..n)
                .map(|_| {
                    let t = Instant::now();
                    let _ = img.png().unwrap();
                    t.elapsed().as_secs_f64()
                })
                .collect();
            png.sort_by(|a, b| a.total_cmp(b));
            println!(
                "| {name} ({}) | {} | {:.0} ms | {:.1} ms | {:.1} ms |",
                r.adapter_info,
                if msaa { "4×" } else { "off" },
                first * 1e3,
                ts[ts.len() / 2] * 1e3,
                png[png.len() / 2] * 1e3
            );
        }
    }
}
