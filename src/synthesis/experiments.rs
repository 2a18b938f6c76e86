//! The experiment scenes (`scenes/experiments/`, written by
//! `simrun generate-scenes`): the thesis's nine runs (§5.4, Tables 5.3, 5.5,
//! 5.7) and the Ch. 7 block grasp. Palm poses are computed so the palm just
//! touches the object: the palm is moved along its normal toward the object
//! until contact (bisection to 1e-9 on intersection tests).

use super::scene::{ContactSpec, GraspScene, ObjectSpec, ThesisStage, TorqueScaleSpec};
use crate::collision::{ConvexBody, Obstacle, Target};
use crate::geom::pose_of;
use crate::model::hand::Hand;
use crate::model::kinematics::{mul, translation, Mat4};
use crate::model::shape::Pose;
use crate::model::TriMesh;
use std::path::Path;

/// The palm pose with orientation `rpy`, whose centre line (through `aim`, along
/// the palm normal) is approached until the palm touches the object at `object_pose`.
pub fn touching_palm(
    hand: &Hand,
    object: &TriMesh,
    object_pose: &Mat4,
    rpy: [f64; 3],
    aim: [f64; 3],
) -> Pose {
    let target = Target::new(object, object_pose).expect("generated objects are valid");
    let palm = ConvexBody::from_geometry(&hand.palm);
    let r = Pose { xyz: [0.0; 3], rpy }.matrix();
    let n = [r[0][2], r[1][2], r[2][2]];
    let at = |s: f64| {
        let m = mul(
            &translation(aim[0] - n[0] * s, aim[1] - n[1] * s, aim[2] - n[2] * s),
            &r,
        );
        (m, pose_of(&m))
    };
    // Moved in along the palm normal from 100 units out until it touches
    // (the planner's bisection, in steps of 0.05 to 1e-9).
    let hi = super::planner::touching_offset(
        100.0,
        0.05,
        -100.0,
        1e-9,
        |s| target.intersects(&palm, &at(s).1),
        |s| target.distance(&palm, &at(s).1, 200.0),
    )
    .expect("the generated palm line meets the object");
    let p = Pose::from_matrix(&at(hi).0);
    Pose {
        xyz: p.xyz.map(|v| (v * 1e9).round() / 1e9),
        rpy,
    }
}

struct Spec {
    file: &'static str,
    name: &'static str,
    hand: &'static str,
    object: &'static str,
    object_rpy: [f64; 3],
    palm_rpy: [f64; 3],
    aim: [f64; 3],
    order: &'static [&'static str],
    thesis: Option<(ThesisStage, ThesisStage)>,
}

fn th(
    q1: f64,
    t1: f64,
    f1: usize,
    q2: f64,
    t2: f64,
    f2: usize,
) -> Option<(ThesisStage, ThesisStage)> {
    Some((
        ThesisStage {
            quality: q1,
            time_s: t1,
            fingers: f1,
        },
        ThesisStage {
            quality: q2,
            time_s: t2,
            fingers: f2,
        },
    ))
}

