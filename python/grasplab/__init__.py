"""grasplab: grasp mechanics, synthesis and physics validation from Python.

The Rust library behind the ``simrun`` command, with numpy arrays in and out
(float64; object frame; contact normals pointing into the object; lengths in
the hand's and object's units). See docs/python.md.
"""

from ._grasplab import (  # noqa: F401
    Grasp,
    Hand,
    Mesh,
    Simulation,
    __version__,
    plan,
    quality,
    quality_batch,
    render_grasp,
    run_scene,
    validate,
)


_HEADER_KEYS = ("source", "length_unit", "dt", "every", "gravity", "events")


def load_states(path):
    """The arrays of a states file (``simrun run --states``, ``simrun
    validate --states``): a dict with ``time (T,)``, ``step (T,)``,
    ``body_names (B,)``, ``position (T,B,3)``, ``quaternion (T,B,4)`` (x, y,
    z, w), ``linear_velocity``/``angular_velocity (T,B,3)`` and, with a hand,
    ``palm_position (T,3)``, ``palm_quaternion (T,4)``, ``joint_names (J,)``,
    ``joints``/``joint_targets (T,J)``, ``link_names (L,)``, ``link_force
    (T,L,3)`` and ``contacts (K,6)`` (sample, link, body, fx, fy, fz); plus
    ``header`` (a dict: source, length_unit, dt, every, gravity, events).
    World frame, the run's length unit (docs/states.md).

    ``.npz`` files are read with ``numpy.load`` (no pickles); JSON Lines are
    parsed here into the same arrays.
    """
    import json

    import numpy as np

    path = str(path)
    if path.lower().endswith(".npz"):
        with np.load(path, allow_pickle=False) as z:
            out = {k: z[k] for k in z.files}
        head = json.loads(str(out.pop("header")[0]))
        out["header"] = {k: head[k] for k in _HEADER_KEYS}
        return out
    with open(path, encoding="utf-8") as f:
        lines = [json.loads(line) for line in f if line.strip()]
    if not lines or lines[0].get("format") != "grasplab-states":
        raise ValueError(f"{path}: line 1 is not a grasplab states header")
    header, rows = lines[0], lines[1:]
    out = {
        "header": {k: header[k] for k in _HEADER_KEYS},
        "time": np.array([r["time"] for r in rows], dtype=float),
        "step": np.array([r["step"] for r in rows], dtype=np.int64),
        "body_names": np.array(header["bodies"], dtype=str),
    }
    nb = len(header["bodies"])
    for key, width in (("position", 3), ("quaternion", 4), ("linear_velocity", 3), ("angular_velocity", 3)):
        out[key] = np.array([r[key] for r in rows], dtype=float).reshape(len(rows), nb, width)
    if rows and rows[0]["palm_position"] is not None:
        out["palm_position"] = np.array([r["palm_position"] for r in rows], dtype=float).reshape(len(rows), 3)
        out["palm_quaternion"] = np.array([r["palm_quaternion"] for r in rows], dtype=float).reshape(len(rows), 4)
        out["joint_names"] = np.array(
            [f"{f['name']}/{i}" for f in header["fingers"] for i in range(f["dof"])], dtype=str
        )
        nj = len(out["joint_names"])
        for key in ("joints", "joint_targets"):
            out[key] = np.array([[v for q in r[key] for v in q] for r in rows], dtype=float).reshape(len(rows), nj)
        out["link_names"] = np.array(header["links"], dtype=str)
        nl = len(header["links"])
        out["link_force"] = np.array([r["link_force"] for r in rows], dtype=float).reshape(len(rows), nl, 3)
        out["contacts"] = np.array(
            [[s] + c for s, r in enumerate(rows) for c in r["contacts"]], dtype=float
        ).reshape(-1, 6)
    return out


__all__ = [
    "load_states",
    "Grasp",
    "Hand",
    "Mesh",
    "Simulation",
    "plan",
    "quality",
    "quality_batch",
    "render_grasp",
    "run_scene",
    "validate",
]
