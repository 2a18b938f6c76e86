//! Rigid-body simulation with rapier (f64, sharing parry with the CCD code):
//! static and dynamic bodies built from the same shape descriptions as hand
//! files ([`crate::model::shape::Shape`]), stepping, and watchdogs (NaN, a
//! body leaving the world bounds, runaway speeds stop the run with an error
//! naming the body and the time). Units: the scene's (≈ cm, g = 981 by
//! default, as measured in `shared/guide/dependency-facts.md`).
//!
//! The hand is [`hand::SimHand`]: one kinematic position-based body per link,
//! placed by forward kinematics every step; objects are held by friction only.

use crate::geom::pose_of;
use crate::model::kinematics::Mat4;
use crate::model::shape::{ConvexPiece, ConvexShape};
use rapier3d_f64::prelude::*;

mod articulation;
pub mod hand;
pub mod known;
pub mod proxy;
mod queries;
pub mod states;

pub use articulation::ArticulationJoint;

/// How a body moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BodyKind {
    /// Never moves.
    Static,
    /// Moved by the solver.
    Dynamic,
    /// Moved by the program (position-based: [`World::set_kinematic`]); pushes
    /// dynamic bodies, ignores static and kinematic ones.
    Kinematic,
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
    /// rapier's contact recycling (keep a pair's contact frame while the two
    /// bodies do not move relative to each other). Off by default: a held
    /// object never moves relative to the fingers, so its contact normals
    /// would go stale while the hand turns (measured: twice the slip).
    pub contact_recycling: bool,
    /// Warm-start coefficient (default 1; 0 drops held objects: the grip is
    /// built up by warm-started impulses).
    pub warmstart: f64,
    /// Length units per metre (100: centimetres; 1: metres). rapier's
    /// tolerances are set to the same physical values in any unit — the
    /// values its defaults give a centimetre world, where every measured
    /// result of this project was made: speculative-contact margin 0.2 mm,
    /// geometric slop 0.05 mm, penetration recovery at most 3 cm/s, speed
    /// cap 4 m/s. (rapier's own metre defaults are 100× looser; a 2 cm
    /// contact margin on a hand-sized object made metre-unit grasps slower
    /// and less stable: BENCHMARKS.md, 2026-12-18 session 11.)
    pub length_unit: f64,
}

impl WorldSettings {
    /// The measured defaults: g = (0, 0, −981) (cm), 120 Hz, 4 solver
    /// iterations, bounds ±1000, speed limit 5000, contact recycling off,
    /// warm start 1.
    pub fn cm() -> Self {
        WorldSettings {
            gravity: [0.0, 0.0, -981.0],
            dt: 1.0 / 120.0,
            solver_iterations: 4,
            bounds: ([-1000.0; 3], [1000.0; 3]),
            max_speed: 5000.0,
            contact_recycling: false,
            warmstart: 1.0,
            length_unit: 100.0,
        }
    }
}

/// A body that cannot be added to the world.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PhysicsError {
    /// A convex hull piece whose points span no volume.
    #[error("degenerate convex hull")]
    DegenerateHull,
    /// A given mass that is not finite and positive, or a shape without volume.
    #[error("mass {0} must be finite and > 0 (and the shape have a volume)")]
    Mass(f64),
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

/// One body of a [`World`].
#[derive(Debug, Clone)]
pub struct Body {
    /// Unique name.
    pub name: String,
    /// rapier handle.
    pub handle: RigidBodyHandle,
    /// How it moves.
    pub kind: BodyKind,
    /// Its colliders (one per convex piece).
    pub colliders: Vec<ColliderHandle>,
    /// Set when the body was removed: its last world pose (ids stay stable).
    pub removed: Option<Mat4>,
}

