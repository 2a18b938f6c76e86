"""grasplab from Python, checked against the simrun CLI on the same inputs.

Run by scripts/test.sh (pytest, after `pip install ./python`). SIMRUN names
the simrun binary (default: target/release/simrun, then target/debug/simrun).
"""

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import grasplab

ROOT = Path(__file__).resolve().parents[2]


def simrun():
    env = os.environ.get("SIMRUN")
    if env:
        return env
    for p in ("target/release/simrun", "target/debug/simrun"):
        if (ROOT / p).exists():
            return str(ROOT / p)
    pytest.skip("no simrun binary built (set SIMRUN)")


def cli(*args):
    out = subprocess.run([simrun(), *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


EXAMPLES = ["tetra_pf", "antipodal_pf", "antipodal_sfce", "cube7_fpc"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_quality_equals_the_cli_bit_for_bit(name):
    path = ROOT / "tests" / "data" / f"{name}.json"
    req = json.loads(path.read_text())
    p = np.array([c["p"] for c in req["contacts"]], dtype=np.float64)
    n = np.array([c["n"] for c in req["contacts"]], dtype=np.float64)
    kw = {k: req[k] for k in ("mu", "model", "cone_edges", "gamma", "Q", "torque_scale", "center") if k in req}
    if "center" in kw:
        kw["center"] = tuple(kw["center"])
    ours = grasplab.quality(p, n, volume=True, **kw)
    theirs = json.loads(cli("quality", path))
    for key in ("force_closure", "epsilon", "volume", "rank", "n_wrenches", "torque_scale_used"):
        assert ours[key] == theirs[key], key


def test_quality_batch_equals_single_calls_and_releases_the_gil():
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(400, 20, 3))
    pts /= np.linalg.norm(pts, axis=2, keepdims=True)
    normals = -pts
    # A second Python thread counts while the batch runs.
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    t0 = time.perf_counter()
    out = grasplab.quality_batch(pts, normals, threads=2)
    t1 = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if t0 < x < t1]
    assert t1 - t0 > 0.05, "the batch should take a while"
    assert len(during) >= 10, f"the other thread ran only {len(during)} times in {t1 - t0:.3f} s"
    assert out["epsilon"].shape == (400,) and out["epsilon"].dtype == np.float64
    assert out["force_closure"].dtype == np.bool_
    for k in (0, 17, 399):
        one = grasplab.quality(pts[k], normals[k])
        assert one["epsilon"] == out["epsilon"][k]
        assert one["force_closure"] == out["force_closure"][k]


def test_bad_input_raises_the_right_exception():
    p = np.zeros((2, 3))
    n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    with pytest.raises(ValueError, match="expected shape"):
        grasplab.quality(np.zeros((2, 2)), n)
    with pytest.raises(ValueError, match="not finite"):
        grasplab.quality(np.array([[np.nan, 0, 0], [1, 0, 0]]), n)
    with pytest.raises(ValueError, match="unknown contact model"):
        grasplab.quality(p, n, model="XYZ")
    with pytest.raises(ValueError, match="normal has zero length"):
        grasplab.quality(p, np.zeros((2, 3)))
    with pytest.raises(FileNotFoundError, match="nonexistent.ron"):
        grasplab.Hand.load("/nonexistent.ron")
    with pytest.raises(FileNotFoundError, match="nonexistent.stl"):
        grasplab.Mesh.load("/nonexistent.stl")
    with pytest.raises(ValueError, match="outside the limits"):
        grasplab.Hand.load(ROOT / "hands" / "rowdy.ron").fk({"index": [9.0, 0.0, 0.0, 0.0]})
    with pytest.raises(ValueError, match="no finger named"):
        grasplab.Hand.load(ROOT / "hands" / "rowdy.ron").fk({"pinky": [0.0]})


@pytest.mark.parametrize(
    "path,root",
    [("hands/rowdy.ron", None), ("hands/robot16/robot16.urdf", "hands/robot16"), ("hands/robot16/robot16.xml", None)],
)
def test_fk_equals_simrun_hand_json(path, root):
    h = grasplab.Hand.load(ROOT / path, package_root=(ROOT / root) if root else None)
    assert h.dof == sum(len(v) for v in h.joint_limits.values())
    f0 = h.fingers[0]
    lim = h.joint_limits[f0]
    q = [float(x) for x in 0.3 * lim[:, 0] + 0.7 * lim[:, 1]]
    args = ["hand", ROOT / path, "--json", "--joints", f"{f0}=" + ",".join(repr(x) for x in q)]
    if root:
        args += ["--package-root", ROOT / root]
    theirs = json.loads(cli(*args))
    ours = h.fk({f0: q})
    assert h.name == theirs["name"] and h.fingers == [f["name"] for f in theirs["fingers"]]
    for f in theirs["fingers"]:
        frames = np.array([l["frame"] for l in f["links"]])
        assert ours[f["name"]].shape == frames.shape
        assert np.array_equal(ours[f["name"]], frames), f["name"]


def test_mjcf_angle_reads_a_fragment_in_radians():
    frag = ROOT / "tests" / "fixtures" / "mjcf" / "angle_fragment.xml"
    # Alone, degrees as MuJoCo reads it: 1.51 degrees.
    assert grasplab.Hand.load(frag).joint_limits["a"][0][1] == pytest.approx(0.026354471705114374)
    assert grasplab.Hand.load(frag, mjcf_angle="radian").joint_limits["a"][0][1] == 1.51
    with pytest.raises(ValueError, match="mjcf_angle"):
        grasplab.Hand.load(frag, mjcf_angle="grad")


def test_root_and_palm_choose_the_hand_in_a_file_and_units_travel():
    two = ROOT / "tests" / "fixtures" / "mjcf" / "two_hands.xml"
    with pytest.raises(ValueError, match="--root"):
        grasplab.Hand.load(two)
    h = grasplab.Hand.load(two, root="mount", palm="palm")
    theirs = json.loads(cli("hand", two, "--root", "mount", "--json"))
    assert h.fingers == [f["name"] for f in theirs["fingers"]] == ["left", "right"]
    assert h.length_unit == 1.0
    assert grasplab.Hand.load(ROOT / "hands" / "rowdy.ron").length_unit == 100.0


def test_mesh_arrays():
    m = grasplab.Mesh.load(ROOT / "objects" / "rook.stl")
    assert m.vertices.dtype == np.float64 and m.vertices.shape[1] == 3
    assert m.triangles.shape[1] == 3 and m.triangles.max() < len(m.vertices)
    assert m.closed
    half = grasplab.Mesh.load(ROOT / "objects" / "rook.stl", scale=0.5)
    assert np.allclose(half.vertices, 0.5 * m.vertices)


def test_plan_equals_simrun_plan_for_a_seed(tmp_path):
    h = grasplab.Hand.load(ROOT / "hands" / "rowdy.ron")
    m = grasplab.Mesh.load(ROOT / "objects" / "sphere.stl")
    gs = grasplab.plan(h, m, grasps=3, seed=5, attempts=8, threads=2)
    out = tmp_path / "plan.json"
    cli("plan", "--no-validate", "--hand", "hands/rowdy.ron", "--object", "objects/sphere.stl", "--grasps", 3,
        "--seed", 5, "--attempts", 8, "--json", out)
    theirs = json.loads(out.read_text())["grasps"]
    assert len(gs) == len(theirs) >= 1
    for g, t in zip(gs, theirs):
        d = g.to_dict()
        for k in ("rank", "palm_in_object", "joints", "force_closure", "epsilon", "contacts"):
            assert d[k] == t[k], k
        assert g.palm_in_object.shape == (4, 4)
        assert g.contact_points.shape == g.contact_normals.shape
        assert g.epsilon == t["epsilon"]
    # The Grasp wraps the library's grasp: ranks 1..n, the palm its exact
    # matrix (within rounding of the written roll-pitch-yaw).
    assert [g.rank for g in gs] == list(range(1, len(gs) + 1))
    for g, t in zip(gs, theirs):
        x = t["palm_in_object"]["xyz"]
        assert np.allclose(g.palm_in_object[:3, 3], x, atol=1e-12)


def test_plan_with_physics_in_the_loop_equals_simrun_plan(tmp_path):
    # validate=True: the candidates validated in ε order, only those that
    # hold returned, ranked by robustness — what `simrun plan` does by default.
    h = grasplab.Hand.load(ROOT / "hands" / "rowdy.ron")
    m = grasplab.Mesh.load(ROOT / "objects" / "rook.stl")
    proto = {"duration": 0.5}
    gs = grasplab.plan(h, m, grasps=3, seed=0, attempts=16, threads=2, validate=True, protocol=proto)
    (tmp_path / "p.ron").write_text("(duration: 0.5)")
    out = tmp_path / "plan.json"
    cli("plan", "--hand", "hands/rowdy.ron", "--object", "objects/rook.stl", "--grasps", 3,
        "--attempts", 16, "--validate", tmp_path / "p.ron", "--json", out)
    doc = json.loads(out.read_text())
    theirs = doc["grasps"]
    assert doc["validation"]["drive"] == "kinematic"
    assert len(gs) == len(theirs) >= 1
    for g, t in zip(gs, theirs):
        d = g.to_dict()
        for k in ("rank", "palm_in_object", "joints", "epsilon", "robustness"):
            assert d[k] == t[k], k
        assert 0.0 < g.robustness <= 1.0
    assert [g.rank for g in gs] == list(range(1, len(gs) + 1))
    # Planning alone has no scores; a protocol without validate is refused.
    assert all(g.robustness is None for g in grasplab.plan(h, m, grasps=2, attempts=4))
    with pytest.raises(ValueError, match="validate=True"):
        grasplab.plan(h, m, grasps=2, attempts=4, protocol=proto)
    with pytest.raises(ValueError, match="drive"):
        grasplab.plan(h, m, grasps=2, attempts=4, validate=True, drive="telepathic")


def test_validate_equals_simrun_validate(tmp_path):
    h = grasplab.Hand.load(ROOT / "hands" / "rowdy.ron")
    m = grasplab.Mesh.load(ROOT / "objects" / "rook.stl")
    gs = grasplab.plan(h, m, grasps=2, seed=0, attempts=8)
    grasps = tmp_path / "g.jsonl"
    grasps.write_text("".join(json.dumps({k: g.to_dict()[k] for k in ("palm_in_object", "joints", "epsilon")}) + "\n" for g in gs))
    proto = tmp_path / "p.ron"
    proto.write_text("(length_unit: 100.0, duration: 0.5)")
    # The grasps as the file has them (roll-pitch-yaw rounded): bit-identical
    # to the CLI on the same file. The Grasp objects themselves carry the
    # planner's exact palm (no JSON round trip): the same verdicts.
    dicts = [{k: g.to_dict()[k] for k in ("palm_in_object", "joints", "epsilon")} for g in gs]
    for drive in ("kinematic", "actuated"):
        r = grasplab.validate(h, m, dicts, protocol={"length_unit": 100.0, "duration": 0.5}, drive=drive, threads=2)
        exact = grasplab.validate(h, m, gs, protocol={"length_unit": 100.0, "duration": 0.5}, drive=drive, threads=2)
        assert [g["success"] for g in exact["grasps"]] == [g["success"] for g in r["grasps"]], drive
        out = tmp_path / f"{drive}.json"
        cli("validate", "--hand", "hands/rowdy.ron", "--object", "objects/rook.stl", "--grasps", grasps,
            "--protocol", proto, "--drive", drive, "--json", out)
        theirs = json.loads(out.read_text())
        assert r["drive"] == drive
        assert r["success_rate"] == theirs["success_rate"]
        # Equal but for the per-phase wall times.
        untimed = lambda gs: [{k: v for k, v in g.items() if k != "time"} for g in gs]
        assert untimed(r["grasps"]) == untimed(theirs["grasps"]), drive
        assert r["object_proxy"] == theirs["object_proxy"], drive
    # By default the hand's own drive: the thesis's hand files name no
    # actuators, so Rowdy is driven kinematically, as the CLI's default.
    auto = grasplab.validate(h, m, dicts, protocol={"length_unit": 100.0, "duration": 0.5}, threads=2)
    assert (auto["drive"], auto["drive_choice"]) == ("kinematic", "auto")
    kin = grasplab.validate(h, m, dicts, protocol={"length_unit": 100.0, "duration": 0.5}, drive="kinematic", threads=2)
    assert untimed(auto["grasps"]) == untimed(kin["grasps"])
    with pytest.raises(ValueError, match="drive"):
        grasplab.validate(h, m, gs, drive="telepathic")
    with pytest.raises(ValueError, match="protocol"):
        grasplab.validate(h, m, gs, protocol={"mu": -1.0})


def test_render_grasp_is_an_rgb_picture():
    h = grasplab.Hand.load(ROOT / "hands" / "rowdy.ron")
    m = grasplab.Mesh.load(ROOT / "objects" / "sphere.stl")
    g = grasplab.plan(h, m, grasps=1, attempts=4)[0]
    img = grasplab.render_grasp(h, m, g, size=(160, 120))
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20, "a picture, not a flat colour"


# --- Simulation: a control loop in Python -----------------------------------

SCENE = ROOT / "scenes" / "control" / "grip_sphere.ron"


def load_example():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "force_feedback", ROOT / "python" / "examples" / "force_feedback.py"
    )
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def test_force_feedback_grip_lifts_the_sphere_and_a_weak_one_loses_it():
    ex = load_example()
    strong = ex.grip_and_lift(3e5)
    # Held by friction alone, the sphere rises with the palm.
    assert abs(strong["palm_rise"] - 10.0) < 1e-9
    assert abs(strong["rise"] - 10.0) < 0.3, strong["rise"]
    # The rule holds each finger's force near its target.
    for f, v in strong["end_forces"].items():
        assert abs(v - 3e5) < 0.05 * 3e5, (f, v)
    # A tenth of that cannot carry m·g ≈ 3.5e5 at μ = 1: it slips.
    weak = ex.grip_and_lift(3e4)
    assert weak["rise"] < 8.0, weak["rise"]


