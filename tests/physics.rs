//! The physics layer: contact forces from solver impulses, overlap detection,
//! and a kinematically driven hand holding a block by friction alone.

use grasplab::model::kinematics::{translation, Mat4, IDENTITY};
use grasplab::model::shape::{ConvexPiece, Shape};
use grasplab::physics::{BodyKind, Material, World, WorldSettings};
use std::path::Path;

fn world() -> World {
    World::new(WorldSettings::cm())
}

const MAT: Material = Material {
    density: 1.0,
    friction: 0.5,
    restitution: 0.0,
    angular_damping: 0.0,
    mass: None,
};

/// Adds a box of `size` at `pose` (world).
fn add_box(
    w: &mut World,
    name: &str,
    size: [f64; 3],
    pose: &Mat4,
    kind: BodyKind,
    m: Material,
) -> usize {
    let (shape, _, _) = Shape::Box { size }.compile(Path::new(".")).unwrap();
    let piece = ConvexPiece {
        pose: grasplab::model::kinematics::IDENTITY,
        shape,
    };
    w.add_pieces(name, &[piece], pose, kind, m).unwrap()
}

#[test]
fn resting_box_contact_force_is_its_weight() {
    let mut w = world();
    let floor = add_box(
        &mut w,
        "floor",
        [100.0, 100.0, 2.0],
        &translation(0.0, 0.0, -1.0),
        BodyKind::Static,
        MAT,
    );
    let b = add_box(
        &mut w,
        "box",
        [4.0, 5.0, 6.0],
        &translation(0.0, 0.0, 3.0),
        BodyKind::Dynamic,
        MAT,
    );
    for _ in 0..240 {
        w.step().unwrap();
    }
    let weight = w.mass(b) * 981.0;
    assert!((w.mass(b) - 120.0).abs() < 1e-9);
    // A given mass overrides the density.
    let heavy = Material {
        mass: Some(7.5),
        ..MAT
    };
    let c = add_box(
        &mut w,
        "c",
        [1.0, 1.0, 1.0],
        &translation(20.0, 0.0, 0.5),
        BodyKind::Dynamic,
        heavy,
    );
    assert!((w.mass(c) - 7.5).abs() < 1e-9);
    let f = w.contact_force(floor, b);
    assert!(
        (f - weight).abs() < 0.02 * weight,
        "force {f} vs weight {weight}"
    );
    // The force vector on the box points up, the floor's points down.
    let up = w.contact_force_on(b, &[floor, c]);
    assert!(
        (up[2] - weight).abs() < 0.02 * weight && up[0].abs() < 1e-6 * weight,
        "force on the box {up:?} vs weight {weight}"
    );
    let down = w.contact_force_on(floor, &[b]);
    assert!(
        (down[2] + up[2]).abs() < 1e-9 * weight,
        "{down:?} vs {up:?}"
    );
    let (v, om) = w.velocity(b);
    assert!(v.iter().chain(&om).all(|x| x.abs() < 1e-2), "{v:?} {om:?}");
}

#[test]
fn overlaps_find_a_box_inside_another_and_nothing_else() {
    let mut w = world();
    let a = add_box(
        &mut w,
        "a",
        [4.0, 4.0, 4.0],
        &IDENTITY,
        BodyKind::Dynamic,
        MAT,
    );
    let _far = add_box(
        &mut w,
        "far",
        [4.0, 4.0, 4.0],
        &translation(10.0, 0.0, 0.0),
        BodyKind::Dynamic,
        MAT,
    );
    let k = add_box(
        &mut w,
        "k",
        [1.0, 1.0, 1.0],
        &translation(1.0, 0.0, 0.0),
        BodyKind::Kinematic,
        MAT,
    );
    let o = w.overlaps(0.01);
    assert_eq!(o.len(), 1, "{o:?}");
    assert_eq!((o[0].0, o[0].1), (a, k));
    assert!(o[0].2 > 1.0);
    // A row of 60 unit boxes 1.5 apart (added in reverse x order) overlaps
    // nothing; one more box half-way into the 40th is found, and only it.
    let first = w.bodies.len();
    for i in (0..60).rev() {
        add_box(
            &mut w,
            &format!("r{i}"),
            [1.0; 3],
            &translation(-100.0 + 1.5 * i as f64, 50.0, 0.0),
            BodyKind::Dynamic,
            MAT,
        );
    }
    let extra = add_box(
        &mut w,
        "x",
        [1.0; 3],
        &translation(-100.0 + 1.5 * 40.0 + 0.5, 50.0, 0.0),
        BodyKind::Dynamic,
        MAT,
    );
    let o = w.overlaps(0.01);
    assert_eq!(o.len(), 2, "{o:?}");
    let r40 = w.find("r40").unwrap();
    assert!(r40 >= first);
    assert_eq!((o[1].0, o[1].1), (r40, extra));
    assert!((o[1].2 - 0.5).abs() < 1e-6, "{o:?}");
}

