//! Running a compiled [`Scene`]: a short loop of named stages, in the manner of
//! MuJoCo's `mj_step` calling one function per stage:
//!
//! 1. [`build_world`] — the rapier world and the scene's bodies (compiled pieces);
//! 2. [`super::grasps::synthesize`] — every `Synthesize` task, before simulating;
//! 3. [`add_hand`] — the kinematic hand at its initial state;
//! 4. [`start_controller`] — the task list expanded, the start checked for overlaps;
//! 5. per step: [`Output::frame`] (render), [`Run::control`] (hand command),
//!    [`World::step`] (physics), [`Run::observe`] (carries, lowest body);
//! 6. [`super::checks::evaluate`] and [`write_result`] (`result.json`).

use super::checks::{self, Observed};
use super::load::Scene;
use super::result::SceneResult;
use super::spec::Check;
use super::task::{Action, Controller, StoredGrasp};
use super::Error;
use crate::error::LoadError;
use crate::model::TriMesh;
use crate::physics::hand::{Drive, SimHand};
use crate::physics::{BodyKind, Material, World, WorldSettings};
use crate::render::frames::FrameWriter;
use crate::render::{Backend, Camera};
use crate::render::{Item, RenderScene};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Run options from the command line.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder (frames in `out/frames/`, verdicts in `out/result.json`).
    pub out: PathBuf,
    /// Skip frames.
    pub no_render: bool,
    /// Frames per simulated second (overrides the scene's).
    pub fps: Option<f64>,
    /// Frame size in pixels (overrides the scene's).
    pub size: Option<(u32, u32)>,
    /// Graphics backend (None: `WGPU_BACKEND` or auto).
    pub backend: Option<Backend>,
    /// No progress line.
    pub quiet: bool,
    /// Where to write the run's states ([`crate::physics::states`]: JSON
    /// Lines, or `.npz` by extension); none when `None`.
    pub states: Option<PathBuf>,
    /// Steps between states samples (None: the frame rate's).
    pub states_every: Option<u64>,
    /// Where to write the run as an animated glTF binary
    /// ([`crate::render::gltf`]); none when `None`.
    pub gltf: Option<PathBuf>,
}

impl RunOptions {
    /// Options that write into `out` and change nothing else (the scene's
    /// frames, rate and size; no states).
    pub fn new(out: impl Into<PathBuf>) -> Self {
        RunOptions {
            out: out.into(),
            no_render: false,
            fps: None,
            size: None,
            backend: None,
            quiet: false,
            states: None,
            states_every: None,
            gltf: None,
        }
    }
}

/// What was drawn: a world body, its render mesh and colour.
pub type DrawItem = (usize, Arc<TriMesh>, [f32; 3]);

/// Stage 1: the world and the scene's bodies (body id = index in the scene).
/// Returns the world and one draw item per body.
pub fn build_world(scene: &Scene) -> Result<(World, Vec<DrawItem>), LoadError> {
    let w = &scene.spec.world;
    let mut world = World::new(WorldSettings {
        gravity: w.gravity,
        dt: w.dt,
        solver_iterations: w.solver_iterations,
        bounds: w.bounds,
        max_speed: w.max_speed,
        contact_recycling: w.contact_recycling,
        warmstart: w.warmstart,
        length_unit: w.unit(),
    });
    world.sleep = w.sleep;
    let mut items = Vec::with_capacity(scene.bodies.len());
    for b in &scene.bodies {
        let s = &b.spec;
        let material = Material {
            density: s.density,
            friction: s.friction,
            restitution: s.restitution,
            angular_damping: s.angular_damping,
            mass: s.mass,
        };
        let id = world
            .add_pieces(&s.name, &b.shape.pieces, &s.pose.matrix(), s.kind, material)
            .map_err(|e| scene.error(format!("body {:?}", s.name), e))?;
        items.push((id, b.shape.mesh.clone(), s.color));
    }
    Ok((world, items))
}

