//! Ranking and distinctness: force-closure grasps by decreasing ε (ties:
//! lower attempt index first), each kept only when its palm pose differs
//! from every grasp kept before it.

use crate::geom::norm;
use crate::model::kinematics::Mat4;

/// The rotation angle between two poses' orientations, degrees.
pub fn angle_between(a: &Mat4, b: &Mat4) -> f64 {
    let mut tr = 0.0;
    for i in 0..3 {
        for k in 0..3 {
            tr += a[k][i] * b[k][i];
        }
    }
    ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Whether two palm poses are one grasp: closer than `min_distance` and
/// turned by less than `min_angle_deg`.
pub fn same_grasp(p: &Mat4, q: &Mat4, min_distance: f64, min_angle_deg: f64) -> bool {
    let d = norm([0, 1, 2].map(|i| p[i][3] - q[i][3]));
    d < min_distance && angle_between(p, q) < min_angle_deg
}

/// A candidate for ranking: ε, attempt index and palm pose.
#[derive(Debug, Clone, Copy)]
pub struct Candidate {
    /// ε of the grasp.
    pub epsilon: f64,
    /// Attempt index.
    pub attempt: usize,
    /// Palm pose (object frame).
    pub palm: Mat4,
}

/// The indices (into `candidates`) of at most `wanted` distinct grasps, best
/// first: sorted by decreasing ε, then attempt index; each taken unless it is
/// [`same_grasp`] as one taken before.
pub fn distinct(
    candidates: &[Candidate],
    wanted: usize,
    min_distance: f64,
    min_angle_deg: f64,
) -> Vec<usize> {
    let mut by_rank: Vec<usize> = (0..candidates.len()).collect();
    by_rank.sort_by(|&a, &b| {
        let (a, b) = (&candidates[a], &candidates[b]);
        b.epsilon
            .total_cmp(&a.epsilon)
            .then(a.attempt.cmp(&b.attempt))
    });
    let mut kept: Vec<usize> = Vec::new();
    for i in by_rank {
        if kept.len() >= wanted {
            break;
        }
        let p = &candidates[i].palm;
        if !kept
            .iter()
            .any(|&k| same_grasp(p, &candidates[k].palm, min_distance, min_angle_deg))
        {
            kept.push(i);
        }
    }
    kept
}
