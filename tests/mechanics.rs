//! Grasp mechanics against known results (thesis Ch. 3).

use grasplab::mechanics::samples::sphere_grasp;
use grasplab::mechanics::{
    evaluate, force_closure, ConeSpec, Contact, ContactModel, QualityOptions, TorqueScale,
    WrenchSpace,
};

fn c(p: [f64; 3], n: [f64; 3], mu: f64, gamma: f64) -> Contact {
    Contact {
        p,
        n,
        t: None,
        mu,
        gamma,
    }
}

fn spec(model: ContactModel, edges: usize) -> ConeSpec {
    ConeSpec { model, edges, q: 2 }
}

fn quality(cs: &[Contact], sp: ConeSpec, ts: TorqueScale) -> grasplab::mechanics::Quality {
    let ws = WrenchSpace::new(cs, sp, [0.0; 3], ts, None).unwrap();
    evaluate(&ws, QualityOptions::default()).unwrap()
}

fn cube_face_centres() -> Vec<Contact> {
    let mut v = Vec::new();
    for k in 0..3 {
        for s in [1.0, -1.0] {
            let mut p = [0.0; 3];
            p[k] = s;
            let mut n = [0.0; 3];
            n[k] = -s;
            v.push(c(p, n, 0.0, 0.0));
        }
    }
    v
}

/// Seven frictionless contacts on the faces of the cube [-1, 1]^3 (found by a
/// seeded search, verified here by ray shooting, the full hull, and in
/// `crosscheck.rs` by LP and brute force).
pub fn seven_frictionless() -> Vec<Contact> {
    let raw: [([f64; 3], [f64; 3]); 7] = [
        ([1.0, -0.1, -0.3], [-1.0, 0.0, 0.0]),
        ([-1.0, 0.4, 0.0], [1.0, 0.0, 0.0]),
        ([-0.8, 1.0, -0.3], [0.0, -1.0, 0.0]),
        ([0.4, -1.0, 0.1], [0.0, 1.0, 0.0]),
        ([-0.1, -0.4, 1.0], [0.0, 0.0, -1.0]),
        ([-0.2, 0.4, -1.0], [0.0, 0.0, 1.0]),
        ([0.6, -0.7, -1.0], [0.0, 0.0, 1.0]),
    ];
    raw.iter().map(|&(p, n)| c(p, n, 0.0, 0.0)).collect()
}

#[test]
fn six_frictionless_face_centres_are_not_force_closure() {
    let q = quality(
        &cube_face_centres(),
        spec(ContactModel::Fpc, 8),
        TorqueScale::None,
    );
    assert!(!q.force_closure);
    assert_eq!(q.epsilon, 0.0);
    assert_eq!(q.rank, 3); // no torques at all
}

#[test]
fn seven_well_placed_frictionless_contacts_are_force_closure() {
    let cs = seven_frictionless();
    let q = quality(&cs, spec(ContactModel::Fpc, 8), TorqueScale::None);
    assert!(q.force_closure);
    assert!(q.epsilon > 0.05, "ε = {}", q.epsilon);
    assert!(q.volume.unwrap() > 0.0);
    // Six frictionless contacts can never be force closure in 3-D: drop any one.
    for skip in 0..7 {
        let sub: Vec<Contact> = cs
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != skip)
            .map(|(_, c)| c.clone())
            .collect();
        let q = quality(&sub, spec(ContactModel::Fpc, 8), TorqueScale::None);
        assert!(
            !q.force_closure && q.epsilon == 0.0,
            "without contact {skip}"
        );
    }
}

fn tetrahedral(mu: f64) -> Vec<Contact> {
    let s = 1.0 / 3f64.sqrt();
    [
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ]
    .iter()
    .map(|v| {
        let p = [v[0] * s, v[1] * s, v[2] * s];
        c(p, [-p[0], -p[1], -p[2]], mu, 0.0)
    })
    .collect()
}