def test_simulation_is_deterministic_and_observes_shapes():
    def run():
        sim = grasplab.Simulation(str(SCENE))
        palm = sim.observe()["palm"].copy()
        for k in range(30):
            p = palm.copy()
            p[2, 3] -= 0.2 * k
            sim.step(2, palm=p, joint_targets={"finger2": [0.01 * k] * 3})
        return sim, sim.observe()

    (sim, a), (_, b) = run(), run()
    n = len(a["names"])
    assert a["poses"].shape == (n, 4, 4) and a["linear_velocity"].shape == (n, 3)
    assert a["contact_forces"].shape == (len(a["links"]), 3)
    assert abs(sim.time - 60 * sim.dt) < 1e-12
    assert sim.drive == "kinematic"
    # The kinematic drive has exactly its (clamped) command.
    assert np.array_equal(a["joints"]["finger2"], np.full(3, 0.29))
    for k in ("poses", "linear_velocity", "angular_velocity", "contact_forces"):
        assert np.array_equal(a[k], b[k]), k
    img = sim.render((160, 120))
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8 and img.std() > 1.0


def test_simulation_bad_commands_raise(tmp_path):
    sim = grasplab.Simulation(str(SCENE))
    with pytest.raises(ValueError, match="no such finger"):
        sim.step(joint_targets={"thumb": [0.0, 0.0, 0.0]})
    with pytest.raises(ValueError, match="3 joints"):
        sim.step(joint_targets={"finger1": [0.0]})
    bad = np.eye(4)
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="palm"):
        sim.step(palm=bad)
    with pytest.raises(FileNotFoundError):
        grasplab.Simulation(str(tmp_path / "missing.ron"))
    broken = tmp_path / "broken.ron"
    broken.write_text(SCENE.read_text().replace("drive: kinematic", "drive: magnetic"))
    with pytest.raises(ValueError, match="broken.ron"):
        grasplab.Simulation(str(broken))
    # A scene driven by its own tasks refuses Python's commands.
    tasks = grasplab.Simulation(str(ROOT / "scenes" / "falling_boxes.ron"), tasks=True)
    z0 = tasks.observe()["poses"][:, 2, 3].copy()
    tasks.step(30)
    assert (tasks.observe()["poses"][:, 2, 3] < z0 - 1e-3).any()  # boxes fall
    assert (tasks.observe()["poses"][:, 2, 3] <= z0 + 1e-9).all()
    with pytest.raises(ValueError):
        tasks.step(palm=np.eye(4))


