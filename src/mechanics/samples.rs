//! Seeded random grasps for tests and benchmarks (deterministic: same seed,
//! same grasp on every machine).

use super::contact::Contact;
use crate::util::SplitMix64;

/// `n` contacts at uniformly random points of a sphere of `radius` about the
/// origin, with inward normals tilted away from the centre by up to
/// `max_tilt` radians (0: normals through the centre), friction `mu`, spin `gamma`.
pub fn sphere_grasp(
    seed: u64,
    n: usize,
    radius: f64,
    max_tilt: f64,
    mu: f64,
    gamma: f64,
) -> Vec<Contact> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let u = rng.unit3();
            let p = [radius * u[0], radius * u[1], radius * u[2]];
            let inward = [-u[0], -u[1], -u[2]];
            let n = if max_tilt > 0.0 {
                // Tilt by a random angle about a random tangent axis.
                let a = rng.unit3();
                let ad = a[0] * u[0] + a[1] * u[1] + a[2] * u[2];
                let mut t = [a[0] - ad * u[0], a[1] - ad * u[1], a[2] - ad * u[2]];
                let tl = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt().max(1e-12);
                t.iter_mut().for_each(|x| *x /= tl);
                let ang = rng.range(0.0, max_tilt);
                let (s, c) = ang.sin_cos();
                [
                    c * inward[0] + s * t[0],
                    c * inward[1] + s * t[1],
                    c * inward[2] + s * t[2],
                ]
            } else {
                inward
            };
            Contact {
                p,
                n,
                t: None,
                mu,
                gamma,
            }
        })
        .collect()
}
