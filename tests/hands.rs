//! Hands: the shipped thesis hands, forward kinematics through whole hands,
//! URDF loading, and every bad-input case of the hand loaders.

mod common;

use grasplab::model::generate;
use grasplab::model::hand::{palm_pose, Hand};
use grasplab::model::kinematics::{mul, IDENTITY};
use grasplab::model::{ConvexShape, JointKind};
use std::path::{Path, PathBuf};

fn tmpdir(tag: &str) -> PathBuf {
    common::fresh_dir(tag)
}

fn pos(m: &[[f64; 4]; 4]) -> [f64; 3] {
    [m[0][3], m[1][3], m[2][3]]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// (file, DOF, finger names, the tables' link lengths per finger, thesis triangle count).
type Spec = (&'static str, usize, Vec<&'static str>, Vec<Vec<f64>>, usize);

fn specs() -> Vec<Spec> {
    vec![
        (
            "three_finger.ron",
            9,
            vec!["finger1", "finger2", "finger3"],
            vec![vec![5.0, 5.0, 5.0]; 3],
            5984,
        ),
        (
            "rowdy.ron",
            16,
            vec!["index", "middle", "ring", "thumb"],
            vec![
                vec![0.0, 5.0, 4.0, 3.0],
                vec![0.0, 5.0, 4.0, 3.0],
                vec![0.0, 5.0, 4.0, 3.0],
                vec![0.0, 6.0, 5.0, 4.0],
            ],
            28066,
        ),
        (
            "prototype1.ron",
            20,
            vec!["index", "middle", "ring", "pinky", "thumb"],
            vec![
                vec![0.0, 3.81, 2.7, 2.26],
                vec![0.0, 4.45, 2.86, 2.26],
                vec![0.0, 3.81, 2.86, 2.26],
                vec![0.0, 3.18, 2.22, 2.26],
                vec![0.0, 5.08, 3.33, 2.26],
            ],
            30908,
        ),
    ]
}

#[test]
fn shipped_hands_match_the_thesis_tables() {
    for (file, dof, names, lengths, tris) in specs() {
        let h = Hand::load(&Path::new("hands").join(file), None).unwrap();
        assert_eq!(h.dof(), dof, "{file}");
        let got: Vec<&str> = h.fingers.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(got, names, "{file}");
        for (f, want) in h.fingers.iter().zip(&lengths) {
            // Straight finger at rest: the distance from the base to each frame is the
            // running sum of the table's link lengths.
            let q = vec![0.0; f.dof()];
            let fr = f.frames(&IDENTITY, &q);
            let base = pos(&f.chain.base);
            let mut sum = 0.0;
            for (k, a) in want.iter().enumerate() {
                sum += a;
                assert!(
                    (dist(pos(&fr[k]), base) - sum).abs() < 1e-9,
                    "{file} {}",
                    f.name
                );
            }
            assert!(f.chain.joints.iter().all(|j| j.kind == JointKind::Revolute));
        }
        let t = h.triangle_count();
        assert!(
            (t as f64 - tris as f64).abs() < 0.05 * tris as f64,
            "{file}: {t} triangles vs the thesis's {tris}"
        );
        assert!(h.palm.mesh.is_closed(), "{file}: palm mesh");
        assert_eq!(h.contact_model, grasplab::mechanics::ContactModel::Pf);
        assert_eq!((h.mu, h.edges), (0.5, 8));
    }
}

#[test]
fn thesis_search_orders() {
    // Tables 5.3, 5.5, 5.7 (sphere column): [2 1 3], [4 2 3 1], [5 2 1 3 4].
    for (file, order) in [
        ("three_finger.ron", vec![1, 0, 2]),
        ("rowdy.ron", vec![3, 1, 2, 0]),
        ("prototype1.ron", vec![4, 1, 0, 2, 3]),
    ] {
        let h = Hand::load(&Path::new("hands").join(file), None).unwrap();
        assert_eq!(h.search_order, order, "{file}");
    }
}

#[test]
fn every_joint_of_every_finger_moves_its_tip() {
    for (file, ..) in specs() {
        let h = Hand::load(&Path::new("hands").join(file), None).unwrap();
        let palm = palm_pose([1.0, -2.0, 3.0, 0.2, -0.3, 0.4]);
        for f in &h.fingers {
            let rest: Vec<f64> = f.limits().iter().map(|l| 0f64.clamp(l.0, l.1)).collect();
            for (k, l) in f.limits().iter().enumerate() {
                let mut lo = rest.clone();
                let mut hi = rest.clone();
                lo[k] = l.0;
                hi[k] = l.1;
                let a = pos(f.frames(&palm, &lo).last().unwrap());
                let b = pos(f.frames(&palm, &hi).last().unwrap());
                assert!(
                    dist(a, b) > 0.5,
                    "{file} {} joint {k}: tip moves {}",
                    f.name,
                    dist(a, b)
                );
            }
            // Profiles lie inside the limits and have steps.
            for (p, l) in f.profiles.iter().zip(f.limits()) {
                assert!(p.start >= l.0 && p.end <= l.1 && p.steps >= 1);
            }
        }
    }
}

#[test]
fn flexion_closes_toward_the_palm() {
    // Three Finger: positive flexion brings every fingertip closer to the palm axis.
    let h = Hand::load(Path::new("hands/three_finger.ron"), None).unwrap();
    for f in &h.fingers {
        let r = |q: &[f64]| {
            let p = pos(f.frames(&IDENTITY, q).last().unwrap());
            (p[0] * p[0] + p[1] * p[1]).sqrt()
        };
        assert!(
            r(&[0.2, 0.2, 0.2]) < r(&[0.0, 0.0, 0.0]) - 3.0,
            "{}",
            f.name
        );
    }
    // Rowdy: upper fingers bend toward −y (over the palm), the thumb toward +y.
    let h = Hand::load(Path::new("hands/rowdy.ron"), None).unwrap();
    for f in &h.fingers {
        let y0 = pos(f.frames(&IDENTITY, &[0.0; 4]).last().unwrap())[1];
        let y1 = pos(f.frames(&IDENTITY, &[0.0, 0.5, 0.5, 0.5]).last().unwrap())[1];
        if f.name == "thumb" {
            assert!(y1 > y0 + 3.0);
        } else {
            assert!(y1 < y0 - 3.0, "{}", f.name);
        }
        // Abduction (the universal joint's first axis) moves the tip sideways (x).
        let x0 = pos(f.frames(&IDENTITY, &[0.0; 4]).last().unwrap())[0];
        let x1 = pos(f.frames(&IDENTITY, &[0.3, 0.0, 0.0, 0.0]).last().unwrap())[0];
        assert!((x1 - x0).abs() > 2.0, "{}", f.name);
    }
}

#[test]
fn palm_pose_composes_with_every_frame() {
    let h = Hand::load(Path::new("hands/prototype1.ron"), None).unwrap();
    let palm = palm_pose([3.0, 1.0, -2.0, 0.5, 0.1, -1.2]);
    let q = [0.1, 0.3, 0.6, 0.2];
    for f in &h.fingers {
        let local = f.frames(&IDENTITY, &q);
        let world = f.frames(&palm, &q);
        for (l, w) in local.iter().zip(&world) {
            let want = mul(&palm, l);
            for i in 0..4 {
                for j in 0..4 {
                    assert!((want[i][j] - w[i][j]).abs() < 1e-12);
                }
            }
        }
    }
}

#[test]
fn committed_hands_are_the_generator_output() {
    for (name, hf) in generate::hands() {
        let text = std::fs::read_to_string(Path::new("hands").join(name)).unwrap();
        assert_eq!(
            text,
            hf.to_ron(),
            "hands/{name} is stale: run `simrun generate-hands hands`"
        );
    }
}

#[test]
fn link_geometry_has_both_views() {
    for (file, ..) in specs() {
        let h = Hand::load(&Path::new("hands").join(file), None).unwrap();
        for f in &h.fingers {
            for (k, l) in f.links.iter().enumerate() {
                assert!(!l.collision.is_empty(), "{file} {} link {k}", f.name);
                assert!(l.mesh.is_closed() && l.mesh.degenerate_count() == 0);
                // The render mesh lies inside the convex collision pieces' bounds
                // (rounded boxes: outer half extents = inner + radius).
                for c in &l.collision {
                    if let ConvexShape::RoundCuboid { half, radius } = c.shape {
                        let (lo, hi) = l.mesh.bbox();
                        let cx = c.pose[0][3];
                        assert!((hi[0] - lo[0]) <= 2.0 * (half[0] + radius) + 1e-9);
                        assert!((lo[0] + hi[0]) / 2.0 - cx < 1e-9);
                    }
                }
            }
        }
    }
}

const GRIPPER: &str = r#"<?xml version="1.0"?>
<robot name="gripper">
  <link name="base">
    <visual><geometry><box size="4 1 1"/></geometry></visual>
  </link>
  <link name="mount">
    <collision><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.5" length="0.5"/></geometry></collision>
  </link>
  <link name="left">
    <visual><origin xyz="0 0 1"/><geometry><box size="0.4 0.4 2"/></geometry></visual>
  </link>
  <link name="left_tip">
    <visual><geometry><mesh filename="package://grip/meshes/tip.stl" scale="0.5 0.5 0.5"/></geometry></visual>
  </link>
  <link name="right">
    <visual><origin xyz="0 0 1"/><geometry><box size="0.4 0.4 2"/></geometry></visual>
  </link>
  <link name="right_tip">
    <visual><geometry><sphere radius="0.3"/></geometry></visual>
  </link>
  <joint name="base_mount" type="fixed">
    <parent link="base"/><child link="mount"/><origin xyz="0 0 0.5"/>
  </joint>
  <joint name="left_slide" type="prismatic">
    <parent link="mount"/><child link="left"/><origin xyz="-1 0 0.5"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.8" effort="1" velocity="1"/>
  </joint>
  <joint name="left_tip_joint" type="revolute">
    <parent link="left"/><child link="left_tip"/><origin xyz="0 0 2"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="right_slide" type="prismatic">
    <parent link="mount"/><child link="right"/><origin xyz="1 0 0.5" rpy="0 0 3.141592653589793"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="left_slide"/>
  </joint>
  <joint name="right_tip_joint" type="fixed">
    <parent link="right"/><child link="right_tip"/><origin xyz="0 0 2"/>
  </joint>
</robot>
"#;

fn write_gripper(dir: &Path, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir.join("grip/meshes")).unwrap();
    grasplab::model::TriMesh::cuboid(1.0, 1.0, 1.0)
        .write_stl(&dir.join("grip/meshes/tip.stl"))
        .unwrap();
    let p = dir.join("gripper.urdf");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn urdf_joint_friction_is_the_joints_dry_friction() {
    // `<dynamics friction>` on the left tip's revolute joint; none elsewhere.
    let text = GRIPPER.replacen(
        r#"<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        r#"<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/><dynamics damping="0.3" friction="0.25"/>"#,
        1,
    );
    assert_ne!(text, GRIPPER);
    let dir = tmpdir("urdf_dynamics");
    let p = write_gripper(&dir, &text);
    let h = Hand::load(&p, Some(&dir)).unwrap();
    let left = &h.fingers[0].chain.joints;
    let d = |j: &grasplab::model::kinematics::Joint| (j.dynamics.armature, j.dynamics.friction);
    assert_eq!(d(&left[0]), (None, None), "the slide has no <dynamics>");
    assert_eq!(d(&left[1]), (None, Some(0.25)));
    // The actuated drive takes it only when asked: N·m to g·cm²/s² here.
    let mut a = grasplab::physics::hand::Actuators::default();
    assert_eq!(a.servos(&h)[0][1].friction, 0.0);
    a.file_joint_dynamics = true;
    let s = a.servos(&h)[0][1];
    assert!((s.friction - 0.25 * 1000.0 * 1e4).abs() < 1e-6, "{s:?}");
    assert_eq!(a.servos(&h)[0][0].friction, 0.0);
}

#[test]
fn urdf_gripper_becomes_a_hand() {
    let dir = tmpdir("urdf");
    let p = write_gripper(&dir, GRIPPER);
    let h = Hand::load(&p, Some(&dir)).unwrap();
    assert_eq!(h.name, "gripper");
    let names: Vec<&str> = h.fingers.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["left", "right"]);
    // Left: prismatic + revolute; right: a prismatic coupled to the left one by
    // <mimic> (a hand-level coupling) + a fixed tip.
    assert_eq!((h.fingers[0].dof(), h.fingers[1].dof(), h.dof()), (2, 1, 2));
    assert_eq!(h.couplings.len(), 1);
    let left = &h.fingers[0];
    // The base is the palm group's transform (the fixed mount, 0.5 up).
    assert!((left.chain.base[2][3] - 0.5).abs() < 1e-12);
    let f = left.frames(&IDENTITY, &[0.3, 0.0]);
    assert!((pos(&f[0])[0] - (-1.0 + 0.3)).abs() < 1e-12 && (pos(&f[0])[2] - 1.0).abs() < 1e-12);
    assert!((pos(&f[1])[2] - 3.0).abs() < 1e-12);
    // The revolute tip rotates about y: its frame's x axis tilts by the angle.
    let f = left.frames(&IDENTITY, &[0.0, 0.5]);
    assert!((f[1][0][0] - 0.5f64.cos()).abs() < 1e-12 && (f[1][2][0] + 0.5f64.sin()).abs() < 1e-12);
    // The right slide mimics the left one, mirrored by the yaw of π: the two
    // finger frames stay symmetric about x = 0.
    let mut st = h.rest_state(IDENTITY);
    st.joints[0] = vec![0.6, 0.0];
    h.apply_couplings(&mut st);
    assert_eq!(st.joints[1], vec![0.6]);
    let fr = h.frames(&st);
    assert!((pos(&fr[0][0])[0] + pos(&fr[1][0])[0]).abs() < 1e-12);
    assert!((pos(&fr[1][0])[0] - 0.4).abs() < 1e-12);
    // Geometry: the fixed mount merged into the palm (box + cylinder); the tip mesh
    // resolved through package:// and scaled by 0.5.
    assert_eq!(h.palm.collision.len(), 2);
    assert!(h.palm.mesh.is_closed());
    let tip = &left.links[1];
    let (lo, hi) = tip.mesh.bbox();
    assert!((hi[0] - lo[0] - 0.5).abs() < 1e-6);
    assert!(matches!(&tip.collision[0].shape, ConvexShape::Hull { points } if points.len() == 8));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn urdf_mimic_within_a_finger_follows_its_leader() {
    let text = GRIPPER.replace(
        r#"<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        r#"<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="left_slide" multiplier="2" offset="0.1"/>"#,
    );
    let dir = tmpdir("urdf-mimic");
    let p = write_gripper(&dir, &text);
    let h = Hand::load(&p, Some(&dir)).unwrap();
    let left = &h.fingers[0];
    assert_eq!(left.dof(), 1);
    let all = left.chain.expand(&[0.25]);
    assert!((all[1] - 0.6).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn hand_err(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    Hand::load(&p, Some(dir)).unwrap_err().to_string()
}

#[test]
fn bad_hand_files_name_the_file_and_place() {
    let dir = tmpdir("badhand");
    let good = std::fs::read_to_string("hands/three_finger.ron").unwrap();
    let cases: Vec<(&str, String, &[&str])> = vec![
        (
            "syntax.ron",
            good.replacen("name: \"three_finger\",", "name: \"three_finger\"", 1),
            &["syntax.ron", "line 4, column"],
        ),
        (
            "kind.ron",
            good.replacen("limits: (-0.6, 1.75),", "kind: Spherical,\n limits: (-0.6, 1.75),", 1),
            &["kind.ron", "line", "Spherical"],
        ),
        (
            "order.ron",
            good.replacen("\"finger2\",\n    \"finger1\"", "\"finger2\",\n    \"thumb\"", 1),
            &["order.ron", "search_order[1]", "no finger named \"thumb\""],
        ),
        (
            "limits.ron",
            good.replacen("limits: (-0.6, 1.75),", "limits: (1.0, -1.0),", 1),
            &["limits.ron", "fingers[0] \"finger1\".joints[0]", "min > max"],
        ),
        (
            "dup.ron",
            good.replacen("name: \"finger2\"", "name: \"finger1\"", 1),
            &["dup.ron", "fingers[1]", "duplicate finger name"],
        ),
        (
            "profile.ron",
            good.replacen("end: 1.6,", "end: 2.6,", 1),
            &["profile.ron", "joints[0].profile", "outside the limits"],
        ),
        (
            "mesh.ron",
            good.replacen(
                "shape: Cylinder(\n        radius: 6.0,\n        length: 1.5,\n        segments: 160,\n      ),",
                "shape: Mesh(file: \"missing.stl\"),",
                1,
            ),
            &["mesh.ron", "palm[0]", "missing.stl", "cannot read STL"],
        ),
        (
            "radius.ron",
            good.replacen("radius: 0.3,", "radius: 0.9,", 1),
            &["radius.ron", "joints[0].geometry[0]", "less than half"],
        ),
        (
            "nan.ron",
            good.replacen("a: 5.0,", "a: NaN,", 1),
            &["nan.ron", "joints[0]", "not finite"],
        ),
        (
            "unknown.ron",
            good.replacen("name: \"three_finger\",", "name: \"three_finger\",\n  colour: 3,", 1),
            &["unknown.ron", "line 4, column 3", "colour"],
        ),
    ];
    for (name, text, needles) in cases {
        assert_ne!(text, good, "{name}: the test's edit did not apply");
        let msg = hand_err(&dir, name, &text);
        for n in needles {
            assert!(msg.contains(n), "{name}: {msg:?} lacks {n:?}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_urdf_files_name_the_file_and_place() {
    let dir = tmpdir("badurdf");
    let cases: Vec<(&str, String, &[&str])> = vec![
        (
            "missing_parent.urdf",
            GRIPPER.replace(r#"<parent link="left"/>"#, r#"<parent link="lefty"/>"#),
            &["missing_parent.urdf", "joint \"left_tip_joint\"", "parent link \"lefty\" is not defined"],
        ),
        (
            "cycle.urdf",
            GRIPPER.replace(
                "</robot>",
                r#"<joint name="loop" type="fixed"><parent link="left_tip"/><child link="base"/></joint></robot>"#,
            ),
            &["cycle.urdf", "cycle"],
        ),
        (
            "two_parents.urdf",
            GRIPPER.replace(
                "</robot>",
                r#"<joint name="again" type="fixed"><parent link="right"/><child link="left_tip"/></joint></robot>"#,
            ),
            &["two_parents.urdf", "joint \"again\"", "not a tree"],
        ),
        (
            "floating.urdf",
            GRIPPER.replace(r#"name="left_tip_joint" type="revolute""#, r#"name="left_tip_joint" type="floating""#),
            &["floating.urdf", "joint \"left_tip_joint\"", "unsupported joint type"],
        ),
        (
            "unknown.urdf",
            GRIPPER.replace(r#"name="left_tip_joint" type="revolute""#, r#"name="left_tip_joint" type="hinge""#),
            &["unknown.urdf", "invalid URDF", "hinge"],
        ),
        (
            "branch.urdf",
            GRIPPER.replace(
                "</robot>",
                r#"<link name="extra"/><joint name="extra_joint" type="fixed"><parent link="left"/><child link="extra"/></joint></robot>"#,
            ),
            &["branch.urdf", "link \"left\"", "serial chains"],
        ),
        (
            "nomesh.urdf",
            GRIPPER.replace("package://grip/meshes/tip.stl", "package://grip/meshes/gone.stl"),
            &["nomesh.urdf", "link \"left_tip\"", "gone.stl", "cannot read STL"],
        ),
        ("garbage.urdf", "<robot name=".to_string(), &["garbage.urdf", "invalid URDF"]),
        (
            "nan_origin.urdf",
            GRIPPER.replace(r#"<origin xyz="0 0 2"/>"#, r#"<origin xyz="0 NaN 2"/>"#),
            &["nan_origin.urdf", "joint \"left_tip_joint\"", "origin.xyz[1]", "not finite"],
        ),
        (
            "inf_mimic.urdf",
            GRIPPER.replace(r#"<mimic joint="left_slide"/>"#, r#"<mimic joint="left_slide" multiplier="inf"/>"#),
            &["inf_mimic.urdf", "joint \"right_slide\"", "mimic.multiplier", "not finite"],
        ),
        (
            "nan_size.urdf",
            GRIPPER.replace(r#"<box size="4 1 1"/>"#, r#"<box size="4 nan 1"/>"#),
            &["nan_size.urdf", "link \"base\"", "not finite"],
        ),
    ];
    std::fs::create_dir_all(dir.join("grip/meshes")).unwrap();
    grasplab::model::TriMesh::cuboid(1.0, 1.0, 1.0)
        .write_stl(&dir.join("grip/meshes/tip.stl"))
        .unwrap();
    for (name, text, needles) in cases {
        let msg = hand_err(&dir, name, &text);
        for n in needles {
            assert!(msg.contains(n), "{name}: {msg:?} lacks {n:?}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn mesh_links_warn_about_degenerate_and_open_meshes() {
    let dir = tmpdir("meshwarn");
    let mut m = grasplab::model::TriMesh::cuboid(1.0, 1.0, 1.0);
    m.triangles.pop(); // open
    m.triangles.push([0, 0, 1]); // degenerate
    m.write_stl(&dir.join("pad.stl")).unwrap();
    let text = r#"(name: "m", palm: [(shape: Box(size: (1.0, 1.0, 1.0)))],
      fingers: [(name: "f", base: (), joints: [(a: 1.0, alpha: 0.0, limits: (0.0, 1.0),
        geometry: [(shape: Mesh(file: "pad.stl", scale: 2.0))])])])"#;
    let p = dir.join("m.ron");
    std::fs::write(&p, text).unwrap();
    let h = Hand::load(&p, None).unwrap();
    let w = h.warnings.join("\n");
    assert!(
        w.contains("fingers[0] \"f\".joints[0].geometry[0]") && w.contains("dropped 1 degenerate"),
        "{w}"
    );
    assert!(w.contains("not closed"), "{w}");
    // The mesh collides as its hull (8 corners of the scaled cube).
    match &h.fingers[0].links[0].collision[0].shape {
        ConvexShape::Hull { points } => {
            assert_eq!(points.len(), 8);
            assert!(points
                .iter()
                .all(|p| p.iter().all(|c| (c.abs() - 1.0).abs() < 1e-6)));
        }
        s => panic!("{s:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