def test_simulation_actuated_drive_servos_reach_their_targets(tmp_path):
    scene = tmp_path / "actuated.ron"
    text = SCENE.read_text().replace("drive: kinematic", "drive: actuated")
    text = text.replace('"../../hands/', '"' + str(ROOT / "hands") + "/")
    scene.write_text(text)
    sim = grasplab.Simulation(str(scene))
    assert sim.drive == "actuated"
    q = {"finger1": [0.3, 0.2, 0.1], "finger2": [-0.2, 0.0, 0.4], "finger3": [0.5, 0.5, 0.5]}
    sim.step(round(1.0 / sim.dt), joint_targets=q)
    o = sim.observe()
    for f, v in q.items():
        # Free of contact, the servos settle on their targets.
        assert np.allclose(o["joints"][f], v, atol=1e-4), (f, o["joints"][f])
        assert np.array_equal(o["joint_targets"][f], np.array(v))


def test_load_states_reads_both_formats_to_the_same_arrays_and_the_example_runs(tmp_path):
    out = tmp_path / "run"
    j, z = tmp_path / "pp.jsonl", tmp_path / "pp.npz"
    for f in (j, z):
        cli("run", "scenes/pick_place.ron", "--out", out, "--no-render", "--fps", "4", "--states", f, "-q")
    a, b = grasplab.load_states(j), grasplab.load_states(z)
    assert set(a) == set(b)
    for k in a:
        if k == "header":
            assert a[k] == b[k]
        else:
            assert np.array_equal(a[k], b[k]), k
    # numpy alone reads the .npz (no pickles).
    with np.load(z, allow_pickle=False) as raw:
        assert np.array_equal(raw["position"], a["position"])
    names = list(a["body_names"])
    t, n = a["time"].shape[0], len(names)
    assert a["position"].shape == (t, n, 3) and a["quaternion"].shape == (t, n, 4)
    assert np.allclose(np.linalg.norm(a["quaternion"], axis=2), 1.0)
    # result.json's final state is the last sample's where the run ends on one.
    res = json.loads((out / "result.json").read_text())
    sphere = names.index("sphere")
    fin = next(b for b in res["body_states"] if b["name"] == "sphere")
    if res["steps"] % a["header"]["every"] == 0:
        assert np.array_equal(a["position"][-1, sphere], fin["position"])
    # The sphere ends 40 units from where it started (pedestal to pedestal).
    assert abs(np.linalg.norm(a["position"][-1, sphere] - a["position"][0, sphere]) - 40.0) < 0.5
    ex = ROOT / "python" / "examples" / "tower_heights.py"
    r = subprocess.run([sys.executable, str(ex), str(z), "sphere"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "sphere" in r.stdout and "samples" in r.stdout
