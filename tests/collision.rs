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

/// Brute force: the least distance from a link piece's core at world pose `p`
/// to any of the target's triangles, less the piece's margin.
fn brute_mesh_distance(target: &Target, pc: &grasplab::collision::Piece, p: &Pose) -> f64 {
    (0..target.shape.num_triangles() as u32)
        .map(|t| {
            parry3d_f64::query::distance(
                p,
                pc.shape.as_ref(),
                &Pose::IDENTITY,
                &target.shape.triangle(t),
            )
            .unwrap()
            .distance
        })
        .fold(f64::INFINITY, f64::min)
        - pc.margin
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
    // Far: a conservative lower bound (separating axes; exact on this
    // convex mesh, which lies up to 0.0055 inside the sphere); near contact: exact.
    let lb = target.distance(&small, &far, f64::INFINITY);
    assert!(lb <= 5.5 + 0.0055 && lb > 0.9 * 5.5, "{lb}");
    let near = pose_of(&translation(4.55, 0.0, 0.0));
    let d = target.distance(&small, &near, f64::INFINITY);
    assert!(
        (0.05 - 1e-9..0.05 + 0.006).contains(&d),
        "{d} (the mesh lies up to 0.0055 inside the sphere)"
    );
}

/// An open mesh (the rook with its base cut away, as a scan taken on a table
/// comes) has an inside only where its surface winds around: a small box in
/// the rook's hollow lies wholly inside, one under the open base (behind the
/// rim's faces, as parry's pseudo-normal test sees it) or beyond a lone
/// sheet's back does not. Before the winding-number test the box under the
/// base and the one behind the sheet were both called inside.
#[test]
fn an_open_mesh_is_inside_only_where_its_surface_winds_around() {
    let rook = TriMesh::load_stl(Path::new("objects/rook.stl"), 1.0).unwrap();
    let mut open = rook.clone();
    open.triangles.retain(|t| {
        t.iter()
            .map(|&i| rook.vertices[i as usize][2])
            .fold(f64::NEG_INFINITY, f64::max)
            > -5.2
    });
    assert!(!open.is_closed());
    let small = body(
        ConvexShape::Cuboid {
            half: [0.1, 0.1, 0.1],
        },
        [0.0; 3],
    );
    let at = |x: f64, y: f64, z: f64| pose_of(&translation(x, y, z));
    for (mesh, closed) in [(&rook, true), (&open, false)] {
        let target = Target::new(mesh, &IDENTITY).unwrap();
        // In the hollow, well above the base: inside either way.
        assert!(target.intersects(&small, &at(0.0, 0.0, 0.0)));
        assert!(target.engulfs(&small, &at(0.0, 0.0, 0.0)));
        // Just above the base plane (z = −5.25), inside the closed rook and
        // in the open one's mouth, where it still winds more than half way.
        assert!(target.engulfs(&small, &at(0.0, 0.0, -4.9)));
        // Below the base: outside the closed rook; under the open one's
        // mouth the pseudo-normal test says inside, the winding number not.
        assert!(
            !target.engulfs(&small, &at(0.0, 0.0, -5.8)),
            "closed {closed}"
        );
        assert!(
            !target.engulfs(&small, &at(0.0, 0.0, -7.0)),
            "closed {closed}"
        );
        // Outside beside it: outside either way.
        assert!(!target.engulfs(&small, &at(4.0, 0.0, 0.0)));
    }
    // A lone sheet (two triangles, facing +z): nothing behind it is inside.
    let sheet = TriMesh {
        vertices: vec![
            [-1.5, -1.5, 0.0],
            [1.5, -1.5, 0.0],
            [1.5, 1.5, 0.0],
            [-1.5, 1.5, 0.0],
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    };
    let target = Target::new(&sheet, &IDENTITY).unwrap();
    for z in [-0.5, -2.0] {
        assert!(!target.intersects(&small, &at(0.3, -0.2, z)), "{z}");
    }
    assert!(target.intersects(&small, &at(0.3, -0.2, 0.05)));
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

#[test]
fn a_large_link_hull_is_simplified_and_dilated_to_contain_it() {
    use grasplab::collision::body::{planner_hull, HULL_SIMPLIFY_ABOVE, HULL_TOLERANCE};
    use parry3d_f64::query::PointQuery;
    // A rounded box's tessellation: 4 × 4 × 2 with corner radius 0.5, many
    // hull vertices (as a raw link mesh has).
    let mesh = grasplab::model::shape::rounded_box([4.0, 4.0, 2.0], 0.5, 12);
    let pts = grasplab::model::shape::hull_vertices(&mesh.vertices);
    assert!(pts.len() > HULL_SIMPLIFY_ABOVE, "{}", pts.len());
    let (h, margin) = planner_hull(&pts);
    assert!(h.len() < pts.len() / 2, "{} of {}", h.len(), pts.len());
    let size = (4.0f64 * 4.0 + 4.0 * 4.0 + 2.0 * 2.0).sqrt();
    assert!(
        margin > 0.0 && margin <= HULL_TOLERANCE * size + 1e-12,
        "{margin}"
    );
    // Every vertex of the link's hull lies within the margin of the
    // simplified hull (so the dilated piece contains the link), and the
    // margin is the exact largest such distance.
    let core = parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(
        &h.iter()
            .map(|p| parry3d_f64::math::Vector::new(p[0], p[1], p[2]))
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let worst = pts
        .iter()
        .map(|p| {
            let v = parry3d_f64::math::Vector::new(p[0], p[1], p[2]);
            core.project_local_point(v, true).point.distance(v)
        })
        .fold(0.0, f64::max);
    assert!((worst - margin).abs() < 1e-12, "{worst} vs {margin}");
    // The planner's piece is that core and margin: a point just outside the
    // link's hull along a face normal is at the piece's surface within the
    // margin, and distances to the object come out at most `margin` short.
    let b = ConvexBody::from_geometry(&LinkGeometry {
        collision: vec![ConvexPiece {
            shape: ConvexShape::Hull {
                points: pts.clone(),
            },
            pose: IDENTITY,
        }],
        mesh: TriMesh::default(),
    });
    assert_eq!(b.pieces.len(), 1);
    assert!((b.pieces[0].margin - margin).abs() < 1e-15);
    let sphere = TriMesh::load(Path::new("objects/sphere.stl"), 1.0).unwrap();
    let target = Target::new(&sphere, &IDENTITY).unwrap();
    let exact_hull = parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(
        &pts.iter()
            .map(|p| parry3d_f64::math::Vector::new(p[0], p[1], p[2]))
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let mut rng = SplitMix64::new(7);
    let mut checked = 0;
    for _ in 0..150 {
        // Poses 0.2–3 units off the sphere (radius 4), turned at random.
        let dir = loop {
            let d = [0; 3].map(|_| 2.0 * rng.next_f64() - 1.0);
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if n > 0.1 && n < 1.0 {
                break d.map(|v| v / n);
            }
        };
        let r = 4.0 + 3.0 + 0.2 + 2.8 * rng.next_f64();
        let rot = parry3d_f64::math::Rotation::from_scaled_axis(parry3d_f64::math::Vector::new(
            rng.next_f64(),
            rng.next_f64(),
            rng.next_f64(),
        ));
        let pose = Pose::from_parts(
            parry3d_f64::math::Vector::new(r * dir[0], r * dir[1], r * dir[2]),
            rot,
        );
        let exact =
            parry3d_f64::query::distance(&pose, &exact_hull, &Pose::IDENTITY, &target.shape)
                .unwrap()
                .distance;
        if exact > 3.0 {
            continue;
        }
        // Far out the planner's distance is a lower bound (separating axes).
        let d = target.distance(&b, &pose, 10.0);
        assert!(d <= exact + 1e-9, "planner {d}, exact {exact}");
        // Moved in along the line to the centre to near contact, where it is
        // exact for the dilated piece: at most `margin` short.
        let moved = Pose::from_parts(
            pose.translation
                - parry3d_f64::math::Vector::new(dir[0], dir[1], dir[2]) * (exact - 0.005),
            rot,
        );
        let exact =
            parry3d_f64::query::distance(&moved, &exact_hull, &Pose::IDENTITY, &target.shape)
                .unwrap()
                .distance;
        if exact > 0.005 * target.radius {
            continue;
        }
        let d = target.distance(&b, &moved, 10.0);
        assert!(
            d <= exact + 1e-9 && d >= exact - margin - 1e-9,
            "planner {d}, exact {exact}, margin {margin}"
        );
        checked += 1;
    }
    assert!(checked >= 20, "{checked} poses near the sphere");
    // Small hulls are kept as they are.
    let small = grasplab::model::shape::hull_vertices(
        &grasplab::model::shape::rounded_box([4.0, 4.0, 2.0], 0.5, 1).vertices,
    );
    if small.len() <= HULL_SIMPLIFY_ABOVE {
        assert_eq!(planner_hull(&small), (small.clone(), 0.0));
    }
}

/// The mesh queries the sweeps run — distance (exact near contact, a lower
/// bound farther out) and intersection — against brute force over every
/// triangle (parry's distance per triangle; inside = the piece's origin inside
/// the closed mesh), for every core the planner builds: box, rounded box, ball,
/// cylinder, capsule and hull, at 600 seeded poses near the sphere and the rook.
/// Pins the pruning (separating axes, sphere covers, the last closest
/// triangle's seed, the intersection test's early exit) to the plain answer.
#[test]
fn mesh_distance_and_intersection_agree_with_brute_force_for_every_core() {
    use parry3d_f64::query::{self, PointQuery};
    let shapes = [
        ConvexShape::Cuboid {
            half: [1.2, 0.4, 0.3],
        },
        ConvexShape::RoundCuboid {
            half: [1.0, 0.3, 0.3],
            radius: 0.2,
        },
        ConvexShape::Ball { radius: 0.6 },
        ConvexShape::Cylinder {
            half_length: 1.4,
            radius: 0.4,
        },
        ConvexShape::Capsule {
            half_length: 1.0,
            radius: 0.35,
        },
        ConvexShape::Hull {
            points: vec![
                [-1.0, -0.4, -0.3],
                [1.1, -0.3, -0.35],
                [0.9, 0.45, -0.3],
                [-0.8, 0.4, -0.25],
                [0.0, 0.0, 0.6],
                [0.5, -0.1, 0.5],
            ],
        },
    ];
    let mut rng = SplitMix64::new(77);
    let (mut exact_checked, mut hits) = (0, 0);
    for file in ["objects/sphere.stl", "objects/rook.stl"] {
        let mesh = TriMesh::load_stl(Path::new(file), 1.0).unwrap();
        let target = Target::new(&mesh, &IDENTITY).unwrap();
        let near = 0.005 * target.radius;
        let (lo, hi) = mesh.bbox();
        for i in 0..300 {
            let shape = shapes[i % shapes.len()].clone();
            let link = body(shape, [0.0; 3]);
            let pc = &link.pieces[0];
            // A pose near the surface: a random vertex pushed out (or in) along a
            // random direction by up to 3 units, a random orientation.
            let v = mesh.vertices[(rng.next_f64() * mesh.vertices.len() as f64) as usize];
            let d = rng.unit3();
            let s = rng.range(-0.5, 3.0);
            let at = [0, 1, 2].map(|k| (v[k] + d[k] * s).clamp(lo[k] - 2.0, hi[k] + 2.0));
            let axis = rng.unit3();
            let rot = parry3d_f64::math::Rotation::from_axis_angle(
                grasplab::geom::v3(axis),
                rng.range(0.0, PI),
            );
            let pose = Pose::from_parts(grasplab::geom::v3(at), rot);
            // Brute force: the core's least distance to any triangle, less the margin.
            let p = pose * pc.pose;
            let brute = brute_mesh_distance(&target, pc, &p);
            let inside = target.shape.contains_point(&Pose::IDENTITY, p.translation);
            // A core that overlaps a triangle is at distance 0: overlap decided by
            // parry's intersection test per triangle.
            let overlaps = (0..target.shape.num_triangles() as u32).any(|t| {
                query::intersection_test(
                    &p,
                    pc.shape.as_ref(),
                    &Pose::IDENTITY,
                    &target.shape.triangle(t),
                )
                .unwrap()
                .intersecting
            });
            // Twice: the second query is seeded with the first's closest triangle.
            for pass in 0..2 {
                let got = target.distance(&link, &pose, 10.0);
                assert!(
                    got <= brute.max(0.0) + 1e-9,
                    "{file} pose {i} pass {pass}: distance {got} above the brute-force {brute}"
                );
                if brute <= near {
                    assert!(
                        (got - brute.max(0.0)).abs() <= 1e-9,
                        "{file} pose {i} pass {pass}: distance {got}, brute force {brute}"
                    );
                    exact_checked += 1;
                }
                let want = overlaps || brute < 0.0 || inside;
                // Away from a grazing touch, where GJK's tolerance decides.
                if overlaps || brute.abs() > 1e-9 {
                    assert_eq!(
                        target.intersects(&link, &pose),
                        want,
                        "{file} pose {i} pass {pass}: brute-force distance {brute}, inside {inside}"
                    );
                    hits += usize::from(want);
                }
            }
        }
    }
    // The sample reaches both regimes and both verdicts.
    assert!(
        exact_checked >= 100 && hits >= 100,
        "{exact_checked} exact, {hits} hits"
    );
    eprintln!("{exact_checked} exact distances, {hits} intersecting poses");
}

/// The convex object's support walk (`HullWalk`): the thesis sphere and a
/// box are convex, the rook, an open mesh and a box with a dented face are
/// not; on the convex ones the walk's support point attains the scan's
/// value in every direction, from wherever the last walk ended.
#[test]
fn hull_walk_finds_the_scans_support_point_and_only_convex_meshes_get_one() {
    use grasplab::collision::hull_walk::HullWalk;
    use parry3d_f64::math::Vector;
    use parry3d_f64::shape::SupportMap;
    let load = |f: &str| TriMesh::load_stl(Path::new(f), 1.0).unwrap();
    let radius = |m: &TriMesh| {
        let (lo, hi) = m.bbox();
        (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt() / 2.0
    };
    let sphere = load("objects/sphere.stl");
    let cube = TriMesh::cuboid(2.0, 1.0, 0.5);
    let rook = load("objects/rook.stl");
    assert!(
        HullWalk::of_convex(&rook, radius(&rook)).is_none(),
        "the rook is not convex"
    );
    let mut open = cube.clone();
    open.triangles.pop();
    assert!(
        HullWalk::of_convex(&open, radius(&open)).is_none(),
        "an open mesh"
    );
    // A box whose top face has its centre pushed down: closed, not convex.
    let mut dented = TriMesh::uv_sphere(1.0, 8, 4);
    let top = (0..dented.vertices.len())
        .max_by(|&i, &j| dented.vertices[i][2].total_cmp(&dented.vertices[j][2]))
        .unwrap();
    dented.vertices[top][2] = 0.2;
    assert!(dented.is_closed());
    assert!(HullWalk::of_convex(&dented, 1.0).is_none(), "a dented ball");
    let mut rng = SplitMix64::new(31);
    for (name, m) in [("sphere", &sphere), ("cube", &cube)] {
        let walk = HullWalk::of_convex(m, radius(m)).unwrap_or_else(|| panic!("{name} is convex"));
        assert!(!walk.is_empty());
        for i in 0..3000 {
            let d = Vector::from(rng.unit3());
            let (got, want) = (walk.local_support_point(d), walk.scan_support(d));
            assert!(
                (got.dot(d) - want.dot(d)).abs() <= 1e-12,
                "{name} direction {i}: walk {} scan {}",
                got.dot(d),
                want.dot(d)
            );
        }
    }
    // A convex target's queries go to its solid; the rook's to its triangles.
    assert!(Target::new(&sphere, &IDENTITY).unwrap().is_convex());
    assert!(!Target::new(&rook, &IDENTITY).unwrap().is_convex());
}

/// The distance queries' cutoff contract, on the paths that stop early (a
/// convex object's GJK, the environment's box pairs): at or below the cutoff
/// the distance is exact; beyond it, any lower bound above the cutoff. Brute
/// force: parry's distance to every triangle, or to every obstacle piece.
#[test]
fn distances_are_exact_up_to_the_cutoff_and_lower_bounds_beyond() {
    use parry3d_f64::query;
    let mut rng = SplitMix64::new(2112);
    let rot = |rng: &mut SplitMix64| {
        parry3d_f64::math::Rotation::from_axis_angle(
            grasplab::geom::v3(rng.unit3()),
            rng.range(0.0, PI),
        )
    };
    // Poses whose brute-force distance is within the cutoff, and beyond it.
    let (exact, beyond) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let check = |what: &str, got: f64, brute: f64, cutoff: f64| {
        let brute = brute.max(0.0);
        let within = if brute <= cutoff { &exact } else { &beyond };
        within.set(within.get() + 1);
        assert!(
            got <= brute + 1e-9 * (1.0 + brute),
            "{what}: {got} above the brute-force {brute}"
        );
        // GJK's relative tolerance (≈ 5e-8) bounds how far below it may be.
        if brute <= cutoff {
            assert!(
                (got - brute).abs() <= 1e-7 * (1.0 + brute),
                "{what}: {got}, brute force {brute}, cutoff {cutoff}"
            );
        } else {
            assert!(
                got > cutoff - 1e-9,
                "{what}: {got} at or below the cutoff {cutoff} (brute force {brute})"
            );
        }
    };
    let link = |rng: &mut SplitMix64| {
        if rng.next_f64() < 0.5 {
            ConvexShape::Cuboid {
                half: [
                    rng.range(0.3, 1.5),
                    rng.range(0.2, 0.6),
                    rng.range(0.2, 0.6),
                ],
            }
        } else {
            ConvexShape::RoundCuboid {
                half: [
                    rng.range(0.3, 1.5),
                    rng.range(0.2, 0.6),
                    rng.range(0.2, 0.6),
                ],
                radius: 0.15,
            }
        }
    };
    // A convex object (the thesis sphere, r = 4): its hull GJK.
    let mesh = TriMesh::load_stl(Path::new("objects/sphere.stl"), 1.0).unwrap();
    let target = Target::new(&mesh, &IDENTITY).unwrap();
    assert!(target.is_convex());
    for i in 0..120 {
        let b = body(link(&mut rng), [0.0; 3]);
        let pc = &b.pieces[0];
        let dir = rng.unit3();
        let r = rng.range(4.2, 7.0);
        let pose = Pose::from_parts(grasplab::geom::v3(dir.map(|c| c * r)), rot(&mut rng));
        let cutoff = rng.range(0.0, 1.5);
        let p = pose * pc.pose;
        let brute = brute_mesh_distance(&target, pc, &p);
        check(
            &format!("sphere pose {i}"),
            target.distance(&b, &pose, cutoff),
            brute,
            cutoff,
        );
    }
    // The environment: five boxes (plain and rounded) placed at random.
    let mut env = Environment::default();
    let mut placed = Vec::new();
    for _ in 0..5 {
        let at = [
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
        ];
        let pose = Pose::from_parts(grasplab::geom::v3(at), rot(&mut rng));
        let b = body(link(&mut rng), [0.0; 3]);
        placed.push((pose, b.clone()));
        env.push(pose, b);
    }
    for i in 0..400 {
        let b = body(link(&mut rng), [0.0; 3]);
        let at = [
            rng.range(-4.0, 4.0),
            rng.range(-4.0, 4.0),
            rng.range(-4.0, 4.0),
        ];
        let pose = Pose::from_parts(grasplab::geom::v3(at), rot(&mut rng));
        let cutoff = rng.range(0.0, 2.0);
        let pa = pose * b.pieces[0].pose;
        let brute = placed
            .iter()
            .map(|(ep, eb)| {
                let pb = ep * eb.pieces[0].pose;
                query::distance(
                    &pa,
                    b.pieces[0].shape.as_ref(),
                    &pb,
                    eb.pieces[0].shape.as_ref(),
                )
                .unwrap()
                .distance
                    - b.pieces[0].margin
                    - eb.pieces[0].margin
            })
            .fold(f64::INFINITY, f64::min);
        check(
            &format!("environment pose {i}"),
            env.distance(&b, &pose, cutoff),
            brute,
            cutoff,
        );
    }
    // Both regimes are reached.
    assert!(
        exact.get() >= 60 && beyond.get() >= 60,
        "{} exact, {} beyond",
        exact.get(),
        beyond.get()
    );
}

/// The sweep's look-ahead (a query beyond the clear interval, kept only when
/// its own clear interval reaches back) never steps over an obstacle: a box
/// link swept 170° about a hinge across a thin square plate (a closed slab
/// 0.02 thick, 3 × 3) placed at random on or off its path, 400 sweeps, two
/// links turning together in half of them — the same outcome as dense
/// stepping, and first contact within 1e-5 of it.
#[test]
fn the_sweeps_look_ahead_never_steps_over_a_thin_plate() {
    let mut rng = SplitMix64::new(77);
    let (mut hits, mut free) = (0, 0);
    for i in 0..400 {
        // The plate: a 3 × 3 square through a point 2–6 from the hinge, turned at random.
        let c = [
            rng.range(-6.0, 6.0),
            rng.range(-6.0, 6.0),
            rng.range(-1.0, 1.0),
        ];
        let (u, w) = (rng.unit3(), rng.unit3());
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        let ln = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let v = [
            (n[1] * u[2] - n[2] * u[1]) / ln,
            (n[2] * u[0] - n[0] * u[2]) / ln,
            (n[0] * u[1] - n[1] * u[0]) / ln,
        ];
        // A closed slab 0.02 thick (an open sheet has no inside to test).
        let corner = |a: f64, b: f64, e: f64| {
            [0, 1, 2].map(|k| c[k] + 1.5 * (a * u[k] + b * v[k]) + e * 0.01 * n[k] / ln)
        };
        let mut vertices = Vec::new();
        for e in [-1.0, 1.0] {
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                vertices.push(corner(a, b, e));
            }
        }
        // Bottom (0–3), top (4–7), sides; outward for a right-handed (u, v, n).
        let mut triangles = vec![[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7]];
        for k in 0..4u32 {
            let (p, q) = (k, (k + 1) % 4);
            triangles.push([p, q, q + 4]);
            triangles.push([p, q + 4, p + 4]);
        }
        let plate = TriMesh {
            vertices,
            triangles,
        };
        let target = Target::new(&plate, &IDENTITY).unwrap();
        // Links along +x from a hinge about z at the origin.
        let len = rng.range(3.0, 6.0);
        let a = body(
            ConvexShape::Cuboid {
                half: [len / 2.0, 0.15, 0.15],
            },
            [len / 2.0 + 0.5, 0.0, 0.0],
        );
        let b = body(
            ConvexShape::Cuboid {
                half: [0.5, 0.1, 0.1],
            },
            [len + 1.2, 0.3, 0.0],
        );
        let start = Pose::IDENTITY;
        let hinge = Hinge {
            point: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            slide: false,
        };
        let bodies: Vec<(&ConvexBody, Pose)> = if i % 2 == 0 {
            vec![(&a, start)]
        } else {
            vec![(&a, start), (&b, start)]
        };
        let angle = 170f64.to_radians();
        let res = sweep(&bodies, &hinge, angle, &target, &SweepOptions::default());
        let (flag, t) = dense(&bodies, &hinge, angle, &target, 2e-4);
        assert_eq!(res.flag, flag, "sweep {i}: {res:?}, dense {flag:?} at {t}");
        if flag == SweepFlag::TocFound {
            assert!(
                (res.t - t).abs() <= 1e-5,
                "sweep {i}: {} against {t}",
                res.t
            );
            hits += 1;
        } else if flag == SweepFlag::CollisionFree {
            free += 1;
        }
    }
    assert!(hits > 60 && free > 60, "{hits} contacts, {free} free");
}
