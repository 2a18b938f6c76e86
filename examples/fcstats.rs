use grasplab::convex::{largest_ball, HullOptions};
use grasplab::mechanics::quality::force_closure_points;
use grasplab::mechanics::samples::sphere_grasp;
use grasplab::mechanics::{ConeSpec, TorqueScale, WrenchSpace};
fn main() {
    for n in [3, 5, 10, 20] {
        for seed in 1..6 {
            let cs = sphere_grasp(seed, n, 5.0, 0.3, 0.5, 0.2);
            let ws = WrenchSpace::new(&cs, ConeSpec::pf(8), [0.0; 3], TorqueScale::MaxRadius, None)
                .unwrap();
            let p = ws.points();
            let f = force_closure_points(&p);
            let b = largest_ball(&p, HullOptions::default()).unwrap();
            let t = std::time::Instant::now();
            for _ in 0..100 {
                largest_ball(&p, HullOptions::default()).unwrap();
            }
            let el = t.elapsed().as_secs_f64() * 1e4;
            println!("n={n} seed={seed} fc={} ray={} gjk={} | ball added={} facets={} q={} jog={} {el:.1}us", f.force_closure, f.ray_iterations, f.gjk_iterations, b.points_added, b.facets, b.support_queries, b.joggled);
        }
    }
}
