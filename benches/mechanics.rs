//! Criterion benchmarks of the mechanics issue: ε by the full hull and by the
//! incremental largest ball, and force closure by ray shooting, on seeded random
//! force-closure grasps on a sphere (radius 5, normals tilted ≤ 0.3 rad, μ 0.5,
//! γ 0.2, torque scale = max radius). Results: BENCHMARKS.md.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use grasplab::convex::{convex_hull, largest_ball, HullOptions, PointSet};
use grasplab::mechanics::quality::force_closure_points;
use grasplab::mechanics::samples::sphere_grasp;
use grasplab::mechanics::{ConeSpec, ContactModel, TorqueScale, WrenchSpace};
use std::time::Duration;

/// The first seed (from 1) whose grasp is force closure, and its wrench points.
pub fn fc_grasp(n: usize, spec: ConeSpec) -> (u64, PointSet) {
    for seed in 1.. {
        let cs = sphere_grasp(seed, n, 5.0, 0.3, 0.5, 0.2);
        let ws = WrenchSpace::new(&cs, spec, [0.0; 3], TorqueScale::MaxRadius, None).unwrap();
        let pts = ws.points();
        if force_closure_points(&pts).force_closure {
            return (seed, pts);
        }
    }
    unreachable!()
}

fn cases() -> Vec<(String, PointSet)> {
    let mut v = Vec::new();
    for n in [3, 5, 10, 20] {
        let (_, p) = fc_grasp(n, ConeSpec::pf(8));
        v.push((format!("PF_m8/{n}"), p));
    }
    for n in [3, 10, 20] {
        let spec = ConeSpec {
            model: ContactModel::SfcE,
            edges: 8,
            q: 2,
        };
        let (_, p) = fc_grasp(n, spec);
        v.push((format!("SFCE_K8_Q2/{n}"), p));
    }
    v
}

fn bench(c: &mut Criterion) {
    let cases = cases();
    let mut g = c.benchmark_group("epsilon_incremental");
    for (name, pts) in &cases {
        g.bench_with_input(BenchmarkId::from_parameter(name), pts, |b, p| {
            b.iter(|| {
                largest_ball(black_box(p), HullOptions::default())
                    .unwrap()
                    .epsilon
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("force_closure_ray");
    for (name, pts) in &cases {
        g.bench_with_input(BenchmarkId::from_parameter(name), pts, |b, p| {
            b.iter(|| force_closure_points(black_box(p)).force_closure)
        });
    }
    g.finish();
    let mut g = c.benchmark_group("epsilon_full_hull");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    for (name, pts) in &cases {
        g.bench_with_input(BenchmarkId::from_parameter(name), pts, |b, p| {
            b.iter(|| {
                convex_hull(black_box(p), HullOptions::default())
                    .unwrap()
                    .epsilon()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
