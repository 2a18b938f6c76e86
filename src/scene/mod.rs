//! Task scenes (`scenes/*.ron`): a world, bodies, generators of repeated
//! bodies, a camera and frame settings, and checks at the end. Run by
//! `simrun run SCENE.ron --out DIR` (the same as `simrun SCENE.ron`): frames in
//! `DIR/frames/`, verdicts in `DIR/result.json`, exit 0 only when every check
//! passes. This first slice covers static/dynamic bodies (Fig. 6.7's falling
//! boxes); the hand, task actions and the tower are not here yet.

use crate::model::shape::{Pose, Shape};
use crate::model::TriMesh;
use crate::physics::{BodyKind, World, WorldSettings};
use crate::render::frames::{OwnedItem, OwnedScene};
use crate::render::Camera;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn d_gravity() -> [f64; 3] {
    [0.0, 0.0, -981.0]
}
fn d_dt() -> f64 {
    1.0 / 120.0
}
fn d_iters() -> usize {
    4
}
fn d_max_speed() -> f64 {
    5000.0
}
fn d_bounds() -> ([f64; 3], [f64; 3]) {
    ([-1000.0; 3], [1000.0; 3])
}
fn d_density() -> f64 {
    1.0
}
fn d_friction() -> f64 {
    0.5
}
fn d_color() -> [f32; 3] {
    [0.7, 0.7, 0.72]
}
fn d_fps() -> f64 {
    30.0
}
fn d_size() -> (u32, u32) {
    (640, 480)
}
fn d_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}
fn d_fov() -> f64 {
    45.0
}

/// World settings of a scene (all have the documented defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Gravity, length units / s² (default (0, 0, −981): cm).
    #[serde(default = "d_gravity")]
    pub gravity: [f64; 3],
    /// Time step, s (default 1/120).
    #[serde(default = "d_dt")]
    pub dt: f64,
    /// Solver iterations (default 4).
    #[serde(default = "d_iters")]
    pub solver_iterations: usize,
    /// Simulated duration, s.
    pub duration: f64,
    /// World bounds (min, max); a body leaving them stops the run (default ±1000).
    #[serde(default = "d_bounds")]
    pub bounds: ([f64; 3], [f64; 3]),
    /// Speed limit of the runaway watchdog (default 5000).
    #[serde(default = "d_max_speed")]
    pub max_speed: f64,
}

/// One body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name.
    pub name: String,
    /// Shape (as in hand files; meshes relative to the scene).
    pub shape: Shape,
    /// `Static` or `Dynamic`.
    pub kind: BodyKind,
    /// Initial pose.
    #[serde(default)]
    pub pose: Pose,
    /// Density (default 1).
    #[serde(default = "d_density")]
    pub density: f64,
    /// Friction coefficient (default 0.5).
    #[serde(default = "d_friction")]
    pub friction: f64,
    /// Restitution (default 0).
    #[serde(default)]
    pub restitution: f64,
    /// Colour, linear RGB.
    #[serde(default = "d_color")]
    pub color: [f32; 3],
}

/// Repeated bodies (RON has no loops).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Generator {
    /// `counts` bodies along x, y, z from `origin` with `spacing`; named `name_i_j_k`.
    Grid {
        /// Name prefix.
        name: String,
        /// The body (its `pose` is ignored; `name` is the prefix).
        body: BodySpec,
        /// Centre of the first body.
        origin: [f64; 3],
        /// Counts along x, y, z.
        counts: [u32; 3],
        /// Spacing along x, y, z.
        spacing: [f64; 3],
    },
}

/// The camera of the frames.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Eye.
    pub eye: [f64; 3],
    /// Target.
    pub target: [f64; 3],
    /// Up (default +z).
    #[serde(default = "d_up")]
    pub up: [f64; 3],
    /// Vertical field of view, degrees (default 45).
    #[serde(default = "d_fov")]
    pub fov_y_deg: f64,
}

/// Frame settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// Frames per simulated second (default 30).
    #[serde(default = "d_fps")]
    pub fps: f64,
    /// Width × height (default 640 × 480).
    #[serde(default = "d_size")]
    pub size: (u32, u32),
}

impl Default for FrameSpec {
    fn default() -> Self {
        Self {
            fps: d_fps(),
            size: d_size(),
        }
    }
}

