//! Task scenes (`scenes/*.ron`): a world, bodies, generators of repeated
//! bodies, a camera and frame settings, and checks at the end. Run by
//! `simrun run SCENE.ron --out DIR` (the same as `simrun SCENE.ron`): frames in
//! `DIR/frames/`, verdicts in `DIR/result.json`, exit 0 only when every check
//! passes. A scene may hold a hand (kinematically driven, see
//! [`crate::physics::hand`]) and a task list ([`task::Action`]): grasps
//! synthesized in-process, palm and finger motions, pick-and-place.

use crate::model::kinematics::origin_distance;
use crate::model::shape::{Pose, Shape};
use crate::model::TriMesh;
use crate::physics::{BodyKind, World, WorldSettings};
use crate::render::frames::{OwnedItem, OwnedScene};
use crate::render::Camera;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub mod task;
use task::{Action, Controller, Grasp, Motion};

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
    /// Simulated duration, s (default: until the task list is done; required
    /// without tasks).
    #[serde(default)]
    pub duration: Option<f64>,
    /// World bounds (min, max); a body leaving them stops the run (default ±1000).
    #[serde(default = "d_bounds")]
    pub bounds: ([f64; 3], [f64; 3]),
    /// Speed limit of the runaway watchdog (default 5000).
    #[serde(default = "d_max_speed")]
    pub max_speed: f64,
    /// Let bodies at rest sleep (rapier islands; default false). Faster for
    /// scenes where most bodies stand still, e.g. a finished tower level.
    #[serde(default)]
    pub sleep: bool,
    /// rapier's contact recycling (default false: stale normals on held bodies).
    #[serde(default)]
    pub contact_recycling: bool,
    /// Warm-start coefficient (default 1).
    #[serde(default = "d_warm")]
    pub warmstart: f64,
}

fn d_warm() -> f64 {
    1.0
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
    /// Mass (overrides `density` when given).
    #[serde(default)]
    pub mass: Option<f64>,
    /// Friction coefficient (default 0.5).
    #[serde(default = "d_friction")]
    pub friction: f64,
    /// Restitution (default 0).
    #[serde(default)]
    pub restitution: f64,
    /// Colour, linear RGB.
    #[serde(default = "d_color")]
    pub color: [f32; 3],
    /// Angular velocity damping, 1/s (default 0; a stand-in for rolling
    /// resistance, which rapier does not model).
    #[serde(default)]
    pub angular_damping: f64,
    /// Where the tasks should leave this body (checked by `AtTarget`).
    #[serde(default)]
    pub target: Option<Pose>,
}

/// The hand of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandSpec {
    /// Hand file (`.ron` or `.urdf`), relative to the scene.
    pub file: String,
    /// Initial palm pose (world).
    #[serde(default)]
    pub palm: Pose,
    /// Initial joint values per finger name (default: the search's start
    /// posture, i.e. the profile starts, when the scene synthesizes a grasp;
    /// else 0 clamped into the limits).
    #[serde(default)]
    pub joints: std::collections::BTreeMap<String, Vec<f64>>,
    /// Friction of the links (default 0.5).
    #[serde(default = "d_friction")]
    pub friction: f64,
    /// Colour.
    #[serde(default = "d_hand_color")]
    pub color: [f32; 3],
}

