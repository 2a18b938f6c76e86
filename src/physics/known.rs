//! Cases whose answer is known, to tell which engine is nearer the truth
//! (BENCHMARKS.md): a ball pinched between two pads (sustained pushes on a
//! grasp), a box on an incline ([`Incline`]: static friction on a slope) and
//! a box resting on a sphere ([`BoxOnCap`]: what decides whether the falling
//! boxes stay on the sphere's cap).
//!
//! A ball (radius `r`, density ρ, mass `m`) floats between two flat pads
//! (boxes 2 m tall, free to slide along x only, not to turn), each pressed against it
//! with a constant force `N`; gravity off; friction μ. After `settle`, a
//! constant force `F` along +z acts on the ball's centre. Coulomb friction
//! with rigid bodies: the two contacts resist up to `2μN` together, and
//! their torques about the centre cancel (opposite points, equal forces),
//! so the ball neither rolls nor slides while `F ≤ 2μN` (displacement 0),
//! and slides with acceleration `(F − 2μN) / m` otherwise.
//! Units: metres, kilograms, seconds, newtons.

use super::{BodyKind, Material, World, WorldSettings};
use crate::model::kinematics::translation;
use crate::model::shape::{ConvexPiece, ConvexShape};

/// The cases' material: `density` and friction `mu`, no restitution or damping.
fn frictional(density: f64, mu: f64) -> Material {
    Material {
        density,
        friction: mu,
        restitution: 0.0,
        angular_damping: 0.0,
        mass: None,
    }
}

/// A convex piece at its body's origin.
fn piece(shape: ConvexShape) -> ConvexPiece {
    ConvexPiece {
        shape,
        pose: crate::model::kinematics::IDENTITY,
    }
}

/// The case's settings (SI).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PinchedBall {
    /// Ball radius, m.
    pub radius: f64,
    /// Ball density, kg/m³.
    pub density: f64,
    /// Force pressing each pad, N.
    pub normal_force: f64,
    /// Friction coefficient (ball and pads).
    pub mu: f64,
    /// Force on the ball along +z after the settle, N.
    pub push: f64,
    /// Time step, s.
    pub dt: f64,
    /// Solver iterations.
    pub solver_iterations: usize,
    /// Time pressed before the push, s.
    pub settle: f64,
    /// Time pushed, s.
    pub duration: f64,
}

impl Default for PinchedBall {
    /// A 3 cm ball of water density (0.113 kg) pressed by 1 N per pad at
    /// μ 0.5 (it resists 1 N), pushed with 0.5 N, at the validation's 120 Hz
    /// and 4 iterations.
    fn default() -> Self {
        PinchedBall {
            radius: 0.03,
            density: 1000.0,
            normal_force: 1.0,
            mu: 0.5,
            push: 0.5,
            dt: 1.0 / 120.0,
            solver_iterations: 4,
            settle: 0.25,
            duration: 1.0,
        }
    }
}

/// What the case measured, with the rigid-Coulomb answer.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PinchedBallResult {
    /// Ball mass, kg.
    pub mass: f64,
    /// The ball's displacement along z over the push, m.
    pub displacement: f64,
    /// Its acceleration along z over the push's second half (velocity
    /// change ÷ time: past the onset of sliding), m/s².
    pub acceleration: f64,
    /// The answer: `max(0, F − 2μN) / m`, m/s².
    pub expected_acceleration: f64,
}