/// Material of a body's colliders.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Density (mass per cubic length unit).
    pub density: f64,
    /// Friction coefficient (rapier combines pairs by their average).
    pub friction: f64,
    /// Restitution.
    pub restitution: f64,
    /// Angular velocity damping, 1/s (0: none; rapier has no rolling
    /// friction, so a ball released on a flat top rolls on without it).
    pub angular_damping: f64,
    /// Total mass of the body (overrides `density`, split over its pieces by volume).
    pub mass: Option<f64>,
}

/// A rapier world with named bodies.
pub struct World {
    world: PhysicsWorld,
    settings: WorldSettings,
    /// Bodies in insertion order (index = body id).
    pub bodies: Vec<Body>,
    /// Simulated time, seconds.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Whether bodies added from now on may sleep (rapier's islands: bodies
    /// at rest stop being simulated until touched).
    pub sleep: bool,
    /// While set, [`World::step`] does nothing (time stands still).
    pub paused: bool,
}

/// A body's colliders and mass properties built once, added to many worlds
/// with [`World::add_shapes`] (rapier shares the shapes: cloning is cheap).
#[derive(Clone)]
pub struct BodyShapes {
    colliders: Vec<Collider>,
    /// Mass properties given to the body (body frame) rather than the colliders.
    mass: Option<MassProperties>,
}

impl std::fmt::Debug for BodyShapes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "BodyShapes({} colliders)", self.colliders.len())
    }
}

impl BodyShapes {
    /// The colliders of an object `mesh` simulated as `proxy` (the mesh
    /// itself when exact), with the mass properties of the mesh's convex hull
    /// at `material.density`.
    pub fn of_mesh(
        mesh: &crate::model::TriMesh,
        proxy: &proxy::Proxy,
        material: Material,
    ) -> Result<BodyShapes, PhysicsError> {
        let to_v = |m: &crate::model::TriMesh| -> Vec<Vector> {
            m.vertices
                .iter()
                .map(|p| Vector::new(p[0], p[1], p[2]))
                .collect()
        };
        let mp = ColliderBuilder::convex_hull(&to_v(mesh))
            .ok_or(PhysicsError::DegenerateHull)?
            .density(material.density)
            .build()
            .mass_properties();
        // parry's internal-edge correction bends a contact's normal at a
        // mesh edge into the normal cone its two faces span, against the
        // bumps an object sliding over a flat, finely triangulated surface
        // would otherwise feel at edges inside it. An open mesh's hole border
        // has one face: its pseudo-normal is that face's normal, so a
        // fingertip pressing on the rim of a scan's open base could push
        // only along the wall, never up against the rim (measured: 28 grasps
        // the Three Finger hand plans on the thesis rook with its base cut
        // away — 23 of them hook a fingertip under the rim — held 1 of 28
        // with the correction, 15 of 28 without it, 14 of 28 on the closed
        // rook; a cup without its bottom face, set down on its rim, fell
        // through the floor: `tests/physics.rs`). An open mesh is simulated
        // without it; a closed one with it, as before.
        let flags = if mesh.is_closed() {
            TriMeshFlags::FIX_INTERNAL_EDGES
        } else {
            TriMeshFlags::empty()
        };
        let trimesh = |m: &crate::model::TriMesh| -> Result<Collider, PhysicsError> {
            Ok(
                ColliderBuilder::trimesh_with_flags(to_v(m), m.triangles.clone(), flags)
                    .map_err(|_| PhysicsError::DegenerateHull)?
                    .mass_properties(mp)
                    .friction(material.friction)
                    .restitution(material.restitution)
                    .build(),
            )
        };
        match (&proxy.kind, &proxy.mesh) {
            (proxy::ProxyKind::Exact, _) => Ok(BodyShapes {
                colliders: vec![trimesh(mesh)?],
                mass: None,
            }),
            (proxy::ProxyKind::Mesh, Some(simple)) => Ok(BodyShapes {
                colliders: vec![trimesh(simple)?],
                mass: None,
            }),
            _ => {
                // The body carries the mass properties; the pieces add none.
                let mut colliders = Vec::new();
                for p in &proxy.pieces {
                    let (cb, local) = collider_of(&p.shape)?;
                    colliders.push(
                        cb.position(pose_of(&p.pose) * local)
                            .friction(material.friction)
                            .restitution(material.restitution)
                            .density(0.0)
                            .build(),
                    );
                }
                Ok(BodyShapes {
                    colliders,
                    mass: Some(mp),
                })
            }
        }
    }
}