fn specs() -> Vec<Spec> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let up = [0.0; 3];
    let down = [PI, 0.0, 0.0];
    let tf = &["finger2", "finger1", "finger3"][..];
    let rw = &["thumb", "middle", "ring", "index"][..];
    vec![
        Spec {
            file: "01_three_finger_sphere.ron",
            name: "three_finger/sphere",
            hand: "three_finger.ron",
            object: "sphere.stl",
            object_rpy: up,
            palm_rpy: up,
            aim: [0.0; 3],
            order: tf,
            thesis: th(0.4392, 4.16, 1, 0.6905, 30.48, 3),
        },
        Spec {
            file: "02_three_finger_rook.ron",
            name: "three_finger/rook",
            hand: "three_finger.ron",
            object: "rook.stl",
            object_rpy: up,
            palm_rpy: up,
            aim: [0.0; 3],
            order: tf,
            thesis: th(0.0002, 4.14, 1, 0.1975, 7.16, 3),
        },
        Spec {
            file: "03_three_finger_rabbit.ron",
            name: "three_finger/rabbit",
            hand: "three_finger.ron",
            object: "rabbit.stl",
            object_rpy: up,
            palm_rpy: down,
            aim: [2.0, 0.0, 11.0],
            order: tf,
            thesis: th(0.0367, 7.35, 1, 0.1484, 22.99, 3),
        },
        Spec {
            file: "04_rowdy_sphere.ron",
            name: "rowdy/sphere",
            hand: "rowdy.ron",
            object: "sphere.stl",
            object_rpy: up,
            palm_rpy: up,
            aim: [0.0; 3],
            order: rw,
            thesis: th(0.139688131, 7.346436, 1, 0.577532726, 15.0815, 4),
        },
        Spec {
            file: "05_rowdy_rook.ron",
            name: "rowdy/rook",
            hand: "rowdy.ron",
            object: "rook.stl",
            object_rpy: up,
            palm_rpy: up,
            aim: [0.0; 3],
            order: rw,
            thesis: th(0.210036925, 16.54367, 1, 0.305938205, 20.8084, 4),
        },
        Spec {
            file: "06_rowdy_rabbit.ron",
            name: "rowdy/rabbit",
            hand: "rowdy.ron",
            object: "rabbit.stl",
            object_rpy: up,
            palm_rpy: up,
            aim: [0.0; 3],
            order: rw,
            thesis: th(0.100525552, 23.6711, 1, 0.17160677, 42.73118, 4),
        },
        Spec {
            file: "07_prototype1_sphere.ron",
            name: "prototype1/sphere",
            hand: "prototype1.ron",
            object: "sphere.stl",
            object_rpy: up,
            palm_rpy: up,
            aim: [0.0, 0.5, 0.0],
            order: &["thumb", "middle", "index", "ring", "pinky"],
            thesis: th(0.100, 7.75, 1, 0.349, 24.52, 5),
        },
        Spec {
            file: "08_prototype1_rook.ron",
            name: "prototype1/rook",
            hand: "prototype1.ron",
            object: "rook.stl",
            object_rpy: up,
            palm_rpy: up,
            aim: [0.0, 0.5, 0.0],
            order: &["thumb", "pinky", "middle", "ring", "index"],
            thesis: th(0.005, 16.57, 3, 0.082, 8.96, 5),
        },
        Spec {
            file: "09_prototype1_rabbit.ron",
            name: "prototype1/rabbit",
            hand: "prototype1.ron",
            object: "rabbit.stl",
            object_rpy: [0.0, 0.0, 165.0f64.to_radians()],
            palm_rpy: up,
            aim: [0.0, 0.5, 0.0],
            order: &["index", "thumb", "middle", "ring", "pinky"],
            thesis: th(0.078, 38.21, 2, 0.200, 37.64, 5),
        },
        Spec {
            file: "10_rowdy_block.ron",
            name: "rowdy/block (Ch. 7)",
            hand: "rowdy.ron",
            object: "block.stl",
            object_rpy: [0.0, 0.0, FRAC_PI_2],
            palm_rpy: up,
            aim: [0.0; 3],
            order: rw,
            thesis: None,
        },
    ]
}

/// The experiment scenes as `(file name, scene)`; `root` is the repository root
/// (hands and objects are read from it to compute touching palm poses).
pub fn scenes(root: &Path) -> Result<Vec<(&'static str, GraspScene)>, crate::model::ModelError> {
    let mut out = Vec::new();
    for s in specs() {
        let hand = Hand::load(&root.join("hands").join(s.hand), None)?;
        let object = TriMesh::load(&root.join("objects").join(s.object), 1.0)?;
        let opose = Pose {
            xyz: [0.0; 3],
            rpy: s.object_rpy,
        };
        let palm = touching_palm(&hand, &object, &opose.matrix(), s.palm_rpy, s.aim);
        out.push((
            s.file,
            GraspScene {
                name: s.name.into(),
                hand: format!("../../hands/{}", s.hand),
                object: ObjectSpec {
                    file: format!("../../objects/{}", s.object),
                    scale: 1.0,
                    pose: opose,
                },
                palm,
                search_order: s.order.iter().map(|x| x.to_string()).collect(),
                profiles: Default::default(),
                contact: Some(ContactSpec {
                    model: "PF".into(),
                    mu: 0.5,
                    edges: 8,
                }),
                torque_scale: TorqueScaleSpec::MaxRadius,
                floor: None,
                thesis: s.thesis,
            },
        ));
    }
    Ok(out)
}

/// The `.ron` scenes of folder `dir`, sorted by name (at least one).
pub fn scene_files(dir: &Path) -> Result<Vec<std::path::PathBuf>, crate::error::LoadError> {
    let name = dir.display().to_string();
    let rd = std::fs::read_dir(dir)
        .map_err(|e| crate::error::LoadError::file(&name, format!("cannot read folder: {e}")))?;
    let mut v: Vec<std::path::PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(crate::error::LoadError::file(&name, "no .ron scenes"));
    }
    Ok(v)
}

/// Writes the experiment scenes into `dir` (touching palm poses computed from
/// the hands and objects under `root`); returns the files written.
pub fn write_scenes(
    root: &Path,
    dir: &Path,
) -> Result<Vec<std::path::PathBuf>, crate::model::ModelError> {
    crate::error::create_dir(dir)?;
    let mut out = Vec::new();
    for (name, s) in scenes(root)? {
        let p = dir.join(name);
        crate::error::write_file(&p, to_ron(&s).as_bytes())?;
        out.push(p);
    }
    Ok(out)
}

/// A scene as RON text.
pub fn to_ron(s: &GraspScene) -> String {
    let cfg = ron::ser::PrettyConfig::new()
        .struct_names(false)
        .indentor("  ")
        .extensions(ron::extensions::Extensions::IMPLICIT_SOME);
    let mut t = ron::ser::to_string_pretty(s, cfg).expect("scenes serialise");
    t.push('\n');
    t
}