/// Stage 3: the hand's bodies at the initial state (the first grasp's open
/// posture, then the file's `hand.joints`); adds its draw items.
pub fn add_hand(
    scene: &Scene,
    world: &mut World,
    grasps: &[StoredGrasp],
    items: &mut Vec<DrawItem>,
) -> Result<Option<SimHand>, LoadError> {
    let (Some(spec), Some(model)) = (&scene.spec.hand, &scene.hand) else {
        return Ok(None);
    };
    let mut state = model.rest_state(spec.palm.matrix());
    if let Some(g) = grasps.first() {
        state.joints = g.open.clone();
    }
    for (name, q) in &spec.joints {
        let place = format!("hand.joints[{name:?}]");
        let f = model
            .finger(name)
            .ok_or_else(|| scene.error(&place, "no such finger"))?;
        if q.len() != model.fingers[f].dof() || q.iter().any(|v| !v.is_finite()) {
            return Err(scene.error(
                &place,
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
    let h = match spec.drive {
        Drive::Kinematic => SimHand::add(world, model.clone(), state, "hand", material),
        Drive::Actuated => {
            // As in `simrun validate --drive actuated`: hand–object contacts
            // are dynamic–dynamic, given the stiffer softness rapier gives
            // contacts with kinematic bodies (every contact of the world).
            world.set_contact_softness(60.0, 10.0);
            let a = &spec.actuators;
            // Rows without collision pieces: a 5 mm ball of the hand's density.
            let r = 0.005 * a.unit();
            let m = material.density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            SimHand::add_actuated(
                world,
                model.clone(),
                state,
                "hand",
                material,
                &a.servos(model),
                m,
                r,
                Some(carried_root(model, material.density)),
            )
        }
    }
    .map_err(|e| scene.error("hand", e))?;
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
    Ok(Some(h))
}

/// The carried root of an actuated hand in a scene (the palm moves): mass
/// 1000 × the hand's links' (solid, at `density`), a ball of the palm's
/// size — heavy enough that what the fingers hold barely moves it against
/// its weld to the palm.
fn carried_root(model: &crate::model::hand::Hand, density: f64) -> (f64, f64) {
    let (lo, hi) = model.palm.mesh.bbox();
    let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(1e-3);
    let links: f64 = model
        .fingers
        .iter()
        .flat_map(|f| f.links.iter())
        .map(|l| l.mesh.signed_volume().abs())
        .sum();
    let m = (1000.0 * density * links).max(1e-3);
    (m, 0.5 * size)
}

/// Stage 4: the task list expanded into a controller; the start is checked
/// (hand actions need a hand, no two bodies overlap).
pub fn start_controller(
    scene: &Scene,
    world: &World,
    grasps: Vec<StoredGrasp>,
    has_hand: bool,
) -> Result<Controller, LoadError> {
    let s = &scene.spec;
    let names: Vec<String> = world.bodies.iter().map(|b| b.name.clone()).collect();
    let dynamic_id = |n: &str| {
        world
            .bodies
            .iter()
            .position(|b| b.name == n && b.kind == BodyKind::Dynamic)
    };
    let target_of = |id: usize| scene.target(id);
    let needs_hand = s
        .tasks
        .iter()
        .any(|a| !matches!(a, Action::Wait { .. } | Action::Synthesize { .. }));
    if needs_hand && !has_hand {
        return Err(scene.error("tasks", "hand actions need a `hand`"));
    }
    let ctrl = Controller::new(&s.tasks, s.motion, grasps, &dynamic_id, &names, &target_of)
        .map_err(|e| scene.error(format!("tasks[{}]", e.task), e.message))?;
    if let Some((a, b, d)) = world.overlaps(0.01).first() {
        return Err(scene.error(
            "",
            format!(
                "bodies {:?} and {:?} overlap by {d:.3} at the start",
                world.bodies[*a].name, world.bodies[*b].name
            ),
        ));
    }
    Ok(ctrl)
}

/// The frames of a run: folder, writer (none with `--no-render`), camera and rate.
pub struct Output {
    dir: PathBuf,
    writer: Option<FrameWriter>,
    camera: Camera,
    items: Vec<DrawItem>,
    /// Frames written so far.
    pub frames: u64,
    /// Steps between frames.
    pub every: u64,
    /// The glTF animation being sampled (at the frame steps), and its file.
    gltf: Option<(PathBuf, String, crate::render::gltf::Animation)>,
}

impl Output {
    /// Creates `out/frames/` and opens the renderer unless `no_render`.
    pub fn open(scene: &Scene, opts: &RunOptions, items: Vec<DrawItem>) -> Result<Self, Error> {
        let s = &scene.spec;
        let dir = opts.out.join("frames");
        let fps = opts.fps.unwrap_or(s.frames.fps).max(1e-3);
        let size = opts.size.unwrap_or(s.frames.size);
        let writer = if opts.no_render {
            None
        } else {
            let w = FrameWriter::new(Backend::from_env(opts.backend)?, 4)?;
            if !opts.quiet {
                eprintln!("simrun: rendering with {}", w.adapter_info);
            }
            if size.0 > w.max_side || size.1 > w.max_side {
                return Err(scene
                    .error(
                        "frames.size",
                        format!(
                            "{}×{} exceeds the adapter's largest frame side ({} pixels)",
                            size.0, size.1, w.max_side
                        ),
                    )
                    .into());
            }
            Some(w)
        };
        // Only after every check: a refused run leaves no folder behind.
        crate::error::create_dir(&dir)?;
        let camera = camera(scene, size);
        Ok(Output {
            dir,
            writer,
            camera,
            items,
            frames: 0,
            every: ((1.0 / fps) / s.world.dt).round().max(1.0) as u64,
            gltf: opts
                .gltf
                .clone()
                .map(|p| (p, s.name.clone(), Default::default())),
        })
    }

    /// Stage 5a: renders the world into the next frame when `step` is a frame step.
    pub fn frame(&mut self, world: &World, step: u64) -> Result<(), Error> {
        if !step.is_multiple_of(self.every) {
            return Ok(());
        }
        if let Some((_, _, a)) = &mut self.gltf {
            a.times.push(world.time);
            a.poses
                .push(self.items.iter().map(|(h, _, _)| world.pose(*h)).collect());
        }
        let Some(wr) = &self.writer else {
            return Ok(());
        };
        let scene = picture(&self.items, world, self.camera);
        wr.submit(
            self.dir.join(format!("frame_{:06}.png", self.frames)),
            scene,
        )?;
        self.frames += 1;
        Ok(())
    }

    /// Waits for the last frames to be written; writes the glTF file
    /// (the parts named after their bodies, `length_unit` the world's).
    pub fn finish(self, world: &World) -> Result<(), Error> {
        if let Some(wr) = self.writer {
            wr.finish()?;
        }
        if let Some((path, name, a)) = self.gltf {
            let parts = self
                .items
                .iter()
                .enumerate()
                .map(|(i, (h, m, c))| crate::render::gltf::Part {
                    name: world.bodies[*h].name.clone(),
                    mesh: m.clone(),
                    color: *c,
                    alpha: 1.0,
                    pose: a.poses.first().map_or_else(|| world.pose(*h), |p| p[i]),
                })
                .collect();
            let g = crate::render::gltf::GltfScene {
                name,
                parts,
                length_unit: world.settings().length_unit,
                animation: Some(a),
            };
            g.write(&path)?;
        }
        Ok(())
    }
}

/// The scene's camera for frames of `size` pixels.
pub fn camera(scene: &Scene, size: (u32, u32)) -> Camera {
    let c = &scene.spec.camera;
    Camera {
        eye: c.eye,
        target: c.target,
        up: c.up,
        fov_y_deg: c.fov_y_deg,
        width: size.0,
        height: size.1,
    }
}

/// The world as the frames draw it: every draw item at its body's pose,
/// seen by `camera`.
pub fn picture(items: &[DrawItem], world: &World, camera: Camera) -> RenderScene {
    RenderScene {
        items: items
            .iter()
            .map(|(h, m, c)| Item {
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
    }
}

/// The state of a run between stages.
pub struct Run<'a> {
    scene: &'a Scene,
    /// The world.
    pub world: World,
    /// The hand, if any.
    pub hand: Option<SimHand>,
    /// The task controller.
    pub ctrl: Controller,
    /// What the checks need from the whole run.
    pub observed: Observed,
    track_lowest: bool,
    /// Hand body ids, when a `HandClear` check asks for them every step.
    hand_ids: Option<Vec<usize>>,
}

impl Run<'_> {
    /// Stage 5b: the controller's next hand state, commanded for the end of the step.
    pub fn control(&mut self) {
        if let Some(h) = self.hand.as_mut() {
            let dt = self.scene.spec.world.dt;
            let st = self.ctrl.next(&self.world, h, dt, self.world.time);
            h.drive(&mut self.world, st);
        }
    }

    /// Stage 5d: carries observed, the lowest body tracked when a check asks.
    pub fn observe(&mut self) {
        if let Some(h) = &self.hand {
            self.ctrl.observe(&self.world, h);
        }
        if self.track_lowest {
            self.observed.lowest_ever = self.observed.lowest_ever.min(checks::lowest(&self.world));
        }
        if let Some(ids) = &self.hand_ids {
            let (d, b) = self.world.static_penetration(ids);
            if d > self.observed.hand_depth.0 {
                self.observed.hand_depth = (d, b);
            }
        }
    }

    /// Whether the run is over before step `step`.
    fn finished(&self, step: u64, max_steps: u64) -> bool {
        match self.scene.spec.world.duration {
            Some(_) => step >= max_steps,
            None => self.ctrl.done() || step >= max_steps,
        }
    }
}

/// Runs a compiled scene: simulate, write frames and `result.json`; returns
/// whether every check passed. A run the watchdog stops (NaN, a body out of
/// bounds, runaway speed) is a failed run, not an error: `result.json` has
/// `passed: false`, a failed `watchdog` check with the reason and a top-level
/// `"stopped"` string, and the call returns `Ok(false)`.
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<bool, Error> {
    let t0 = Instant::now();
    let grasps = super::grasps::synthesize(scene)?;
    let result = run_grasps(scene, opts, grasps, t0)?;
    Ok(result.passed)
}

/// [`run`] after the planning stage: simulates with `grasps` (from
/// [`super::grasps::synthesize_on`]), writes frames and `result.json`, and
/// returns the result; `t0` is when the run
/// started (its `wall_time_s`).
pub fn run_grasps(
    scene: &Scene,
    opts: &RunOptions,
    grasps: Vec<StoredGrasp>,
    t0: Instant,
) -> Result<SceneResult, Error> {
    let s = &scene.spec;
    let w = &s.world;
    let (mut world, mut items) = build_world(scene)?;
    let grasp_reports = grasps
        .iter()
        .map(|g| (g.name.clone(), g.report.clone()))
        .collect();
    let squeezes = grasps
        .iter()
        .map(|g| (g.name.clone(), g.squeeze.clone()))
        .collect();
    let hand = add_hand(scene, &mut world, &grasps, &mut items)?;
    let ctrl = start_controller(scene, &world, grasps, hand.is_some())?;
    let mut out = Output::open(scene, opts, items)?;
    let starts: Vec<_> = (0..scene.bodies.len()).map(|i| world.pose(i)).collect();
    let mut states = opts.states.as_ref().map(|_| {
        let ids = crate::physics::states::hand_ids(hand.as_ref());
        let others = crate::physics::states::other_ids(&world, &ids);
        let every = opts.states_every.unwrap_or(out.every).max(1);
        let rec = crate::physics::states::States::new(crate::physics::states::StatesHeader {
            source: s.name.clone(),
            length_unit: w.unit(),
            dt: w.dt,
            every,
            gravity: w.gravity,
            events: Vec::new(),
        });
        (rec, others, every)
    });
    let track_lowest = s
        .checks
        .iter()
        .any(|c| matches!(c, Check::NoneBelow { during: true, .. }));
    let observed = Observed {
        lowest_ever: checks::lowest(&world),
        failure: None,
        hand_depth: (0.0, None),
    };
    let hand_ids = hand
        .as_ref()
        .filter(|_| {
            s.checks
                .iter()
                .any(|c| matches!(c, Check::HandClear { .. }))
        })
        .map(|h| h.names.iter().map(|(_, id)| *id).collect());
    let mut run = Run {
        scene,
        world,
        hand,
        ctrl,
        observed,
        track_lowest,
        hand_ids,
    };
    let max_steps = match w.duration {
        Some(d) => (d / w.dt).round() as u64,
        None => (36_000.0 / w.dt) as u64,
    };
    let mut progress = Progress::new(opts.quiet, w.duration);
    let mut step = 0u64;
    loop {
        out.frame(&run.world, step)?;
        if let Some((rec, others, every)) = &mut states {
            if step.is_multiple_of(*every) {
                let o = crate::physics::states::observe(&run.world, run.hand.as_ref(), others);
                rec.push(step, o);
            }
        }
        if run.finished(step, max_steps) {
            break;
        }
        run.control();
        if let Err(e) = run.world.step() {
            run.observed.failure = Some(e.to_string());
            break;
        }
        step += 1;
        run.observe();
        progress.show(&run, step, out.frames, t0);
    }
    progress.end();
    let frames = out.frames;
    out.finish(&run.world)?;
    if let (Some((rec, _, _)), Some(path)) = (&states, &opts.states) {
        rec.write(path)?;
    }
    let checks = checks::evaluate(scene, &run.world, &run.ctrl, &run.observed);
    let result = SceneResult {
        bodies: scene.bodies.len(),
        body_states: starts
            .iter()
            .enumerate()
            .map(|(i, p)| super::result::BodyFinal::of(&run.world, i, p))
            .collect(),
        carries: run.ctrl.carries.clone(),
        passed: checks.iter().all(|c| c.passed),
        checks,
        frames,
        grasp: grasp_reports,
        scene: s.name.clone(),
        sim_time_s: run.world.time,
        squeeze: squeezes,
        steps: run.world.steps,
        stopped: run.observed.failure.clone(),
        wall_time_s: t0.elapsed().as_secs_f64(),
    };
    write_result(opts, &result)?;
    if let Some(f) = &run.observed.failure {
        eprintln!("simrun: {}: the watchdog stopped the run: {f}", scene.file);
    }
    Ok(result)
}

/// Stage 6: `out/result.json`, written atomically (through a JSON value,
/// so every object's keys come out sorted, as the file always had them).
pub fn write_result(opts: &RunOptions, result: &SceneResult) -> Result<(), Error> {
    let path = opts.out.join("result.json");
    let v = serde_json::to_value(result).map_err(|e| Error::io(&path, e.into()))?;
    Ok(crate::error::write_json(&path, &v)?)
}

/// The progress line on a terminal (standard error), four times a second.
struct Progress {
    on: bool,
    last: Instant,
    duration: Option<f64>,
}

impl Progress {
    fn new(quiet: bool, duration: Option<f64>) -> Self {
        use std::io::IsTerminal;
        Progress {
            on: !quiet && std::io::stderr().is_terminal(),
            last: Instant::now(),
            duration,
        }
    }

    fn show(&mut self, run: &Run, step: u64, frames: u64, t0: Instant) {
        use std::io::Write;
        if !self.on || self.last.elapsed().as_secs_f64() <= 0.25 {
            return;
        }
        self.last = Instant::now();
        let wall = t0.elapsed().as_secs_f64().max(1e-9);
        let total = self
            .duration
            .map(|d| format!("/{d:.1}"))
            .unwrap_or_default();
        eprint!(
            "\rsimrun: t {:.1}{total} s · {:.0} steps/s · {frames} frames · {} carries   ",
            run.world.time,
            step as f64 / wall,
            run.ctrl.carries.len()
        );
        let _ = std::io::stderr().flush();
    }

    fn end(&self) {
        if self.on {
            eprintln!();
        }
    }
}
