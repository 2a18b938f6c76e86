//! `simrun hand` and `simrun mesh` end to end: JSON schema, Fig. 6.4 through a
//! hand file, URDF input, and exit status 2 with one error line on bad input.

mod common;

use common::simrun;
use std::path::Path;

/// The planar part of Prototype1's index finger (Fig. 6.4) as a one-finger hand file.
const FIG_6_4: &str = r#"(
  name: "fig_6_4",
  palm: [(shape: Box(size: (1.0, 1.0, 1.0)), pose: (xyz: (0.0, 0.0, -0.5)))],
  fingers: [(
    name: "index",
    base: (),
    joints: [
      (a: 3.81, alpha: 0.0, limits: (-3.2, 3.2), geometry: [(shape: Box(size: (3.5, 0.8, 0.8)), pose: (xyz: (-1.905, 0.0, 0.0)))]),
      (a: 2.7, alpha: 0.0, limits: (-3.2, 3.2)),
      (a: 2.26, alpha: 0.0, limits: (-3.2, 3.2)),
    ],
  )],
)
"#;

#[test]
fn hand_json_reproduces_figure_6_4() {
    let dir = std::env::temp_dir().join(format!("grasplab-clihand-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("fig.ron");
    std::fs::write(&p, FIG_6_4).unwrap();
    let q = format!(
        "index={},{},{}",
        std::f64::consts::PI / 10.0,
        std::f64::consts::PI / 6.0,
        std::f64::consts::PI / 6.0
    );
    let (code, out, err) = simrun(&["hand", p.to_str().unwrap(), "--joints", &q, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let links = v["fingers"][0]["links"].as_array().unwrap();
    assert_eq!(links.len(), 3);
    let want = [[3.6235, 1.1774], [5.4302, 3.1838], [5.9001, 5.3945]];
    for (l, w) in links.iter().zip(want) {
        let f = &l["frame"];
        assert_eq!(f.as_array().unwrap().len(), 4);
        assert!((f[0][3].as_f64().unwrap() - w[0]).abs() < 1e-4);
        assert!((f[1][3].as_f64().unwrap() - w[1]).abs() < 1e-4);
        assert_eq!(f[3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
    }
    // A palm pose translates every frame.
    let (code, out, _) = simrun(&[
        "hand",
        p.to_str().unwrap(),
        "--joints",
        &q,
        "--palm",
        "1,2,3,0,0,0",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let f = &v["fingers"][0]["links"][2]["frame"];
    assert!((f[0][3].as_f64().unwrap() - 6.9001).abs() < 1e-4);
    assert!((f[2][3].as_f64().unwrap() - 3.0).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn hand_summary_for_every_shipped_hand() {
    for (file, dof) in [
        ("hands/three_finger.ron", 9),
        ("hands/rowdy.ron", 16),
        ("hands/prototype1.ron", 20),
    ] {
        let (code, out, err) = simrun(&["hand", file, "--json"]);
        assert_eq!(code, 0, "{file}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["dof"], dof);
        let rows: usize = v["fingers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["links"].as_array().unwrap().len())
            .sum();
        assert_eq!(rows, dof, "{file}: one frame per DH row");
        let (code, out, _) = simrun(&["hand", file]);
        assert_eq!(code, 0);
        assert!(out.contains(&format!("{dof} DOF")));
    }
}

#[test]
fn hand_and_mesh_bad_input_exit_2_with_one_line() {
    let dir = std::env::temp_dir().join(format!("grasplab-clibad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.ron");
    std::fs::write(
        &bad,
        "(name: \"x\", palm: [], fingers: [(name: \"f\" base: ())])",
    )
    .unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["hand".into(), bad.display().to_string()],
            "line 1, column",
        ),
        (
            vec![
                "hand".into(),
                "hands/rowdy.ron".into(),
                "--joints".into(),
                "pinky=0,0,0,0".into(),
            ],
            "no finger named \"pinky\"",
        ),
        (
            vec![
                "hand".into(),
                "hands/rowdy.ron".into(),
                "--joints".into(),
                "thumb=0,0".into(),
            ],
            "2 values given, the finger has 4",
        ),
        (
            vec![
                "hand".into(),
                "hands/rowdy.ron".into(),
                "--joints".into(),
                "thumb=0,9,0,0".into(),
            ],
            "outside the limits",
        ),
        (
            vec![
                "hand".into(),
                "hands/rowdy.ron".into(),
                "--palm".into(),
                "1,2".into(),
            ],
            "expected 6 numbers",
        ),
        (
            vec!["hand".into(), dir.join("none.urdf").display().to_string()],
            "cannot read",
        ),
        (
            vec!["mesh".into(), dir.join("none.obj").display().to_string()],
            "none.obj",
        ),
    ];
    for (args, needle) in cases {
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let (code, out, err) = simrun(&a);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn hand_from_urdf_on_the_command_line() {
    let dir = std::env::temp_dir().join(format!("grasplab-cliurdf-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("pkg/m")).unwrap();
    grasplab::model::TriMesh::cuboid(0.5, 0.5, 0.5)
        .write_stl(&dir.join("pkg/m/pad.stl"))
        .unwrap();
    let urdf = r#"<robot name="two">
  <link name="palm"><visual><geometry><box size="2 1 0.5"/></geometry></visual></link>
  <link name="a"><visual><geometry><mesh filename="package://pkg/m/pad.stl"/></geometry></visual></link>
  <link name="b"><visual><geometry><cylinder radius="0.2" length="1"/></geometry></visual></link>
  <joint name="ja" type="revolute"><parent link="palm"/><child link="a"/><origin xyz="-0.8 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="jb" type="continuous"><parent link="palm"/><child link="b"/><origin xyz="0.8 0 0.5"/>
    <axis xyz="0 0 1"/></joint>
</robot>"#;
    let p = dir.join("two.urdf");
    std::fs::write(&p, urdf).unwrap();
    let root = dir.display().to_string();
    let (code, out, err) = simrun(&[
        "hand",
        p.to_str().unwrap(),
        "--package-root",
        &root,
        "--joints",
        "b=0.5",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["dof"], 2);
    assert_eq!(v["fingers"][0]["name"], "a");
    let f = &v["fingers"][1]["links"][0]["frame"];
    assert!((f[0][0].as_f64().unwrap() - 0.5f64.cos()).abs() < 1e-12);
    assert!((f[0][3].as_f64().unwrap() - 0.8).abs() < 1e-12);
    // `simrun mesh` reads the OBJ/STL the URDF points at.
    let (code, out, _) = simrun(&[
        "mesh",
        dir.join("pkg/m/pad.stl").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0);
    assert!(Path::new(&dir).exists() && out.contains("\"triangles\":12"));
    std::fs::remove_dir_all(&dir).unwrap();
}
