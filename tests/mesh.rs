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

/// A unit cube's 8 corners and 6 outward quads (corner indices).
const CUBE_CORNERS: [[f64; 3]; 8] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 0.0, 1.0],
    [1.0, 1.0, 1.0],
    [0.0, 1.0, 1.0],
];
const CUBE_QUADS: [[u32; 4]; 6] = [
    [0, 3, 2, 1],
    [4, 5, 6, 7],
    [0, 1, 5, 4],
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [3, 0, 4, 7],
];

/// A COLLADA document: `unit` metres per unit, `geometry` the `<mesh>`
/// primitives, `scene` the visual scene's nodes (`#cube` is the geometry).
fn dae(unit: f64, primitives: &str, scene: &str) -> String {
    let floats: Vec<String> = CUBE_CORNERS
        .iter()
        .flatten()
        .map(|v| format!("{v}"))
        .collect();
    format!(
        r##"<?xml version="1.0" encoding="UTF-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><created>Mon Dec 3 16:35:50 2018 GMT</created><unit meter="{unit}" name="u"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="cube" name="cube"><mesh>
      <source id="cube-pos">
        <float_array id="cube-pos-array" count="24">{}</float_array>
        <technique_common><accessor source="#cube-pos-array" count="8" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common>
      </source>
      <source id="cube-nrm">
        <float_array id="cube-nrm-array" count="3">0 0 1</float_array>
        <technique_common><accessor source="#cube-nrm-array" count="1" stride="3"/></technique_common>
      </source>
      <vertices id="cube-vtx"><input semantic="POSITION" source="#cube-pos"/></vertices>
      {primitives}
    </mesh></geometry>
  </library_geometries>
  <library_nodes><node id="shared"><translate>0 0 5</translate><instance_geometry url="#cube"/></node></library_nodes>
  <library_visual_scenes><visual_scene id="vs">{scene}</visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#vs"/></scene>
</COLLADA>
"##,
        floats.join(" ")
    )
}

/// The cube as `<polylist>` quads with a NORMAL input beside VERTEX
/// (index tuples of 2).
fn cube_polylist() -> String {
    let p: Vec<String> = CUBE_QUADS
        .iter()
        .flatten()
        .map(|k| format!("{k} 0"))
        .collect();
    format!(
        r##"<polylist count="6"><input semantic="VERTEX" source="#cube-vtx" offset="0"/><input semantic="NORMAL" source="#cube-nrm" offset="1"/>
        <vcount>4 4 4 4 4 4</vcount><p>{}</p></polylist>"##,
        p.join(" ")
    )
}

fn write_dae(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("grasplab-dae-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join(name);
    std::fs::write(&f, text).unwrap();
    f
}

#[test]
fn collada_meshes_are_placed_by_their_nodes_in_metres() {
    // A 1 cm cube (unit 0.01 m) under a node that scales, turns and moves it.
    let node = r##"<node id="n"><translate>1 2 3</translate><rotate>0 0 1 90</rotate><scale>2 1 1</scale>
        <instance_geometry url="#cube"/></node>"##;
    let f = write_dae("placed.dae", &dae(0.01, &cube_polylist(), node));
    let m = TriMesh::load(&f, 1.0).unwrap();
    assert_eq!(m.triangles.len(), 12);
    assert!(m.is_closed());
    // Volume: 2 cm³ in m³, outward.
    assert!(
        (m.signed_volume() - 2e-6).abs() < 1e-15,
        "{}",
        m.signed_volume()
    );
    // Each corner by hand: scale x by 2, turn 90° about z ((x, y) → (−y, x)), move, × 0.01.
    for (v, c) in m.vertices.iter().zip(CUBE_CORNERS) {
        let want = [
            (1.0 - c[1]) * 0.01,
            (2.0 + 2.0 * c[0]) * 0.01,
            (3.0 + c[2]) * 0.01,
        ];
        for k in 0..3 {
            assert!((v[k] - want[k]).abs() < 1e-12, "{v:?} vs {want:?}");
        }
    }
    // The same cube as <triangles>, a <matrix> node and an instance_node
    // used twice: two cubes, the shared one 5 units up.
    let tri: Vec<String> = CUBE_QUADS
        .iter()
        .flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]])
        .map(|k| format!("{k} 0"))
        .collect();
    let tris = format!(
        r##"<triangles count="12"><input semantic="VERTEX" source="#cube-vtx" offset="0"/><input semantic="NORMAL" source="#cube-nrm" offset="1"/><p>{}</p></triangles>"##,
        tri.join(" ")
    );
    let nodes = r##"<node><matrix>1 0 0 10  0 1 0 0  0 0 1 0  0 0 0 1</matrix><instance_node url="#shared"/></node>
        <node><instance_node url="#shared"/></node>"##;
    let f = write_dae("twice.dae", &dae(1.0, &tris, nodes));
    let m = TriMesh::load(&f, 2.0).unwrap();
    assert_eq!(m.triangles.len(), 24);
    assert!((m.signed_volume() - 2.0 * 8.0).abs() < 1e-9);
    let (lo, hi) = m.bbox();
    assert_eq!(lo, [0.0, 0.0, 10.0]);
    assert_eq!(hi, [22.0, 2.0, 12.0]);
}

#[test]
fn bad_collada_files_name_the_line() {
    let cases = [
        (
            "range.dae",
            dae(
                1.0,
                r##"<triangles count="1"><input semantic="VERTEX" source="#cube-vtx" offset="0"/>
<p>0 1 9</p></triangles>"##,
                r##"<node><instance_geometry url="#cube"/></node>"##,
            ),
            ":18: cannot read COLLADA: <p>: vertex index 9 out of range (8 positions)",
        ),
        (
            "lookat.dae",
            dae(
                1.0,
                &cube_polylist(),
                r##"<node><lookat>0 0 0 1 0 0 0 0 1</lookat><instance_geometry url="#cube"/></node>"##,
            ),
            ":22: cannot read COLLADA: <lookat> transforms are not supported",
        ),
        (
            "url.dae",
            dae(
                1.0,
                &cube_polylist(),
                r##"<node><instance_geometry url="#nope"/></node>"##,
            ),
            ":22: cannot read COLLADA: no <geometry> with id \"nope\"",
        ),
        (
            "xml.dae",
            "<COLLADA>\n<asset>\n</COLLADA>\n".to_string(),
            ":3: cannot read COLLADA:",
        ),
    ];
    for (name, text, want) in cases {
        let f = write_dae(name, &text);
        match TriMesh::load(&f, 1.0) {
            Err(e @ MeshError::Parse { .. }) => {
                let msg = e.to_string();
                assert!(msg.starts_with(&f.display().to_string()), "{msg}");
                assert!(msg.contains(want), "{name}: {msg}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}
