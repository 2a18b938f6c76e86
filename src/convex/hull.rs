//! Convex hulls in N dimensions (thesis §4.4) and the hull-free largest-ball
//! computation that the quality measure of §3.4 needs.
//!
//! Written by hand: `chull` panics above 3-D, and the `qhull` bindings need
//! libclang at build time (see `shared/guide/dependency-facts.md`). Both
//! algorithms here share one incremental simplicial [`Polytope`]
//! (beneath–beyond insertion with facet adjacency):
//!
//! * [`convex_hull`] — Quickhull with outside sets: the full facet list with
//!   unit normals, offsets, neighbours and the volume.
//! * [`largest_ball`] — an *expanding polytope*: starting from a simplex of the
//!   input, repeatedly take the facet closest to the origin, add the input's
//!   support point along its normal, and stop when no point lies beyond it.
//!   The inner polytope is always inside `conv(P)`, so its smallest facet
//!   offset never exceeds the true ε, and at the stop that facet's plane
//!   supports `conv(P)`: the result is exact (to the tolerance) while only the
//!   region near the origin is ever refined.
//!
//! Robustness: visibility uses a tolerance `tol = 1e-12 · max|coordinate|`;
//! sets of affine rank < d are reported as not full-dimensional (never a
//! crash); if finite precision ever breaks the facet topology, the build is
//! retried on a deterministically joggled copy of the input (Qhull's `QJ`
//! idea) with amplitudes 1e-11 … 1e-8 of the scale.

use super::linalg::{det_in_place, dot, hyperplane_normal, norm, MAX_DIM};
use super::support::PointSet;
use crate::util::SplitMix64;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The ridges of the facets one insertion creates, waiting for their
/// partner: an open-addressing table keyed by the ridge's `d − 2` vertices
/// other than the new point (every such ridge contains it), cleared in O(1)
/// by an epoch stamp and kept across insertions. Written by hand: a general
/// `HashMap` spent a third of the ε computation hashing and comparing full
/// fixed-size keys.
struct RidgeTable {
    slots: Vec<Slot>,
    epoch: u32,
    /// Entries inserted and not yet matched.
    open: usize,
    /// Slots used this epoch (matched ones stay as tombstones).
    used: usize,
}

/// One slot: a ridge key (its `d − 2` sorted vertex ids), the new facet
/// holding the ridge and the position `j` of the vertex opposite it there
/// (`nf == u32::MAX`: matched, a tombstone), and the epoch that wrote it.
#[derive(Clone, Copy)]
struct Slot {
    key: [u32; MAX_DIM - 2],
    nf: u32,
    j: u32,
    stamp: u32,
}

impl RidgeTable {
    /// A table without slots (a placeholder; never used).
    fn empty() -> Self {
        RidgeTable {
            slots: Vec::new(),
            epoch: 0,
            open: 0,
            used: 0,
        }
    }

    fn new() -> Self {
        let mut t = Self::empty();
        t.resize(1024);
        t
    }

    fn resize(&mut self, cap: usize) {
        self.slots = vec![
            Slot {
                key: [0; MAX_DIM - 2],
                nf: u32::MAX,
                j: 0,
                stamp: 0,
            };
            cap
        ];
        self.epoch = 1;
    }

    /// Empties the table.
    fn clear(&mut self) {
        if self.epoch == u32::MAX {
            self.slots.iter_mut().for_each(|s| s.stamp = 0);
            self.epoch = 1;
        } else {
            self.epoch += 1;
        }
        self.open = 0;
        self.used = 0;
    }

    #[inline]
    fn hash(key: &[u32]) -> usize {
        let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
        for &v in key {
            h = (h ^ v as u64).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        }
        (h ^ (h >> 29)) as usize
    }

    /// Doubles the capacity, keeping the unmatched entries (`m`: key length).
    fn grow(&mut self, m: usize) {
        let e = self.epoch;
        let live: Vec<Slot> = self
            .slots
            .iter()
            .filter(|s| s.stamp == e && s.nf != u32::MAX)
            .copied()
            .collect();
        self.resize(2 * self.slots.len());
        let mask = self.slots.len() - 1;
        for s in live {
            let mut h = Self::hash(&s.key[..m]) & mask;
            while self.slots[h].stamp == self.epoch {
                h = (h + 1) & mask;
            }
            self.slots[h] = Slot {
                stamp: self.epoch,
                ..s
            };
        }
        self.used = self.open;
    }

