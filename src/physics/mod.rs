//! Rigid-body simulation with rapier (f64, sharing parry with the CCD code):
//! static and dynamic bodies built from the same shape descriptions as hand
//! files ([`crate::model::shape::Shape`]), stepping, and watchdogs (NaN, a
//! body leaving the world bounds, runaway speeds stop the run with an error
//! naming the body and the time). Units: the scene's (≈ cm, g = 981 by
//! default, as measured in `shared/guide/dependency-facts.md`).
//!
//! Not here yet (see README "Status"): the kinematically driven hand, grip
//! readout, task actions.

use crate::collision::pose_of;
use crate::model::kinematics::Mat4;
use crate::model::shape::Shape;
use rapier3d_f64::prelude::*;

/// How a body moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BodyKind {
    /// Never moves.
    Static,
    /// Moved by the solver.
    Dynamic,
}

/// World settings (defaults from the measured facts: 120 Hz, 4 solver
/// iterations, contact recycling off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldSettings {
    /// Gravity (length units / s²).
    pub gravity: [f64; 3],
    /// Time step, seconds.
    pub dt: f64,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// World bounds `(min, max)`: a body outside stops the run.
    pub bounds: ([f64; 3], [f64; 3]),
    /// Speed above which a body is "exploding" (length units / s).
    pub max_speed: f64,
}

/// A simulation failure.
#[derive(Debug, thiserror::Error)]
#[error("t = {time:.4} s: body {body:?}: {what}")]
pub struct Watchdog {
    /// Simulated time.
    pub time: f64,
    /// Body name.
    pub body: String,
    /// What happened.
    pub what: String,
}

/// A rapier world with named bodies.
pub struct World {
    world: PhysicsWorld,
    settings: WorldSettings,
    /// Body names, handles and kinds, in insertion order.
    pub bodies: Vec<(String, RigidBodyHandle, BodyKind)>,
    /// Simulated time, seconds.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
}

fn collider_for(shape: &Shape, dir: &std::path::Path) -> Result<(ColliderBuilder, Pose), String> {
    use crate::model::shape::ConvexShape;
    let (c, _, _) = shape.compile(dir).map_err(|e| e.to_string())?;
    let v = |p: [f64; 3]| Vector::new(p[0], p[1], p[2]);
    Ok(match c {
        ConvexShape::Cuboid { half } => (
            ColliderBuilder::cuboid(half[0], half[1], half[2]),
            Pose::IDENTITY,
        ),
        ConvexShape::RoundCuboid { half, radius } => (
            ColliderBuilder::round_cuboid(half[0], half[1], half[2], radius),
            Pose::IDENTITY,
        ),
        ConvexShape::Ball { radius } => (ColliderBuilder::ball(radius), Pose::IDENTITY),
        ConvexShape::Capsule {
            half_length,
            radius,
        } => (
            ColliderBuilder::capsule_z(half_length, radius),
            Pose::IDENTITY,
        ),
        ConvexShape::Cylinder {
            half_length,
            radius,
        } => (
            ColliderBuilder::cylinder(half_length, radius),
            Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2)),
        ),
        ConvexShape::Hull { points } => {
            let pts: Vec<Vector> = points.iter().map(|p| v(*p)).collect();
            (
                ColliderBuilder::convex_hull(&pts).ok_or("degenerate convex hull")?,
                Pose::IDENTITY,
            )
        }
    })
}

impl World {
    /// An empty world.
    pub fn new(settings: WorldSettings) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(
            settings.gravity[0],
            settings.gravity[1],
            settings.gravity[2],
        );
        world.integration_parameters.dt = settings.dt;
        world.integration_parameters.num_solver_iterations = settings.solver_iterations.max(1);
        world.integration_parameters.contact_recycling = false;
        World {
            world,
            settings,
            bodies: Vec::new(),
            time: 0.0,
            steps: 0,
        }
    }

    /// Adds a body of `shape` at `pose` (world); `dir` resolves mesh files.
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        name: &str,
        shape: &Shape,
        dir: &std::path::Path,
        pose: &Mat4,
        kind: BodyKind,
        density: f64,
        friction: f64,
        restitution: f64,
    ) -> Result<RigidBodyHandle, String> {
        let rb = match kind {
            BodyKind::Static => RigidBodyBuilder::fixed(),
            BodyKind::Dynamic => RigidBodyBuilder::dynamic(),
        }
        .pose(pose_of(pose))
        .can_sleep(false)
        .build();
        let h = self.world.bodies.insert(rb);
        let (cb, local) = collider_for(shape, dir)?;
        let col = cb
            .position(local)
            .density(density)
            .friction(friction)
            .restitution(restitution)
            .build();
        self.world
            .colliders
            .insert_with_parent(col, h, &mut self.world.bodies);
        self.bodies.push((name.to_string(), h, kind));
        Ok(h)
    }

    /// One step, then the watchdogs.
    pub fn step(&mut self) -> Result<(), Watchdog> {
        self.world.step();
        self.time += self.settings.dt;
        self.steps += 1;
        let (lo, hi) = self.settings.bounds;
        for (name, h, kind) in &self.bodies {
            if *kind != BodyKind::Dynamic {
                continue;
            }
            let b = &self.world.bodies[*h];
            let t = b.translation();
            let v = b.linvel();
            let bad = |what: String| Watchdog {
                time: self.time,
                body: name.clone(),
                what,
            };
            if !(t.x.is_finite()
                && t.y.is_finite()
                && t.z.is_finite()
                && v.x.is_finite()
                && v.y.is_finite()
                && v.z.is_finite())
            {
                return Err(bad("position or velocity is NaN".into()));
            }
            let p = [t.x, t.y, t.z];
            if (0..3).any(|k| p[k] < lo[k] || p[k] > hi[k]) {
                return Err(bad(format!(
                    "left the world bounds at ({:.3}, {:.3}, {:.3})",
                    p[0], p[1], p[2]
                )));
            }
            if v.length() > self.settings.max_speed {
                return Err(bad(format!(
                    "speed {:.1} exceeds {:.1}",
                    v.length(),
                    self.settings.max_speed
                )));
            }
        }
        Ok(())
    }

    /// The world pose of a body.
    pub fn pose(&self, h: RigidBodyHandle) -> Mat4 {
        crate::collision::mat_of(self.world.bodies[h].position())
    }

    /// The linear speed of a body.
    pub fn speed(&self, h: RigidBodyHandle) -> f64 {
        self.world.bodies[h].linvel().length()
    }
}
