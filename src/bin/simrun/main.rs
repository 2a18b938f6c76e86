//! `simrun`: the grasplab command line. A thin shell over the library: every
//! subcommand is a library call, its handler in its own module of `cmd/`;
//! argument types (sizes, poses, joint lists, backends) are parsed by clap
//! value parsers in `args.rs`. Exit codes are decided here only: 0 success,
//! 1 a negative result where a subcommand defines one, 2 bad input or an
//! environment error (one line on standard error naming the file and place).

mod args;
mod cmd;

use clap::{Parser, Subcommand};
use grasplab::render::Backend;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "simrun",
    version,
    about = "grasplab: grasp mechanics, synthesis and simulation"
)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

/// How frames are rendered (`grasp` and `experiments`).
#[derive(clap::Args)]
struct FrameArgs {
    /// Graphics backend: auto (Vulkan, else GL), vulkan or gl (default: $WGPU_BACKEND or auto).
    #[arg(long, value_parser = args::backend)]
    backend: Option<Backend>,
    /// Frame size WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480", value_parser = args::size)]
    size: (u32, u32),
    /// 4× multisampling.
    #[arg(long)]
    msaa: bool,
}

// Parsed once per process: the size of the `plan` variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Force closure, largest-ball quality ε and volume of a grasp given as contacts JSON.
    ///
    /// Reads FILE (or standard input for `-`) in the contacts schema documented in
    /// README.md and prints one JSON object on standard output.
    Quality {
        /// Contacts JSON file, or `-` for standard input.
        file: PathBuf,
        /// Skip the full-hull volume (ε and force closure need no hull).
        #[arg(long)]
        no_volume: bool,
        /// Pretty-print the JSON.
        #[arg(long)]
        pretty: bool,
        /// One request per line in, one result per line out, in order
        /// (a bad line gives an error record with its line number).
        #[arg(long)]
        jsonl: bool,
        /// Worker threads for --jsonl (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Summary of a triangle mesh (STL, binary or ASCII, or OBJ): counts, bounding box,
    /// closedness, degenerate triangles.
    Mesh {
        /// Mesh file.
        file: PathBuf,
        /// Print JSON `{"triangles","vertices","bbox":{"min","max"},"closed","degenerate"}`.
        #[arg(long)]
        json: bool,
    },
    /// Writes the generated thesis objects (sphere, rook, rabbit, block STL) into DIR.
    GenerateObjects {
        /// Output folder (created if missing).
        #[arg(default_value = "objects")]
        dir: PathBuf,
    },
    /// Writes the generated thesis hands (three_finger, rowdy, prototype1 RON) into DIR.
    GenerateHands {
        /// Output folder (created if missing).
        #[arg(default_value = "hands")]
        dir: PathBuf,
    },
    /// Two-stage grasp synthesis (thesis Ch. 5) on a grasp scene; exit 1 when no
    /// force-closure grasp is found.
    Grasp {
        /// Grasp scene (`.ron`, see README "Grasp scenes").
        scene: PathBuf,
        /// Write the result JSON here (atomically).
        #[arg(long)]
        json: Option<PathBuf>,
        /// Also compute each stage's wrench-space volume (full hull; slower).
        #[arg(long)]
        volume: bool,
        /// Write the views (start posture, stage-1 and improved grasp, two viewpoints
        /// each, with contacts and friction cones) to DIR/frames/frame_NNNNNN.png.
        #[arg(long, value_name = "DIR")]
        frames: Option<PathBuf>,
        #[command(flatten)]
        view: FrameArgs,
    },
    /// Runs every experiment scene (the thesis's nine and the Ch. 7 block grasp)
    /// and prints the table of Tables 5.3/5.5/5.7 beside the thesis's values.
    Experiments {
        /// Folder of experiment scenes.
        #[arg(long, default_value = "scenes/experiments")]
        dir: PathBuf,
        /// Write `{"runs":[…]}` here (atomically).
        #[arg(long)]
        json: Option<PathBuf>,
        /// Also compute wrench-space volumes.
        #[arg(long)]
        volume: bool,
        /// Write each run's views and wrench-space pictures under DIR/<scene>/.
        #[arg(long, value_name = "DIR")]
        frames: Option<PathBuf>,
        #[command(flatten)]
        view: FrameArgs,
    },
    /// Writes the experiment scenes (the thesis's nine and the Ch. 7 block grasp) into DIR.
    GenerateScenes {
        /// Output folder (created if missing).
        #[arg(default_value = "scenes/experiments")]
        dir: PathBuf,
    },
    /// Compares two PNG frames, or two runs' frame folders (frames matched by
    /// name): a pixel differs when a channel differs by more than --threshold, a
    /// frame when more than --max-pixels differ. Exit 0 when everything matches,
    /// 1 when not (or frames are missing or extra), 2 when unreadable or of
    /// different sizes (files). Prints JSON.
    Diff {
        /// First image or frame folder.
        a: PathBuf,
        /// Second image or frame folder.
        b: PathBuf,
        /// Files: write a difference image here (differing pixels red). Folders:
        /// write the difference images of the --worst worst frames into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Folders: how many difference images --out receives.
        #[arg(long, default_value_t = 3)]
        worst: usize,
        /// Channel difference (0–255) above which a pixel differs.
        #[arg(long, default_value_t = 8)]
        threshold: u8,
        /// Differing pixels tolerated.
        #[arg(long, default_value_t = 16)]
        max_pixels: usize,
    },
    /// Renders the golden frames of tests/golden into DIR (refresh them deliberately:
    /// scripts/refresh-goldens.sh; tests never write them).
    Golden {
        /// Output folder.
        #[arg(default_value = "tests/golden")]
        dir: PathBuf,
        /// Graphics backend (auto, vulkan, gl).
        #[arg(long, value_parser = args::backend)]
        backend: Option<Backend>,
    },
    /// Runs a task scene (`scenes/*.ron`): frames in DIR/frames/, verdicts in
    /// DIR/result.json; exit 0 only when every check passes. `simrun SCENE.ron` is the same.
    Run {
        /// Task scene.
        scene: PathBuf,
        /// Output folder (default out/<scene name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Skip rendering frames.
        #[arg(long)]
        no_render: bool,
        /// Frames per simulated second (default: the scene's).
        #[arg(long)]
        fps: Option<f64>,
        /// Frame size WIDTHxHEIGHT (default: the scene's).
        #[arg(long, value_parser = args::size)]
        size: Option<(u32, u32)>,
        /// Graphics backend (auto, vulkan, gl).
        #[arg(long, value_parser = args::backend)]
        backend: Option<Backend>,
        /// No progress bar (it is shown only when standard error is a terminal).
        #[arg(long, short)]
        quiet: bool,
        /// Also write an animated preview of the frames: `.gif` (≤ 300 frames,
        /// ≤ 320 px wide) or `.mp4` (ffmpeg, every frame).
        #[arg(long, value_name = "FILE")]
        video: Option<PathBuf>,
    },
    /// Automatic grasp planning: palm poses sampled around the object, finger
    /// order chosen by rule, both stages at each pose; writes the ranked,
    /// distinct force-closure grasps as JSON. Exit 1 when none is found.
    Plan {
        /// Plan file (RON, see README "simrun plan"); the flags override it.
        plan: Option<PathBuf>,
        /// Hand: `.ron` hand file or `.urdf`.
        #[arg(long)]
        hand: Option<PathBuf>,
        /// Object mesh (STL or OBJ).
        #[arg(long)]
        object: Option<PathBuf>,
        /// Uniform scale applied to the object on load.
        #[arg(long)]
        scale: Option<f64>,
        /// Distinct grasps wanted (default 10).
        #[arg(long)]
        grasps: Option<usize>,
        /// Seed of the surface samples (default 0).
        #[arg(long)]
        seed: Option<u64>,
        /// Stop starting attempts after this many seconds (the finished prefix is reported).
        #[arg(long, value_name = "SECONDS")]
        time_budget: Option<f64>,
        /// Approaches tried, exactly (default 64).
        #[arg(long)]
        attempts: Option<usize>,
        /// Worker threads (default: all cores); results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Folder that URDF `package://` paths resolve against (then $ROS_PACKAGE_PATH).
        #[arg(long)]
        package_root: Option<PathBuf>,
        /// Contact model: FPC, PF, SFCL or SFCE (default: the hand's).
        #[arg(long)]
        contact: Option<String>,
        /// Friction coefficient μ (default: the hand's).
        #[arg(long)]
        mu: Option<f64>,
        /// Friction-cone edges (default: the hand's).
        #[arg(long)]
        edges: Option<usize>,
        /// Roll angles per surface sample (default 4).
        #[arg(long)]
        rolls: Option<usize>,
        /// Palm standoffs beyond touching, comma-separated (default 0).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        standoffs: Option<Vec<f64>>,
        /// A floor: object-frame z of its top face; no link may reach below it.
        #[arg(long, allow_hyphen_values = true)]
        floor: Option<f64>,
        /// Steps of every joint profile (default: the hand's; fewer is faster).
        #[arg(long)]
        steps: Option<u32>,
        /// Stop at stage 1 (force closure with the fewest fingers; no ε improvement).
        #[arg(long)]
        no_improve: bool,
        /// Write the result here (atomically).
        #[arg(long)]
        json: PathBuf,
        /// Write two views of each kept grasp and a contact sheet into DIR.
        #[arg(long, value_name = "DIR")]
        frames: Option<PathBuf>,
        #[command(flatten)]
        view: FrameArgs,
    },
    /// Validates grasps in physics: the hand closes on the free object, which
    /// is then pushed along ±x, ±y, ±z in turn (README "simrun validate").
    Validate {
        /// Hand: `.ron`, `.urdf` or MJCF `.xml`.
        #[arg(long)]
        hand: PathBuf,
        /// Object mesh (STL or OBJ).
        #[arg(long)]
        object: PathBuf,
        /// Uniform scale applied to the object on load.
        #[arg(long, default_value_t = 1.0)]
        scale: f64,
        /// `simrun plan` output, or JSON Lines with one grasp per line.
        #[arg(long)]
        grasps: PathBuf,
        /// Write the result here (atomically).
        #[arg(long)]
        json: PathBuf,
        /// Protocol (RON; default: the README's).
        #[arg(long)]
        protocol: Option<PathBuf>,
        /// Hand drive: kinematic (joints follow exactly) or actuated
        /// (effort-limited joint servos of a rapier multibody).
        #[arg(long, default_value = "kinematic")]
        drive: String,
        /// Worker threads (default: all cores); results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Folder that URDF `package://` paths resolve against.
        #[arg(long)]
        package_root: Option<PathBuf>,
        /// Render each test into DIR/grasp_III/ (8 frames per direction) with
        /// a contact sheet per grasp (the last frame of each direction).
        #[arg(long, value_name = "DIR")]
        frames: Option<PathBuf>,
        #[command(flatten)]
        view: FrameArgs,
    },
    /// Batches over a manifest: run a shard, merge, Slurm scripts, report
    /// (README "Batches").
    Batch {
        #[command(subcommand)]
        action: BatchCmd,
    },
    #[command(external_subcommand)]
    External(Vec<String>),
    /// Summary and forward kinematics of a hand (`.ron` hand file or `.urdf`).
    Hand {
        /// Hand file.
        file: PathBuf,
        /// Joint values of one finger, `finger=v1,v2,..` (one per actuated joint; repeatable).
        #[arg(long = "joints", value_name = "FINGER=V1,V2,..", value_parser = args::joints)]
        joints: Vec<(String, Vec<f64>)>,
        /// Palm pose `x,y,z,roll,pitch,yaw` (radians).
        #[arg(long, allow_hyphen_values = true, value_parser = args::pose6)]
        palm: Option<[f64; 6]>,
        /// Folder that `package://` mesh paths resolve against (URDF; default: the URDF's folder).
        #[arg(long)]
        package_root: Option<PathBuf>,
        /// Print JSON: one world frame (4×4, row-major) per joint of every finger.
        #[arg(long)]
        json: bool,
    },
}