    /// The partner `(facet, j)` waiting under `key` (its first `m` ids,
    /// sorted; removed), or `None` after storing `(nf, j)` under it.
    #[inline]
    fn match_or_insert(
        &mut self,
        key: &[u32; MAX_DIM - 2],
        m: usize,
        (nf, j): (u32, u32),
    ) -> Option<(u32, u32)> {
        if 2 * (self.used + 1) > self.slots.len() {
            self.grow(m);
        }
        let mask = self.slots.len() - 1;
        let mut h = Self::hash(&key[..m]) & mask;
        loop {
            let s = &mut self.slots[h];
            if s.stamp != self.epoch {
                *s = Slot {
                    key: *key,
                    nf,
                    j,
                    stamp: self.epoch,
                };
                self.open += 1;
                self.used += 1;
                return None;
            }
            if s.nf != u32::MAX && (0..m).all(|t| s.key[t] == key[t]) {
                self.open -= 1;
                let v = (s.nf, s.j);
                s.nf = u32::MAX;
                return Some(v);
            }
            h = (h + 1) & mask;
        }
    }
}

/// Why a hull could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HullError {
    /// The dimension is outside `2..=MAX_DIM`.
    #[error("hull dimension {0} not supported (2..={MAX_DIM})")]
    Dimension(usize),
    /// More live facets than the configured budget.
    #[error("convex hull exceeds the facet budget of {0} facets")]
    TooLarge(usize),
    /// Finite precision broke the facet topology even after joggling.
    #[error("convex hull failed numerically (precision) even after joggling")]
    Precision,
}

/// One facet of a [`Hull`]: the hyperplane `normal · x = offset` with `normal`
/// a unit vector pointing out of the hull.
#[derive(Debug, Clone, PartialEq)]
pub struct Facet {
    /// Indices (into the input point set) of the `d` vertices of this simplicial facet.
    pub vertices: Vec<usize>,
    /// Outward unit normal.
    pub normal: Vec<f64>,
    /// Signed distance of the facet's plane from the origin (positive when the
    /// origin is on the inner side).
    pub offset: f64,
    /// `neighbors[k]` is the facet sharing every vertex but `vertices[k]`.
    pub neighbors: Vec<usize>,
}

/// A convex hull: simplicial facets with adjacency, and its volume.
#[derive(Debug, Clone, PartialEq)]
pub struct Hull {
    /// Ambient dimension.
    pub dim: usize,
    /// False when the input's affine rank is below `dim` (then `facets` is empty
    /// and `volume` is 0).
    pub full_dimensional: bool,
    /// Facets (coplanar input gives several simplicial facets on one plane).
    pub facets: Vec<Facet>,
    /// `d`-dimensional volume.
    pub volume: f64,
    /// Indices of the input points that are hull vertices, ascending.
    pub vertices: Vec<usize>,
    /// Whether the input had to be joggled to build the hull.
    pub joggled: bool,
}

impl Hull {
    /// Smallest facet offset (signed distance of the closest facet plane to the
    /// origin); `None` for a hull that is not full-dimensional.
    pub fn min_offset(&self) -> Option<f64> {
        self.facets.iter().map(|f| f.offset).min_by(f64::total_cmp)
    }

    /// Largest-ball radius about the origin: the smallest facet offset, or 0
    /// when the origin is not strictly inside.
    pub fn epsilon(&self) -> f64 {
        self.min_offset().map_or(0.0, |m| m.max(0.0))
    }

    /// Whether `x` lies inside or on the hull (within `tol`).
    pub fn contains(&self, x: &[f64], tol: f64) -> bool {
        self.full_dimensional
            && self
                .facets
                .iter()
                .all(|f| dot(&f.normal, x) <= f.offset + tol)
    }
}

/// Options for the hull algorithms.
#[derive(Debug, Clone, Copy)]
pub struct HullOptions {
    /// Visibility tolerance relative to the largest absolute coordinate.
    pub rel_tol: f64,
    /// Abort with [`HullError::TooLarge`] above this many live facets.
    pub max_facets: usize,
}

impl Default for HullOptions {
    fn default() -> Self {
        Self {
            rel_tol: 1e-12,
            max_facets: 4_000_000,
        }
    }
}

#[derive(Debug)]
enum BuildError {
    Degenerate,
    Topology,
    TooLarge(usize),
}