impl PinchedBall {
    /// Runs the case in rapier (our engine, the validation's settings).
    pub fn run(&self) -> Result<PinchedBallResult, super::Watchdog> {
        let mut w = World::new(WorldSettings {
            gravity: [0.0; 3],
            dt: self.dt,
            solver_iterations: self.solver_iterations,
            bounds: ([-10.0; 3], [10.0; 3]),
            max_speed: 1000.0,
            contact_recycling: false,
            warmstart: 1.0,
            length_unit: 1.0,
        });
        let mat = frictional(self.density, self.mu);
        let r = self.radius;
        let ball = w
            .add_pieces(
                "ball",
                &[piece(ConvexShape::Ball { radius: r })],
                &crate::model::kinematics::IDENTITY,
                BodyKind::Dynamic,
                mat,
            )
            .expect("a ball");
        // Pads: 2 cm thick, 8r wide, 2 m tall (the ball slides on them for
        // the whole push), their faces touching the ball.
        let half = [0.01, 4.0 * r, 1.0];
        let mut pads = Vec::new();
        for s in [1.0, -1.0] {
            let id = w
                .add_pieces(
                    if s > 0.0 { "pad+x" } else { "pad-x" },
                    &[piece(ConvexShape::Cuboid { half })],
                    &translation(s * (r + half[0]), 0.0, 0.0),
                    BodyKind::Dynamic,
                    mat,
                )
                .expect("a pad");
            w.restrict(id, [true, false, false], false);
            w.set_force(id, [-s * self.normal_force, 0.0, 0.0]);
            pads.push(id);
        }
        let steps = |t: f64| (t / self.dt).round() as usize;
        for _ in 0..steps(self.settle) {
            w.step()?;
        }
        let z0 = w.pose(ball)[2][3];
        w.set_force(ball, [0.0, 0.0, self.push]);
        let n = steps(self.duration);
        let mut v_mid = 0.0;
        for k in 0..n {
            w.step()?;
            if k + 1 == n / 2 {
                v_mid = w.velocity(ball).0[2];
            }
        }
        let d = w.pose(ball)[2][3] - z0;
        let m = w.mass(ball);
        Ok(PinchedBallResult {
            mass: m,
            displacement: d,
            acceleration: (w.velocity(ball).0[2] - v_mid) / ((n - n / 2) as f64 * self.dt),
            expected_acceleration: (self.push - 2.0 * self.mu * self.normal_force).max(0.0) / m,
        })
    }
}

/// A box resting face down on an incline of `angle_deg` (friction μ, both
/// surfaces): Coulomb friction holds it while `tan θ ≤ μ` (displacement 0)
/// and lets it slide with acceleration `g (sin θ − μ cos θ)` above. Built as
/// a flat floor under gravity turned by θ about y (the same statics and
/// dynamics as a turned slope under vertical gravity). The falling boxes'
/// world: centimetres, g = 981 cm/s², 1/120 s, 4 solver iterations, unit
/// boxes of density 1, μ 0.5 (friction angle 26.57°).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Incline {
    /// Slope angle, degrees.
    pub angle_deg: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Box edge, cm.
    pub size: f64,
    /// Gravity, cm/s².
    pub g: f64,
    /// Time step, s.
    pub dt: f64,
    /// Solver iterations.
    pub solver_iterations: usize,
    /// Time simulated, s.
    pub duration: f64,
}

impl Default for Incline {
    fn default() -> Self {
        Incline {
            angle_deg: 20.0,
            mu: 0.5,
            size: 1.0,
            g: 981.0,
            dt: 1.0 / 120.0,
            solver_iterations: 4,
            duration: 5.0,
        }
    }
}

/// What [`Incline`] measured, with the rigid-Coulomb answer.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct InclineResult {
    /// Distance slid along the slope (downhill positive), cm.
    pub displacement: f64,
    /// Speed at the end, cm/s.
    pub speed: f64,
    /// Acceleration along the slope over the second half, cm/s².
    pub acceleration: f64,
    /// The answer: `max(0, g (sin θ − μ cos θ))`, cm/s².
    pub expected_acceleration: f64,
}

