"""Mesh geometry for the MuJoCo peer scripts: how far a convex decomposition
of an object departs from its triangle mesh.

Vectorised with numpy, brute force over all triangles (no BVH): seconds to a
minute for a 6,624-triangle mesh, so callers cache the results.
"""

import numpy as np


def point_triangle_distance(p, tris):
    """Distance from each point of `p` (m x 3) to the nearest triangle of
    `tris` (n x 3 x 3): the exact closest point by Voronoi region (Ericson,
    Real-Time Collision Detection, 5.1.5)."""
    a, b, c = tris[:, 0][None], tris[:, 1][None], tris[:, 2][None]
    p = p[:, None, :]
    ab, ac = b - a, c - a
    ap, bp, cp = p - a, p - b, p - c
    d1, d2 = (ab * ap).sum(-1), (ac * ap).sum(-1)
    d3, d4 = (ab * bp).sum(-1), (ac * bp).sum(-1)
    d5, d6 = (ab * cp).sum(-1), (ac * cp).sum(-1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2

    def safe(x):
        return np.where(np.abs(x) < 1e-300, 1e-300, x)

    denom = safe(va + vb + vc)
    q = a + ab * (vb / denom)[..., None] + ac * (vc / denom)[..., None]
    # The regions, later ones overriding: edges, then vertices.
    t = (d4 - d3) / safe((d4 - d3) + (d5 - d6))
    q = np.where(((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0))[..., None], b + (c - b) * t[..., None], q)
    t = d2 / safe(d2 - d6)
    q = np.where(((vb <= 0) & (d2 >= 0) & (d6 <= 0))[..., None], a + ac * t[..., None], q)
    t = d1 / safe(d1 - d3)
    q = np.where(((vc <= 0) & (d1 >= 0) & (d3 <= 0))[..., None], a + ab * t[..., None], q)
    q = np.where(((d6 >= 0) & (d5 <= d6))[..., None], np.broadcast_to(c, q.shape), q)
    q = np.where(((d3 >= 0) & (d4 <= d3))[..., None], np.broadcast_to(b, q.shape), q)
    q = np.where(((d1 <= 0) & (d2 <= 0))[..., None], np.broadcast_to(a, q.shape), q)
    return np.sqrt(((q - p) ** 2).sum(-1)).min(axis=1)


def inside(p, tris, direction=(0.5773, 0.5774, 0.5776)):
    """Whether each point of `p` is inside the closed mesh `tris` (the parity
    of a ray's crossings, Möller–Trumbore; the direction is off every axis)."""
    d = np.array(direction)
    d /= np.linalg.norm(d)
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    e1, e2 = b - a, c - a
    h = np.cross(d, e2)
    det = (e1 * h).sum(-1)
    ok = np.abs(det) > 1e-300
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = p[:, None, :] - a[None]
    u = (s * h[None]).sum(-1) * inv
    qv = np.cross(s, e1[None])
    v = (qv * d).sum(-1) * inv
    t = (qv * e2[None]).sum(-1) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    return hit.sum(axis=1) % 2 == 1


def chunked(f, p, *args, n=256):
    """`f` over `p` in chunks of `n` points (bounded memory)."""
    if len(p) == 0:
        return np.zeros(0)
    return np.concatenate([f(p[i : i + n], *args) for i in range(0, len(p), n)])


def face_samples(tris, per=2):
    """Deterministic points on each triangle: the barycentric grid of step
    1/`per` without the corners (edge midpoints and inner points)."""
    w = [
        (i / per, j / per, (per - i - j) / per)
        for i in range(per + 1)
        for j in range(per + 1 - i)
        if per not in (i, j, per - i - j)
    ]
    w = np.array(w)
    return (w[None, :, :, None] * tris[:, None, :, :]).sum(2).reshape(-1, 3)


def decomposition_deviation(tris, parts):
    """How far the union of the convex `parts` ([(vertices, faces)]) departs
    from the closed mesh `tris` (metres): `outside_max`/`outside_p99`, the
    largest and 99th-percentile distance to the mesh of the parts' surface
    samples that lie outside it (where the decomposition adds material:
    bridges over notches and hollows), and `uncovered_max`, the largest
    distance of a mesh sample (vertices and face samples) outside every part
    (a lower bound: the largest plane distance of the nearest part)."""
    ptris = np.concatenate([np.asarray(v)[np.asarray(f)] for v, f in parts])
    s = face_samples(ptris)
    out = s[~chunked(inside, s, tris).astype(bool)]
    dist = chunked(point_triangle_distance, out, tris)
    ms = np.concatenate([face_samples(tris), tris.reshape(-1, 3)])
    best = np.full(len(ms), np.inf)
    for v, f in parts:
        v, f = np.asarray(v), np.asarray(f)
        tri = v[f]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.linalg.norm(n, axis=1)[:, None] + 1e-300
        off = (n * tri[:, 0]).sum(1)
        # Outward: the part's centroid is behind every face.
        flip = np.where((n @ v.mean(0)) - off > 0, -1.0, 1.0)
        n, off = n * flip[:, None], off * flip
        best = np.minimum(best, (ms @ n.T - off).max(axis=1))
    return {
        "samples_outside": int(len(out)),
        "samples": int(len(s)),
        "outside_max": float(dist.max()) if len(dist) else 0.0,
        "outside_p99": float(np.percentile(dist, 99)) if len(dist) else 0.0,
        "uncovered_max": float(max(0.0, best.max())),
    }