/// The growable storage of a [`Polytope`], kept per thread between builds:
/// one ε computation creates some 10⁴ facets, and fresh vectors each time
/// cost page faults and copies (a tenth of the time).
#[derive(Default)]
struct Storage {
    verts: Vec<u32>,
    neigh: Vec<u32>,
    normal: Vec<f64>,
    offset: Vec<f64>,
    alive: Vec<bool>,
    vis_mark: Vec<u32>,
    seen_mark: Vec<u32>,
    ridges: Option<RidgeTable>,
    stack: Vec<u32>,
    last_visible: Vec<u32>,
    last_new: Vec<u32>,
    horizon: Vec<(u32, u32)>,
}

thread_local! {
    static STORAGE: std::cell::RefCell<Storage> = std::cell::RefCell::new(Storage::default());
}

/// An incremental simplicial polytope over a borrowed point set.
struct Polytope<'a> {
    d: usize,
    pts: &'a [f64],
    verts: Vec<u32>,
    neigh: Vec<u32>,
    normal: Vec<f64>,
    offset: Vec<f64>,
    alive: Vec<bool>,
    n_alive: usize,
    interior: Vec<f64>,
    tol: f64,
    vis_mark: Vec<u32>,
    seen_mark: Vec<u32>,
    epoch: u32,
    ridges: RidgeTable,
    stack: Vec<u32>,
    last_visible: Vec<u32>,
    last_new: Vec<u32>,
    horizon: Vec<(u32, u32)>,
    max_facets: usize,
}

impl Drop for Polytope<'_> {
    /// Hands the storage back to this thread for the next build.
    fn drop(&mut self) {
        let st = Storage {
            verts: std::mem::take(&mut self.verts),
            neigh: std::mem::take(&mut self.neigh),
            normal: std::mem::take(&mut self.normal),
            offset: std::mem::take(&mut self.offset),
            alive: std::mem::take(&mut self.alive),
            vis_mark: std::mem::take(&mut self.vis_mark),
            seen_mark: std::mem::take(&mut self.seen_mark),
            ridges: Some(std::mem::replace(&mut self.ridges, RidgeTable::empty())),
            stack: std::mem::take(&mut self.stack),
            last_visible: std::mem::take(&mut self.last_visible),
            last_new: std::mem::take(&mut self.last_new),
            horizon: std::mem::take(&mut self.horizon),
        };
        // A thread being torn down has no storage left to return to.
        let _ = STORAGE.try_with(|s| *s.borrow_mut() = st);
    }
}

impl<'a> Polytope<'a> {
    #[inline]
    fn point(&self, i: u32) -> &[f64] {
        let i = i as usize;
        &self.pts[i * self.d..(i + 1) * self.d]
    }

    #[inline]
    fn dist(&self, f: u32, x: &[f64]) -> f64 {
        let f = f as usize;
        dot(&self.normal[f * self.d..(f + 1) * self.d], x) - self.offset[f]
    }

    /// Greedy initial simplex: the point farthest from the mean, then repeatedly the
    /// point farthest from the affine span of those chosen.
    fn initial_simplex(pts: &[f64], d: usize, tol: f64) -> Option<Vec<u32>> {
        let n = pts.len() / d;
        if n < d + 1 {
            return None;
        }
        let mut mean = vec![0.0; d];
        for p in pts.chunks_exact(d) {
            for k in 0..d {
                mean[k] += p[k] / n as f64;
            }
        }
        let far = |from: &[f64]| {
            let mut best = (0usize, -1.0f64);
            for (i, p) in pts.chunks_exact(d).enumerate() {
                let dd: f64 = p.iter().zip(from).map(|(a, b)| (a - b) * (a - b)).sum();
                if dd > best.1 {
                    best = (i, dd);
                }
            }
            best.0
        };
        let a = far(&mean);
        let c0 = pts[a * d..a * d + d].to_vec();
        let mut chosen = vec![a as u32];
        let mut basis: Vec<Vec<f64>> = Vec::new();
        let mut r = vec![0.0; d];
        for _ in 0..d {
            let mut best = (0usize, -1.0f64, Vec::new());
            for (i, p) in pts.chunks_exact(d).enumerate() {
                for k in 0..d {
                    r[k] = p[k] - c0[k];
                }
                for q in &basis {
                    let s = dot(&r, q);
                    for k in 0..d {
                        r[k] -= s * q[k];
                    }
                }
                let nn = norm(&r);
                if nn > best.1 {
                    best = (i, nn, r.clone());
                }
            }
            if best.1 <= tol {
                return None;
            }
            chosen.push(best.0 as u32);
            let mut q = best.2;
            // Re-orthogonalise for stability.
            for b in &basis {
                let s = dot(&q, b);
                for k in 0..d {
                    q[k] -= s * b[k];
                }
            }
            let nq = norm(&q);
            q.iter_mut().for_each(|x| *x /= nq);
            basis.push(q);
        }
        Some(chosen)
    }