#[test]
fn bodies_are_added_and_removed_while_running_and_pause_stops_time() {
    let mut w = world();
    let floor = add_box(
        &mut w,
        "floor",
        [100.0, 100.0, 2.0],
        &translation(0.0, 0.0, -1.0),
        BodyKind::Static,
        MAT,
    );
    let a = add_box(
        &mut w,
        "a",
        [2.0, 2.0, 2.0],
        &translation(0.0, 0.0, 1.0),
        BodyKind::Dynamic,
        MAT,
    );
    for _ in 0..60 {
        w.step().unwrap();
    }
    // A box dropped from 20 while running lands on the floor.
    let b = add_box(
        &mut w,
        "b",
        [2.0, 2.0, 2.0],
        &translation(5.0, 0.0, 20.0),
        BodyKind::Dynamic,
        MAT,
    );
    for _ in 0..240 {
        w.step().unwrap();
    }
    assert!((w.pose(b)[2][3] - 1.0).abs() < 0.05, "{}", w.pose(b)[2][3]);
    assert!(w.contact_force(floor, b) > 0.0);
    // Paused: nothing moves, time stands still.
    w.paused = true;
    let (t, steps, p) = (w.time, w.steps, w.pose(b));
    w.step().unwrap();
    assert_eq!((w.time, w.steps, w.pose(b)), (t, steps, p));
    w.paused = false;
    // Removed: no more contact, its last pose kept; the rest goes on.
    w.remove(a);
    let last = w.pose(a);
    for _ in 0..60 {
        w.step().unwrap();
    }
    assert_eq!(w.pose(a), last);
    assert_eq!(w.contact_force(floor, a), 0.0);
    assert_eq!(w.steps, steps + 60);
    assert!((w.pose(b)[2][3] - 1.0).abs() < 0.05);
}

/// The known-answer case of `physics::known` (a ball pinched between two
/// pads pressed with N each, pushed along the pads with F): rigid Coulomb
/// friction holds it while F ≤ 2μN and lets it slide at (F − 2μN)/m above;
/// rapier at the validation's settings (120 Hz, 4 iterations) does both.
#[test]
fn a_pinched_ball_holds_below_two_mu_n_and_slides_at_the_coulomb_rate_above() {
    use grasplab::physics::known::PinchedBall;
    let base = PinchedBall::default();
    for frac in [0.5, 0.9] {
        let r = PinchedBall {
            push: frac * 2.0 * base.mu * base.normal_force,
            ..base
        }
        .run()
        .unwrap();
        assert_eq!(r.expected_acceleration, 0.0);
        assert!(
            r.displacement.abs() < 1e-3,
            "at {frac} of 2μN it held: {r:?}"
        );
    }
    let r = PinchedBall {
        push: 2.0 * 2.0 * base.mu * base.normal_force,
        duration: 0.4,
        ..base
    }
    .run()
    .unwrap();
    assert!((r.mass - 1000.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.03f64.powi(3)).abs() < 1e-9);
    assert!(
        (r.acceleration - r.expected_acceleration).abs() < 0.1 * r.expected_acceleration,
        "slides at (F − 2μN)/m: {r:?}"
    );
}

