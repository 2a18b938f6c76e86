//! One module per subcommand; each handler returns the exit code for a
//! result (0, or 1 for a negative result where the subcommand defines one) and
//! an error for refused input or a failed environment (exit 2, decided in `main`).

pub mod batch;
pub mod diff;
pub mod generate;
pub mod grasp;
pub mod hand;
pub mod mesh;
pub mod plan;
pub mod quality;
pub mod run;
pub mod validate;

use anyhow::Result;
use grasplab::render::frames::FrameWriter;
use grasplab::render::Backend;

/// Opens the frame writer (4 frames in flight), logging the adapter.
pub fn open_writer(backend: Option<Backend>) -> Result<FrameWriter> {
    let w = FrameWriter::new(Backend::from_env(backend)?, 4)?;
    eprintln!("simrun: rendering with {}", w.adapter_info);
    Ok(w)
}

/// `--gltf PATH` must name a binary glTF file (`.glb`).
pub fn check_glb(path: &std::path::Path) -> Result<()> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
    if ext.as_deref() != Some("glb") {
        anyhow::bail!(
            "--gltf {}: must end in .glb (a binary glTF 2.0 file)",
            path.display()
        );
    }
    Ok(())
}

/// `--threads T`: T ≥ 1, or every core when not given.
pub fn threads(t: Option<usize>) -> Result<usize> {
    match t {
        Some(0) => anyhow::bail!("--threads: must be ≥ 1"),
        Some(t) => Ok(t),
        None => Ok(grasplab::util::default_threads()),
    }
}

/// A validation protocol file (RON), every value checked; the error names
/// the file and the field (`validate --protocol`, `plan --validate`).
pub fn read_protocol(p: &std::path::Path) -> Result<grasplab::validate::Protocol> {
    let pr: grasplab::validate::Protocol = grasplab::error::read_ron(p)?;
    pr.check()
        .map_err(|e| e.in_file(&p.display().to_string()))?;
    Ok(pr)
}

/// `--root BODY` and `--palm BODY`: which part of a URDF/MJCF file is the hand.
#[derive(clap::Args, Clone, Default)]
pub struct HandBody {
    /// URDF/MJCF: the hand's root body (link); default: the one top-level body with joints.
    #[arg(long, value_name = "BODY")]
    pub root: Option<String>,
    /// URDF/MJCF: the palm body (link); default: inferred going down from the root.
    #[arg(long, value_name = "BODY", alias = "palm-body")]
    pub palm: Option<String>,
    /// MJCF: the angle unit (degree or radian) of a file whose `<compiler>` sets none (MuJoCo's default: degree; robosuite's gripper fragments are written for radian).
    #[arg(long, value_name = "UNIT", value_parser = crate::args::angle_unit)]
    pub mjcf_angle: Option<grasplab::model::AngleUnit>,
}

impl HandBody {
    /// The load options with `package_root`.
    pub fn options<'a>(
        &'a self,
        package_root: Option<&'a std::path::Path>,
    ) -> grasplab::model::LoadOptions<'a> {
        grasplab::model::LoadOptions {
            package_root,
            root: self.root.as_deref(),
            palm: self.palm.as_deref(),
            mjcf_angle: self.mjcf_angle,
        }
    }
}

/// `--drive auto|kinematic|actuated`.
pub fn parse_drive(d: &str) -> Result<grasplab::validate::DriveChoice> {
    grasplab::validate::DriveChoice::parse(d)
        .ok_or_else(|| anyhow::anyhow!("--drive {d:?}: expected auto, kinematic or actuated"))
}

/// How `drive` was chosen, for a line on standard error: the auto choice's
/// reason, nothing for an explicit one.
pub fn drive_note(
    choice: grasplab::validate::DriveChoice,
    drive: grasplab::validate::Drive,
) -> Option<&'static str> {
    use grasplab::validate::{Drive, DriveChoice};
    match (choice, drive) {
        (DriveChoice::Auto, Drive::Actuated) => Some(
            "the actuated drive, the hand's own: its file rates or servos its joints (--drive kinematic for rigid fingers)",
        ),
        (DriveChoice::Auto, Drive::Kinematic) => Some(
            "the kinematic drive, the hand's own: its file names no actuators (--drive actuated for servos)",
        ),
        _ => None,
    }
}

/// How frames are rendered (`grasp`, `experiments`, `plan`, `validate`, `batch report`).
#[derive(clap::Args)]
pub struct FrameArgs {
    /// Graphics backend: auto (Vulkan, else GL), vulkan or gl (default: $WGPU_BACKEND or auto).
    #[arg(long, value_parser = crate::args::backend)]
    pub backend: Option<Backend>,
    /// Frame size WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480", value_parser = crate::args::size)]
    pub size: (u32, u32),
    /// 4× multisampling.
    #[arg(long)]
    pub msaa: bool,
}

impl From<FrameArgs> for grasp::View {
    fn from(v: FrameArgs) -> Self {
        grasp::View {
            backend: v.backend,
            size: v.size,
            msaa: v.msaa,
        }
    }
}