    fn new_seeded(
        pts: &'a [f64],
        d: usize,
        tol: f64,
        max_facets: usize,
    ) -> Result<Self, BuildError> {
        let simplex = Self::initial_simplex(pts, d, tol).ok_or(BuildError::Degenerate)?;
        let mut interior = vec![0.0; d];
        for &i in &simplex {
            for k in 0..d {
                interior[k] += pts[i as usize * d + k] / (d + 1) as f64;
            }
        }
        let mut st = STORAGE.with(|s| std::mem::take(&mut *s.borrow_mut()));
        for v in [
            &mut st.verts,
            &mut st.neigh,
            &mut st.vis_mark,
            &mut st.seen_mark,
        ] {
            v.clear();
        }
        st.normal.clear();
        st.offset.clear();
        st.alive.clear();
        let mut poly = Polytope {
            d,
            pts,
            verts: st.verts,
            neigh: st.neigh,
            normal: st.normal,
            offset: st.offset,
            alive: st.alive,
            n_alive: 0,
            interior,
            tol,
            vis_mark: st.vis_mark,
            seen_mark: st.seen_mark,
            epoch: 0,
            ridges: st.ridges.unwrap_or_else(RidgeTable::new),
            stack: st.stack,
            last_visible: st.last_visible,
            last_new: st.last_new,
            horizon: st.horizon,
            max_facets,
        };
        poly.last_visible.clear();
        poly.last_new.clear();
        poly.horizon.clear();
        for i in 0..=d {
            for j in 0..=d {
                if j != i {
                    poly.verts.push(simplex[j]);
                    poly.neigh.push(j as u32);
                }
            }
            poly.push_facet_storage();
        }
        for f in 0..=d as u32 {
            poly.compute_plane(f)?;
        }
        Ok(poly)
    }

    fn push_facet_storage(&mut self) {
        self.normal.extend(std::iter::repeat_n(0.0, self.d));
        self.offset.push(0.0);
        self.alive.push(true);
        self.vis_mark.push(0);
        self.seen_mark.push(0);
        self.n_alive += 1;
    }

    fn compute_plane(&mut self, f: u32) -> Result<(), BuildError> {
        let d = self.d;
        let fu = f as usize;
        let mut rows = [0.0f64; MAX_DIM * MAX_DIM];
        let mut v0 = [0.0f64; MAX_DIM];
        v0[..d].copy_from_slice(self.point(self.verts[fu * d]));
        for k in 1..d {
            let vk = self.point(self.verts[fu * d + k]);
            for t in 0..d {
                rows[(k - 1) * d + t] = vk[t] - v0[t];
            }
        }
        let mut n = [0.0f64; MAX_DIM];
        hyperplane_normal(&rows[..(d - 1) * d], d, &mut n[..d]).ok_or(BuildError::Topology)?;
        let side: f64 = (0..d).map(|t| n[t] * (self.interior[t] - v0[t])).sum();
        if side.abs() <= self.tol {
            return Err(BuildError::Topology);
        }
        if side > 0.0 {
            n[..d].iter_mut().for_each(|x| *x = -*x);
        }
        self.normal[fu * d..fu * d + d].copy_from_slice(&n[..d]);
        self.offset[fu] = dot(&n[..d], &v0[..d]);
        Ok(())
    }

