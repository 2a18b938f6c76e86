//! `simrun hand FILE [--joints finger=v1,..]... [--palm x,y,z,r,p,y] [--json]`.

use anyhow::{bail, Result};
use grasplab::model::hand::{palm_pose, Hand};
use std::path::Path;
use std::path::PathBuf;

/// Summary and forward kinematics. Joints not given are 0 clamped into their
/// limits; given values outside the limits are an error. JSON: one world frame
/// per joint (DH row), 4×4 row-major.
pub fn run(
    file: &Path,
    joints: &[(String, Vec<f64>)],
    palm: Option<[f64; 6]>,
    opts: &grasplab::model::LoadOptions,
    json: bool,
    picture: Option<(&Path, super::grasp::View)>,
    gltf: Option<&Path>,
) -> Result<u8> {
    if let Some(g) = gltf {
        super::check_glb(g)?;
    }
    let h = Hand::load_with(file, opts)?;
    // The open posture the planner starts from (profile starts, fingers
    // that would overlap restarted at their opening limits).
    let open = || {
        let (profiles, _) = grasplab::synthesis::planner::open_profiles(&h);
        let mut state = h.rest_state(
            palm.map(palm_pose)
                .unwrap_or(grasplab::model::kinematics::IDENTITY),
        );
        for (s, p) in state.joints.iter_mut().zip(&profiles) {
            *s = p.iter().map(|p| p.start).collect();
        }
        h.apply_couplings(&mut state);
        state
    };
    if let Some(out) = gltf {
        use grasplab::render::gltf::{hand_parts, GltfScene};
        let state = open();
        let scene = GltfScene {
            name: h.name.clone(),
            parts: hand_parts(&h, &state, &grasplab::render::grasp::FINGER_COLORS),
            length_unit: h.length_unit,
            animation: None,
        };
        scene.write(out)?;
        eprintln!(
            "simrun: wrote {} (open posture; nodes hand/palm, hand/<finger>/<link>; docs/gltf.md)",
            out.display()
        );
    }
    if let Some((out, view)) = picture {
        let state = open();
        let r =
            grasplab::render::Renderer::new(grasplab::render::Backend::from_env(view.backend)?)?;
        eprintln!("simrun: rendering with {}", r.adapter_info);
        let imgs = [0, 2]
            .map(|v| {
                let mut sc = grasplab::render::grasp::hand_scene(&h, &state, v, view.size);
                sc.msaa = view.msaa;
                r.render(&sc)
            })
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        grasplab::render::grasp::contact_sheet(&imgs).save(out)?;
        eprintln!("simrun: wrote {} (open posture, two views; fingers coloured in order, joint axes dark)", out.display());
    }
    for w in &h.warnings {
        eprintln!("simrun: warning: {w}");
    }
    let pose = palm
        .map(palm_pose)
        .unwrap_or(grasplab::model::kinematics::IDENTITY);
    let mut state = h.rest_state(pose);
    for (name, v) in joints {
        let Some(fi) = h.finger(name) else {
            let names: Vec<&str> = h.fingers.iter().map(|f| f.name.as_str()).collect();
            bail!("--joints: no finger named {name:?} (fingers: {names:?})");
        };
        let f = &h.fingers[fi];
        if v.len() != f.dof() {
            bail!(
                "--joints {name}: {} values given, the finger has {} actuated joints",
                v.len(),
                f.dof()
            );
        }
        for (k, (x, l)) in v.iter().zip(f.limits()).enumerate() {
            if *x < l.0 - 1e-12 || *x > l.1 + 1e-12 {
                bail!(
                    "--joints {name}: value {k} = {x} is outside the limits ({}, {})",
                    l.0,
                    l.1
                );
            }
        }
        state.joints[fi] = v.clone();
    }
    // Joints coupled to another finger's (URDF <mimic>) follow their leader.
    h.apply_couplings(&mut state);
    let frames = h.frames(&state);
    if json {
        let fingers: Vec<serde_json::Value> = h
            .fingers
            .iter()
            .zip(&frames)
            .zip(&state.joints)
            .map(|((f, fr), q)| {
                serde_json::json!({
                    "name": f.name,
                    "dof": f.dof(),
                    "joints": q,
                    "links": fr.iter().zip(&f.joint_names).map(|(m, n)| serde_json::json!({"joint": n, "frame": m})).collect::<Vec<_>>(),
                })
            })
            .collect();
        let v = serde_json::json!({
            "name": h.name,
            "dof": h.dof(),
            "triangles": h.triangle_count(),
            "palm": pose,
            "search_order": h.search_order.iter().map(|&i| h.fingers[i].name.clone()).collect::<Vec<_>>(),
            "fingers": fingers,
        });
        println!("{v}");
    } else {
        println!(
            "{}: hand {:?}, {} fingers, {} DOF, {} triangles",
            file.display(),
            h.name,
            h.fingers.len(),
            h.dof(),
            h.triangle_count()
        );
        for (f, fr) in h.fingers.iter().zip(&frames) {
            let tip = fr
                .last()
                .map(|m| [m[0][3], m[1][3], m[2][3]])
                .unwrap_or_default();
            println!(
                "  {}: {} joints ({} actuated), tip at ({:.4}, {:.4}, {:.4})",
                f.name,
                f.chain.joints.len(),
                f.dof(),
                tip[0],
                tip[1],
                tip[2]
            );
        }
    }
    Ok(0)
}

