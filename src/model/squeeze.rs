//! The squeeze: a grasp's joint values pushed a little further along each
//! finger's closing direction, so the fingers press on the object (task
//! scenes and validation close onto it).

use super::hand::Hand;
use super::kinematics::origin_distance;

/// Joint values `q` pushed further along each used finger's closing direction
/// (`q − open`) until its fingertip (last joint frame origin) has travelled
/// `squeeze` length units (first-order; unused fingers unchanged).
pub fn squeezed(hand: &Hand, open: &[Vec<f64>], q: &[Vec<f64>], squeeze: f64) -> Vec<Vec<f64>> {
    let palm = crate::model::kinematics::IDENTITY;
    hand.fingers
        .iter()
        .enumerate()
        .map(|(f, fin)| {
            let d: Vec<f64> = q[f].iter().zip(&open[f]).map(|(a, b)| a - b).collect();
            let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            if n < 1e-9 || squeeze == 0.0 {
                return q[f].clone();
            }
            let tip = |qq: &[f64]| fin.frames(&palm, qq).last().copied().unwrap_or(palm);
            let h = 1e-4;
            let q2: Vec<f64> = q[f].iter().zip(&d).map(|(a, b)| a + h * b / n).collect();
            let mut rate = origin_distance(&tip(&q[f]), &tip(&q2)) / h;
            if rate < 1e-9 {
                // The last frame does not move (a finger of one revolute
                // joint: its frame sits on its own axis — robosuite's
                // Robotiq 85 and 140 inner knuckles): the centre of the last
                // link with collision geometry travels instead.
                rate = fin
                    .links
                    .iter()
                    .rposition(|l| !l.collision.is_empty())
                    .map_or(0.0, |l| {
                        let (lo, hi) = fin.links[l].mesh.bbox();
                        let c = [
                            0.5 * (lo[0] + hi[0]),
                            0.5 * (lo[1] + hi[1]),
                            0.5 * (lo[2] + hi[2]),
                        ];
                        let at =
                            |qq: &[f64]| crate::geom::transform_point(&fin.frames(&palm, qq)[l], c);
                        crate::geom::norm(crate::geom::sub(at(&q[f]), at(&q2))) / h
                    });
            }
            if rate < 1e-9 {
                return q[f].clone();
            }
            let k = squeeze / rate;
            q[f].iter().zip(&d).map(|(a, b)| a + k * b / n).collect()
        })
        .collect()
}