    /// Plane of new facet `nf` = ridge(`f` ∩ `g`) + `p`, in O(d): its normal is
    /// orthogonal to the ridge, so it lies in span{n_f, n_g}; containing `p` fixes
    /// it as `a·n_g − b·n_f` with `a = dist_f(p) > 0`, `b = dist_g(p) ≤ tol`.
    /// Verified against every vertex; returns false (use [`Self::compute_plane`])
    /// when the combination is ill-conditioned or the check fails.
    fn plane_from_ridge(&mut self, nf: u32, f: u32, g: u32, p: &[f64]) -> bool {
        let d = self.d;
        let a = self.dist(f, p);
        let b = self.dist(g, p);
        let (fu, gu, nu) = (f as usize, g as usize, nf as usize);
        let mut n = [0.0f64; MAX_DIM];
        for t in 0..d {
            n[t] = a * self.normal[gu * d + t] - b * self.normal[fu * d + t];
        }
        let nn = norm(&n[..d]);
        if !(nn > 0.25 * (a + b.abs())) {
            return false;
        }
        n[..d].iter_mut().for_each(|x| *x /= nn);
        let off = dot(&n[..d], p);
        for k in 0..d {
            let v = self.point(self.verts[nu * d + k]);
            if (dot(&n[..d], v) - off).abs() > 1e-3 * self.tol {
                return false;
            }
        }
        if off - dot(&n[..d], &self.interior) <= self.tol {
            return false;
        }
        self.normal[nu * d..nu * d + d].copy_from_slice(&n[..d]);
        self.offset[nu] = off;
        true
    }

    /// Adds point `p` (beyond facet `start` by more than `tol`): removes the connected
    /// region of facets that see it and cones the horizon to `p`.
    fn add_point(&mut self, p: u32, start: u32) -> Result<(), BuildError> {
        let d = self.d;
        self.epoch += 1;
        let ep = self.epoch;
        let mut ptb = [0.0f64; MAX_DIM];
        ptb[..d].copy_from_slice(self.point(p));
        let pt = &ptb[..d];
        self.last_visible.clear();
        self.last_new.clear();
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        stack.push(start);
        self.vis_mark[start as usize] = ep;
        self.seen_mark[start as usize] = ep;
        while let Some(f) = stack.pop() {
            self.last_visible.push(f);
            for k in 0..d {
                let g = self.neigh[f as usize * d + k];
                if self.seen_mark[g as usize] == ep {
                    continue;
                }
                self.seen_mark[g as usize] = ep;
                if self.dist(g, pt) > self.tol {
                    self.vis_mark[g as usize] = ep;
                    stack.push(g);
                }
            }
        }
        self.stack = stack;
        self.horizon.clear();
        let visible = std::mem::take(&mut self.last_visible);
        self.ridges.clear();
        for &f in &visible {
            for k in 0..d {
                let g = self.neigh[f as usize * d + k];
                if self.vis_mark[g as usize] == ep {
                    continue;
                }
                let nf = self.alive.len() as u32;
                for j in 0..d {
                    let v = if j == k {
                        p
                    } else {
                        self.verts[f as usize * d + j]
                    };
                    self.verts.push(v);
                    self.neigh.push(u32::MAX);
                }
                self.push_facet_storage();
                self.neigh[nf as usize * d + k] = g;
                let slot = (0..d)
                    .find(|&j| self.neigh[g as usize * d + j] == f)
                    .ok_or(BuildError::Topology)?;
                self.neigh[g as usize * d + slot] = nf;
                // The ridge opposite vertex j (≠ k) holds p and the others:
                // keyed by those d − 2 others, sorted. Sort the d − 1
                // non-p vertices once; each key leaves one of them out.
                let base = nf as usize * d;
                let mut r = [(0u32, 0u32); MAX_DIM];
                let mut c = 0;
                for t in 0..d {
                    if t != k {
                        r[c] = (self.verts[base + t], t as u32);
                        c += 1;
                    }
                }
                r[..c].sort_unstable();
                for skip in 0..c {
                    let mut key = [0u32; MAX_DIM - 2];
                    let mut m = 0;
                    for (i, &(v, _)) in r[..c].iter().enumerate() {
                        if i != skip {
                            key[m] = v;
                            m += 1;
                        }
                    }
                    let j = r[skip].1;
                    if let Some((of, oj)) = self.ridges.match_or_insert(&key, m, (nf, j)) {
                        self.neigh[base + j as usize] = of;
                        self.neigh[of as usize * d + oj as usize] = nf;
                    }
                }
                self.last_new.push(nf);
                self.horizon.push((f, g));
            }
        }
        if self.ridges.open != 0 {
            return Err(BuildError::Topology);
        }
        for &f in &visible {
            self.alive[f as usize] = false;
            self.n_alive -= 1;
        }
        let new = std::mem::take(&mut self.last_new);
        let horizon = std::mem::take(&mut self.horizon);
        for (&nf, &(f, g)) in new.iter().zip(&horizon) {
            if !self.plane_from_ridge(nf, f, g, &pt[..d]) {
                self.compute_plane(nf)?;
            }
        }
        self.horizon = horizon;
        self.last_new = new;
        self.last_visible = visible;
        if self.n_alive > self.max_facets {
            return Err(BuildError::TooLarge(self.max_facets));
        }
        Ok(())
    }

