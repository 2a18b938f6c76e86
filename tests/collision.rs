//! CCD sweeps: the analytic hinge-into-sphere case, inside-ness, and agreement
//! with dense stepping + bisection on 1,000 seeded sweeps.

use grasplab::collision::{
    sweep, ConvexBody, Environment, Hinge, Obstacle, SweepFlag, SweepOptions, Target,
};
use grasplab::geom::pose_of;
use grasplab::model::kinematics::{translation, IDENTITY};
use grasplab::model::shape::{ConvexPiece, ConvexShape, LinkGeometry};
use grasplab::model::TriMesh;
use grasplab::util::SplitMix64;
use parry3d_f64::math::Pose;
use std::f64::consts::PI;
use std::path::Path;

fn body(shape: ConvexShape, at: [f64; 3]) -> ConvexBody {
    ConvexBody::from_geometry(&LinkGeometry {
        collision: vec![ConvexPiece {
            pose: translation(at[0], at[1], at[2]),
            shape,
        }],
        mesh: TriMesh::default(),
    })
}

#[test]
fn box_link_hinged_into_an_exact_sphere_meets_it_at_the_closed_form_angle() {
    // Hinge at the origin about +z; a box from x = g to g + L, width w; a ball of
    // radius R at distance ρ, polar angle φ. The leading face y = w/2 touches the
    // ball when ρ·sin(φ − θ) = R + w/2.
    let (g, l, w, h) = (0.1, 8.0, 0.5, 0.6);
    for (rho, phi, r) in [(6.0, PI / 3.0, 1.0), (4.0, 1.2, 0.5), (7.5, 0.9, 2.0)] {
        let link = body(
            ConvexShape::Cuboid {
                half: [l / 2.0, w / 2.0, h / 2.0],
            },
            [g + l / 2.0, 0.0, 0.0],
        );
        let mut env = Environment::default();
        env.push(
            pose_of(&translation(rho * phi.cos(), rho * phi.sin(), 0.0)),
            body(ConvexShape::Ball { radius: r }, [0.0; 3]),
        );
        let hinge = Hinge {
            point: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            slide: false,
        };
        let angle = PI / 2.0;
        let res = sweep(
            &[(&link, Pose::IDENTITY)],
            &hinge,
            angle,
            &env,
            &SweepOptions::default(),
        );
        let want = (phi - ((r + w / 2.0) / rho).asin()) / angle;
        assert_eq!(res.flag, SweepFlag::TocFound);
        assert!((res.t - want).abs() < 1e-6, "t {} vs {want}", res.t);
        // Sweeping the other way is free; a shorter sweep stopping before contact is free.
        let away = sweep(
            &[(&link, Pose::IDENTITY)],
            &hinge,
            -angle,
            &env,
            &SweepOptions::default(),
        );
        assert_eq!(away.flag, SweepFlag::CollisionFree);
        let short = sweep(
            &[(&link, Pose::IDENTITY)],
            &hinge,
            0.99 * want * angle,
            &env,
            &SweepOptions::default(),
        );
        assert_eq!(short.flag, SweepFlag::CollisionFree);
    }
}

#[test]
fn a_link_wholly_inside_the_object_interferes_at_start() {
    let sphere = TriMesh::load_stl(Path::new("objects/sphere.stl"), 1.0).unwrap();
    let target = Target::new(&sphere, &IDENTITY).unwrap();
    let small = body(
        ConvexShape::Cuboid {
            half: [0.5, 0.2, 0.2],
        },
        [0.0; 3],
    );
    assert!(target.intersects(&small, &Pose::IDENTITY));
    let hinge = Hinge {
        point: [0.0, 0.0, -1.0],
        axis: [1.0, 0.0, 0.0],
        slide: false,
    };
    let res = sweep(
        &[(&small, Pose::IDENTITY)],
        &hinge,
        1.0,
        &target,
        &SweepOptions::default(),
    );
    assert_eq!(res.flag, SweepFlag::InterferenceAtStart);
    // Outside, it is free or touches; never "inside".
    let far = pose_of(&translation(10.0, 0.0, 0.0));
    assert!(!target.intersects(&small, &far));
    // Far: a conservative lower bound (separating axes); near contact: exact.
    let lb = target.distance(&small, &far, f64::INFINITY);
    assert!(lb <= 5.5 + 1e-9 && lb > 0.9 * 5.5, "{lb}");
    let near = pose_of(&translation(4.55, 0.0, 0.0));
    let d = target.distance(&small, &near, f64::INFINITY);
    assert!(
        (0.05 - 1e-9..0.05 + 0.006).contains(&d),
        "{d} (the mesh lies up to 0.0055 inside the sphere)"
    );
}