/// A check evaluated at the end of the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Check {
    /// Every dynamic body moves slower than `max_speed` (length units / s).
    AllAtRest {
        /// Speed limit.
        max_speed: f64,
    },
    /// Every dynamic body's centre lies above `z_min` (nothing fell through).
    NoneBelow {
        /// Height limit.
        z_min: f64,
    },
}

/// A task scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskScene {
    /// Name (default output folder `out/<name>`).
    pub name: String,
    /// World settings.
    pub world: WorldSpec,
    /// Bodies.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Generators of repeated bodies.
    #[serde(default)]
    pub generators: Vec<Generator>,
    /// Camera.
    pub camera: CameraSpec,
    /// Frame settings.
    #[serde(default)]
    pub frames: FrameSpec,
    /// Checks.
    #[serde(default)]
    pub checks: Vec<Check>,
}

/// Run options from the command line.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Skip frames.
    pub no_render: bool,
    /// Frames per second override.
    pub fps: Option<f64>,
    /// Size override.
    pub size: Option<(u32, u32)>,
    /// Graphics backend.
    pub backend: Option<String>,
}

fn err(file: &str, place: &str, msg: impl std::fmt::Display) -> String {
    if place.is_empty() {
        format!("{file}: {msg}")
    } else {
        format!("{file}: {place}: {msg}")
    }
}

/// Parses a scene file and expands its generators into bodies.
pub fn load(path: &Path) -> Result<(TaskScene, Vec<BodySpec>), String> {
    let file = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|e| err(&file, "", format!("cannot read: {e}")))?;
    let opts =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let s: TaskScene = opts.from_str(&text).map_err(|e| {
        err(
            &file,
            &format!("line {}, column {}", e.span.start.line, e.span.start.col),
            e.code,
        )
    })?;
    let w = &s.world;
    if !(w.dt > 0.0 && w.dt <= 0.1 && w.duration >= 0.0 && w.duration.is_finite()) {
        return Err(err(
            &file,
            "world",
            "dt must be in (0, 0.1] and duration finite and ≥ 0",
        ));
    }
    let mut bodies = s.bodies.clone();
    for (gi, g) in s.generators.iter().enumerate() {
        match g {
            Generator::Grid {
                name,
                body,
                origin,
                counts,
                spacing,
            } => {
                let n = counts[0] as u64 * counts[1] as u64 * counts[2] as u64;
                if n > 100_000 {
                    return Err(err(
                        &file,
                        &format!("generators[{gi}]"),
                        format!("{n} bodies is too many"),
                    ));
                }
                for k in 0..counts[2] {
                    for j in 0..counts[1] {
                        for i in 0..counts[0] {
                            let mut b = body.clone();
                            b.name = format!("{name}_{i}_{j}_{k}");
                            b.pose.xyz = [
                                origin[0] + i as f64 * spacing[0],
                                origin[1] + j as f64 * spacing[1],
                                origin[2] + k as f64 * spacing[2],
                            ];
                            bodies.push(b);
                        }
                    }
                }
            }
        }
    }
    let mut seen = std::collections::HashSet::new();
    for (i, b) in bodies.iter().enumerate() {
        if !seen.insert(b.name.clone()) {
            return Err(err(
                &file,
                &format!("bodies[{i}] {:?}", b.name),
                "duplicate body name",
            ));
        }
        if !(b.density > 0.0 && b.friction >= 0.0 && b.restitution >= 0.0) {
            return Err(err(
                &file,
                &format!("body {:?}", b.name),
                "density must be > 0, friction and restitution ≥ 0",
            ));
        }
    }
    Ok((s, bodies))
}