    fn volume(&self) -> f64 {
        let d = self.d;
        let mut fact = 1.0;
        for k in 2..=d {
            fact *= k as f64;
        }
        let mut m = vec![0.0; d * d];
        let mut total = 0.0;
        for f in 0..self.alive.len() {
            if !self.alive[f] {
                continue;
            }
            for k in 0..d {
                let v = self.point(self.verts[f * d + k]);
                for t in 0..d {
                    m[k * d + t] = v[t] - self.interior[t];
                }
            }
            total += det_in_place(&mut m, d).abs();
        }
        total / fact
    }
}

fn joggled(pts: &[f64], amp: f64, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    pts.iter()
        .map(|x| x + amp * (2.0 * rng.next_f64() - 1.0))
        .collect()
}

/// Runs `build` on the input, then on joggled copies while the topology breaks.
/// `Ok(None)`: the input is not full-dimensional (never joggled into a sliver).
fn with_joggle<T>(
    pts: &[f64],
    scale: f64,
    mut build: impl FnMut(&[f64]) -> Result<T, BuildError>,
) -> Result<Option<(T, bool)>, HullError> {
    match build(pts) {
        Ok(v) => return Ok(Some((v, false))),
        Err(BuildError::TooLarge(n)) => return Err(HullError::TooLarge(n)),
        Err(BuildError::Degenerate) => return Ok(None),
        Err(BuildError::Topology) => {}
    }
    for (i, amp) in [1e-11, 1e-10, 1e-9, 1e-8].iter().enumerate() {
        let j = joggled(pts, amp * scale, 0x9e37_79b9 + i as u64);
        match build(&j) {
            Ok(v) => return Ok(Some((v, true))),
            Err(BuildError::TooLarge(n)) => return Err(HullError::TooLarge(n)),
            Err(BuildError::Degenerate) => return Ok(None),
            Err(BuildError::Topology) => {}
        }
    }
    Err(HullError::Precision)
}

fn check_dim(d: usize) -> Result<(), HullError> {
    if (2..=MAX_DIM).contains(&d) {
        Ok(())
    } else {
        Err(HullError::Dimension(d))
    }
}

/// Full convex hull of `set` by Quickhull (see the module doc for tolerances).
///
/// Inputs of affine rank below the dimension (including fewer than `d + 1` points)
/// give `full_dimensional: false`, no facets and volume 0.
pub fn convex_hull(set: &PointSet, opts: HullOptions) -> Result<Hull, HullError> {
    let d = set.dim();
    check_dim(d)?;
    let scale = set.scale().max(f64::MIN_POSITIVE);
    let tol = opts.rel_tol * scale;
    let degenerate = Hull {
        dim: d,
        full_dimensional: false,
        facets: Vec::new(),
        volume: 0.0,
        vertices: Vec::new(),
        joggled: false,
    };
    let res = with_joggle(set.as_flat(), scale, |pts| {
        let mut poly = Polytope::new_seeded(pts, d, tol, opts.max_facets)?;
        let n = pts.len() / d;
        let mut outside: Vec<Vec<u32>> = vec![Vec::new(); poly.alive.len()];
        let mut in_simplex = vec![false; n];
        for f in 0..=d {
            for k in 0..d {
                in_simplex[poly.verts[f * d + k] as usize] = true;
            }
        }
        for i in 0..n as u32 {
            if in_simplex[i as usize] {
                continue;
            }
            let x = poly.point(i);
            if let Some(f) = (0..=d as u32).find(|&f| poly.dist(f, x) > tol) {
                outside[f as usize].push(i);
            }
        }
        let mut work: Vec<u32> = (0..=d as u32)
            .filter(|&f| !outside[f as usize].is_empty())
            .collect();
        while let Some(f) = work.pop() {
            if !poly.alive[f as usize] || outside[f as usize].is_empty() {
                continue;
            }
            let (mut bp, mut bd) = (u32::MAX, f64::NEG_INFINITY);
            for &i in &outside[f as usize] {
                let dd = poly.dist(f, poly.point(i));
                if dd > bd {
                    bd = dd;
                    bp = i;
                }
            }
            poly.add_point(bp, f)?;
            outside.resize(poly.alive.len(), Vec::new());
            let mut orphans = Vec::new();
            for &v in &poly.last_visible {
                orphans.append(&mut outside[v as usize]);
            }
            for q in orphans {
                if q == bp {
                    continue;
                }
                let x = poly.point(q);
                if let Some(&nf) = poly.last_new.iter().find(|&&nf| poly.dist(nf, x) > tol) {
                    outside[nf as usize].push(q);
                }
            }
            for &nf in &poly.last_new {
                if !outside[nf as usize].is_empty() {
                    work.push(nf);
                }
            }
        }
        Ok(extract(&poly))
    });
    Ok(match res? {
        Some((mut hull, jog)) => {
            hull.joggled = jog;
            hull
        }
        None => degenerate,
    })
}

