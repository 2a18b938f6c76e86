"""Python-side benchmarks of grasplab (BENCHMARKS.md): the per-call cost of
grasplab.quality on one 20-contact PF grasp, quality_batch throughput on
1 and 2 threads, and scipy's Qhull ε on the same arrays (one thread), with
the largest |ε − ε_scipy|. Medians of 3 (quality: of 2000 calls).
Usage: python benches/py/bench_python.py [N]"""
import statistics
import sys
import time

import numpy as np

import grasplab

sys.path.insert(0, "benches/py")
from qhull_epsilon import epsilon, wrenches  # noqa: E402

N = int(sys.argv[1]) if len(sys.argv) > 1 else 4000
rng = np.random.default_rng(7)
pts = rng.normal(size=(N, 20, 3))
pts /= np.linalg.norm(pts, axis=2, keepdims=True)
nrm = -pts
# The tangents quality_batch's frames use are its own; give scipy the same:
# ask grasplab.quality for t1 via a call with explicit tangents instead.
a = np.where(np.abs(nrm[..., :1]) < 0.9, np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
tan = np.cross(a, nrm)
tan /= np.linalg.norm(tan, axis=2, keepdims=True)

# Per call.
times = []
for k in range(2000):
    t0 = time.perf_counter()
    grasplab.quality(pts[k % N], nrm[k % N], tangents=tan[k % N])
    times.append(time.perf_counter() - t0)
per_call = statistics.median(times)

def med(f, reps=3):
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        r = f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), r

t1, b1 = med(lambda: grasplab.quality_batch(pts, nrm, threads=1))
t2, b2 = med(lambda: grasplab.quality_batch(pts, nrm, threads=2))
assert np.array_equal(b1["epsilon"], b2["epsilon"])
M = min(N, 400)
ours = np.array([grasplab.quality(pts[k], nrm[k], tangents=tan[k])["epsilon"] for k in range(M)])
grasps = [{"contacts": [{"p": pts[k, i].tolist(), "n": nrm[k, i].tolist(), "t": tan[k, i].tolist()} for i in range(20)],
           "mu": 0.5, "cone_edges": 8} for k in range(M)]
t0 = time.perf_counter()
theirs = np.array([epsilon(wrenches(g)) for g in grasps])
ts = time.perf_counter() - t0
print(f"| grasplab.quality, one 20-contact PF grasp | {per_call * 1e6:.0f} µs per call |")
print(f"| quality_batch, {N} grasps, 1 thread | {t1:.3f} s | {N / t1:.0f} grasps/s per core |")
print(f"| quality_batch, {N} grasps, 2 threads | {t2:.3f} s | {N / t2 / 2:.0f} grasps/s per core ({t1 / t2:.2f}×) |")
print(f"| scipy ConvexHull ε, {M} grasps, 1 thread | {ts:.3f} s | {M / ts:.0f} grasps/s |")
print(f"quality_batch per core ÷ scipy: {(N / t1) / (M / ts):.0f}×; largest |ε − ε_scipy| over {M}: {np.abs(ours - theirs).max():.2e}")
# The per-call overhead: one call's median against the per-grasp cost of the
# same computation inside Rust (quality_batch on one thread, no Python per grasp).
rust_per_grasp = t1 / N
print(f"per-call overhead of grasplab.quality: {(per_call - rust_per_grasp) * 1e6:.0f} µs "
      f"({per_call * 1e6:.0f} µs per call vs {rust_per_grasp * 1e6:.0f} µs per grasp in Rust, {per_call / rust_per_grasp:.2f}×)")
