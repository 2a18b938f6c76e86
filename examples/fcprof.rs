use grasplab::mechanics::quality::force_closure_points;
use grasplab::mechanics::samples::sphere_grasp;
use grasplab::mechanics::{ConeSpec, TorqueScale, WrenchSpace};
fn main() {
    let cs = sphere_grasp(1, 20, 5.0, 0.3, 0.5, 0.2);
    let ws =
        WrenchSpace::new(&cs, ConeSpec::pf(8), [0.0; 3], TorqueScale::MaxRadius, None).unwrap();
    let p = ws.points();
    let mut c = 0;
    for _ in 0..20000 {
        c += force_closure_points(&p).force_closure as usize;
    }
    println!("{c}");
}
