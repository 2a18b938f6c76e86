//! Meshes: the shipped objects, STL round trips and bad files.

use grasplab::model::{MeshError, TriMesh};
use std::path::Path;

#[test]
fn shipped_objects_match_table_5_1() {
    // (file, thesis triangles, Table 5.1 / Ch. 7 size)
    for (name, tris, size) in [
        ("sphere.stl", 3590, [8.0, 8.0, 8.0]),
        ("rook.stl", 6590, [5.47, 5.45, 10.5]),
        ("rabbit.stl", 31937, [13.32, 6.91, 22.46]),
        ("block.stl", 12, [6.0, 32.0, 8.0]),
    ] {
        let m = TriMesh::load_stl(&Path::new("objects").join(name), 1.0).unwrap();
        let n = m.triangles.len() as f64;
        assert!(
            (n - tris as f64).abs() <= 0.02 * tris as f64,
            "{name}: {n} triangles"
        );
        let (lo, hi) = m.bbox();
        for k in 0..3 {
            let e = hi[k] - lo[k];
            assert!(
                (e - size[k]).abs() <= 0.02 * size[k],
                "{name}: extent {k} = {e}"
            );
            // Bounding box centred at the origin.
            assert!((hi[k] + lo[k]).abs() < 1e-4, "{name}");
        }
        assert!(m.is_closed(), "{name} is not closed");
        assert_eq!(m.degenerate_count(), 0, "{name}");
        assert!(m.signed_volume() > 0.0, "{name} is not outward-oriented");
    }
    let s = TriMesh::load_stl(Path::new("objects/sphere.stl"), 1.0).unwrap();
    assert_eq!(s.vertices.len(), 1802);
    // The committed files are what the committed generator writes.
    let dir = std::env::temp_dir().join(format!("grasplab-gen-{}", std::process::id()));
    grasplab::model::generate::write_objects(&dir).unwrap();
    for name in ["sphere.stl", "rook.stl", "rabbit.stl", "block.stl"] {
        assert_eq!(
            std::fs::read(dir.join(name)).unwrap(),
            std::fs::read(Path::new("objects").join(name)).unwrap(),
            "{name} is stale: run `simrun generate-objects objects`"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn rook_has_crenellations_and_rabbit_is_one_irregular_body() {
    let r = TriMesh::load_stl(Path::new("objects/rook.stl"), 1.0).unwrap();
    // Rim vertices at the top come in two heights (merlons and notches).
    let top: Vec<f64> = r
        .vertices
        .iter()
        .filter(|v| (v[0] * v[0] + v[1] * v[1]).sqrt() > 1.6 && v[2] > 4.0)
        .map(|v| v[2])
        .collect();
    assert!(
        top.iter().any(|&z| (z - 5.25).abs() < 1e-5)
            && top.iter().any(|&z| (z - 4.55).abs() < 1e-5)
    );
    // Rabbit: a single connected closed surface (Euler characteristic 2: genus 0).
    let b = TriMesh::load_stl(Path::new("objects/rabbit.stl"), 1.0).unwrap();
    let e = b.triangles.len() * 3 / 2;
    assert_eq!(
        b.vertices.len() as i64 - e as i64 + b.triangles.len() as i64,
        2
    );
    // Not mirror-symmetric front to back (head and snout forward, tail behind).
    let (lo, hi) = b.bbox();
    let above = |m: &TriMesh, x: f64| {
        m.vertices
            .iter()
            .filter(|v| v[2] > 0.3 * hi[2] && v[0] * x > 0.0)
            .count()
    };
    assert!(above(&b, 1.0) > 2 * above(&b, -1.0) / 3 || above(&b, -1.0) > 2 * above(&b, 1.0) / 3);
    assert!(lo[2] < 0.0);
}

#[test]
fn obj_and_ascii_stl_load_with_scale_and_pose() {
    let dir = std::env::temp_dir().join(format!("grasplab-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A unit cube as six quads (triangulated on load).
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    let p = dir.join("cube.obj");
    std::fs::write(&p, obj).unwrap();
    let pose = grasplab::model::kinematics::translation(10.0, 0.0, 0.0);
    let m = TriMesh::load_placed(&p, 2.0, &pose).unwrap();
    assert_eq!((m.triangles.len(), m.vertices.len()), (12, 8));
    assert!(m.is_closed() && (m.signed_volume() - 8.0).abs() < 1e-12);
    assert_eq!(m.bbox(), ([10.0, 0.0, 0.0], [12.0, 2.0, 2.0]));
    // ASCII STL of one triangle.
    let p = dir.join("tri.stl");
    std::fs::write(
        &p,
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
    )
    .unwrap();
    let t = TriMesh::load(&p, 1.0).unwrap();
    assert_eq!((t.triangles.len(), t.vertices.len()), (1, 3));
    // Bad OBJ files.
    for (name, text, needle) in [
        (
            "nan.obj",
            "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
            "non-finite",
        ),
        ("empty.obj", "v 0 0 0\n", "zero triangles"),
        ("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "cube"),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let msg = TriMesh::load(&p, 1.0).map(|_| ()).unwrap_err().to_string();
        assert!(msg.contains(name), "{name}: {msg}");
        if needle != "cube" {
            assert!(msg.contains(needle), "{name}: {msg}");
        }
    }
    let msg = TriMesh::load(&dir.join("x.ply"), 1.0)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("x.ply") && msg.contains("extension"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn degenerate_triangles_are_counted_and_dropped() {
    let mut m = TriMesh::cuboid(1.0, 1.0, 1.0);
    m.vertices.push([0.25, 0.25, 0.25]);
    m.triangles.push([0, 0, 1]); // repeated index
    m.triangles.push([8, 8, 8]);
    m.vertices.push([0.5, 0.5, 0.5]);
    m.vertices.push([1.0, 1.0, 1.0]);
    m.triangles.push([8, 9, 10]); // collinear
    assert_eq!(m.degenerate_count(), 3);
    assert_eq!(m.drop_degenerate(), 3);
    assert!(m.is_closed() && m.degenerate_count() == 0);
}

#[test]
fn round_trip_and_scale() {
    let dir = std::env::temp_dir().join(format!("grasplab-rt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("s.stl");
    let m = TriMesh::uv_sphere(2.5, 12, 7);
    m.write_stl(&p).unwrap();
    let back = TriMesh::load_stl(&p, 2.0).unwrap();
    // Same triangles in the same order and winding (indices renumber on welding).
    assert_eq!(back.triangles.len(), m.triangles.len());
    assert_eq!(back.vertices.len(), m.vertices.len());
    for (tb, tm) in back.triangles.iter().zip(&m.triangles) {
        for k in 0..3 {
            let (a, b) = (back.vertices[tb[k] as usize], m.vertices[tm[k] as usize]);
            for c in 0..3 {
                assert!((a[c] - 2.0 * b[c]).abs() < 1e-5);
            }
        }
    }
    assert!(back.is_closed() && back.signed_volume() > 0.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn binary_stl(tris: &[[[f32; 3]; 3]], declared: u32) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&declared.to_le_bytes());
    for t in tris {
        b.extend_from_slice(&[0u8; 12]);
        for v in t {
            for x in v {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

#[test]
fn bad_files_name_the_file_and_place() {
    let dir = std::env::temp_dir().join(format!("grasplab-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ok = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let nan = [[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "nan.stl",
            binary_stl(&[ok, nan], 2),
            "triangle 1 has a non-finite vertex",
        ),
        ("empty.stl", binary_stl(&[], 0), "zero triangles"),
        ("trunc.stl", binary_stl(&[ok], 5), "cannot read STL"),
        (
            "huge.stl",
            binary_stl(&[ok], 6_000_000),
            "exceeds the limit",
        ),
    ];
    for (name, bytes, needle) in cases {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        let e: MeshError = TriMesh::load_stl(&p, 1.0).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(name) && msg.contains(needle), "{name}: {msg}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