#[test]
fn four_tetrahedral_contacts_close_with_friction_only() {
    let q = quality(
        &tetrahedral(0.5),
        spec(ContactModel::Pf, 8),
        TorqueScale::None,
    );
    assert!(q.force_closure && q.epsilon > 0.0);
    let q = quality(
        &tetrahedral(0.0),
        spec(ContactModel::Fpc, 8),
        TorqueScale::None,
    );
    assert!(!q.force_closure && q.epsilon == 0.0);
}

#[test]
fn two_antipodal_contacts_need_soft_fingers() {
    for mu in [0.1, 0.3, 0.5, 1.0, 2.0, 10.0] {
        let cs = vec![
            c([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], mu, 0.2),
            c([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], mu, 0.2),
        ];
        let q = quality(&cs, spec(ContactModel::Pf, 8), TorqueScale::None);
        assert!(!q.force_closure, "PF antipodal μ={mu}");
        assert_eq!(q.rank, 5, "rotation about the contact axis is free");
        for model in [ContactModel::SfcL, ContactModel::SfcE] {
            let q = quality(&cs, spec(model, 8), TorqueScale::None);
            assert!(
                q.force_closure && q.epsilon > 0.0,
                "{model} antipodal μ={mu}"
            );
        }
    }
}

/// Rotation matrix from axis-angle.
fn rot(axis: [f64; 3], ang: f64) -> [[f64; 3]; 3] {
    let l = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let (x, y, z) = (axis[0] / l, axis[1] / l, axis[2] / l);
    let (s, c) = ang.sin_cos();
    let t = 1.0 - c;
    [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]
}
fn apply(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

#[test]
fn closure_and_epsilon_are_invariant_under_rigid_motion() {
    let models = [
        ContactModel::Fpc,
        ContactModel::Pf,
        ContactModel::SfcL,
        ContactModel::SfcE,
    ];
    let mut fc_seen = 0;
    for seed in 0..40u64 {
        let model = models[seed as usize % 4];
        let n = if model == ContactModel::Fpc {
            9
        } else {
            3 + seed as usize % 3
        };
        let cs = sphere_grasp(seed, n, 2.0, 0.5, 0.6, 0.1);
        let sp = spec(model, 6);
        let center = [0.1, -0.2, 0.3];
        let ws = WrenchSpace::new(&cs, sp, center, TorqueScale::MaxRadius, None).unwrap();
        let q0 = evaluate(&ws, QualityOptions::default()).unwrap();
        let r = rot([0.3, -1.0, 0.7], 0.3 + seed as f64);
        let tr = [5.0, -3.0, 2.0];
        // Move contacts, their frames' t1 (so the cone phase moves too), and the center.
        let moved: Vec<Contact> = cs
            .iter()
            .zip(&ws.sets)
            .map(|(c, set)| {
                let p = apply(&r, c.p);
                Contact {
                    p: [p[0] + tr[0], p[1] + tr[1], p[2] + tr[2]],
                    n: apply(&r, c.n),
                    t: Some(apply(&r, set.frame.t1)),
                    mu: c.mu,
                    gamma: c.gamma,
                }
            })
            .collect();
        let mc = apply(&r, center);
        let mc = [mc[0] + tr[0], mc[1] + tr[1], mc[2] + tr[2]];
        let ws1 = WrenchSpace::new(&moved, sp, mc, TorqueScale::MaxRadius, None).unwrap();
        let q1 = evaluate(&ws1, QualityOptions::default()).unwrap();
        assert_eq!(q0.force_closure, q1.force_closure, "seed {seed}");
        assert!(
            (q0.epsilon - q1.epsilon).abs() <= 1e-9 * q0.epsilon.max(1e-6),
            "seed {seed}"
        );
        assert!(
            (q0.volume.unwrap() - q1.volume.unwrap()).abs() <= 1e-7 * q0.volume.unwrap().max(1e-9)
        );
        assert!((ws.torque_scale - ws1.torque_scale).abs() < 1e-12);
        fc_seen += q0.force_closure as usize;
    }
    assert!(
        fc_seen >= 10,
        "the test set must contain force-closure grasps ({fc_seen})"
    );
}

#[test]
fn epsilon_grows_with_friction_and_cone_refinement() {
    let mut fc_seen = 0;
    for seed in 100..160u64 {
        let base = sphere_grasp(seed, 4, 1.0, 0.4, 0.2, 0.0);
        let eps_at = |mu: f64, m: usize| {
            let cs: Vec<Contact> = base.iter().map(|c| Contact { mu, ..c.clone() }).collect();
            quality(&cs, spec(ContactModel::Pf, m), TorqueScale::None).epsilon
        };
        let mut prev = 0.0;
        for mu in [0.1, 0.2, 0.4, 0.8, 1.6] {
            let e = eps_at(mu, 8);
            assert!(e >= prev - 1e-12, "seed {seed}: ε({mu}) = {e} < {prev}");
            prev = e;
        }
        fc_seen += (prev > 0.0) as usize;
        for m in [3, 4, 6, 8] {
            let (e1, e2) = (eps_at(0.5, m), eps_at(0.5, 2 * m));
            assert!(
                e2 >= e1 - 1e-12,
                "seed {seed}: ε(m={m}) = {e1} > ε(2m) = {e2}"
            );
        }
    }
    assert!(fc_seen > 10);
}

#[test]
fn torque_scale_is_explicit_and_reported() {
    let cs = sphere_grasp(5, 4, 3.0, 0.3, 0.5, 0.0);
    let none = WrenchSpace::new(
        &cs,
        spec(ContactModel::Pf, 8),
        [0.0; 3],
        TorqueScale::None,
        None,
    )
    .unwrap();
    let rad = WrenchSpace::new(
        &cs,
        spec(ContactModel::Pf, 8),
        [0.0; 3],
        TorqueScale::MaxRadius,
        None,
    )
    .unwrap();
    let obj = WrenchSpace::new(
        &cs,
        spec(ContactModel::Pf, 8),
        [0.0; 3],
        TorqueScale::MaxRadius,
        Some(4.5),
    )
    .unwrap();
    assert_eq!(none.torque_scale, 1.0);
    assert!((rad.torque_scale - 3.0).abs() < 1e-12);
    assert_eq!(obj.torque_scale, 4.5);
    // Forces unchanged, torques divided by s.
    let (a, b) = (none.sets[0].wrenches[3], rad.sets[0].wrenches[3]);
    assert_eq!(a[..3], b[..3]);
    assert!((a[4] / 3.0 - b[4]).abs() < 1e-12);
    assert!(force_closure(&rad).rank == 6);
}

#[test]
fn cone_wrenches_are_the_grasp_map_applied_to_the_edges() {
    use grasplab::mechanics::{cone_edges, grasp_map, WrenchSet};
    let contact = Contact {
        p: [0.3, -1.2, 2.0],
        n: [0.2, 0.9, -0.4],
        t: None,
        mu: 0.7,
        gamma: 0.15,
    };
    let center = [0.5, 0.1, -0.2];
    for model in [
        ContactModel::Fpc,
        ContactModel::Pf,
        ContactModel::SfcL,
        ContactModel::SfcE,
    ] {
        let sp = spec(model, 5);
        let g = grasp_map(&contact, model, center, 2.0).unwrap(); // columns of G_i (eq. 3.4)
        let set = WrenchSet::new(&contact, sp, center, 2.0).unwrap();
        let edges = cone_edges(sp, contact.mu, contact.gamma);
        assert_eq!(set.wrenches.len(), edges.len());
        for (w, e) in set.wrenches.iter().zip(&edges) {
            let comps = [e[0], e[1], e[2], e[3]];
            let mut gw = [0.0; 6];
            for (col, &f) in g.iter().zip(&comps) {
                for k in 0..6 {
                    gw[k] += col[k] * f;
                }
            }
            for k in 0..6 {
                assert!((gw[k] - w[k]).abs() < 1e-12, "{model}: G·f ≠ w");
            }
        }
        // Every edge has unit normal component: f·n = 1.
        let n = set.frame.n;
        for w in &set.wrenches {
            assert!((w[0] * n[0] + w[1] * n[1] + w[2] * n[2] - 1.0).abs() < 1e-12);
        }
    }
}