/// Parses the arguments; a usage error is one line on standard error, exit 2.
fn parse(argv: Vec<String>) -> Result<Args, ExitCode> {
    Args::try_parse_from(argv).map_err(|e| {
        use clap::error::ErrorKind;
        if matches!(
            e.kind(),
            ErrorKind::DisplayHelp
                | ErrorKind::DisplayVersion
                | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
        ) {
            let _ = e.print();
            return ExitCode::from(
                if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    2
                } else {
                    0
                },
            );
        }
        let text = e.to_string();
        eprintln!(
            "simrun: {}",
            text.lines().next().unwrap_or("error: bad arguments")
        );
        ExitCode::from(2)
    })
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().collect();
    let mut args = match parse(argv) {
        Ok(a) => a,
        Err(code) => return code,
    };
    // `simrun SCENE.ron …` means `simrun run SCENE.ron …`.
    if let Command::External(v) = &args.command {
        if v.first().is_some_and(|s| s.ends_with(".ron")) {
            let mut argv = vec!["simrun".to_string(), "run".to_string()];
            argv.extend(v.iter().cloned());
            args = match parse(argv) {
                Ok(a) => a,
                Err(code) => return code,
            };
        } else {
            eprintln!(
                "simrun: error: unknown subcommand {:?} (see simrun --help)",
                v.first().cloned().unwrap_or_default()
            );
            return ExitCode::from(2);
        }
    }
    let res = match args.command {
        Command::Quality {
            file,
            no_volume,
            pretty,
            jsonl,
            threads,
        } => {
            if jsonl {
                cmd::threads(threads).and_then(|t| cmd::quality::run_jsonl(&file, no_volume, t))
            } else {
                cmd::quality::run(&file, no_volume, pretty)
            }
        }
        Command::Mesh { file, json } => cmd::mesh::run(&file, json),
        Command::GenerateObjects { dir } => cmd::generate::objects(&dir),
        Command::GenerateHands { dir } => cmd::generate::hands(&dir),
        Command::GenerateScenes { dir } => cmd::generate::scenes(&dir),
        Command::Grasp {
            scene,
            json,
            volume,
            frames,
            view,
        } => cmd::grasp::run(
            &scene,
            json.as_deref(),
            volume,
            frames.as_deref().map(|d| (d, view.into())),
        ),
        Command::Experiments {
            dir,
            json,
            volume,
            frames,
            view,
        } => cmd::grasp::experiments(
            &dir,
            json.as_deref(),
            volume,
            frames.as_deref().map(|d| (d, view.into())),
        ),
        Command::Diff {
            a,
            b,
            out,
            worst,
            threshold,
            max_pixels,
        } => cmd::diff::run(
            &a,
            &b,
            out.as_deref(),
            grasplab::render::diff::Tolerance {
                threshold,
                max_pixels,
            },
            worst,
        ),
        Command::Golden { dir, backend } => cmd::diff::golden(&dir, backend),
        Command::Run {
            scene,
            out,
            no_render,
            fps,
            size,
            backend,
            quiet,
            video,
        } => cmd::run::run(
            &scene,
            out,
            video.as_deref(),
            grasplab::scene::RunOptions {
                out: PathBuf::new(),
                no_render,
                fps,
                size,
                backend,
                quiet,
            },
        ),
        Command::Plan {
            plan,
            hand,
            object,
            scale,
            grasps,
            seed,
            time_budget,
            attempts,
            threads,
            package_root,
            contact,
            mu,
            edges,
            rolls,
            standoffs,
            floor,
            steps,
            no_improve,
            json,
            frames,
            view,
        } => cmd::plan::run(
            plan.as_deref(),
            &cmd::plan::Overrides {
                hand,
                object,
                scale,
                grasps,
                seed,
                time_budget,
                attempts,
                package_root,
                contact,
                mu,
                edges,
                rolls,
                standoffs,
                floor,
                steps,
                no_improve,
            },
            threads,
            &json,
            frames.as_deref().map(|d| (d, view.into())),
        ),
        Command::Validate {
            hand,
            object,
            scale,
            grasps,
            json,
            protocol,
            drive,
            threads,
            package_root,
            frames,
            view,
        } => cmd::validate::run(
            &hand,
            &object,
            scale,
            &grasps,
            &json,
            protocol.as_deref(),
            &drive,
            threads,
            package_root.as_deref(),
            frames.as_deref().map(|d| (d, view.into())),
        ),
        Command::Batch { action } => match action {
            BatchCmd::Run {
                manifest,
                out,
                shard,
                shard_count,
                threads,
            } => cmd::batch::run(&manifest, &out, shard.as_deref(), shard_count, threads),
            BatchCmd::Merge {
                manifest,
                out,
                shards,
            } => cmd::batch::merge(&manifest, &out, shards),
            BatchCmd::Slurm {
                manifest,
                out,
                shards,
                partition,
                time,
                cpus,
                mem,
                submit,
            } => cmd::batch::slurm(
                &manifest,
                &out,
                &cmd::batch::SlurmArgs {
                    shards,
                    partition: partition.as_deref(),
                    time: time.as_deref(),
                    cpus,
                    mem: mem.as_deref(),
                    submit,
                },
            ),
            BatchCmd::Report {
                out,
                manifest,
                pictures,
                view,
            } => cmd::batch::report(&out, manifest.as_deref(), pictures, view.into()),
        },
        Command::External(_) => unreachable!("handled above"),
        Command::Hand {
            file,
            joints,
            palm,
            package_root,
            json,
        } => cmd::hand::run(&file, &joints, palm, package_root.as_deref(), json),
    };
    match res {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            // One line on standard error, whatever an error quoted from the input.
            let msg = grasplab::error::one_line(e.to_string());
            eprintln!("simrun: error: {msg}");
            ExitCode::from(2)
        }
    }
}