fn d_hand_color() -> [f32; 3] {
    [0.42, 0.45, 0.52]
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
    /// Ch. 7's tower: `rows × per_row` bodies starting in rows, each with a
    /// target in a ring tower of `per_level` bodies per level, level `L`
    /// turned by `L · twist_deg`. Body `i` (named `name_i`) starts at
    /// `start + (i mod per_row)·along + (i div per_row)·across` with yaw
    /// `start_yaw_deg`; its target is level `L = i div per_level`, slot
    /// `j = i mod per_level`: angle `φ = L·twist + j·360°/per_level`, centre
    /// `center + radius·(cos φ, sin φ, 0) + (0, 0, L·level_height)`, yaw `φ`
    /// (the body's y axis along the ring's tangent).
    TowerRing {
        /// Name prefix.
        name: String,
        /// The body (its `pose` and `target` are ignored).
        body: BodySpec,
        /// Centre of the first start body.
        start: [f64; 3],
        /// Step between bodies of a row.
        along: [f64; 3],
        /// Step between rows.
        across: [f64; 3],
        /// Bodies per row.
        per_row: u32,
        /// Rows.
        rows: u32,
        /// Yaw of the start bodies, degrees.
        #[serde(default)]
        start_yaw_deg: f64,
        /// Centre of the tower's first level (body centres' height).
        center: [f64; 3],
        /// Distance of a body centre from the tower axis.
        radius: f64,
        /// Bodies per level.
        per_level: u32,
        /// Height between levels.
        level_height: f64,
        /// Turn of each level from the one below, degrees.
        twist_deg: f64,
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

/// A check evaluated at the end of the run. `bodies` patterns are a name or
/// a prefix ending in `*`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Check {
    /// Every matching body with a target lies within `position_tol` of it and,
    /// when `yaw_tol_deg` is given, within that yaw (about world z).
    AtTarget {
        /// Bodies.
        bodies: String,
        /// Position tolerance (length units).
        position_tol: f64,
        /// Yaw tolerance, degrees.
        #[serde(default)]
        yaw_tol_deg: Option<f64>,
    },
    /// Every carry kept its body within `max_slip` of where it sat in the hand
    /// when the fingers closed (nothing dropped).
    Held {
        /// Largest allowed slip, length units.
        max_slip: f64,
    },
    /// Matching bodies moved at most `max_drift` from the last release (fingers
    /// open, hand retracted) to the end: the structure stands.
    MaxDrift {
        /// Bodies.
        bodies: String,
        /// Largest allowed drift, length units.
        max_drift: f64,
    },
    /// Every dynamic body moves slower than `max_speed` (length units / s).
    AllAtRest {
        /// Speed limit.
        max_speed: f64,
    },
    /// Every dynamic body's centre lies above `z_min` (nothing fell through):
    /// at the end, or with `during: true` at every step of the run.
    NoneBelow {
        /// Height limit.
        z_min: f64,
        /// Check every step, not only the end (default false).
        #[serde(default)]
        during: bool,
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
    /// The hand (required by grasp actions).
    #[serde(default)]
    pub hand: Option<HandSpec>,
    /// Motion settings of the tasks.
    #[serde(default)]
    pub motion: Motion,
    /// Task actions, in order.
    #[serde(default)]
    pub tasks: Vec<Action>,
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
    /// No progress bar.
    pub quiet: bool,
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
    let dur_ok = w
        .duration
        .is_none_or(|d| d >= 0.0 && d.is_finite() && d <= 36_000.0);
    if !(w.dt > 0.0 && w.dt <= 0.1 && dur_ok) {
        return Err(err(
            &file,
            "world",
            "dt must be in (0, 0.1] and duration in [0, 36000] s",
        ));
    }
    if w.duration.is_none() && s.tasks.is_empty() {
        return Err(err(
            &file,
            "world.duration",
            "required when there are no tasks",
        ));
    }
    let mut bodies = s.bodies.clone();
    for (gi, g) in s.generators.iter().enumerate() {
        let place = format!("generators[{gi}]");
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
                    return Err(err(&file, &place, format!("{n} bodies is too many")));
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
            Generator::TowerRing {
                name,
                body,
                start,
                along,
                across,
                per_row,
                rows,
                start_yaw_deg,
                center,
                radius,
                per_level,
                level_height,
                twist_deg,
            } => {
                if *per_row == 0 || *per_level == 0 || *rows as u64 * *per_row as u64 > 10_000 {
                    return Err(err(
                        &file,
                        &place,
                        "per_row and per_level must be ≥ 1 and rows × per_row ≤ 10000",
                    ));
                }
                for i in 0..rows * per_row {
                    let mut b = body.clone();
                    b.name = format!("{name}_{i}");
                    let (r, k) = ((i / per_row) as f64, (i % per_row) as f64);
                    b.pose = Pose {
                        xyz: [0, 1, 2].map(|c| start[c] + k * along[c] + r * across[c]),
                        rpy: [0.0, 0.0, start_yaw_deg.to_radians()],
                    };
                    let (l, j) = ((i / per_level) as f64, (i % per_level) as f64);
                    let phi = (l * twist_deg + j * 360.0 / *per_level as f64).to_radians();
                    b.target = Some(Pose {
                        xyz: [
                            center[0] + radius * phi.cos(),
                            center[1] + radius * phi.sin(),
                            center[2] + l * level_height,
                        ],
                        rpy: [0.0, 0.0, phi],
                    });
                    bodies.push(b);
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
        if !(b.density > 0.0
            && b.friction >= 0.0
            && b.restitution >= 0.0
            && b.angular_damping >= 0.0)
        {
            return Err(err(
                &file,
                &format!("body {:?}", b.name),
                "density must be > 0; friction, restitution and angular_damping ≥ 0",
            ));
        }
    }
    Ok((s, bodies))
}

/// Whether `name` matches `pattern` (a name, or a prefix ending in `*`).
pub fn matches(pattern: &str, name: &str) -> bool {
    match pattern.strip_suffix('*') {
        Some(p) => name.starts_with(p),
        None => pattern == name,
    }
}

fn yaw_of(m: &crate::model::kinematics::Mat4) -> f64 {
    m[1][0].atan2(m[0][0])
}

/// Runs every `Synthesize` action (before simulating: a grasp depends only on
/// the models) and returns the stored grasps.
fn synthesize(
    file: &str,
    s: &TaskScene,
    bodies: &[BodySpec],
    hand: Option<&crate::model::hand::Hand>,
    dir: &Path,
) -> Result<Vec<Grasp>, String> {
    use crate::synthesis::scene::{cone_spec, floor_obstacle, search_order};
    use crate::synthesis::{plan, PlanInput};
    let mut out: Vec<Grasp> = Vec::new();
    for (i, a) in s.tasks.iter().enumerate() {
        let Action::Synthesize {
            name,
            object,
            palm,
            search_order: names,
            contact,
            floor,
            avoid,
        } = a
        else {
            continue;
        };
        let place = format!("tasks[{i}] Synthesize {name:?}");
        let hand = hand.ok_or_else(|| err(file, &place, "the scene has no hand"))?;
        if out.iter().any(|g| &g.name == name) {
            return Err(err(file, &place, "a grasp of this name exists already"));
        }
        let b = bodies
            .iter()
            .find(|b| &b.name == object)
            .ok_or_else(|| err(file, &place, format!("no body named {object:?}")))?;
        let (_, mesh, _) = b.shape.compile(dir).map_err(|e| err(file, &place, e))?;
        let order =
            search_order(hand, names).map_err(|(p, m)| err(file, &format!("{place}.{p}"), m))?;
        let (spec, mu) = cone_spec(hand, contact.as_ref())
            .map_err(|(p, m)| err(file, &format!("{place}.{p}"), m))?;
        let input = PlanInput {
            hand,
            object: &mesh,
            object_pose: crate::model::kinematics::IDENTITY,
            palm: palm.matrix(),
            order,
            profiles: hand.fingers.iter().map(|f| f.profiles.clone()).collect(),
            spec,
            mu,
            torque_scale: crate::mechanics::TorqueScale::MaxRadius,
            search: Default::default(),
            volume: false,
            obstacles: floor.map(floor_obstacle).into_iter().collect(),
        };
        let mut input = input;
        let to_object = crate::model::kinematics::inverse(&b.pose.matrix());
        for n in avoid {
            let o = bodies
                .iter()
                .find(|o| &o.name == n)
                .ok_or_else(|| err(file, &place, format!("avoid: no body named {n:?}")))?;
            let (c, _, _) = o.shape.compile(dir).map_err(|e| err(file, &place, e))?;
            let g = crate::model::shape::LinkGeometry {
                collision: vec![crate::model::shape::ConvexPiece {
                    pose: crate::model::kinematics::IDENTITY,
                    shape: c,
                }],
                mesh: TriMesh::default(),
            };
            let pose = crate::model::kinematics::mul(&to_object, &o.pose.matrix());
            input.obstacles.push((pose, g));
        }
        let r = plan(&input).map_err(|e| err(file, &place, e))?;
        if let Some(f) = &r.failure {
            return Err(err(file, &place, format!("no force-closure grasp: {f}")));
        }
        let open: Vec<Vec<f64>> = input
            .profiles
            .iter()
            .map(|p| p.iter().map(|j| j.start).collect())
            .collect();
        let squeezed = task::squeezed(hand, &open, &r.final_joints, s.motion.squeeze);
        let joints: serde_json::Map<String, serde_json::Value> = hand
            .fingers
            .iter()
            .zip(&r.final_joints)
            .map(|(f, q)| (f.name.clone(), serde_json::json!(q)))
            .collect();
        let summary = serde_json::json!({
            "hand": hand.name,
            "object": object,
            "palm_in_object": Pose::from_matrix(&input.palm),
            "force_closure": true,
            "stages": r.stages.iter().map(|st| serde_json::json!({
                "stage": st.stage, "epsilon": st.epsilon, "fingers_searched": st.fingers_searched,
                "contacts": st.contacts, "wall_time_s": st.time_s,
            })).collect::<Vec<_>>(),
            "epsilon": r.stages.last().map(|st| st.epsilon),
            "contacts": r.contacts.len(),
            "joints": joints,
            "squeeze": s.motion.squeeze,
        });
        out.push(Grasp {
            name: name.clone(),
            palm_in_object: input.palm,
            joints: r.final_joints.clone(),
            squeezed,
            open,
            summary,
        });
    }
    Ok(out)
}

/// Runs a scene: simulate, write frames and `result.json`; returns whether every check passed.
pub fn run(path: &Path, opts: &RunOptions) -> Result<bool, String> {
    use crate::model::hand::Hand;
    use crate::physics::hand::SimHand;
    use crate::physics::Material;
    use std::io::{IsTerminal, Write};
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
        contact_recycling: w.contact_recycling,
        warmstart: w.warmstart,
    });
    world.sleep = w.sleep;
    // Render meshes: one per distinct shape.
    let mut meshes: Vec<(Shape, Arc<TriMesh>)> = Vec::new();
    let mut items: Vec<(usize, Arc<TriMesh>, [f32; 3])> = Vec::new();
    let mut targets = Vec::new();
    for b in &bodies {
        let material = Material {
            density: b.density,
            friction: b.friction,
            restitution: b.restitution,
            angular_damping: b.angular_damping,
            mass: b.mass,
        };
        let id = world
            .add(&b.name, &b.shape, dir, &b.pose.matrix(), b.kind, material)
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
        items.push((id, mesh, b.color));
        targets.push(b.target.as_ref().map(|t| t.matrix()));
    }
    let hand_model = match &s.hand {
        Some(h) => Some(Hand::load(&dir.join(&h.file), None).map_err(|e| err(&file, "hand", e))?),
        None => None,
    };
    let grasps = synthesize(&file, &s, &bodies, hand_model.as_ref(), dir)?;
    let grasp_json: serde_json::Map<String, serde_json::Value> = grasps
        .iter()
        .map(|g| (g.name.clone(), g.summary.clone()))
        .collect();
    let mut hand = None;
    if let (Some(spec), Some(model)) = (&s.hand, hand_model) {
        let mut state = model.rest_state(spec.palm.matrix());
        if let Some(g) = grasps.first() {
            state.joints = g.open.clone();
        }
        for (name, q) in &spec.joints {
            let f = model
                .finger(name)
                .ok_or_else(|| err(&file, &format!("hand.joints[{name:?}]"), "no such finger"))?;
            if q.len() != model.fingers[f].dof() || q.iter().any(|v| !v.is_finite()) {
                return Err(err(
                    &file,
                    &format!("hand.joints[{name:?}]"),
                    format!("needs {} finite values", model.fingers[f].dof()),
                ));
            }
            state.joints[f] = q.clone();
        }
        let material = Material {
            density: 1.0,
            friction: spec.friction,
            restitution: 0.0,
            angular_damping: 0.0,
            mass: None,
        };
        let h = SimHand::add(&mut world, model, state, "hand", material)
            .map_err(|e| err(&file, "hand", e))?;
        for (i, f) in h.hand.fingers.iter().enumerate() {
            for (l, id) in h.links[i].iter().enumerate() {
                if let Some(id) = id {
                    items.push((*id, Arc::new(f.links[l].mesh.clone()), spec.color));
                }
            }
        }
        if let Some(p) = h.palm {
            items.push((p, Arc::new(h.hand.palm.mesh.clone()), spec.color));
        }
        hand = Some(h);
    }
    let names: Vec<String> = world.bodies.iter().map(|b| b.name.clone()).collect();
    let dynamic_id = |n: &str| {
        world
            .bodies
            .iter()
            .position(|b| b.name == n && b.kind == BodyKind::Dynamic)
    };
    let target_of = |id: usize| targets.get(id).copied().flatten();
    let needs_hand = s
        .tasks
        .iter()
        .any(|a| !matches!(a, Action::Wait { .. } | Action::Synthesize { .. }));
    if needs_hand && hand.is_none() {
        return Err(err(&file, "tasks", "hand actions need a `hand`"));
    }
    let mut ctrl = Controller::new(&s.tasks, s.motion, grasps, &dynamic_id, &names, &target_of)
        .map_err(|e| err(&file, "", e))?;
    if let Some((a, b, d)) = world.overlaps(0.01).first() {
        return Err(err(
            &file,
            "",
            format!(
                "bodies {:?} and {:?} overlap by {d:.3} at the start",
                world.bodies[*a].name, world.bodies[*b].name
            ),
        ));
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
        if !opts.quiet {
            eprintln!("simrun: rendering with {}", w.adapter_info);
        }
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
    let max_steps = match w.duration {
        Some(d) => (d / w.dt).round() as u64,
        None => (36_000.0 / w.dt) as u64,
    };
    let frame_every = ((1.0 / fps) / w.dt).round().max(1.0) as u64;
    let progress = !opts.quiet && std::io::stderr().is_terminal();
    // The lowest dynamic body centre now, and over the run when a check asks.
    let lowest = |world: &World| {
        (0..world.bodies.len())
            .filter(|&i| world.bodies[i].kind == BodyKind::Dynamic)
            .map(|i| world.pose(i)[2][3])
            .fold(f64::INFINITY, f64::min)
    };
    let track_lowest = s
        .checks
        .iter()
        .any(|c| matches!(c, Check::NoneBelow { during: true, .. }));
    let mut lowest_ever = lowest(&world);
    let mut last_report = std::time::Instant::now();
    let mut frame = 0u64;
    let mut failure = None;
    let mut step = 0u64;
    loop {
        if step.is_multiple_of(frame_every) {
            if let Some(wr) = &writer {
                wr.submit(
                    frames_dir.join(format!("frame_{frame:06}.png")),
                    snapshot(&world),
                )
                .map_err(|e| e.to_string())?;
                frame += 1;
            }
        }
        let finished = match w.duration {
            Some(_) => step >= max_steps,
            None => ctrl.done() || step >= max_steps,
        };
        if finished {
            break;
        }
        if let Some(h) = hand.as_mut() {
            let st = ctrl.next(&world, h, w.dt, world.time);
            h.drive(&mut world, st);
        }
        if let Err(e) = world.step() {
            failure = Some(e.to_string());
            break;
        }
        step += 1;
        if let Some(h) = &hand {
            ctrl.observe(&world, h);
        }
        if track_lowest {
            lowest_ever = lowest_ever.min(lowest(&world));
        }
        if progress && last_report.elapsed().as_secs_f64() > 0.25 {
            last_report = std::time::Instant::now();
            let wall = t0.elapsed().as_secs_f64().max(1e-9);
            let total = w.duration.map(|d| format!("/{d:.1}")).unwrap_or_default();
            eprint!(
                "\rsimrun: t {:.1}{total} s · {:.0} steps/s · {frame} frames · {} carries   ",
                world.time,
                step as f64 / wall,
                ctrl.carries.len()
            );
            let _ = std::io::stderr().flush();
        }
    }
    if progress {
        eprintln!();
    }
    if let Some(wr) = writer {
        wr.finish().map_err(|e| e.to_string())?;
    }
    let mut checks = Vec::new();
    let check = |name: &str, passed: bool, value: serde_json::Value, limit: f64| serde_json::json!({"name": name, "passed": passed, "value": value, "limit": limit});
    let dynamic: Vec<usize> = (0..world.bodies.len())
        .filter(|&i| world.bodies[i].kind == BodyKind::Dynamic)
        .collect();
    if !s.tasks.is_empty() {
        let done = ctrl.done();
        checks.push(
            serde_json::json!({"name": "tasks_done", "passed": done, "value": done, "limit": null}),
        );
    }
    for c in &s.checks {
        match c {
            Check::AllAtRest { max_speed } => {
                let v = dynamic.iter().map(|&b| world.speed(b)).fold(0.0, f64::max);
                checks.push(check("all_at_rest", v <= *max_speed, v.into(), *max_speed));
            }
            Check::NoneBelow { z_min, during } => {
                let z = if *during { lowest_ever } else { lowest(&world) };
                checks.push(check("none_below", z >= *z_min, z.into(), *z_min));
            }
            Check::AtTarget {
                bodies: pat,
                position_tol,
                yaw_tol_deg,
            } => {
                let (mut worst, mut worst_yaw, mut n) = (0.0f64, 0.0f64, 0);
                for &b in &dynamic {
                    let (Some(t), true) = (target_of(b), matches(pat, &names[b])) else {
                        continue;
                    };
                    n += 1;
                    let p = world.pose(b);
                    worst = worst.max(origin_distance(&p, &t));
                    let mut dy = (yaw_of(&p) - yaw_of(&t)).to_degrees().rem_euclid(360.0);
                    if dy > 180.0 {
                        dy = 360.0 - dy;
                    }
                    worst_yaw = worst_yaw.max(dy);
                }
                checks.push(check(
                    "at_target_position",
                    n > 0 && worst <= *position_tol,
                    worst.into(),
                    *position_tol,
                ));
                if let Some(y) = yaw_tol_deg {
                    checks.push(check(
                        "at_target_yaw_deg",
                        n > 0 && worst_yaw <= *y,
                        worst_yaw.into(),
                        *y,
                    ));
                }
            }
            Check::Held { max_slip } => {
                let v = ctrl.carries.iter().map(|c| c.max_slip).fold(0.0, f64::max);
                let ok = !ctrl.carries.is_empty() && v <= *max_slip;
                checks.push(check("held", ok, v.into(), *max_slip));
            }
            Check::MaxDrift {
                bodies: pat,
                max_drift,
            } => {
                // The largest drift and the body that made it.
                let worst = ctrl.last_release.as_ref().map(|(_, poses)| {
                    dynamic
                        .iter()
                        .filter(|&&b| matches(pat, &names[b]))
                        .map(|&b| (origin_distance(&world.pose(b), &poses[b]), b))
                        .fold(
                            (0.0, None),
                            |acc, (d, b)| {
                                if d >= acc.0 {
                                    (d, Some(b))
                                } else {
                                    acc
                                }
                            },
                        )
                });
                let v = worst.map(|w| w.0);
                let worst = worst.and_then(|w| w.1).map(|b| names[b].clone());
                let ok = v.is_some_and(|v| v <= *max_drift);
                let stood = ctrl.last_release.as_ref().map(|(t, _)| world.time - t);
                let mut c = check("max_drift", ok, v.into(), *max_drift);
                c["since_release_s"] = stood.into();
                c["worst_body"] = worst.into();
                checks.push(c);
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
        "grasp": grasp_json,
        "carries": ctrl.carries,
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