/// A 4 cm box landing on a floor and sliding under a tilted gravity
/// (6 m/s² along x against μ 0.5 × 9.81 m/s²), built once in metres and once
/// in centimetres; returns its position over time in metres.
fn sliding_box(length_unit: f64) -> Vec<[f64; 3]> {
    let u = length_unit;
    let mut w = World::new(WorldSettings {
        gravity: [6.0 * u, 0.0, -9.81 * u],
        bounds: ([-10.0 * u; 3], [10.0 * u; 3]),
        max_speed: 50.0 * u,
        length_unit: u,
        ..WorldSettings::cm()
    });
    let m = Material {
        density: 1000.0 / (u * u * u),
        ..MAT
    };
    let s = 0.01 * u;
    add_box(
        &mut w,
        "floor",
        [200.0 * s, 200.0 * s, 2.0 * s],
        &translation(0.0, 0.0, -s),
        BodyKind::Static,
        m,
    );
    let b = add_box(
        &mut w,
        "box",
        [4.0 * s, 4.0 * s, 4.0 * s],
        &translation(0.0, 0.0, 2.5 * s),
        BodyKind::Dynamic,
        m,
    );
    (0..120)
        .map(|_| {
            w.step().unwrap();
            let p = w.pose(b);
            [p[0][3] / u, p[1][3] / u, p[2][3] / u]
        })
        .collect()
}

#[test]
fn a_world_in_metres_moves_as_the_same_world_in_centimetres() {
    // rapier's tolerances are set to the same physical values in any unit
    // (`WorldSettings::length_unit`), so the two runs are the same motion up
    // to rounding (measured: 9 µm apart after 0.63 m of sliding; with
    // rapier's metre defaults in the metre world, as before, 4.7 cm apart).
    let m = sliding_box(1.0);
    let cm = sliding_box(100.0);
    let worst = m
        .iter()
        .zip(&cm)
        .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-4,
        "metre and centimetre runs differ by {worst} m"
    );
    // And the motion is Coulomb's: resting on the floor, sliding at
    // (6 − 0.5 × 9.81) m/s² over the last half second.
    let last = m.last().unwrap();
    assert!(
        (last[2] - 0.02).abs() < 2e-4,
        "box centre at z = {} m",
        last[2]
    );
    let (a, b) = (&m[59], &m[119]);
    let (va, vb) = ((m[59][0] - m[58][0]) * 120.0, (b[0] - m[118][0]) * 120.0);
    let acc = (vb - va) / 0.5;
    let expected = 6.0 - 0.5 * 9.81;
    assert!(
        (acc - expected).abs() < 0.03 * expected,
        "sliding at {acc} m/s², Coulomb gives {expected} (x from {} to {})",
        a[0],
        b[0]
    );
}

/// The lowest centre height of a box resting on the floor while a second box
/// dropped from 40 cm (≈ 280 cm/s at impact) lands on it, with the resting
/// box asleep at the impact when `sleep` is set.
fn lowest_under_impact(sleep: bool) -> (f64, bool) {
    let mut w = world();
    w.sleep = sleep;
    add_box(
        &mut w,
        "floor",
        [100.0, 100.0, 2.0],
        &translation(0.0, 0.0, -1.0),
        BodyKind::Static,
        MAT,
    );
    let a = add_box(
        &mut w,
        "a",
        [1.0, 1.0, 1.0],
        &translation(0.0, 0.0, 0.5),
        BodyKind::Dynamic,
        MAT,
    );
    for _ in 0..180 {
        w.step().unwrap();
    }
    let asleep = w.is_sleeping(a);
    add_box(
        &mut w,
        "b",
        [1.0, 1.0, 1.0],
        &translation(0.1, 0.0, 41.5),
        BodyKind::Dynamic,
        MAT,
    );
    let mut lowest = f64::INFINITY;
    for _ in 0..120 {
        w.step().unwrap();
        lowest = lowest.min(w.pose(a)[2][3]);
    }
    (lowest, asleep)
}

#[test]
fn a_sleeping_box_hit_from_above_stays_on_the_floor() {
    // rapier leaves a sleeping body's supports out of the step in which it
    // is first hit; `World::step` wakes it beforehand (without that, this box
    // sank 0.055 cm, and a box of scenes/falling_boxes.ron 1.1 cm).
    let (awake, _) = lowest_under_impact(false);
    let (slept, asleep) = lowest_under_impact(true);
    assert!(asleep, "the resting box fell asleep before the impact");
    assert!(
        awake > 0.5 - 0.02,
        "without sleeping the box stays up: {awake}"
    );
    // Measured: 0.49310 both ways with the wake-up; 0.4452 asleep without it.
    assert!(
        (slept - awake).abs() < 0.002,
        "asleep at the impact, the box sank to a centre height of {slept} against {awake} awake \
         (floor top 0, half size 0.5)"
    );
}