/// Runs a scene: simulate, write frames and `result.json`; returns whether every check passed.
pub fn run(path: &Path, opts: &RunOptions) -> Result<bool, String> {
    let file = path.display().to_string();
    let (s, bodies) = load(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let t0 = std::time::Instant::now();
    let w = &s.world;
    let mut world = World::new(WorldSettings {
        gravity: w.gravity,
        dt: w.dt,
        solver_iterations: w.solver_iterations,
        bounds: w.bounds,
        max_speed: w.max_speed,
    });
    // Render meshes: one per distinct shape.
    let mut meshes: Vec<(Shape, Arc<TriMesh>)> = Vec::new();
    let mut items = Vec::new();
    for b in &bodies {
        let h = world
            .add(
                &b.name,
                &b.shape,
                dir,
                &b.pose.matrix(),
                b.kind,
                b.density,
                b.friction,
                b.restitution,
            )
            .map_err(|e| err(&file, &format!("body {:?}", b.name), e))?;
        let mesh = match meshes.iter().find(|(sh, _)| *sh == b.shape) {
            Some((_, m)) => m.clone(),
            None => {
                let (_, m, _) = b
                    .shape
                    .compile(dir)
                    .map_err(|e| err(&file, &format!("body {:?}", b.name), e))?;
                let m = Arc::new(m);
                meshes.push((b.shape.clone(), m.clone()));
                m
            }
        };
        items.push((h, mesh, b.color));
    }
    let frames_dir = opts.out.join("frames");
    std::fs::create_dir_all(&frames_dir).map_err(|e| format!("{}: {e}", frames_dir.display()))?;
    let fps = opts.fps.unwrap_or(s.frames.fps).max(1e-3);
    let size = opts.size.unwrap_or(s.frames.size);
    let writer = if opts.no_render {
        None
    } else {
        let b =
            crate::render::Backend::from_env(opts.backend.as_deref()).map_err(|e| e.to_string())?;
        let w = crate::render::frames::FrameWriter::new(b, 4).map_err(|e| e.to_string())?;
        eprintln!("simrun: rendering with {}", w.adapter_info);
        Some(w)
    };
    let camera = Camera {
        eye: s.camera.eye,
        target: s.camera.target,
        up: s.camera.up,
        fov_y_deg: s.camera.fov_y_deg,
        width: size.0,
        height: size.1,
    };
    let snapshot = |world: &World| OwnedScene {
        items: items
            .iter()
            .map(|(h, m, c)| OwnedItem {
                mesh: m.clone(),
                pose: world.pose(*h),
                color: *c,
                unlit: false,
            })
            .collect(),
        camera,
        light_dir: [-0.4, 0.3, -1.0],
        ground: None,
        grid: 10.0,
        background: [0.93, 0.94, 0.96],
        shadows: true,
        msaa: false,
    };
    let total_steps = (w.duration / w.dt).round() as u64;
    let frame_every = ((1.0 / fps) / w.dt).round().max(1.0) as u64;
    let mut frame = 0u64;
    let mut failure = None;
    for step in 0..=total_steps {
        if step % frame_every == 0 {
            if let Some(wr) = &writer {
                wr.submit(
                    frames_dir.join(format!("frame_{frame:06}.png")),
                    snapshot(&world),
                )
                .map_err(|e| e.to_string())?;
                frame += 1;
            }
        }
        if step == total_steps {
            break;
        }
        if let Err(e) = world.step() {
            failure = Some(e.to_string());
            break;
        }
    }
    if let Some(wr) = writer {
        wr.finish().map_err(|e| e.to_string())?;
    }
    let mut checks = Vec::new();
    let dynamic: Vec<_> = world
        .bodies
        .iter()
        .filter(|b| b.2 == BodyKind::Dynamic)
        .collect();
    for c in &s.checks {
        match c {
            Check::AllAtRest { max_speed } => {
                let v = dynamic.iter().map(|b| world.speed(b.1)).fold(0.0, f64::max);
                checks.push(serde_json::json!({"name": "all_at_rest", "passed": v <= *max_speed, "value": v, "limit": max_speed}));
            }
            Check::NoneBelow { z_min } => {
                let z = dynamic
                    .iter()
                    .map(|b| world.pose(b.1)[2][3])
                    .fold(f64::INFINITY, f64::min);
                checks.push(serde_json::json!({"name": "none_below", "passed": z >= *z_min, "value": z, "limit": z_min}));
            }
        }
    }
    if let Some(f) = &failure {
        checks.push(
            serde_json::json!({"name": "watchdog", "passed": false, "value": f, "limit": null}),
        );
    }
    let passed = checks.iter().all(|c| c["passed"] == true);
    let result = serde_json::json!({
        "scene": s.name,
        "passed": passed,
        "checks": checks,
        "sim_time_s": world.time,
        "wall_time_s": t0.elapsed().as_secs_f64(),
        "steps": world.steps,
        "bodies": bodies.len(),
        "frames": frame,
    });
    let text = serde_json::to_string_pretty(&result).map_err(|e| e.to_string())? + "\n";
    crate::util::write_atomic(&opts.out.join("result.json"), text.as_bytes())
        .map_err(|e| format!("{}: {e}", opts.out.display()))?;
    if let Some(f) = failure {
        return Err(err(&file, "", f));
    }
    Ok(passed)
}
