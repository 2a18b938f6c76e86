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

pub mod hand;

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
        let pts: Vec<Vector> = mesh
            .vertices
            .iter()
            .map(|p| Vector::new(p[0], p[1], p[2]))
            .collect();
        let hull = ColliderBuilder::convex_hull(&pts)
            .ok_or(PhysicsError::DegenerateHull)?
            .density(material.density)
            .build();
        let mp = hull.mass_properties();
        let col = ColliderBuilder::trimesh_with_flags(
            pts,
            mesh.triangles.clone(),
            TriMeshFlags::FIX_INTERNAL_EDGES,
        )
        .map_err(|_| PhysicsError::DegenerateHull)?
        .mass_properties(mp)
        .friction(material.friction)
        .restitution(material.restitution)
        .build();
        let rb = self.rigid_body(pose, kind, material);
        let h = self.world.bodies.insert(rb);
        let c = self
            .world
            .colliders
            .insert_with_parent(col, h, &mut self.world.bodies);
        self.bodies.push(Body {
            name: name.to_string(),
            handle: h,
            kind,
            colliders: vec![c],
            removed: None,
        });
        Ok(self.bodies.len() - 1)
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

    /// Moves the kinematic root of an articulation (see
    /// [`World::articulate`]) to `pose` now, so its links follow from this
    /// step on. rapier writes a multibody's link poses, its root's included,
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

    /// The normal contact force (length·mass/s² units) between bodies `a` and
    /// `b` in the last step: the solver's accumulated normal impulses of the
    /// step ÷ dt (checked against m·g for a resting box in the tests).
    pub fn contact_force(&self, a: usize, b: usize) -> f64 {
        let mut sum = 0.0;
        for &ca in &self.bodies[a].colliders {
            for &cb in &self.bodies[b].colliders {
                if let Some(p) = self.world.narrow_phase.contact_pair(ca, cb) {
                    sum += p.total_impulse_magnitude();
                }
            }
        }
        sum / self.settings.dt
    }

    /// Mass of a body.
    pub fn mass(&self, id: usize) -> f64 {
        match self.bodies[id].removed {
            Some(_) => 0.0,
            None => self.world.bodies[self.bodies[id].handle].mass(),
        }
    }

    /// Pairs of bodies whose colliders overlap deeper than `tol` now (static or
    /// kinematic pairs aside): `(a, b, depth)`. Run before simulating.
    pub fn overlaps(&self, tol: f64) -> Vec<(usize, usize, f64)> {
        let mut aabbs = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            for &c in &b.colliders {
                aabbs.push((i, c, self.world.colliders[c].compute_aabb()));
            }
        }
        let mut out: Vec<(usize, usize, f64)> = Vec::new();
        // Sweep and prune along x: only boxes whose x ranges overlap are compared.
        aabbs.sort_by(|a, b| a.2.mins.x.total_cmp(&b.2.mins.x));
        for x in 0..aabbs.len() {
            for y in x + 1..aabbs.len() {
                let (i, ci, ai) = &aabbs[x];
                let (j, cj, aj) = &aabbs[y];
                if aj.mins.x > ai.maxs.x {
                    break;
                }
                let (i, j, ci, cj) = if i < j {
                    (i, j, ci, cj)
                } else {
                    (j, i, cj, ci)
                };
                if i == j
                    || (self.bodies[*i].kind != BodyKind::Dynamic
                        && self.bodies[*j].kind != BodyKind::Dynamic)
                    || !ai.intersects(aj)
                {
                    continue;
                }
                let depth = self.pair_depth(*ci, *cj);
                if depth > tol && !out.iter().any(|o| o.0 == *i && o.1 == *j) {
                    out.push((*i, *j, depth));
                }
            }
        }
        // Report in body order, whatever the sweep order was.
        out.sort_by_key(|o| (o.0, o.1));
        out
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

    /// The deepest penetration (≥ 0) between any collider of body `a` and any
    /// of body `b` at their current poses (whatever their kinds).
    pub fn depth_between(&self, a: usize, b: usize) -> f64 {
        let mut d: f64 = 0.0;
        for &ca in &self.bodies[a].colliders {
            for &cb in &self.bodies[b].colliders {
                d = d.max(self.pair_depth(ca, cb));
            }
        }
        d
    }

    /// Penetration depth (≥ 0) of two colliders at their current poses; 0
    /// when apart or touching. Pairs without a contact query (e.g. round
    /// shapes) that intersect count as an overlap of unknown (infinite) depth.
    fn pair_depth(&self, ci: ColliderHandle, cj: ColliderHandle) -> f64 {
        let (c1, c2) = (&self.world.colliders[ci], &self.world.colliders[cj]);
        let (p1, p2) = (c1.position(), c2.position());
        match parry3d_f64::query::contact(p1, c1.shape(), p2, c2.shape(), 0.0) {
            Ok(Some(c)) => (-c.dist).max(0.0),
            Ok(None) => 0.0,
            Err(_) => match parry3d_f64::query::intersection_test(p1, c1.shape(), p2, c2.shape()) {
                Ok(r) if r.intersecting => f64::INFINITY,
                _ => 0.0,
            },
        }
    }

    /// The deepest penetration (≥ 0, length units) of any collider of the
    /// bodies `ids` into any static body, and that static body — rapier
    /// computes no contacts between kinematic and static bodies, so a
    /// kinematic hand passing through the floor would otherwise go unseen.
    pub fn static_penetration(&self, ids: &[usize]) -> (f64, Option<usize>) {
        let mut best = (0.0, None);
        let statics: Vec<(usize, ColliderHandle, _)> = self
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.kind == BodyKind::Static && b.removed.is_none())
            .flat_map(|(i, b)| b.colliders.iter().map(move |&c| (i, c)))
            .map(|(i, c)| (i, c, self.world.colliders[c].compute_aabb()))
            .collect();
        for &id in ids {
            if self.bodies[id].removed.is_some() {
                continue;
            }
            for &ch in &self.bodies[id].colliders {
                let a = self.world.colliders[ch].compute_aabb();
                for (si, sc, sa) in &statics {
                    let (si, sc) = (*si, *sc);
                    if !a.intersects(sa) {
                        continue;
                    }
                    let d = self.pair_depth(ch, sc);
                    if d > best.0 {
                        best = (d, Some(si));
                    }
                }
            }
        }
        best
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

    /// One step, then the watchdogs (nothing while [`World::paused`]).
    pub fn step(&mut self) -> Result<(), Watchdog> {
        if self.paused {
            return Ok(());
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

    /// The normal contact force (world, length·mass/s²) that the bodies
    /// `others` exerted on body `id` in the last step: each contact pair's
    /// normal impulses along its normal ÷ dt, signed so that it pushes `id`
    /// away from the others (a box resting on the floor feels +z·m·g).
    pub fn contact_force_on(&self, id: usize, others: &[usize]) -> [f64; 3] {
        let mut sum = [0.0; 3];
        for &ca in &self.bodies[id].colliders {
            for &o in others {
                if o == id {
                    continue;
                }
                for &cb in &self.bodies[o].colliders {
                    if let Some(p) = self.world.narrow_phase.contact_pair(ca, cb) {
                        // rapier's manifold normal points from collider1 to
                        // collider2; the impulse pushes collider2 along it.
                        let i = p.total_impulse();
                        let s = if p.collider1 == ca { -1.0 } else { 1.0 };
                        sum[0] += s * i.x;
                        sum[1] += s * i.y;
                        sum[2] += s * i.z;
                    }
                }
            }
        }
        sum.map(|v| v / self.settings.dt)
    }

    /// Body id by name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The settings.
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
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

    /// Gives body `id` extra mass `mass` as a solid ball of radius `radius`
    /// about its origin (links without collision pieces in an articulation,
    /// whose reduced-coordinate mass matrix must stay invertible).
    pub fn add_mass(&mut self, id: usize, mass: f64, radius: f64) {
        let h = self.bodies[id].handle;
        let i = 0.4 * mass * radius * radius;
        let mp = MassProperties::new(Vector::ZERO, mass, Vector::new(i, i, i));
        self.world.bodies[h].set_additional_mass_properties(mp, false);
    }

    /// Joins `child` to `parent` by a joint of a rapier multibody (reduced
    /// coordinates: the chain cannot come apart), with a position servo on
    /// its coordinate. The bodies' poses follow from the coordinates: call
    /// [`World::place_articulations`] once every joint is added.
    pub fn articulate(&mut self, parent: usize, child: usize, j: &ArticulationJoint) -> bool {
        let locked = match j.kind {
            crate::model::kinematics::JointKind::Revolute => JointAxesMask::LOCKED_REVOLUTE_AXES,
            crate::model::kinematics::JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
            crate::model::kinematics::JointKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
        };
        let mut b = GenericJointBuilder::new(locked)
            .local_frame1(pose_of(&j.frame1))
            .local_frame2(pose_of(&j.frame2))
            .contacts_enabled(false);
        if let Some(axis) = j.axis() {
            b = b
                .limits(axis, [j.limits.0, j.limits.1])
                .motor_model(axis, MotorModel::ForceBased)
                .motor_position(axis, j.start, j.stiffness, j.damping)
                .motor_max_force(axis, j.max_force);
        }
        let (hp, hc) = (self.bodies[parent].handle, self.bodies[child].handle);
        let Some(handle) = self.world.multibody_joints.insert(hp, hc, b.build(), true) else {
            return false;
        };
        if let Some((mb, link)) = self.world.multibody_joints.get_mut(handle) {
            mb.set_self_contacts_enabled(false);
            if j.axis().is_some() {
                if let Some(l) = mb.link_mut(link) {
                    l.joint.apply_displacement(&[j.start]);
                }
                // The new link's one degree of freedom is the last one.
                if let Some(a) = mb.armature_mut().as_mut_slice().last_mut() {
                    *a = j.armature;
                }
            }
        }
        true
    }

    /// Places every articulated body from its joint coordinates (after
    /// [`World::articulate`]).
    pub fn place_articulations(&mut self) {
        let w = &mut self.world;
        let roots: Vec<RigidBodyHandle> = w
            .multibody_joints
            .multibodies()
            .map(|m| m.root().rigid_body_handle())
            .collect();
        for r in roots {
            if let Some(link) = w.multibody_joints.rigid_body_link(r).copied() {
                if let Some(mb) = w.multibody_joints.get_multibody_mut(link.multibody) {
                    mb.forward_kinematics(&w.bodies, true);
                    mb.update_rigid_bodies(&mut w.bodies, true);
                }
            }
        }
    }

    /// Sets the servo target of the joint that attaches articulated body
    /// `child` to its parent (its coordinate: radians or length units).
    pub fn set_joint_target(&mut self, child: usize, target: f64, j: &ArticulationJoint) {
        let Some(axis) = j.axis() else { return };
        let h = MultibodyJointHandle(self.bodies[child].handle.0);
        if let Some((mb, link)) = self.world.multibody_joints.get_mut(h) {
            if let Some(l) = mb.link_mut(link) {
                l.joint
                    .data
                    .set_motor_position(axis, target, j.stiffness, j.damping);
            }
        }
    }

    /// The coordinate of the joint attaching articulated body `child`.
    pub fn joint_coordinate(&self, child: usize) -> f64 {
        let h = MultibodyJointHandle(self.bodies[child].handle.0);
        match self.world.multibody_joints.get(h) {
            Some((mb, link)) => {
                let j = &mb.link(link).expect("link of a joint").joint;
                let c = j.coords();
                if j.data.locked_axes.contains(JointAxesMask::LIN_X) {
                    c[3]
                } else {
                    c[0]
                }
            }
            None => 0.0,
        }
    }
}

/// A joint of an articulation (rapier multibody) with a position servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArticulationJoint {
    /// Revolute (about the frames' x axis), prismatic (along it) or fixed.
    pub kind: crate::model::kinematics::JointKind,
    /// The joint frame in the parent body's frame (x: the motion axis).
    pub frame1: Mat4,
    /// The joint frame in the child body's frame at coordinate 0.
    pub frame2: Mat4,
    /// Limits of the coordinate.
    pub limits: (f64, f64),
    /// Initial coordinate (and servo target).
    pub start: f64,
    /// Servo stiffness (force or torque per unit of coordinate error).
    pub stiffness: f64,
    /// Servo damping (force or torque per unit of coordinate rate).
    pub damping: f64,
    /// Largest servo force or torque (the actuator's effort limit).
    pub max_force: f64,
    /// Reflected rotor inertia added to the coordinate's mass (MuJoCo's
    /// `armature`): mass·length² (revolute) or mass (prismatic).
    pub armature: f64,
}

impl ArticulationJoint {
    fn axis(&self) -> Option<JointAxis> {
        match self.kind {
            crate::model::kinematics::JointKind::Revolute => Some(JointAxis::AngX),
            crate::model::kinematics::JointKind::Prismatic => Some(JointAxis::LinX),
            crate::model::kinematics::JointKind::Fixed => None,
        }
    }
}