fn extract(poly: &Polytope) -> Hull {
    let d = poly.d;
    let mut map = vec![usize::MAX; poly.alive.len()];
    let mut c = 0;
    for f in 0..poly.alive.len() {
        if poly.alive[f] {
            map[f] = c;
            c += 1;
        }
    }
    let mut facets = Vec::with_capacity(c);
    let mut vertices = Vec::new();
    for f in 0..poly.alive.len() {
        if !poly.alive[f] {
            continue;
        }
        let vs: Vec<usize> = poly.verts[f * d..f * d + d]
            .iter()
            .map(|&v| v as usize)
            .collect();
        vertices.extend_from_slice(&vs);
        facets.push(Facet {
            vertices: vs,
            normal: poly.normal[f * d..f * d + d].to_vec(),
            offset: poly.offset[f],
            neighbors: poly.neigh[f * d..f * d + d]
                .iter()
                .map(|&g| map[g as usize])
                .collect(),
        });
    }
    vertices.sort_unstable();
    vertices.dedup();
    Hull {
        dim: d,
        full_dimensional: true,
        facets,
        volume: poly.volume(),
        vertices,
        joggled: false,
    }
}

/// Result of [`largest_ball`].
#[derive(Debug, Clone, PartialEq)]
pub struct BallResult {
    /// Radius of the largest origin-centred ball inside `conv(P)`; 0 when the origin
    /// is not strictly inside (or the set is not full-dimensional).
    pub epsilon: f64,
    /// Signed offset of the supporting facet found (negative: origin outside).
    pub min_offset: f64,
    /// Unit outward normal of that supporting facet (empty when degenerate).
    pub normal: Vec<f64>,
    /// Whether `conv(P)` is full-dimensional.
    pub full_dimensional: bool,
    /// Points inserted into the expanding polytope after the seed simplex.
    pub points_added: usize,
    /// Support-mapping queries made.
    pub support_queries: usize,
    /// Live facets of the expanding polytope at the end.
    pub facets: usize,
    /// Whether the input had to be joggled.
    pub joggled: bool,
}

#[derive(PartialEq)]
struct HeapItem(f64, u32);
impl Eq for HeapItem {}
impl PartialOrd for HeapItem {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for HeapItem {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on offset, ties by facet id for determinism.
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// The support point of the flat `d`-dimensional points along `dir`: (index, height).
fn support(pts: &[f64], d: usize, dir: &[f64]) -> (u32, f64) {
    let (mut bi, mut bh) = (0u32, f64::NEG_INFINITY);
    for (i, p) in pts.chunks_exact(d).enumerate() {
        let h = dot(p, dir);
        if h > bh {
            bh = h;
            bi = i as u32;
        }
    }
    (bi, bh)
}

/// The expanding polytope shared by [`largest_ball`] and [`nearest_facets`]:
/// an inner polytope of `conv(P)` grown from a seed simplex, its facets kept
/// in a heap by offset. [`Expansion::next_verified`] pops the nearest facet;
/// a facet with a point beyond it (support query) is refined by that point,
/// one with none is a facet of `conv(P)` and is returned.
struct Expansion<'a> {
    poly: Polytope<'a>,
    heap: BinaryHeap<HeapItem>,
    pts: &'a [f64],
    d: usize,
    tol: f64,
    /// Points added to the polytope so far.
    added: usize,
    /// Support queries so far.
    queries: usize,
}

impl<'a> Expansion<'a> {
    fn new(pts: &'a [f64], d: usize, tol: f64, max_facets: usize) -> Result<Self, BuildError> {
        let poly = Polytope::new_seeded(pts, d, tol, max_facets)?;
        let mut heap = BinaryHeap::new();
        for f in 0..=d as u32 {
            heap.push(HeapItem(poly.offset[f as usize], f));
        }
        Ok(Expansion {
            poly,
            heap,
            pts,
            d,
            tol,
            added: 0,
            queries: 0,
        })
    }