/// The rapier collider of one convex piece (cylinders turned from rapier's y
/// axis to our z axis).
fn collider_of(c: &ConvexShape) -> Result<(ColliderBuilder, Pose), PhysicsError> {
    let v = |p: [f64; 3]| Vector::new(p[0], p[1], p[2]);
    Ok(match c {
        ConvexShape::Cuboid { half } => (
            ColliderBuilder::cuboid(half[0], half[1], half[2]),
            Pose::IDENTITY,
        ),
        ConvexShape::RoundCuboid { half, radius } => (
            ColliderBuilder::round_cuboid(half[0], half[1], half[2], *radius),
            Pose::IDENTITY,
        ),
        ConvexShape::Ball { radius } => (ColliderBuilder::ball(*radius), Pose::IDENTITY),
        ConvexShape::Capsule {
            half_length,
            radius,
        } => (
            ColliderBuilder::capsule_z(*half_length, *radius),
            Pose::IDENTITY,
        ),
        ConvexShape::Cylinder {
            half_length,
            radius,
        } => (
            ColliderBuilder::cylinder(*half_length, *radius),
            Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2)),
        ),
        ConvexShape::Hull { points } => {
            let pts: Vec<Vector> = points.iter().map(|p| v(*p)).collect();
            (
                ColliderBuilder::convex_hull(&pts).ok_or(PhysicsError::DegenerateHull)?,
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
        world.integration_parameters.contact_recycling = settings.contact_recycling;
        world.integration_parameters.warmstart_coefficient = settings.warmstart;
        // rapier's tolerances scale with its `length_unit` (1 = metres); a
        // centimetre world's defaults are the physical values kept in any unit.
        world.integration_parameters.length_unit = settings.length_unit / 100.0;
        World {
            world,
            settings,
            bodies: Vec::new(),
            time: 0.0,
            steps: 0,
            sleep: false,
            paused: false,
        }
    }

    /// An independent copy of the world as it is now — bodies, colliders,
    /// joints, contacts with their warm-start impulses, islands — to run on
    /// from here (the validation closes the hand once and pushes each
    /// direction from a fork). rapier's pipelines hold only workspace and
    /// start fresh; a fork steps bit-identically to the original (tested).
    pub fn fork(&self) -> World {
        let w = &self.world;
        World {
            world: PhysicsWorld {
                gravity: w.gravity,
                integration_parameters: w.integration_parameters,
                physics_pipeline: PhysicsPipeline::new(),
                collision_pipeline: CollisionPipeline::new(),
                islands: w.islands.clone(),
                broad_phase: w.broad_phase.clone(),
                narrow_phase: w.narrow_phase.clone(),
                bodies: w.bodies.clone(),
                colliders: w.colliders.clone(),
                impulse_joints: w.impulse_joints.clone(),
                multibody_joints: w.multibody_joints.clone(),
                soft_bodies: w.soft_bodies.clone(),
                ccd_solver: w.ccd_solver.clone(),
            },
            settings: self.settings,
            bodies: self.bodies.clone(),
            time: self.time,
            steps: self.steps,
            sleep: self.sleep,
            paused: self.paused,
        }
    }

    /// Adds a body made of convex pieces (poses in the body frame) at `pose`
    /// (world), e.g. a hand link's collision view. Returns the body id.
    pub fn add_pieces(
        &mut self,
        name: &str,
        pieces: &[ConvexPiece],
        pose: &Mat4,
        kind: BodyKind,
        material: Material,
    ) -> Result<usize, PhysicsError> {
        let rb = self.rigid_body(pose, kind, material);
        let mut cols = Vec::new();
        let mut built = Vec::new();
        for p in pieces {
            let (cb, local) = collider_of(&p.shape)?;
            built.push(
                cb.position(pose_of(&p.pose) * local)
                    .density(material.density)
                    .friction(material.friction)
                    .restitution(material.restitution)
                    .build(),
            );
        }
        if let Some(m) = material.mass {
            let total: f64 = built.iter().map(|c| c.mass()).sum();
            if !(m > 0.0 && m.is_finite() && total > 0.0) {
                return Err(PhysicsError::Mass(m));
            }
            for c in &mut built {
                let share = c.mass() / total;
                c.set_mass(m * share);
            }
        }
        let h = self.world.bodies.insert(rb);
        for col in built {
            cols.push(
                self.world
                    .colliders
                    .insert_with_parent(col, h, &mut self.world.bodies),
            );
        }
        self.bodies.push(Body {
            name: name.to_string(),
            handle: h,
            kind,
            colliders: cols,
            removed: None,
        });
        Ok(self.bodies.len() - 1)
    }

    fn rigid_body(&self, pose: &Mat4, kind: BodyKind, material: Material) -> RigidBody {
        match kind {
            BodyKind::Static => RigidBodyBuilder::fixed(),
            BodyKind::Dynamic => RigidBodyBuilder::dynamic(),
            BodyKind::Kinematic => RigidBodyBuilder::kinematic_position_based(),
        }
        .pose(pose_of(pose))
        .angular_damping(material.angular_damping)
        .can_sleep(self.sleep)
        .build()
    }

    /// Adds a body whose collider is the triangle mesh itself (concave objects
    /// held in their hollows: a dynamic object in the validation test). Its
    /// mass properties are its convex hull's at `material.density` (rapier
    /// takes none from an open surface). Returns the body id.
    pub fn add_trimesh(
        &mut self,
        name: &str,
        mesh: &crate::model::TriMesh,
        pose: &Mat4,
        kind: BodyKind,
        material: Material,
    ) -> Result<usize, PhysicsError> {
        let s = BodyShapes::of_mesh(mesh, &proxy::Proxy::exact(mesh, 0.0, ""), material)?;
        Ok(self.add_shapes(name, &s, pose, kind, material))
    }

    /// Adds a body whose colliders are `proxy`'s convex pieces or simplified
    /// mesh standing in for `mesh` (see [`proxy`]), or the mesh itself when
    /// the proxy is [`proxy::ProxyKind::Exact`]. Its mass properties are the
    /// mesh's convex hull's at `material.density` either way. Returns the
    /// body id.
    pub fn add_proxy(
        &mut self,
        name: &str,
        mesh: &crate::model::TriMesh,
        proxy: &proxy::Proxy,
        pose: &Mat4,
        kind: BodyKind,
        material: Material,
    ) -> Result<usize, PhysicsError> {
        let s = BodyShapes::of_mesh(mesh, proxy, material)?;
        Ok(self.add_shapes(name, &s, pose, kind, material))
    }

    /// Adds a body with prebuilt colliders (shared shapes: the same object in
    /// many worlds builds its BVH and hull once). Returns the body id.
    pub fn add_shapes(
        &mut self,
        name: &str,
        shapes: &BodyShapes,
        pose: &Mat4,
        kind: BodyKind,
        material: Material,
    ) -> usize {
        let mut rb = self.rigid_body(pose, kind, material);
        if let Some(mp) = shapes.mass {
            rb.set_additional_mass_properties(mp, false);
        }
        let h = self.world.bodies.insert(rb);
        let cols = shapes
            .colliders
            .iter()
            .map(|c| {
                self.world
                    .colliders
                    .insert_with_parent(c.clone(), h, &mut self.world.bodies)
            })
            .collect();
        self.bodies.push(Body {
            name: name.to_string(),
            handle: h,
            kind,
            colliders: cols,
            removed: None,
        });
        self.bodies.len() - 1
    }

    /// Sets where kinematic body `id` is at the end of the next step (world pose).
    pub fn set_kinematic(&mut self, id: usize, pose: &Mat4) {
        if self.bodies[id].removed.is_some() {
            return;
        }
        let h = self.bodies[id].handle;
        let mut next = pose_of(pose);
        // q and −q are the same rotation, but rapier derives the kinematic
        // angular velocity from the quaternion difference: keep the sign
        // continuous or a flip reads as a full turn in one step.
        if next.rotation.dot(self.world.bodies[h].position().rotation) < 0.0 {
            next.rotation = -next.rotation;
        }
        self.world.bodies[h].set_next_kinematic_position(next);
    }

    /// Moves the non-dynamic (fixed or kinematic) root of an articulation
    /// (see [`World::articulate`]; the actuated hand's uncarried roots are
    /// fixed bodies) to `pose` now, so its links follow from this step on. rapier writes a multibody's link poses, its root's included,
    /// at the start of each step from the root's current pose, which
    /// overwrites a next kinematic pose (measured: a root given only
    /// [`World::set_kinematic`] never moved its fingers).
    pub fn move_root(&mut self, id: usize, pose: &Mat4) {
        if self.bodies[id].removed.is_some() {
            return;
        }
        let h = self.bodies[id].handle;
        let mut p = pose_of(pose);
        if p.rotation.dot(self.world.bodies[h].position().rotation) < 0.0 {
            p.rotation = -p.rotation;
        }
        self.world.bodies[h].set_position(p, true);
    }

    /// Mass of a body.
    pub fn mass(&self, id: usize) -> f64 {
        match self.bodies[id].removed {
            Some(_) => 0.0,
            None => self.world.bodies[self.bodies[id].handle].mass(),
        }
    }

    /// Sets the gravity (length units / s²) from the next step on — the
    /// validation's disturbance acceleration on a free object.
    pub fn set_gravity(&mut self, g: [f64; 3]) {
        self.world.gravity = Vector::new(g[0], g[1], g[2]);
        self.settings.gravity = g;
        for (_, b) in self.world.bodies.iter_mut() {
            b.wake_up(true);
        }
    }

    /// Removes body `id` and its colliders while running (its id stays
    /// reserved; [`World::pose`] keeps answering its last pose).
    pub fn remove(&mut self, id: usize) {
        if self.bodies[id].removed.is_some() {
            return;
        }
        let last = self.pose(id);
        self.world.remove_body(self.bodies[id].handle);
        self.bodies[id].removed = Some(last);
        self.bodies[id].colliders.clear();
    }

    /// Wakes, before a step, every sleeping dynamic body that a moving body
    /// can reach during it. rapier (0.36) skips a contact pair whose bodies
    /// are both asleep or fixed and wakes a sleeping body only after that
    /// step's pair updates, so in the step a fast body first hits a sleeping
    /// one, the sleeping body's own supports are left out of the solve and
    /// the impact drives it into them (measured on scenes/falling_boxes.ron
    /// with sleeping: a box falling at 284 cm/s onto a sleeping one pushed it
    /// 1.1 cm into the floor in one step). Woken here, the sleeping body's
    /// pairs are updated and solved in the step of the impact. A body's reach
    /// is its speed × dt plus its angular speed × dt × its colliders' extent
    /// from its centre of mass; a body that moves less than rapier's
    /// speculative-contact margin in a step wakes nothing (rapier's own wake-up
    /// covers it: such a touch can push a sleeping body at most half that far
    /// unsupported), which also keeps one woken island from waking the next.
    /// Handles are woken in index order (deterministic).
    fn wake_before_impact(&mut self) {
        let w = &self.world;
        // Sleeping bodies with the union of their colliders' AABBs.
        let mut sleeping: Vec<(RigidBodyHandle, Aabb)> = Vec::new();
        for b in &self.bodies {
            if b.kind != BodyKind::Dynamic || b.removed.is_some() {
                continue;
            }
            let rb = &w.bodies[b.handle];
            if !rb.is_sleeping() {
                continue;
            }
            let mut cs = rb
                .colliders()
                .iter()
                .map(|c| w.colliders[*c].compute_aabb());
            if let Some(first) = cs.next() {
                sleeping.push((b.handle, cs.fold(first, |a, c| a.merged(&c))));
            }
        }
        if sleeping.is_empty() {
            return;
        }
        let params = &w.integration_parameters;
        let dt = params.dt;
        let margin = params.prediction_distance();
        // Few sleeping bodies: their AABBs tested directly; many: the broad
        // phase's BVH. Either way a candidate is woken only when one of its
        // colliders is within reach (parry distance), not for an AABB
        // overlap (measured on the tower: AABB overlaps alone woke blocks the
        // hand passed near and cost rapier 10 % more work).
        let use_bvh = sleeping.len() > 32;
        let mut wake = Vec::new();
        for (h, rb) in w.active_bodies() {
            if !rb.is_dynamic_or_kinematic() {
                continue;
            }
            let (v, om) = (rb.linvel().length(), rb.angvel().length());
            if (v + om) * dt == 0.0 {
                continue;
            }
            let com = rb.center_of_mass();
            for ch in rb.colliders() {
                let co = &w.colliders[*ch];
                let aabb = co.compute_aabb();
                let extent = (aabb.center() - com).length() + aabb.half_extents().length();
                let reach = (v + om * extent) * dt;
                if reach <= margin {
                    continue;
                }
                let swept = aabb.loosened(reach + margin);
                let near = |other: &Collider| {
                    parry3d_f64::query::distance(
                        co.position(),
                        co.shape(),
                        other.position(),
                        other.shape(),
                    )
                    .is_ok_and(|d| d.distance <= reach + margin)
                };
                if use_bvh {
                    for (_, other) in w.intersect_aabb_conservative(swept, QueryFilter::default()) {
                        if let Some(p) = other.parent() {
                            let ob = &w.bodies[p];
                            if p != h && ob.is_dynamic() && ob.is_sleeping() && near(other) {
                                wake.push(p);
                            }
                        }
                    }
                } else {
                    for (p, sa) in &sleeping {
                        if *p != h
                            && swept.intersects(sa)
                            && w.bodies[*p]
                                .colliders()
                                .iter()
                                .any(|c| near(&w.colliders[*c]))
                        {
                            wake.push(*p);
                        }
                    }
                }
            }
        }
        wake.sort_by_key(|h| h.into_raw_parts());
        wake.dedup();
        for h in wake {
            self.world.wake_up(h, true);
        }
    }

    /// One step, then the watchdogs (nothing while [`World::paused`]).
    pub fn step(&mut self) -> Result<(), Watchdog> {
        if self.paused {
            return Ok(());
        }
        if self.sleep {
            self.wake_before_impact();
        }
        self.world.step();
        self.time += self.settings.dt;
        self.steps += 1;
        let (lo, hi) = self.settings.bounds;
        for body in &self.bodies {
            if body.kind != BodyKind::Dynamic || body.removed.is_some() {
                continue;
            }
            let name = &body.name;
            let b = &self.world.bodies[body.handle];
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

    /// The world pose of body `id`.
    pub fn pose(&self, id: usize) -> Mat4 {
        match self.bodies[id].removed {
            Some(p) => p,
            None => crate::geom::mat_of(self.world.bodies[self.bodies[id].handle].position()),
        }
    }

    /// Whether body `id` is asleep (rapier's islands; only with [`World::sleep`]).
    pub fn is_sleeping(&self, id: usize) -> bool {
        self.bodies[id].removed.is_none() && self.world.bodies[self.bodies[id].handle].is_sleeping()
    }

    /// The linear speed of body `id`.
    pub fn speed(&self, id: usize) -> f64 {
        match self.bodies[id].removed {
            Some(_) => 0.0,
            None => self.world.bodies[self.bodies[id].handle].linvel().length(),
        }
    }

    /// The linear velocity (length/s, world) and angular velocity (rad/s,
    /// world) of body `id` (zero once removed).
    pub fn velocity(&self, id: usize) -> ([f64; 3], [f64; 3]) {
        match self.bodies[id].removed {
            Some(_) => ([0.0; 3], [0.0; 3]),
            None => {
                let b = &self.world.bodies[self.bodies[id].handle];
                let (v, w) = (b.linvel(), b.angvel());
                ([v.x, v.y, v.z], [w.x, w.y, w.z])
            }
        }
    }

    /// Body id by name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The settings.
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// Contact recycling from the next step on: a contact pair whose two
    /// bodies moved less than `distance` (length units; translation plus
    /// rotation arc) relative to each other since its last full update keeps
    /// its points (their depths follow the motion) instead of running the
    /// narrow phase again. 0 turns it off (every pair every step).
    pub fn set_contact_recycling(&mut self, distance: f64) {
        let ip = &mut self.world.integration_parameters;
        ip.contact_recycling = distance > 0.0;
        if distance > 0.0 {
            ip.normalized_contact_recycle_distance = distance / ip.length_unit;
        }
    }

    /// Sets rapier's contact softness (natural frequency, Hz; damping ratio)
    /// from the next step on; rapier's default is (30, 5).
    pub fn set_contact_softness(&mut self, frequency: f64, damping_ratio: f64) {
        self.world.integration_parameters.contact_softness =
            SpringCoefficients::new(frequency, damping_ratio);
    }

    /// Puts the colliders of `ids` in one group that does not collide with
    /// itself (an actuated hand's palm and links; everything else still
    /// collides with them).
    pub fn exclude_mutual_contacts(&mut self, ids: &[usize]) {
        let g = InteractionGroups::new(
            Group::GROUP_32,
            Group::ALL.difference(Group::GROUP_32),
            InteractionTestMode::And,
        );
        for &id in ids {
            for &c in &self.bodies[id].colliders {
                self.world.colliders[c].set_collision_groups(g);
            }
        }
    }

    /// Scales the gravity (the validation's disturbance) acting on body `id`
    /// (0: none — an actuated hand's links feel only their motors and contacts).
    pub fn set_gravity_scale(&mut self, id: usize, scale: f64) {
        let h = self.bodies[id].handle;
        self.world.bodies[h].set_gravity_scale(scale, false);
    }

    /// Sets a constant force (mass·length/s², world frame, through the
    /// centre of mass) on body `id` from the next step on, replacing any
    /// earlier one.
    pub fn set_force(&mut self, id: usize, f: [f64; 3]) {
        let h = self.bodies[id].handle;
        let b = &mut self.world.bodies[h];
        b.reset_forces(true);
        b.add_force(Vector::new(f[0], f[1], f[2]), true);
    }

    /// Restricts body `id` to translate only along the axes marked `true`
    /// (world axes) and, with `rotations` false, not to turn.
    pub fn restrict(&mut self, id: usize, translations: [bool; 3], rotations: bool) {
        let h = self.bodies[id].handle;
        let b = &mut self.world.bodies[h];
        b.set_enabled_translations(translations[0], translations[1], translations[2], true);
        b.lock_rotations(!rotations, true);
    }

    /// Gives body `id` extra mass `mass` as a solid ball of radius `radius`
    /// about its origin (links without collision pieces in an articulation,
    /// whose reduced-coordinate mass matrix must stay invertible).
    pub fn add_mass(&mut self, id: usize, mass: f64, radius: f64) {
        let h = self.bodies[id].handle;
        let i = 0.4 * mass * radius * radius;
        let mp = MassProperties::new(Vector::ZERO, mass, Vector::new(i, i, i));
        self.world.bodies[h].set_additional_mass_properties(mp, false);
    }
}
