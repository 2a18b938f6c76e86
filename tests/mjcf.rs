//! MJCF hands as public models write them (issue 25): the gallery fixtures
//! in `tests/fixtures/mjcf/` (scenery beside the hand, include fragments and
//! nested classes, couplings in every polynomial form, contact excludes,
//! actuators of several kinds) load with the parts that cannot be used
//! reported, their frames equal forward kinematics composed by hand, and
//! every coupling is followed exactly.

mod common;

use common::{simrun, write};
use grasplab::model::kinematics::{Mat4, IDENTITY};
use grasplab::model::{Hand, LoadOptions};
use std::path::Path;

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/mjcf")
        .join(name)
}

fn load(name: &str) -> Hand {
    Hand::load(&fixture(name), None).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn load_err(name: &str, opts: &LoadOptions) -> String {
    match Hand::load_with(&fixture(name), opts) {
        Ok(_) => panic!("{name} loaded"),
        Err(e) => e.to_string(),
    }
}

fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn trans(x: f64, y: f64, z: f64) -> Mat4 {
    [
        [1.0, 0.0, 0.0, x],
        [0.0, 1.0, 0.0, y],
        [0.0, 0.0, 1.0, z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Rotation about a coordinate axis (0 x, 1 y, 2 z), written out.
fn rot(axis: usize, t: f64) -> Mat4 {
    let (s, c) = t.sin_cos();
    match axis {
        0 => [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, c, -s, 0.0],
            [0.0, s, c, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
        1 => [
            [c, 0.0, s, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [-s, 0.0, c, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
        _ => [
            [c, -s, 0.0, 0.0],
            [s, c, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    }
}

fn close(a: &Mat4, b: &Mat4) -> bool {
    (0..3).all(|i| (0..4).all(|j| (a[i][j] - b[i][j]).abs() < 1e-12))
}

fn finger<'a>(h: &'a Hand, name: &str) -> &'a grasplab::model::Finger {
    &h.fingers[h.finger(name).unwrap_or_else(|| panic!("no finger {name}"))]
}

#[test]
fn scenery_beside_the_hand_is_reported_and_the_hand_is_the_jointed_subtree() {
    let h = load("scenery.xml");
    assert_eq!(h.fingers.len(), 2);
    assert_eq!(h.dof(), 4);
    let w = h.warnings.join("\n");
    for part in [
        "\"table\" (line 7) (jointless)",
        "\"target\" (line 10) (mocap)",
        "\"cube\" (line 13) (free body)",
        "3 bodies beside the hand ignored",
        "1 geoms outside the hand ignored",
        "body \"palm\" (line 18) joint wrist",
    ] {
        assert!(w.contains(part), "{part:?} not in\n{w}");
    }
    // The left finger's tip frame, composed by hand from the file: body pos
    // (0.03, 0, 0.01), hinge about y; child at (0, 0, 0.05), hinge about y.
    let (q1, q2) = (0.3, 0.4);
    let want = mul(
        &mul(&trans(0.03, 0.0, 0.01), &rot(1, q1)),
        &mul(&trans(0.0, 0.0, 0.05), &rot(1, q2)),
    );
    let got = finger(&h, "left").frames(&IDENTITY, &[q1, q2]);
    assert!(close(got.last().unwrap(), &want), "{got:?}\n{want:?}");
    // Naming the palm the loader infers gives the same hand.
    let named = Hand::load_with(
        &fixture("scenery.xml"),
        &LoadOptions {
            palm: Some("palm"),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(named.fingers, h.fingers);
    // A palm that is not a body lists the bodies; one outside the hand says so.
    let e = load_err(
        "scenery.xml",
        &LoadOptions {
            palm: Some("hand"),
            ..Default::default()
        },
    );
    assert!(
        e.contains("--palm \"hand\"")
            && e.contains("bodies: table, target, cube, mount, palm, left"),
        "{e}"
    );
    let e = load_err(
        "scenery.xml",
        &LoadOptions {
            palm: Some("table"),
            ..Default::default()
        },
    );
    assert!(e.contains("not in the hand's subtree"), "{e}");
}

#[test]
fn two_jointed_top_level_bodies_need_a_root_and_the_error_lists_them() {
    let e = load_err("two_hands.xml", &LoadOptions::default());
    assert!(
        e.contains("2 top-level bodies carry joints: \"second\" (line 7), \"mount\" (line 17)")
            && e.contains("--root"),
        "{e}"
    );
    let h = Hand::load_with(
        &fixture("two_hands.xml"),
        &LoadOptions {
            root: Some("mount"),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(h.fingers, load("scenery.xml").fingers);
    assert!(h
        .warnings
        .iter()
        .any(|w| w.contains("\"second\" (line 7) (jointed)")));
    // The command line takes --root too.
    let f = fixture("two_hands.xml");
    let (code, out, err) = simrun(&["hand", f.to_str().unwrap(), "--root", "mount"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("2 fingers, 4 DOF"), "{out}");
    let (code, _, err) = simrun(&["hand", f.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("two_hands.xml") && err.contains("--root BODY"),
        "{err}"
    );
}

#[test]
fn body_includes_and_nested_default_classes_load_and_a_fragment_is_named_as_one() {
    let h = load("main.xml");
    assert_eq!(h.fingers.len(), 2);
    for name in ["f1", "f2"] {
        let f = finger(&h, name);
        let j = &f.chain.joints;
        assert_eq!(j.len(), 2, "{name}");
        // `knuckle` (nested in `hand`) turns about z within ±0.3; the flexion
        // takes `hand`'s y axis and range.
        assert_eq!((j[0].axis, j[0].limits), ([0.0, 0.0, 1.0], (-0.3, 0.3)));
        assert_eq!((j[1].axis, j[1].limits), ([0.0, 1.0, 0.0], (0.0, 1.2)));
    }
    // f1's visual-class box is its render mesh, its capsule the collision piece.
    let l = &finger(&h, "f1").links[1];
    assert_eq!(l.collision.len(), 1);
    assert_eq!(l.mesh.triangles.len(), 12, "a box");
    let e = load_err("hand_fragment.xml", &LoadOptions::default());
    assert!(e.contains("<include> fragment"), "{e}");
    // The same body fragment under MuJoCo 2's <mujocoinclude> root (which
    // MuJoCo still reads; gymnasium-robotics' Adroit hand is written so)
    // gives the same hand.
    let d = common::fresh_dir("mjcf-mujocoinclude");
    let dir = fixture("main.xml").parent().unwrap().to_path_buf();
    for f in ["main.xml", "hand_fragment.xml", "defaults.xml"] {
        let text = std::fs::read_to_string(dir.join(f)).unwrap();
        let text = if f == "hand_fragment.xml" {
            text.replace("<mujoco>", "<mujocoinclude>")
                .replace("<mujoco ", "<mujocoinclude ")
                .replace("</mujoco>", "</mujocoinclude>")
        } else {
            text
        };
        write(&d, f, &text);
    }
    let old = Hand::load(Path::new(&d).join("main.xml").as_path(), None).unwrap();
    assert_eq!(old.fingers, h.fingers);
}

#[test]
fn couplings_follow_their_polynomials_exactly() {
    let h = load("couplings.xml");
    assert!(
        h.warnings
            .iter()
            .any(|w| w.contains("equality[5]: inactive")),
        "{:?}",
        h.warnings
    );
    // a: a_abd held at 0.25 by a one-joint equality: a fixed row whose
    // frame is the body pose turned by 0.25 about x.
    let a = finger(&h, "a");
    assert_eq!(a.chain.dof(), 2);
    let fr = a.frames(&IDENTITY, &[0.0, 0.7]);
    assert!(close(&fr[0], &mul(&trans(0.04, 0.0, 0.01), &rot(0, 0.25))));
    // a_dist − 0 = 0.1 + 0.5 · (a_mid − ref 0.2).
    let all = a.chain.expand(&[0.3, 0.7]);
    assert!(
        (all[3] - (0.1 + 0.5 * (0.7 - 0.2))).abs() < 1e-15,
        "{all:?}"
    );
    // a_mid's body is as written at q = ref: rotated by q − 0.2.
    let mid = mul(
        &mul(&fr[0], &mul(&rot(1, 0.0), &trans(0.0, 0.0, 0.04))),
        &rot(1, 0.7 - 0.2),
    );
    assert!(close(&fr[2], &mid), "{:?}\n{mid:?}", fr[2]);
    // b: quadratic, b_dist = 0.8 m + 0.3 m².
    let b = finger(&h, "b");
    for m in [-0.2, 0.4, 1.5] {
        let all = b.chain.expand(&[0.1, m]);
        assert!((all[2] - (0.8 * m + 0.3 * m * m)).abs() < 1e-15);
    }
    // c: a Jaco-style tendon (0.4 c_prox − 0.4 c_dist) held at 0.
    let c = finger(&h, "c");
    assert_eq!(c.chain.dof(), 1);
    assert_eq!(c.chain.expand(&[0.9]), vec![0.9, 0.9]);
    // d: three joints on a pulled tendon share its length: 2 d_1, 4 d_1.
    let d = finger(&h, "d");
    assert_eq!(d.chain.expand(&[0.2]), vec![0.2, 0.4, 0.8]);
    // Its motor (ctrl 1 × gear 2 on the tendon) rates each joint by its coef.
    let e: Vec<Option<f64>> = d.chain.joints.iter().map(|j| j.effort).collect();
    assert_eq!(e, vec![Some(2.0), Some(1.0), Some(0.5)]);
    // e follows b across fingers, tendon to tendon: 2 e = b + 0.5 b².
    assert_eq!(h.couplings.len(), 1);
    let mut s = h.rest_state(IDENTITY);
    let bi = h.finger("b").unwrap();
    s.joints[bi][0] = 0.6;
    h.apply_couplings(&mut s);
    let ev = s.joints[h.finger("e").unwrap()][0];
    assert!((ev - (0.6 + 0.5 * 0.36) / 2.0).abs() < 1e-15, "{ev}");
    assert_eq!(h.dof(), 6);
}

#[test]
fn couplings_of_couplings_follow_the_composed_polynomial() {
    let h = load("coupling_chain.xml");
    // drive + 1.5 inner_finger = 0 and inner_finger + 3.5 inner_knuckle = 0
    // (the second listed first): the knuckle, a chain of its own, follows
    // the driver at +1/5.25 through the inner finger's −1/1.5.
    let outer = finger(&h, "outer");
    assert_eq!(outer.chain.dof(), 1);
    for x in [0.0, 0.3, 0.7] {
        let all = outer.chain.expand(&[x]);
        assert!((all[1] + x / 1.5).abs() < 1e-15, "{all:?}");
    }
    assert_eq!(h.couplings.len(), 1);
    let mut s = h.rest_state(IDENTITY);
    s.joints[h.finger("outer").unwrap()][0] = 0.63;
    h.apply_couplings(&mut s);
    let k = s.joints[h.finger("knuckle").unwrap()][0];
    assert!((k - 0.63 / 5.25).abs() < 1e-15, "{k}");
    // q_mid = 0.5 p + 0.25 p², q_dist − ref 0.1 = 0.05 + 2 q_mid:
    // q_dist = 0.15 + p + 0.5 p², one variable for the chain.
    let q = finger(&h, "q");
    assert_eq!(q.chain.dof(), 1);
    for p in [-0.2, 0.4, 1.1] {
        let all = q.chain.expand(&[p]);
        assert!((all[1] - (0.5 * p + 0.25 * p * p)).abs() < 1e-15);
        assert!((all[2] - (0.15 + p + 0.5 * p * p)).abs() < 1e-14, "{all:?}");
    }
    assert_eq!(h.dof(), 2);
}

#[test]
fn coupling_cycles_and_compositions_above_the_fourth_degree_are_named() {
    let d = common::fresh_dir("mjcf-chains");
    let hand = |eqs: &str| {
        format!(
            r#"<mujoco model="c">
  <compiler angle="radian"/>
  <default><joint axis="1 0 0" range="-1 1"/><geom type="sphere" size="0.01"/></default>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.02 0.02 0.01"/>
      <body name="f" pos="0 0 0.01">
        <joint name="j1"/><geom/>
        <body name="f2" pos="0 0 0.02"><joint name="j2"/><geom/>
          <body name="f3" pos="0 0 0.02"><joint name="j3"/><geom/></body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
{eqs}
  </equality>
</mujoco>
"#
        )
    };
    // (file, equalities, the equality named, what the error says)
    let cases = [
        (
            "cycle.xml",
            r#"    <joint joint1="j2" joint2="j3" polycoef="0 1 0 0 0"/>
    <joint joint1="j3" joint2="j2" polycoef="0 1 0 0 0"/>"#,
            "equality[0]",
            "cycle",
        ),
        (
            "degree.xml",
            r#"    <joint joint1="j2" joint2="j1" polycoef="0 1 0 1 0"/>
    <joint joint1="j3" joint2="j2" polycoef="0 1 1 0 0"/>"#,
            "equality[1]",
            "fourth degree",
        ),
    ];
    for (name, eqs, place, why) in cases {
        let f = write(&d, name, &hand(eqs));
        let e = Hand::load(Path::new(&f), None).unwrap_err().to_string();
        assert!(
            e.contains(name) && e.contains(place) && e.contains(why),
            "{e}"
        );
    }
}

#[test]
fn contact_excludes_are_honoured_or_reported() {
    let h = load("excludes.xml");
    // pad (part of the palm) – f1_tip (row 2): f1's first three rows skip the palm.
    assert_eq!(finger(&h, "f1").palm_rows, 3);
    assert_eq!(finger(&h, "f2").palm_rows, 1);
    let w = h.warnings.join("\n");
    assert!(
        w.contains("finger \"f1\" rows 1..2 now skip the palm too"),
        "{w}"
    );
    assert!(w.contains("links of fingers \"f1\" and \"f2\""), "{w}");
    assert!(
        w.contains("1 exclude pair(s) not between parts of the hand ignored: \"post\"–\"palm\""),
        "{w}"
    );
}

#[test]
fn contype_conaffinity_bitmasks_that_never_meet_keep_the_fingers_off_the_palm_test() {
    // The same hand as excludes.xml, every hand geom contype 1 conaffinity
    // 0 (the pad included, through the class default): no pair of hand
    // geoms collides in MuJoCo, so no finger row is tested against the palm.
    let h = load("bitmask.xml");
    assert_eq!(finger(&h, "f1").palm_rows, 3);
    assert_eq!(finger(&h, "f2").palm_rows, 2);
    assert!(
        h.warnings
            .iter()
            .any(|w| w.contains("contype/conaffinity") && w.contains("\"f1\" (3 of 3 rows)")),
        "{:?}",
        h.warnings
    );
    // The thumb: its base's (1, 1) marker box sits on the palm, its parent
    // (MuJoCo filters parent and child), its middle never meets the palm,
    // its tip is paired with it: two rows skip the palm (before: one, the
    // base's box taken to collide).
    assert_eq!(finger(&h, "th").palm_rows, 2);
    assert!(
        h.warnings
            .iter()
            .any(|w| w.contains("\"th\" (2 of 3 rows)")),
        "{:?}",
        h.warnings
    );
    // Its tip's range lies below 0: its search profile closes downwards
    // (URDF and MJCF give no closing direction; towards the upper limit, 0,
    // it would not move).
    let th = finger(&h, "th");
    let p = th.profiles[2];
    assert_eq!((p.start, p.end), (0.0, -1.5));
    assert_eq!((th.profiles[0].start, th.profiles[0].end), (0.0, 1.5));
    // Default masks (1, 1) collide: the parent–child rule alone.
    assert_eq!(finger(&load("scenery.xml"), "left").palm_rows, 1);
}

#[test]
fn actuators_rate_their_joints_and_the_rest_are_reported() {
    let h = load("actuators.xml");
    // Position-servo gains kept on their joints (MuJoCo's kp·gear², kv·gear²,
    // a general servo's gain and −biasprm[2]); other kinds carry none.
    let gains = |f: &str| finger(&h, f).chain.joints[0].servo_gains;
    assert_eq!(gains("p"), Some((10.0, 0.0)), "position kp, kv 0");
    assert_eq!(gains("s"), Some((5.0, 0.1)), "general servo");
    assert_eq!(gains("m"), None, "motor");
    assert_eq!(gains("i"), None, "intvelocity: not a position servo");
    // The actuated drive uses them only when asked, the effort limit kept.
    let mut a = grasplab::physics::hand::Actuators {
        length_unit: Some(1.0),
        mass_unit: 1.0,
        ..Default::default()
    };
    let row = |a: &grasplab::physics::hand::Actuators, f: &str| {
        let i = h.fingers.iter().position(|x| x.name == f).unwrap();
        a.servos(&h)[i][0]
    };
    let p = row(&a, "p");
    assert!((p.stiffness - 0.7 / 0.004).abs() < 1e-9, "{p:?}");
    assert!((p.damping - p.stiffness * 0.02).abs() < 1e-9, "{p:?}");
    a.file_servo_gains = true;
    let p = row(&a, "p");
    assert_eq!((p.stiffness, p.damping, p.max_force), (10.0, 0.0, 0.7));
    let s = row(&a, "s");
    assert_eq!((s.stiffness, s.damping, s.max_force), (5.0, 0.1, 0.4));
    let m = row(&a, "m");
    assert!(
        (m.stiffness - 1.0 / 0.004).abs() < 1e-9,
        "no file gains: {m:?}"
    );
    let effort = |f: &str, row: usize| finger(&h, f).chain.joints[row].effort;
    assert_eq!(effort("p", 0), Some(0.7), "position: forcerange");
    assert_eq!(effort("m", 0), Some(1.0), "motor: |ctrl| 2 × gear 0.5");
    assert_eq!(
        effort("g", 0),
        Some(3.0),
        "general motor: gain 3 × |ctrl| 1"
    );
    assert_eq!(effort("s", 0), Some(0.4), "general servo: forcerange");
    assert_eq!(effort("i", 0), Some(0.9), "intvelocity: forcerange");
    assert_eq!(effort("v", 0), None, "velocity servo: not mapped");
    assert_eq!(effort("u", 0), None, "position without a force limit");
    assert_eq!(
        (effort("t", 0), effort("t", 1)),
        (Some(3.0), Some(1.5)),
        "tendon × coef"
    );
    let w = h.warnings.join("\n");
    assert!(
        w.contains("1 actuator(s) not mapped") && w.contains("\"vel\" (line 32) (Velocity)"),
        "{w}"
    );
    assert!(
        w.contains("without a force limit") && w.contains("\"unlimited\" (line 34)"),
        "{w}"
    );
    assert!(w.contains("4 servo(s): their gains"), "{w}");
}

#[test]
fn errors_name_the_element_and_its_line() {
    let d = common::fresh_dir("mjcf-lines");
    let f = write(
        &d,
        "bad.xml",
        r#"<mujoco model="bad">
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.01 0.01 0.01"/>
      <body name="f" pos="0 0 0.01">
        <joint name="slider" type="slide" axis="0 0 1"/>
        <geom type="sphere" size="0.01"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"#,
    );
    let e = Hand::load(Path::new(&f), None).unwrap_err().to_string();
    assert!(
        e.contains("bad.xml")
            && e.contains("body \"f\" (line 5) joint \"slider\" (line 6)")
            && e.contains("needs a range"),
        "{e}"
    );
    let g = write(
        &d,
        "cycle.xml",
        r#"<mujoco><include file="cycle.xml"/><worldbody/></mujoco>"#,
    );
    let e = Hand::load(Path::new(&g), None).unwrap_err().to_string();
    assert!(e.contains("include cycle"), "{e}");
}

#[test]
fn joint_armature_and_friction_loss_reach_the_actuated_drive_when_asked() {
    let h = load("joint_dynamics.xml");
    let f = &h.fingers[0].chain.joints;
    let d = |r: usize| (f[r].dynamics.armature, f[r].dynamics.friction);
    // The class gives both; the tip overrides the armature and has no friction.
    assert_eq!(d(0), (Some(0.002), Some(0.05)));
    assert_eq!(d(1), (Some(0.001), None));
    let mut a = grasplab::physics::hand::Actuators {
        length_unit: Some(1.0),
        mass_unit: 1.0,
        ..Default::default()
    };
    let rows = |a: &grasplab::physics::hand::Actuators| {
        a.servos(&h)[0]
            .iter()
            .map(|s| (s.armature, s.friction))
            .collect::<Vec<_>>()
    };
    // By default the protocol's armature and no friction.
    assert_eq!(rows(&a), [(0.01, 0.0), (0.01, 0.0)]);
    a.file_joint_dynamics = true;
    assert_eq!(rows(&a), [(0.002, 0.05), (0.001, 0.0)]);
    // Still counted among what the default drive does not use.
    let w = h.warnings.join("\n");
    assert!(
        w.contains("2 joint(s) with stiffness, damping, armature or friction loss (the actuated drive uses damping with file_servo_gains, armature and friction loss with file_joint_dynamics; stiffness never)"),
        "{w}"
    );
}

#[test]
fn what_a_hand_model_does_not_use_is_counted() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("hands/robot16/robot16.xml");
    let h = Hand::load(&f, None).unwrap();
    let w = h.warnings.join("\n");
    // robot16.xml: a palm-centre site; every joint has damping (its defaults).
    assert!(
        w.contains("not used by grasplab: 1 site(s) of the hand, 17 joint(s) with stiffness, damping, armature or friction loss (the actuated drive"),
        "{w}"
    );
    assert!(!load("scenery.xml")
        .warnings
        .iter()
        .any(|w| w.contains("not used")));
}

#[test]
fn urdf_hands_take_root_and_palm_too() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("hands/robot16/robot16.urdf");
    let h = Hand::load(&f, None).unwrap();
    let e = match Hand::load_with(
        &f,
        &LoadOptions {
            palm: Some("nope"),
            ..Default::default()
        },
    ) {
        Ok(_) => panic!("loaded"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("--palm \"nope\"") && e.contains("no link of that name"),
        "{e}"
    );
    let text = std::fs::read_to_string(&f).unwrap();
    let root = text
        .split("<link name=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap();
    let same = Hand::load_with(
        &f,
        &LoadOptions {
            root: Some(root),
            palm: None,
            package_root: None,
            mjcf_angle: None,
        },
    )
    .unwrap();
    assert_eq!(same.fingers, h.fingers);
}

#[test]
fn a_tendon_held_to_a_narrow_range_couples_its_joints_at_the_middle() {
    let h = load("tendon_range.xml");
    // ff: −0.00805 ff_dist + 0.00705 ff_mid ∈ [−0.001, 0.001] (0.25 rad of
    // play; the distal joint listed first, as in Shadow): ff_dist =
    // (0.00705 / 0.00805) ff_mid, a mimic of the earlier joint of the finger.
    let ff = finger(&h, "ff");
    assert_eq!(ff.chain.dof(), 1);
    let all = ff.chain.expand(&[0.8]);
    assert!((all[1] - 0.8 * 0.00705 / 0.00805).abs() < 1e-15, "{all:?}");
    // mf: a range of ±0.02 (5 rad of play) is a limit, not a coupling: both
    // joints stay free, and the tendon is counted as unused.
    let mf = finger(&h, "mf");
    assert_eq!(mf.chain.dof(), 2);
    let w = h.warnings.join("\n");
    assert!(
        w.contains("\"ff_cpl\"") && w.contains("couples \"ff_dist\" to \"ff_mid\""),
        "{w}"
    );
    assert!(
        w.contains("1 fixed tendon(s)") && w.contains("\"mf_lim\""),
        "{w}"
    );
}

/// An open mesh warns that it collides as its convex hull only where it
/// collides: as a visual geom (contype and conaffinity 0) beside a capsule
/// it is only drawn and says nothing; as a body's only geom it is that
/// body's collision shape and is reported, naming the geom.
#[test]
fn open_visual_meshes_do_not_warn_of_collisions() {
    let d = common::fresh_dir("mjcf-open-visual");
    // A tetrahedron without its base: 3 triangles, open.
    let open = grasplab::model::TriMesh {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [0.01, 0.0, 0.0],
            [0.0, 0.01, 0.0],
            [0.0, 0.0, 0.01],
        ],
        triangles: vec![[0, 1, 3], [1, 2, 3], [2, 0, 3]],
    };
    assert!(!open.is_closed());
    open.write_stl(&d.join("open.stl")).unwrap();
    let xml = write(
        &d,
        "hand.xml",
        r#"<mujoco model="open">
  <compiler angle="radian"/>
  <asset><mesh name="open" file="open.stl"/></asset>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.02 0.02 0.005"/>
      <body name="a" pos="0.01 0 0.01">
        <joint name="a" axis="0 1 0" range="0 1"/>
        <geom name="a_visual" type="mesh" mesh="open" contype="0" conaffinity="0"/>
        <geom name="a_capsule" type="capsule" fromto="0 0 0 0 0 0.03" size="0.005"/>
        <body name="b" pos="0 0 0.03">
          <joint name="b" axis="0 1 0" range="0 1"/>
          <geom name="b_mesh" type="mesh" mesh="open"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>"#,
    );
    let h = Hand::load(Path::new(&xml), None).unwrap();
    let hull: Vec<&String> = h
        .warnings
        .iter()
        .filter(|w| w.contains("it collides as its convex hull"))
        .collect();
    assert_eq!(hull.len(), 1, "{:?}", h.warnings);
    assert!(hull[0].contains("b_mesh"), "{}", hull[0]);
}

#[test]
fn a_fragment_without_an_angle_unit_reads_degrees_as_mujoco_does_unless_told() {
    use grasplab::model::AngleUnit;
    // Alone, MuJoCo reads `range="0 1.51"` as degrees: 0.0263545 rad
    // (mujoco 4.2.0's jnt_range for robosuite's Jaco gripper, read alone).
    let h = load("angle_fragment.xml");
    let a = finger(&h, "a");
    assert!((a.chain.joints[0].limits.1 - 0.026354471705114374).abs() < 1e-15);
    assert!(
        h.warnings
            .iter()
            .any(|w| w.contains("angle_fragment.xml") && w.contains("--mjcf-angle radian")),
        "{:?}",
        h.warnings
    );
    // The body's euler turns with the unit too: 0.5° about z, then 0.5 rad.
    let base = |h: &Hand| a_base(finger(h, "a"));
    let d = 0.5f64.to_radians();
    assert!(close(&base(&h), &mul(&trans(0.015, 0.0, 0.01), &rot(2, d))));
    let opts = LoadOptions {
        mjcf_angle: Some(AngleUnit::Radian),
        ..LoadOptions::default()
    };
    let r = Hand::load_with(&fixture("angle_fragment.xml"), &opts).unwrap();
    let (a, b) = (finger(&r, "a"), finger(&r, "b"));
    assert_eq!(a.chain.joints[0].limits, (0.0, 1.51));
    assert_eq!(b.chain.joints[0].limits, (-0.2, 1.51));
    assert!(close(
        &base(&r),
        &mul(&trans(0.015, 0.0, 0.01), &rot(2, 0.5))
    ));
    assert!(
        !r.warnings.iter().any(|w| w.contains("compiler")),
        "{:?}",
        r.warnings
    );
    // A file that sets its unit keeps it, and says the option went unused.
    let d = common::fresh_dir("mjcf-angle");
    let text = std::fs::read_to_string(fixture("angle_fragment.xml"))
        .unwrap()
        .replace(
            "<mujoco model=\"angle_fragment\">",
            "<mujoco model=\"angle_fragment\">\n  <compiler angle=\"degree\"/>",
        );
    let f = write(&d, "set.xml", &text);
    let s = Hand::load_with(Path::new(&f), &opts).unwrap();
    assert!((finger(&s, "a").chain.joints[0].limits.1 - 0.026354471705114374).abs() < 1e-15);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("angle=\"degree\"") && w.contains("not applied")),
        "{:?}",
        s.warnings
    );
}

/// The base pose of a finger's first joint (its chain base times the first
/// joint's origin).
fn a_base(f: &grasplab::model::Finger) -> Mat4 {
    mul(&f.chain.base, &f.chain.joints[0].origin)
}

#[test]
fn parallel_jaws_shut_at_zero_close_towards_each_other_and_pass_each_other_by() {
    use grasplab::model::TriMesh;
    use grasplab::synthesis::planner::{PlanSettings, Planner};
    let h = load("parallel_jaws.xml");
    // Both jaws open at 4 cm and close to 0 (towards the other jaw).
    for name in ["left", "right"] {
        let p = &finger(&h, name).profiles[0];
        assert_eq!((p.start, p.end), (0.04, 0.0), "{name}");
    }
    // contype 0 / conaffinity 1 on both: MuJoCo never collides the jaws.
    assert_eq!(h.apart, vec![(0, 1)]);
    assert!(h
        .warnings
        .iter()
        .any(|w| w.contains("never collide with each other")));
    // Their guide blocks overlap by 2 mm in x: tested against each
    // other, no sweep of the jaw searched second could start. A 3 cm cube.
    let d = common::fresh_dir("mjcf-jaws");
    let mut stl = String::from("solid cube\n");
    let v = |i: usize| {
        [
            if i & 1 == 0 { -0.015 } else { 0.015 },
            if i & 2 == 0 { -0.015 } else { 0.015 },
            if i & 4 == 0 { -0.015 } else { 0.015 },
        ]
    };
    for t in [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ] {
        stl.push_str("facet normal 0 0 0\nouter loop\n");
        for i in t {
            let p = v(i);
            stl.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        stl.push_str("endloop\nendfacet\n");
    }
    stl.push_str("endsolid cube\n");
    let block = TriMesh::load(Path::new(&write(&d, "cube.stl", &stl)), 1.0).unwrap();
    let run = |h: &Hand| {
        Planner::new(h, &block)
            .settings(PlanSettings {
                attempts: 8,
                grasps: 2,
                palm_axis: Some([0.0, 0.0, 1.0]),
                ..Default::default()
            })
            .run(1)
            .unwrap()
    };
    let r = run(&h);
    assert!(r.force_closure_attempts > 0, "{r:?}");
    // A jaw the sweep stopped on a face touches it to rounding, which is not
    // "inside at the grasp" (before: every force closure dropped so).
    assert_eq!(r.inside_rejected, 0, "{:?}", r.closing_hits);
    assert!(!r.grasps.is_empty());
    let mut tested = h.clone();
    tested.apart.clear();
    // Tested against each other, the jaw searched second cannot start a
    // sweep (its guide block overlaps the first's): no grasp closes both
    // (a one-jaw grasp against the palm may still be found — or not, by
    // rounding, as the palm lands), while the untested pair closes both.
    assert!(
        r.grasps.iter().all(|g| g.fingers_used.len() == 2),
        "{:?}",
        r.grasps
    );
    let rt = run(&tested);
    assert!(
        rt.grasps.iter().all(|g| g.fingers_used.len() < 2),
        "{:?}",
        rt.grasps
    );
}

#[test]
fn a_finger_of_one_hinge_squeezes_by_its_link_not_its_axis() {
    // The finger's only frame sits on its hinge axis and never moves; the
    // squeeze pushes the link's centre (2 cm from the axis) 2 mm further:
    // 0.1 rad (first order). Before, such fingers (robosuite's Robotiq 85
    // and 140 inner knuckles) were not squeezed at all.
    let d = common::fresh_dir("mjcf-squeeze");
    let f = write(
        &d,
        "one_hinge.xml",
        r#"<mujoco model="one_hinge">
  <compiler angle="radian"/>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.02 0.02 0.01"/>
      <body name="bar" pos="0.02 0 0.01">
        <joint name="bar_hinge" axis="0 1 0" range="0 1"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.004"/>
      </body>
      <body name="other" pos="-0.02 0 0.01">
        <joint name="other_hinge" axis="0 -1 0" range="0 1"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.004"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"#,
    );
    let h = Hand::load(Path::new(&f), None).unwrap();
    let open = vec![vec![0.0], vec![0.0]];
    let q = vec![vec![0.3], vec![0.0]];
    let s = grasplab::model::squeeze::squeezed(&h, &open, &q, 0.002);
    assert!((s[0][0] - 0.4).abs() < 1e-6, "{s:?}");
    assert_eq!(s[1], vec![0.0], "an unused finger stays");
}