impl Incline {
    /// Runs the case in rapier (the task scenes' settings).
    pub fn run(&self) -> Result<InclineResult, super::Watchdog> {
        let th = self.angle_deg.to_radians();
        let mut w = World::new(WorldSettings {
            gravity: [self.g * th.sin(), 0.0, -self.g * th.cos()],
            dt: self.dt,
            solver_iterations: self.solver_iterations,
            ..WorldSettings::cm()
        });
        let mat = frictional(1.0, self.mu);
        let cuboid = |half: [f64; 3]| piece(ConvexShape::Cuboid { half });
        let h = 0.5 * self.size;
        w.add_pieces(
            "slope",
            &[cuboid([500.0, 50.0, 1.0])],
            &translation(0.0, 0.0, -1.0),
            BodyKind::Static,
            mat,
        )
        .expect("a slope");
        let b = w
            .add_pieces(
                "box",
                &[cuboid([h; 3])],
                &translation(0.0, 0.0, h),
                BodyKind::Dynamic,
                mat,
            )
            .expect("a box");
        let x0 = w.pose(b)[0][3];
        let n = (self.duration / self.dt).round() as usize;
        let mut v_mid = 0.0;
        for k in 0..n {
            w.step()?;
            if k + 1 == n / 2 {
                v_mid = w.velocity(b).0[0];
            }
        }
        let v = w.velocity(b).0;
        Ok(InclineResult {
            displacement: w.pose(b)[0][3] - x0,
            speed: (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
            acceleration: (v[0] - v_mid) / ((n - n / 2) as f64 * self.dt),
            expected_acceleration: (self.g * (th.sin() - self.mu * th.cos())).max(0.0),
        })
    }
}

/// A unit box resting face down on a static sphere (the falling boxes'
/// radius 25) at `angle_deg` from its top, its face tangent there: rigid
/// Coulomb friction holds it against sliding while `tan β₀ < μ`, and since
/// its centre of mass is `h = size/2` above the face and `h < R`, rolling
/// the face on the sphere has a stable equilibrium at `β ≈ β₀ (1 + h/R)`:
/// the box rocks a little about it and stays. (Measured: rapier creeps,
/// MuJoCo more so — BENCHMARKS.md; no test asserts holding, since rapier
/// does not.) The falling boxes' world: cm, g = 981, 1/120 s, 4 iterations.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BoxOnCap {
    /// Where the box starts, degrees from the sphere's top.
    pub angle_deg: f64,
    /// Sphere radius, cm.
    pub radius: f64,
    /// Box edge, cm.
    pub size: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Time simulated, s (sampled each second).
    pub duration: f64,
}

impl Default for BoxOnCap {
    fn default() -> Self {
        BoxOnCap {
            angle_deg: 5.0,
            radius: 25.0,
            size: 1.0,
            mu: 0.5,
            duration: 10.0,
        }
    }
}

impl BoxOnCap {
    /// Runs the case in rapier: the angle of the box's centre from the
    /// sphere's top after each whole second, degrees (until the box leaves
    /// the world's bounds).
    pub fn run(&self) -> Vec<f64> {
        use crate::model::kinematics::{mul, rot_axis};
        let mut w = World::new(WorldSettings {
            bounds: ([-200.0; 3], [200.0; 3]),
            ..WorldSettings::cm()
        });
        let mat = frictional(1.0, self.mu);
        w.add_pieces(
            "sphere",
            &[piece(ConvexShape::Ball {
                radius: self.radius,
            })],
            &crate::model::kinematics::IDENTITY,
            BodyKind::Static,
            mat,
        )
        .expect("a sphere");
        let t = self.angle_deg.to_radians();
        let h = 0.5 * self.size;
        let c = self.radius + h;
        let pose = mul(
            &translation(c * t.sin(), 0.0, c * t.cos()),
            &rot_axis([0.0, 1.0, 0.0], t),
        );
        let b = w
            .add_pieces(
                "box",
                &[piece(ConvexShape::Cuboid { half: [h; 3] })],
                &pose,
                BodyKind::Dynamic,
                mat,
            )
            .expect("a box");
        let per_second = (1.0 / w.settings().dt).round() as usize;
        let mut out = Vec::new();
        for _ in 0..self.duration.round() as usize {
            for _ in 0..per_second {
                if w.step().is_err() {
                    return out;
                }
            }
            let p = w.pose(b);
            let (x, y, z) = (p[0][3], p[1][3], p[2][3]);
            out.push((x.hypot(y)).atan2(z).to_degrees());
        }
        out
    }
}

