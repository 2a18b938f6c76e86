"""The baseline for `simrun quality --jsonl` (benches/quality_jsonl.rs): the
largest-ball quality ε of each grasp of a JSON Lines file with scipy's Qhull
(scipy.spatial.ConvexHull of the 6-D wrenches), the way grasp researchers
usually compute it. PF contacts, a linearised cone of `cone_edges` edges
f = n + mu (cos a t1 + sin a t2) about the given tangent t1 (t2 = n x t1),
wrenches (f, (p - center) x f) with torque scale 1 (the files give none).
ε = the smallest facet offset when the origin is inside the hull, else 0.
Prints one line of JSON: {"grasps", "seconds", "epsilons"}."""
import json
import sys
import time

import numpy as np
from scipy.spatial import ConvexHull


def wrenches(g):
    mu = g.get("mu", 0.5)
    m = g.get("cone_edges", 8)
    c = np.array(g.get("center", [0.0, 0.0, 0.0]))
    out = []
    for k in g["contacts"]:
        p = np.array(k["p"], float)
        n = np.array(k["n"], float)
        n /= np.linalg.norm(n)
        t1 = np.array(k["t"], float)
        t1 -= n * n.dot(t1)
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        for j in range(m):
            a = 2 * np.pi * j / m
            f = n + mu * (np.cos(a) * t1 + np.sin(a) * t2)
            out.append(np.concatenate([f, np.cross(p - c, f)]))
    return np.array(out)


def epsilon(w):
    h = ConvexHull(w)
    off = h.equations[:, -1]
    return float(-off.max()) if (off < 0).all() else 0.0


def main():
    grasps = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
    limit = int(sys.argv[2]) if len(sys.argv) > 2 else len(grasps)
    grasps = grasps[:limit]
    t0 = time.perf_counter()
    eps = [epsilon(wrenches(g)) for g in grasps]
    dt = time.perf_counter() - t0
    print(json.dumps({"grasps": len(grasps), "seconds": dt, "epsilons": eps}))


if __name__ == "__main__":
    main()
