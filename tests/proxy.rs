//! The object's physics proxy (`physics::proxy`): the deviation it reports
//! is what an independent, denser measurement finds — exactly for a ball
//! and a simplified hull, within the bound for a simplified mesh — and
//! within the bound (1 % of the object's size); a fork of a world steps
//! bit-identically to the world it was forked from.

use grasplab::model::kinematics::IDENTITY;
use grasplab::model::shape::ConvexShape;
use grasplab::model::TriMesh;
use grasplab::physics::proxy::{Proxy, ProxyKind};
use grasplab::physics::{BodyKind, Material, World, WorldSettings};
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{ConvexPolyhedron, TriMeshFlags};
use std::path::Path;

fn v(p: [f64; 3]) -> Vector {
    Vector::new(p[0], p[1], p[2])
}

/// Points on a mesh: its vertices and 10 barycentric points per triangle.
fn dense(m: &TriMesh) -> Vec<Vector> {
    let mut out: Vec<Vector> = m.vertices.iter().map(|p| v(*p)).collect();
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| v(m.vertices[i as usize]));
        for (x, y) in [
            (1.0, 1.0),
            (2.0, 1.0),
            (1.0, 2.0),
            (4.0, 1.0),
            (1.0, 4.0),
            (3.0, 3.0),
            (0.5, 0.5),
            (5.0, 0.5),
            (0.5, 5.0),
            (2.0, 2.0),
        ] {
            let z = 6.0 - x - y;
            out.push((a * x + b * y + c * z) / 6.0);
        }
    }
    out
}

fn parry(m: &TriMesh) -> parry3d_f64::shape::TriMesh {
    parry3d_f64::shape::TriMesh::with_flags(
        m.vertices.iter().map(|p| v(*p)).collect(),
        m.triangles.clone(),
        TriMeshFlags::FIX_INTERNAL_EDGES | TriMeshFlags::ORIENTED,
    )
    .unwrap()
}

#[test]
fn the_sphere_is_a_ball_within_its_reported_deviation() {
    let m = TriMesh::load(Path::new("objects/sphere.stl"), 1.0).unwrap();
    let p = Proxy::of(&m, 0.01);
    assert_eq!(p.kind, ProxyKind::Ball, "{p:?}");
    let ConvexShape::Ball { radius } = p.pieces[0].shape else {
        panic!("{p:?}")
    };
    let c = [0, 1, 2].map(|k| p.pieces[0].pose[k][3]);
    // Every point of the mesh's surface is within the deviation of the
    // ball's surface (and the nearest surface point of the mesh to the
    // centre is as far inside as the farthest vertex is outside).
    let worst = dense(&m)
        .iter()
        .map(|q| ((*q - v(c)).length() - radius).abs())
        .fold(0.0, f64::max);
    assert!(worst <= p.deviation + 1e-12, "{worst} > {}", p.deviation);
    assert!(worst >= 0.5 * p.deviation, "{worst} vs {}", p.deviation);
    assert!(p.deviation <= p.bound, "{p:?}");
    // 1 % of the sphere's 8-unit size.
    assert!((p.bound - 0.08).abs() < 1e-3, "{p:?}");
}

#[test]
fn a_convex_ellipsoid_is_a_simplified_hull_whose_deviation_is_exact() {
    let mut m = TriMesh::uv_sphere(1.0, 48, 24);
    for p in &mut m.vertices {
        p[0] *= 3.0;
        p[1] *= 2.0;
    }
    assert!(m.is_convex());
    let p = Proxy::of(&m, 0.01);
    assert_eq!(p.kind, ProxyKind::Hull, "{p:?}");
    assert!(
        p.vertices < m.vertices.len() / 2,
        "{} of {}",
        p.vertices,
        m.vertices.len()
    );
    let ConvexShape::Hull { points } = &p.pieces[0].shape else {
        panic!()
    };
    let hull =
        ConvexPolyhedron::from_convex_hull(&points.iter().map(|q| v(*q)).collect::<Vec<_>>())
            .unwrap();
    // The hull lies inside the solid: the largest distance of the mesh's
    // points to it is the Hausdorff distance, and it is the one reported
    // (attained at a vertex: the dense samples find no more).
    let worst = dense(&m)
        .iter()
        .map(|q| hull.distance_to_local_point(*q, true))
        .fold(0.0, f64::max);
    assert!(
        (worst - p.deviation).abs() <= 1e-12,
        "{worst} vs {}",
        p.deviation
    );
    assert!(p.deviation <= p.bound && p.deviation > 0.0, "{p:?}");
    let surface = parry(&m);
    for q in points {
        assert!(surface.distance_to_local_point(v(*q), false) < 1e-9);
    }
}

#[test]
fn the_rook_is_a_simplified_mesh_within_the_bound() {
    let m = TriMesh::load(Path::new("objects/rook.stl"), 1.0).unwrap();
    assert!(!m.is_convex());
    let p = Proxy::of(&m, 0.01);
    assert_eq!(p.kind, ProxyKind::Mesh, "{p:?}");
    let s = p.mesh.as_ref().unwrap();
    assert!(
        s.triangles.len() * 4 < m.triangles.len(),
        "{} of {}",
        s.triangles.len(),
        m.triangles.len()
    );
    // Denser samples both ways than the proxy's own: within the bound, and
    // not far beyond what it reports (it samples vertices, edge midpoints and
    // centroids).
    let (ms, ss) = (parry(&m), parry(s));
    let a = dense(&m)
        .iter()
        .map(|q| ss.distance_to_local_point(*q, false))
        .fold(0.0, f64::max);
    let b = dense(s)
        .iter()
        .map(|q| ms.distance_to_local_point(*q, false))
        .fold(0.0, f64::max);
    let worst = a.max(b);
    assert!(worst <= p.bound, "{worst} > bound {}", p.bound);
    assert!(
        worst <= 1.25 * p.deviation,
        "{worst} vs reported {}",
        p.deviation
    );
    assert!(
        worst >= p.deviation - 1e-12,
        "{worst} vs reported {}",
        p.deviation
    );
}