/// A column of `count` unit boxes (density 1, μ `mu`), their faces aligned
/// one above the other `gap` apart, the lowest `drop` above a static floor,
/// let fall (the falling boxes' world: cm, g = 981, 1/120 s, 4 iterations,
/// without the sphere). The answer, by symmetry: every impact is face to
/// face along the vertical, so nothing turns or moves sideways — the
/// column lands and stands. (Measured: one box lands flat in rapier; a
/// column of 20 topples in rapier and in MuJoCo with pyramidal cones, and
/// stands exactly in MuJoCo with elliptic cones and noslip — BENCHMARKS.md.)
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Column {
    /// Boxes in the column.
    pub count: usize,
    /// Gap between neighbouring boxes, cm.
    pub gap: f64,
    /// Height of the lowest box's bottom face above the floor, cm.
    pub drop: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Time simulated, s.
    pub duration: f64,
    /// Time step, s.
    pub dt: f64,
    /// Solver iterations (substeps).
    pub solver_iterations: usize,
}

impl Default for Column {
    fn default() -> Self {
        Column {
            count: 20,
            gap: 0.1,
            drop: 50.0,
            mu: 0.5,
            duration: 3.0,
            dt: 1.0 / 120.0,
            solver_iterations: 4,
        }
    }
}

/// What [`Column`] measured at its end (the answer: 0, 0 and the stack's
/// height).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ColumnResult {
    /// Largest horizontal displacement of any box, cm.
    pub moved_sideways: f64,
    /// Largest rotation of any box from its start, degrees.
    pub turned_deg: f64,
    /// Highest box centre above the floor, cm (a standing stack of `n`
    /// unit boxes: n − ½).
    pub top: f64,
}

impl Column {
    /// Runs the case in rapier (the task scenes' settings).
    pub fn run(&self) -> Result<ColumnResult, super::Watchdog> {
        use crate::model::kinematics::rotation_angle;
        let mut w = World::new(WorldSettings {
            dt: self.dt,
            solver_iterations: self.solver_iterations,
            ..WorldSettings::cm()
        });
        let mat = frictional(1.0, self.mu);
        let cuboid = |half: [f64; 3]| piece(ConvexShape::Cuboid { half });
        w.add_pieces(
            "floor",
            &[cuboid([200.0, 200.0, 1.0])],
            &translation(0.0, 0.0, -1.0),
            BodyKind::Static,
            mat,
        )
        .expect("a floor");
        let ids: Vec<usize> = (0..self.count)
            .map(|k| {
                let z = self.drop + 0.5 + k as f64 * (1.0 + self.gap);
                w.add_pieces(
                    &format!("box_{k}"),
                    &[cuboid([0.5; 3])],
                    &translation(0.0, 0.0, z),
                    BodyKind::Dynamic,
                    mat,
                )
                .expect("a box")
            })
            .collect();
        let n = (self.duration / w.settings().dt).round() as usize;
        for _ in 0..n {
            w.step()?;
        }
        let mut r = ColumnResult {
            moved_sideways: 0.0,
            turned_deg: 0.0,
            top: f64::NEG_INFINITY,
        };
        for &b in &ids {
            let p = w.pose(b);
            r.moved_sideways = r.moved_sideways.max(p[0][3].hypot(p[1][3]));
            r.turned_deg = r.turned_deg.max(rotation_angle(&p).to_degrees());
            r.top = r.top.max(p[2][3]);
        }
        Ok(r)
    }
}