/// Reference: step by `h` (5e-4 of the sweep) with intersection tests, bisect the first hit to 1e-10.
fn dense(
    bodies: &[(&ConvexBody, Pose)],
    hinge: &Hinge,
    angle: f64,
    obs: &dyn Obstacle,
    h: f64,
) -> (SweepFlag, f64) {
    let hit = |t: f64| {
        let m = hinge.motion(angle * t);
        bodies.iter().any(|(b, p)| obs.intersects(b, &(m * p)))
    };
    if hit(0.0) {
        return (SweepFlag::InterferenceAtStart, 0.0);
    }
    let n = (1.0 / h).ceil() as usize;
    for i in 1..=n {
        let t = (i as f64 * h).min(1.0);
        if hit(t) {
            let (mut lo, mut hi) = (t - h, t);
            while hi - lo > 1e-10 {
                let mid = 0.5 * (lo + hi);
                if hit(mid) {
                    hi = mid
                } else {
                    lo = mid
                }
            }
            return (SweepFlag::TocFound, lo);
        }
    }
    (SweepFlag::CollisionFree, 1.0)
}

#[test]
fn conservative_advancement_agrees_with_dense_stepping_on_1000_sweeps() {
    let mut rng = SplitMix64::new(2026);
    let mut counts = [0usize; 3];
    let mut worst: f64 = 0.0;
    for (file, n) in [("objects/sphere.stl", 500), ("objects/rook.stl", 500)] {
        let mesh = TriMesh::load_stl(Path::new(file), 1.0).unwrap();
        let target = Target::new(&mesh, &IDENTITY).unwrap();
        for i in 0..n {
            // A rounded-box link of random size, hinged at a random point 3–7 units from
            // the object's centre about a random axis, its long axis pointing away from the
            // hinge in a random direction perpendicular to the axis; a 80–126° sweep.
            let len = rng.range(2.0, 6.0);
            let half = [len / 2.0, rng.range(0.2, 0.8), rng.range(0.2, 0.8)];
            let link = body(
                ConvexShape::RoundCuboid { half, radius: 0.1 },
                [len / 2.0 + 0.2, 0.0, 0.0],
            );
            let dir = rng.unit3();
            let point = dir.map(|v| v * rng.range(3.0, 7.0));
            let axis = rng.unit3();
            // Link frame: x perpendicular to the axis, z along the axis.
            let a = rng.unit3();
            let mut x = [
                a[1] * axis[2] - a[2] * axis[1],
                a[2] * axis[0] - a[0] * axis[2],
                a[0] * axis[1] - a[1] * axis[0],
            ];
            let l = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
            x = x.map(|v| v / l);
            let y = [
                axis[1] * x[2] - axis[2] * x[1],
                axis[2] * x[0] - axis[0] * x[2],
                axis[0] * x[1] - axis[1] * x[0],
            ];
            let m = [
                [x[0], y[0], axis[0], point[0]],
                [x[1], y[1], axis[1], point[1]],
                [x[2], y[2], axis[2], point[2]],
                [0.0, 0.0, 0.0, 1.0],
            ];
            let start = pose_of(&m);
            let hinge = Hinge {
                point,
                axis,
                slide: false,
            };
            let angle =
                rng.range(80.0, 126.0).to_radians() * if rng.next_f64() < 0.5 { -1.0 } else { 1.0 };
            let res = sweep(
                &[(&link, start)],
                &hinge,
                angle,
                &target,
                &SweepOptions::default(),
            );
            let (flag, t) = dense(&[(&link, start)], &hinge, angle, &target, 5e-4);
            assert_eq!(
                res.flag, flag,
                "{file} sweep {i}: CA {res:?}, dense {flag:?} {t}"
            );
            if flag == SweepFlag::TocFound {
                worst = worst.max((res.t - t).abs());
                assert!(
                    (res.t - t).abs() <= 1e-5,
                    "{file} sweep {i}: CA {} dense {t}",
                    res.t
                );
            }
            counts[match flag {
                SweepFlag::InterferenceAtStart => 0,
                SweepFlag::CollisionFree => 1,
                SweepFlag::TocFound => 2,
            }] += 1;
        }
    }
    // The sample exercises every outcome.
    assert!(counts.iter().all(|&c| c >= 50), "{counts:?}");
    eprintln!("flags (interference, free, toc) = {counts:?}, worst |ΔTOC| = {worst:e}");
}