#[test]
fn a_fork_steps_bit_identically_to_its_original() {
    let mut w = World::new(WorldSettings::cm());
    let mat = Material {
        density: 1.0,
        friction: 0.5,
        restitution: 0.0,
        angular_damping: 0.0,
        mass: None,
    };
    let floor = TriMesh::cuboid(40.0, 40.0, 2.0);
    let mut placed = floor.clone();
    placed.transform(&grasplab::model::kinematics::translation(0.0, 0.0, -1.0));
    w.add_trimesh("floor", &placed, &IDENTITY, BodyKind::Static, mat)
        .unwrap();
    let rook = TriMesh::load(Path::new("objects/rook.stl"), 1.0).unwrap();
    let proxy = Proxy::of(&rook, 0.01);
    let mut ids = Vec::new();
    for k in 0..3 {
        let pose = grasplab::model::kinematics::translation(
            3.0 * k as f64,
            0.5 * k as f64,
            6.0 + 7.0 * k as f64,
        );
        ids.push(
            w.add_proxy(
                &format!("rook{k}"),
                &rook,
                &proxy,
                &pose,
                BodyKind::Dynamic,
                mat,
            )
            .unwrap(),
        );
    }
    // Falling, colliding, coming to rest: the fork and the original agree
    // to the bit at every step.
    for _ in 0..60 {
        w.step().unwrap();
    }
    let mut f = w.fork();
    for _ in 0..120 {
        w.step().unwrap();
        f.step().unwrap();
        for &i in &ids {
            assert_eq!(w.pose(i), f.pose(i));
            assert_eq!(w.velocity(i), f.velocity(i));
        }
    }
    assert!(w.pose(ids[2])[2][3] < 13.0, "the top rook fell");
}

/// The validation holds the proxy within the squeeze as well as 1 % of the
/// object's size: the 22 cm rabbit's 1 % (2.2 mm) is cut to the 1 mm
/// squeeze, the proxy built is within it and the report says so; with the
/// cap off the bound is 1 % again and the proxy lies farther off than the
/// squeeze. The outcome: the Three Finger hand's planned rabbit grasps that
/// hold on the exact mesh hold on the capped proxy, where the uncapped one
/// (fingers pressing 1 mm into a surface up to 2 mm away) drops them.
#[test]
fn the_proxy_stays_within_the_squeeze() {
    use grasplab::synthesis::planner::{PlanSettings, Planner};
    use grasplab::validate::{validate_all, Protocol, Validator};
    let hand =
        grasplab::model::hand::Hand::load(Path::new("hands/three_finger.ron"), None).unwrap();
    let rabbit = TriMesh::load(Path::new("objects/rabbit.stl"), 1.0).unwrap();
    let size = grasplab::physics::proxy::size_of(&rabbit);
    assert!(size > 20.0, "{size}");
    // Centimetres: the 1 mm squeeze is 0.1 units.
    let capped = Validator::new(&hand, &rabbit);
    let p = &capped.proxy;
    assert_eq!(p.kind, ProxyKind::Mesh, "{p:?}");
    assert!((p.bound - 0.1).abs() < 1e-12, "{}", p.bound);
    assert!(p.deviation <= p.bound, "{} > {}", p.deviation, p.bound);
    let report = grasplab::validate::proxy_report(p, 100.0);
    assert!(
        (report["bound"].as_f64().unwrap() - 0.001).abs() < 1e-12,
        "{report}"
    );
    let open = Validator::new(&hand, &rabbit).protocol(Protocol {
        proxy_squeeze_fraction: 0.0,
        ..Default::default()
    });
    let q = &open.proxy;
    assert!(
        (q.bound - 0.01 * size).abs() < 1e-9,
        "{} vs {size}",
        q.bound
    );
    assert!(q.deviation > 0.1, "{q:?}");
    let exact = Validator::new(&hand, &rabbit).protocol(Protocol {
        exact_geometry: true,
        ..Default::default()
    });

    let plan = Planner::new(&hand, &rabbit)
        .settings(PlanSettings {
            attempts: 64,
            grasps: 64,
            ..Default::default()
        })
        .run(2)
        .unwrap();
    let grasps = plan.grasps;
    assert!(grasps.len() >= 10, "{} grasps", grasps.len());
    let held = |v: &Validator| -> Vec<bool> {
        validate_all(v, &grasps, 2)
            .iter()
            .map(|o| o.success)
            .collect()
    };
    let (on_exact, on_capped, on_open) = (held(&exact), held(&capped), held(&open));
    let count = |h: &[bool]| h.iter().filter(|&&x| x).count();
    let both = on_exact
        .iter()
        .zip(&on_capped)
        .filter(|(a, b)| **a && **b)
        .count();
    assert!(count(&on_exact) >= 3, "exact {on_exact:?}");
    assert!(both >= 3, "exact {on_exact:?} capped {on_capped:?}");
    assert!(
        count(&on_open) < both,
        "uncapped {on_open:?} capped {on_capped:?}"
    );
}
