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
            let rate = origin_distance(&tip(&q[f]), &tip(&q2)) / h;
            if rate < 1e-9 {
                return q[f].clone();
            }
            let k = squeeze / rate;
            q[f].iter().zip(&d).map(|(a, b)| a + k * b / n).collect()
        })
        .collect()
}