/// A horizontal lever (a 0.1 kg bar 10 cm long, 2 cm square, on a hinge
/// about world y at its end; metres) articulated to a kinematic root with no
/// servo and dry joint friction `friction` (N·m), under gravity for `steps`
/// steps at 120 Hz: the hinge angle, rad.
fn lever_angle(friction: f64, steps: usize) -> f64 {
    use grasplab::model::kinematics::{rot_z, JointKind};
    use grasplab::model::shape::ConvexShape;
    let mut w = World::new(WorldSettings {
        gravity: [0.0, 0.0, -9.81],
        length_unit: 1.0,
        bounds: ([-10.0; 3], [10.0; 3]),
        max_speed: 100.0,
        ..WorldSettings::cm()
    });
    let m = Material {
        density: 1000.0,
        mass: Some(0.1),
        ..MAT
    };
    // A fixed root, as the actuated drive's in validation (on a kinematic
    // one rapier 0.36 turns the lever twice as fast as its velocity says).
    let root = w
        .add_pieces("root", &[], &IDENTITY, BodyKind::Static, MAT)
        .unwrap();
    let bar = ConvexPiece {
        pose: translation(0.05, 0.0, 0.0),
        shape: ConvexShape::Cuboid {
            half: [0.05, 0.01, 0.01],
        },
    };
    let link = w
        .add_pieces("link", &[bar], &IDENTITY, BodyKind::Dynamic, m)
        .unwrap();
    // The joint frames' x axis is the motion axis: world y.
    let j = grasplab::physics::ArticulationJoint {
        kind: JointKind::Revolute,
        frame1: rot_z(std::f64::consts::FRAC_PI_2),
        frame2: rot_z(std::f64::consts::FRAC_PI_2),
        limits: (-3.0, 3.0),
        start: 0.0,
        stiffness: 0.0,
        damping: 0.0,
        max_force: 0.0,
        armature: 0.0,
        friction,
    };
    assert!(w.articulate(root, link, &j));
    w.place_articulations();
    for _ in 0..steps {
        w.step().unwrap();
    }
    w.joint_coordinate(link)
}

#[test]
fn dry_joint_friction_holds_a_lever_below_its_torque_and_slows_it_above() {
    // Gravity's torque about the hinge, m g × 5 cm, and the bar's moment of
    // inertia about it, m ((10² + 2²)/12 + 5²) cm².
    let tau = 0.1 * 9.81 * 0.05;
    let inertia = 0.1 * ((0.01 + 0.0004) / 12.0 + 0.0025);
    let (free6, free12) = (lever_angle(0.0, 6).abs(), lever_angle(0.0, 12).abs());
    // α = τ / I from rest: α t² / 2 after 0.05 s (0.182 rad; the steps'
    // discretisation adds a few per cent).
    let expect = 0.5 * tau / inertia * 0.05 * 0.05;
    assert!(
        (free6 / expect - 1.0).abs() < 0.15,
        "free lever {free6} rad after 0.05 s, α t²/2 = {expect}"
    );
    let half = lever_angle(0.5 * tau, 6).abs();
    let held = lever_angle(2.0 * tau, 120).abs();
    // Free, it falls with constant angular acceleration from rest: twice the
    // time, four times the angle (3.7–4 with the steps' discretisation).
    // With rapier's default joint damping (0.1 N·m·s/rad, now off) it fell
    // at a constant 0.49 rad/s instead: ratio 2.1.
    assert!(free6 > 0.05, "free lever: {free6} rad");
    let q = free12 / free6;
    assert!(
        (3.4..4.3).contains(&q),
        "free lever: {free6} then {free12} rad (ratio {q})"
    );
    // Friction of half the torque halves the angular acceleration.
    let r = half / free6;
    assert!(
        (r - 0.5).abs() < 0.05,
        "half friction: {half} vs free {free6} (ratio {r})"
    );
    // Friction above the torque holds it for a whole second.
    assert!(held < 1e-3, "held lever moved {held} rad");
}