    /// Unit outward normal of facet `f`.
    fn normal(&self, f: u32) -> &[f64] {
        &self.poly.normal[f as usize * self.d..(f as usize + 1) * self.d]
    }

    /// The next verified facet `(index, offset)` in heap order; `None` when
    /// the heap is empty.
    fn next_verified(&mut self) -> Result<Option<(u32, f64)>, BuildError> {
        while let Some(HeapItem(off, f)) = self.heap.pop() {
            if !self.poly.alive[f as usize] {
                continue;
            }
            let (bi, bh) = support(self.pts, self.d, self.normal(f));
            self.queries += 1;
            if bh <= off + self.tol {
                return Ok(Some((f, off)));
            }
            self.poly.add_point(bi, f)?;
            self.added += 1;
            for &nf in &self.poly.last_new {
                self.heap.push(HeapItem(self.poly.offset[nf as usize], nf));
            }
        }
        Ok(None)
    }
}

/// Largest origin-centred ball in `conv(set)` without the full hull (module doc).
///
/// Exact to the tolerance `rel_tol · scale`: equals [`Hull::epsilon`] of
/// [`convex_hull`] on the same set.
pub fn largest_ball(set: &PointSet, opts: HullOptions) -> Result<BallResult, HullError> {
    let d = set.dim();
    check_dim(d)?;
    let scale = set.scale().max(f64::MIN_POSITIVE);
    let tol = opts.rel_tol * scale;
    let res = with_joggle(set.as_flat(), scale, |pts| {
        let mut ex = Expansion::new(pts, d, tol, opts.max_facets)?;
        let (f, off) = ex.next_verified()?.ok_or(BuildError::Topology)?;
        Ok(BallResult {
            epsilon: if off > tol { off } else { 0.0 },
            min_offset: off,
            normal: ex.normal(f).to_vec(),
            full_dimensional: true,
            points_added: ex.added,
            support_queries: ex.queries,
            facets: ex.poly.n_alive,
            joggled: false,
        })
    });
    Ok(match res? {
        Some((mut r, jog)) => {
            r.joggled = jog;
            r
        }
        None => BallResult {
            epsilon: 0.0,
            min_offset: 0.0,
            normal: Vec::new(),
            full_dimensional: false,
            points_added: 0,
            support_queries: 0,
            facets: 0,
            joggled: false,
        },
    })
}

/// Up to `max` facets of `conv(set)` near the origin, `(unit outward normal,
/// offset)`, without the full hull: the expanding polytope of [`largest_ball`]
/// continued past the first supporting facet, reporting each facet as it is
/// verified (no point beyond it by more than the tolerance). Every reported
/// plane is a facet plane of `conv(set)`, returned sorted by offset; the first
/// is the closest (ε's facet, found first). The others are not guaranteed to be
/// the 2nd, 3rd … closest of the full hull: a closer facet can still be hidden
/// under an unrefined inner facet. Empty when the set is not full-dimensional.
pub fn nearest_facets(
    set: &PointSet,
    max: usize,
    opts: HullOptions,
) -> Result<Vec<(Vec<f64>, f64)>, HullError> {
    let d = set.dim();
    check_dim(d)?;
    let scale = set.scale().max(f64::MIN_POSITIVE);
    let tol = opts.rel_tol * scale;
    let res = with_joggle(set.as_flat(), scale, |pts| {
        let mut ex = Expansion::new(pts, d, tol, opts.max_facets)?;
        let mut out = Vec::new();
        while out.len() < max {
            let Some((f, off)) = ex.next_verified()? else {
                break;
            };
            out.push((ex.normal(f).to_vec(), off));
        }
        // Verification order is not offset order (facets created later can be
        // closer than ones verified earlier): sort.
        out.sort_by(|a, b| a.1.total_cmp(&b.1));
        Ok(out)
    });
    Ok(res?.map(|(v, _)| v).unwrap_or_default())
}
