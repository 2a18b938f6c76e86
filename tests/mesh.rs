//! Meshes: the shipped objects, STL round trips and bad files.

use grasplab::model::{MeshError, TriMesh};
use std::path::Path;

#[test]
fn shipped_objects_load_closed_with_their_sizes() {
    let s = TriMesh::load_stl(Path::new("objects/sphere.stl"), 1.0).unwrap();
    assert_eq!(s.triangles.len(), 3600);
    assert_eq!(s.vertices.len(), 1802);
    assert!(s.is_closed() && s.degenerate_count() == 0 && s.signed_volume() > 0.0);
    let (lo, hi) = s.bbox();
    for k in 0..3 {
        assert!(
            (hi[k] - lo[k] - 8.0).abs() < 0.02 * 8.0,
            "8 across (Table 5.1)"
        );
    }
    let b = TriMesh::load_stl(Path::new("objects/block.stl"), 1.0).unwrap();
    let (lo, hi) = b.bbox();
    assert_eq!(
        [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]],
        [6.0, 32.0, 8.0]
    );
    assert!(b.is_closed());
    // The committed files are what the committed generator writes.
    let dir = std::env::temp_dir().join(format!("grasplab-gen-{}", std::process::id()));
    grasplab::cli::generate_objects(&dir).unwrap();
    for name in ["sphere.stl", "block.stl"] {
        assert_eq!(
            std::fs::read(dir.join(name)).unwrap(),
            std::fs::read(Path::new("objects").join(name)).unwrap(),
            "{name} is stale: run `simrun generate-objects objects`"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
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