#[test]
fn a_box_on_an_incline_holds_below_the_friction_angle_and_slides_at_the_coulomb_rate_above() {
    use grasplab::physics::known::Incline;
    // μ 0.5: friction angle 26.57°. Held: no creep (MuJoCo with the
    // falling-boxes bench's pyramidal cones creeps at 20° and slides at 25°,
    // BENCHMARKS.md).
    for angle_deg in [10.0, 20.0, 25.0] {
        let r = Incline {
            angle_deg,
            ..Incline::default()
        }
        .run()
        .unwrap();
        assert_eq!(r.expected_acceleration, 0.0);
        assert!(
            r.displacement.abs() < 0.02 && r.speed < 1e-3,
            "held at {angle_deg}°: {r:?}"
        );
    }
    for angle_deg in [30.0, 40.0] {
        let r = Incline {
            angle_deg,
            duration: 1.0,
            ..Incline::default()
        }
        .run()
        .unwrap();
        assert!(
            (r.acceleration - r.expected_acceleration).abs() < 1e-3 * r.expected_acceleration,
            "slides at g (sin θ − μ cos θ) at {angle_deg}°: {r:?}"
        );
    }
}

/// One unit box dropped flat from 50 cm onto the floor (`known::Column` of
/// one): its impact is face to face along the vertical, so it lands flat and
/// stays where it fell, at rest on its face (centre ½ above the floor).
/// (Two boxes so dropped end up side by side in rapier, the upper knocked off
/// the lower, where MuJoCo stacks them — BENCHMARKS.md, session 29 — so no
/// test asserts the column's answer.)
#[test]
fn a_box_dropped_flat_lands_flat_where_it_fell() {
    use grasplab::physics::known::Column;
    let r = Column {
        count: 1,
        ..Column::default()
    }
    .run()
    .unwrap();
    assert!(
        r.moved_sideways < 0.01 && r.turned_deg < 0.01 && (r.top - 0.5).abs() < 0.01,
        "{r:?}"
    );
}

/// A 4 cm cube without its bottom face (an open mesh: five faces, the
/// rim of the missing one its hole's border), set down open side down 0.2 cm
/// above the floor, stands on its rim: in 1 s it lands, stays upright where it
/// was set down and rests with the rim on the floor. (With parry's
/// internal-edge correction an open rim could push only along its walls,
/// never up: the cup fell through the floor, 3 m below it after 1 s.
/// `BodyShapes::of_mesh`.)
#[test]
fn an_open_cup_stands_on_its_rim() {
    use grasplab::model::TriMesh;
    let v = |x: f64, y: f64, z: f64| [2.0 * x, 2.0 * y, 2.0 * z];
    let vertices = vec![
        v(-1.0, -1.0, -1.0),
        v(1.0, -1.0, -1.0),
        v(1.0, 1.0, -1.0),
        v(-1.0, 1.0, -1.0),
        v(-1.0, -1.0, 1.0),
        v(1.0, -1.0, 1.0),
        v(1.0, 1.0, 1.0),
        v(-1.0, 1.0, 1.0),
    ];
    // Outward-facing: top, then the four walls; no bottom.
    let triangles = vec![
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 0, 4],
        [3, 4, 7],
    ];
    let cup = TriMesh {
        vertices,
        triangles,
    };
    assert!(!cup.is_closed());
    let mut w = world();
    add_box(
        &mut w,
        "floor",
        [100.0, 100.0, 2.0],
        &translation(0.0, 0.0, -1.0),
        BodyKind::Static,
        MAT,
    );
    let b = w
        .add_trimesh(
            "cup",
            &cup,
            &translation(0.0, 0.0, 2.2),
            BodyKind::Dynamic,
            MAT,
        )
        .unwrap();
    for _ in 0..120 {
        w.step().unwrap();
    }
    let p = w.pose(b);
    let (x, y, z) = (p[0][3], p[1][3], p[2][3]);
    let upright = p[2][2];
    assert!(
        (z - 2.0).abs() < 0.05 && x.abs() < 0.05 && y.abs() < 0.05 && upright > 0.9999,
        "the cup at ({x}, {y}, {z}), its axis's z {upright}"
    );
}
