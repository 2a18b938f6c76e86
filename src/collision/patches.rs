//! Flat contact patches reduced to the corners of their convex hull.

use crate::geom::{cross, dot, normalize};

/// Most corners kept of one flat contact patch.
pub const MAX_PATCH_CORNERS: usize = 8;

/// Merges flat patches: contacts sharing one normal (within 1e-6) are replaced by
/// the corners of their convex hull in the contact plane (interior points of a
/// flat patch add no wrench outside the hull of the corners' wrenches), at most
/// [`MAX_PATCH_CORNERS`] of them.
pub(crate) fn reduce_patches(cs: Vec<([f64; 3], [f64; 3])>) -> Vec<([f64; 3], [f64; 3])> {
    let mut out: Vec<([f64; 3], [f64; 3])> = Vec::new();
    let mut used = vec![false; cs.len()];
    for i in 0..cs.len() {
        if used[i] {
            continue;
        }
        let n = cs[i].1;
        let group: Vec<usize> = (i..cs.len())
            .filter(|&j| !used[j] && (0..3).all(|k| (cs[j].1[k] - n[k]).abs() < 1e-6))
            .collect();
        for &j in &group {
            used[j] = true;
        }
        if group.len() <= 3 {
            out.extend(group.iter().map(|&j| cs[j]));
            continue;
        }
        // Plane basis.
        let a = if n[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let u = normalize(cross(n, a));
        let v = cross(n, u);
        let mut pts: Vec<(f64, f64, usize)> = group
            .iter()
            .map(|&j| {
                let p = cs[j].0;
                (dot(p, u), dot(p, v), j)
            })
            .collect();
        pts.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        // Andrew's monotone chain.
        let turn = |o: &(f64, f64, usize), a: &(f64, f64, usize), b: &(f64, f64, usize)| {
            (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
        };
        let mut hull: Vec<(f64, f64, usize)> = Vec::new();
        for p in pts.iter().chain(pts.iter().rev().skip(1)) {
            while hull.len() >= 2 && turn(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 1e-12
            {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
        // At most MAX_PATCH_CORNERS corners, evenly spaced along the hull (an inner
        // approximation of a round patch: ε is then a lower bound).
        if hull.len() > MAX_PATCH_CORNERS {
            let n = hull.len();
            hull = (0..MAX_PATCH_CORNERS)
                .map(|k| hull[k * n / MAX_PATCH_CORNERS])
                .collect();
        }
        let mut idx: Vec<usize> = hull.iter().map(|h| h.2).collect();
        idx.sort_unstable();
        idx.dedup();
        out.extend(idx.iter().map(|&j| cs[j]));
    }
    out
}
