//! Loading a task scene: the file is parsed once, its generators expanded and
//! validated, the hand loaded, and every distinct body shape compiled once
//! into its convex collision pieces and its render mesh. Physics, the planner
//! and the renderer take those compiled pieces; no file path or folder goes
//! below this loader.

use super::spec::{BodySpec, Generator, TaskScene};
use crate::error::{read_ron, LoadError};
use crate::model::hand::Hand;
use crate::model::shape::{ConvexPiece, Pose, Shape};
use crate::model::TriMesh;
use std::path::Path;
use std::sync::Arc;

/// A body shape compiled once: convex collision pieces (body frame) for
/// physics and the planner, and the render mesh (body frame).
#[derive(Debug)]
pub struct CompiledShape {
    /// Convex pieces with their poses in the body frame.
    pub pieces: Vec<ConvexPiece>,
    /// Closed render mesh in the body frame (also the planner's object mesh).
    pub mesh: Arc<TriMesh>,
}

/// A body of the loaded scene: its description and its compiled shape
/// (shared by every body with an equal shape).
#[derive(Debug)]
pub struct SceneBody {
    /// The body as the file (or a generator) describes it.
    pub spec: BodySpec,
    /// Its compiled shape.
    pub shape: Arc<CompiledShape>,
}

/// A task scene compiled once: what [`super::run`] simulates.
#[derive(Debug)]
pub struct Scene {
    /// The scene file (as given), for messages.
    pub file: String,
    /// The file's contents.
    pub spec: TaskScene,
    /// Every body, generators expanded, in file order (body id = index).
    pub bodies: Vec<SceneBody>,
    /// The hand model, when the scene has a hand.
    pub hand: Option<Hand>,
    /// Warnings of the shape compiler (e.g. dropped degenerate triangles).
    pub warnings: Vec<String>,
}

impl Scene {
    /// The target pose (world) of body `id`, when it has one.
    pub fn target(&self, id: usize) -> Option<crate::geom::Mat4> {
        self.bodies
            .get(id)
            .and_then(|b| b.spec.target.as_ref())
            .map(|t| t.matrix())
    }