/// Summary and forward kinematics of a hand (`.ron` hand file or `.urdf`).
#[derive(clap::Args)]
pub struct Args {
    /// Hand file.
    pub file: PathBuf,
    /// Joint values of one finger, `finger=v1,v2,..` (one per actuated joint; repeatable).
    #[arg(long = "joints", value_name = "FINGER=V1,V2,..", value_parser = crate::args::joints)]
    pub joints: Vec<(String, Vec<f64>)>,
    /// Palm pose `x,y,z,roll,pitch,yaw` (radians).
    #[arg(long, allow_hyphen_values = true, value_parser = crate::args::pose6)]
    pub palm: Option<[f64; 6]>,
    /// Folder that `package://` mesh paths resolve against (URDF; default: the URDF's folder).
    #[arg(long)]
    pub package_root: Option<PathBuf>,
    /// URDF/MJCF: the hand's root body (link); default: the one top-level body with joints.
    #[arg(long, value_name = "BODY")]
    pub root: Option<String>,
    /// URDF/MJCF: the palm body (link); default: inferred going down from the root.
    #[arg(long, value_name = "BODY")]
    pub palm_body: Option<String>,
    /// MJCF: the angle unit (degree or radian) of a file whose `<compiler>` sets none (MuJoCo's default: degree; robosuite's gripper fragments are written for radian).
    #[arg(long, value_name = "UNIT", value_parser = crate::args::angle_unit)]
    pub mjcf_angle: Option<grasplab::model::AngleUnit>,
    /// Render the hand in its open posture (fingers coloured in finger order,
    /// joint axes drawn) to this PNG: two views side by side.
    #[arg(long, value_name = "OUT.png")]
    pub picture: Option<PathBuf>,
    /// Write the hand in its open posture as a glTF 2.0 binary (`.glb`;
    /// fingers coloured as in --picture; docs/gltf.md).
    #[arg(long, value_name = "OUT.glb")]
    pub gltf: Option<PathBuf>,
    #[command(flatten)]
    pub view: super::FrameArgs,
    /// Print JSON: one world frame (4×4, row-major) per joint of every finger.
    #[arg(long)]
    pub json: bool,
}

/// `simrun hand`.
pub fn exec(a: Args) -> Result<u8> {
    run(
        &a.file,
        &a.joints,
        a.palm,
        &grasplab::model::LoadOptions {
            package_root: a.package_root.as_deref(),
            root: a.root.as_deref(),
            palm: a.palm_body.as_deref(),
            mjcf_angle: a.mjcf_angle,
        },
        a.json,
        a.picture.as_deref().map(|p| (p, a.view.into())),
        a.gltf.as_deref(),
    )
}