#[derive(Subcommand)]
enum BatchCmd {
    /// Runs one shard's items not yet done (each result written atomically
    /// to DIR/items/<id>.json).
    Run {
        /// Batch manifest (RON).
        #[arg(long)]
        manifest: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Shard I/N (0-based I); default: $SLURM_ARRAY_TASK_ID of
        /// $SLURM_ARRAY_TASK_COUNT, or $JOB_COMPLETION_INDEX of --shard-count.
        #[arg(long)]
        shard: Option<String>,
        /// The shard count where the environment gives only the index.
        #[arg(long)]
        shard_count: Option<usize>,
        /// Worker threads per item (default: all cores); results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Checks coverage and writes records.jsonl, summary.csv, summary.json
    /// (exit 1 while items are missing).
    Merge {
        /// Batch manifest (RON).
        #[arg(long)]
        manifest: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Shard count for listing missing shards (default: DIR/slurm/shards.txt).
        #[arg(long)]
        shards: Option<usize>,
    },
    /// Writes the sbatch script of a job array over the shards and a
    /// resubmit script for missing shards; submits with --submit.
    Slurm {
        /// Batch manifest (RON).
        #[arg(long)]
        manifest: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Array tasks.
        #[arg(long)]
        shards: usize,
        /// Slurm partition.
        #[arg(long)]
        partition: Option<String>,
        /// Time limit per task (Slurm syntax, e.g. 01:00:00).
        #[arg(long)]
        time: Option<String>,
        /// CPUs per task (= threads).
        #[arg(long, default_value_t = 1)]
        cpus: usize,
        /// Memory per task (Slurm syntax, e.g. 4G).
        #[arg(long)]
        mem: Option<String>,
        /// Run sbatch.
        #[arg(long)]
        submit: bool,
    },
    /// Writes DIR/report.html: summary table, best grasps' pictures, failures.
    Report {
        /// Output folder of a batch.
        #[arg(long)]
        out: PathBuf,
        /// Manifest (default: the one recorded in DIR/batch.json).
        #[arg(long)]
        manifest: Option<PathBuf>,
        /// Pictures per object × hand.
        #[arg(long, default_value_t = 3)]
        pictures: usize,
        #[command(flatten)]
        view: FrameArgs,
    },
}

impl From<FrameArgs> for cmd::grasp::View {
    fn from(v: FrameArgs) -> Self {
        cmd::grasp::View {
            backend: v.backend,
            size: v.size,
            msaa: v.msaa,
        }
    }
}