    /// Loads and compiles `path`; errors name the file and the place.
    pub fn load(path: &Path) -> Result<Scene, LoadError> {
        let file = path.display().to_string();
        let spec: TaskScene = read_ron(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Scene::from_spec(spec, &file, dir)
    }

    /// Checks and compiles a scene already parsed (`file` names it in
    /// errors; paths relative to `dir`) — e.g. a batch's template filled in
    /// for one item.
    pub fn from_spec(spec: TaskScene, file: &str, dir: &Path) -> Result<Scene, LoadError> {
        let file = file.to_string();
        let (spec, specs) = expand(&file, spec)?;
        let mut compiled: Vec<(Shape, Arc<CompiledShape>)> = Vec::new();
        let mut bodies = Vec::with_capacity(specs.len());
        let mut warnings = Vec::new();
        for b in specs {
            let shape = match compiled.iter().find(|(sh, _)| *sh == b.shape) {
                Some((_, c)) => c.clone(),
                None => {
                    let (convex, mesh, w) = b
                        .shape
                        .compile(dir)
                        .map_err(|e| LoadError::new(&file, format!("body {:?}", b.name), e))?;
                    warnings.extend(
                        w.into_iter()
                            .map(|w| format!("{file}: body {:?}: {w}", b.name)),
                    );
                    let c = Arc::new(CompiledShape {
                        pieces: vec![ConvexPiece {
                            pose: crate::model::kinematics::IDENTITY,
                            shape: convex,
                        }],
                        mesh: Arc::new(mesh),
                    });
                    compiled.push((b.shape.clone(), c.clone()));
                    c
                }
            };
            bodies.push(SceneBody { spec: b, shape });
        }
        let hand = match &spec.hand {
            Some(h) => {
                let root = h.package_root.as_ref().map(|r| dir.join(r));
                let opts = crate::model::LoadOptions {
                    package_root: root.as_deref(),
                    root: h.root.as_deref(),
                    palm: h.palm_body.as_deref(),
                    mjcf_angle: h.mjcf_angle,
                };
                Some(
                    Hand::load_with(&dir.join(&h.file), &opts)
                        .map_err(|e| LoadError::new(&file, "hand", e))?,
                )
            }
            None => None,
        };
        // Units travel with the hand: a scene that leaves `world.length_unit`
        // out is in its hand's unit (centimetres without a hand), and its
        // actuators in the world's.
        let mut spec = spec;
        let world_unit = *spec
            .world
            .length_unit
            .get_or_insert(hand.as_ref().map_or(100.0, |h| h.length_unit));
        if let Some(hs) = &mut spec.hand {
            hs.actuators.length_unit.get_or_insert(world_unit);
        }
        if let (Some(h), Some(hs)) = (&hand, &spec.hand) {
            // A unit given in the scene that is not the hand file's: the hand
            // is simulated at the wrong size and strength.
            let (w, a) = (world_unit, hs.actuators.unit());
            if h.length_unit != w
                || (hs.drive == crate::physics::hand::Drive::Actuated && h.length_unit != a)
            {
                warnings.push(format!(
                    "{file}: hand: {} is in {} length units per metre but the scene says world.length_unit {w}{}: set them to the hand's unit",
                    hs.file,
                    h.length_unit,
                    if hs.drive == crate::physics::hand::Drive::Actuated {
                        format!(", hand.actuators.length_unit {a}")
                    } else {
                        String::new()
                    }
                ));
            }
        }
        Ok(Scene {
            file,
            spec,
            bodies,
            hand,
            warnings,
        })
    }

    /// The scene's name (default output folder `out/<name>`).
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// An error at `place` of this scene's file.
    pub fn error(&self, place: impl Into<String>, message: impl std::fmt::Display) -> LoadError {
        LoadError::new(&self.file, place, message)
    }
}

fn err(file: &str, place: &str, msg: impl std::fmt::Display) -> LoadError {
    LoadError::new(file, place, msg)
}

/// Most bodies a scene may hold after its generators are expanded.
pub const MAX_BODIES: usize = 100_000;

/// Settings outside the ranges the simulator and renderer can honour (all
/// values are already finite).
fn check_ranges(file: &str, s: &TaskScene) -> Result<(), LoadError> {
    let bad = |place: &str, msg: &str| Err(err(file, place, msg));
    let w = &s.world;
    if !(1..=1000).contains(&w.solver_iterations) {
        return bad("world.solver_iterations", "must be in 1..=1000");
    }
    if (0..3).any(|k| w.bounds.0[k] >= w.bounds.1[k]) {
        return bad("world.bounds", "each minimum must be below its maximum");
    }
    if !w.length_unit.is_none_or(|u| u > 0.0) {
        return bad("world.length_unit", "must be > 0 (length units per metre)");
    }
    if !(w.max_speed > 0.0) {
        return bad("world.max_speed", "must be > 0");
    }
    if !(0.0..=1.0).contains(&w.warmstart) {
        return bad("world.warmstart", "must be in [0, 1]");
    }
    if w.gravity.iter().any(|g| g.abs() > 1e7) {
        return bad(
            "world.gravity",
            "each component must be at most 1e7 in size",
        );
    }
    let c = &s.camera;
    if !(c.fov_y_deg >= 1.0 && c.fov_y_deg <= 170.0) {
        return bad("camera.fov_y_deg", "must be in [1, 170] degrees");
    }
    let view = crate::geom::sub(c.target, c.eye);
    if crate::geom::norm(view) < 1e-9 {
        return bad("camera", "eye and target must differ");
    }
    if crate::geom::norm(crate::geom::cross(
        crate::geom::unit(view),
        crate::geom::unit(c.up),
    )) < 1e-6
    {
        return bad(
            "camera.up",
            "must not be parallel to the view direction (or zero)",
        );
    }
    let f = &s.frames;
    if !(f.fps > 0.0 && f.fps <= 1000.0) {
        return bad("frames.fps", "must be in (0, 1000]");
    }
    if !(16..=8192).contains(&f.size.0) || !(16..=8192).contains(&f.size.1) {
        return bad("frames.size", "sides must be 16..=8192 pixels");
    }
    let m = &s.motion;
    for (name, v) in [
        ("speed", m.speed),
        ("slow_speed", m.slow_speed),
        ("turn_speed_deg", m.turn_speed_deg),
        ("max_accel", m.max_accel),
    ] {
        if !(v > 0.0) {
            return bad(&format!("motion.{name}"), "must be > 0");
        }
    }
    for (name, v) in [
        ("clearance", m.clearance),
        ("close_time", m.close_time),
        ("squeeze", m.squeeze),
        ("settle", m.settle),
        ("release_gap", m.release_gap),
    ] {
        if !(v >= 0.0) {
            return bad(&format!("motion.{name}"), "must be ≥ 0");
        }
    }
    if let Some(g) = &m.grip {
        if !(g.safety > 0.0 && g.safety.is_finite()) {
            return bad("motion.grip.safety", "must be finite and > 0");
        }
        if !(g.stiffness > 0.0 && g.stiffness.is_finite()) {
            return bad("motion.grip.stiffness", "must be finite and > 0");
        }
    }
    if let Some(h) = &s.hand {
        if !(h.friction >= 0.0) {
            return bad("hand.friction", "must be ≥ 0");
        }
        if let Err(e) = h.actuators.check() {
            return Err(e.under("hand.actuators").in_file(file));
        }
    }
    Ok(())
}

/// Validates a parsed scene and expands its generators into bodies.
fn expand(file: &str, s: TaskScene) -> Result<(TaskScene, Vec<BodySpec>), LoadError> {
    let file = file.to_string();
    if let Some(place) = crate::finite::first_non_finite(&s) {
        return Err(err(&file, &place, "value is not finite (NaN or infinite)"));
    }
    check_ranges(&file, &s)?;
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
    if bodies.len() > MAX_BODIES {
        return Err(err(
            &file,
            "bodies",
            format!("{} bodies is too many (at most {MAX_BODIES})", bodies.len()),
        ));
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
