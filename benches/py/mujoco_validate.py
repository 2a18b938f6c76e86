"""The peer baseline of `cargo bench --bench validate`: the six-direction
disturbance test of `simrun validate` run in MuJoCo (PyPI `mujoco`) on the
same MJCF hand, the same object mesh, the same grasps and the same protocol.

Input: a job file (JSON) written by the bench (`benches/validate.rs`):
  model            MJCF hand file (metres)
  drop_equalities  delete the file's <equality> couplings (grasps planned on
                   the URDF twin, whose distal joints are free)
  mesh, scale      the object mesh and its scale
  object_geometry  "hull" (default: one mesh geom, which MuJoCo collides as
                   the mesh's convex hull — for a non-convex mesh another
                   object) or "coacd" (the field's way to give MuJoCo a
                   non-convex object: a CoACD convex decomposition, PyPI
                   `coacd`, seed 0, `coacd_threshold` default 0.02, one mesh
                   geom per part; the body keeps the hull case's mass,
                   centre and inertia, so only the surface differs; the
                   parts and their measured departure from the mesh are
                   cached under target/peer-cache/ and reported)
  protocol         dt, close_steps, settle_steps, push_steps, acceleration
                   (m/s^2), max_translation (m), max_rotation_deg, mu,
                   density (kg/m^3), kp, kv, armature, decide_early,
                   rest_window_steps, rest_after_steps, rest_margin, rest_fraction
  grasps           [{object_in_palm: 4x4 row-major, joints: {name: [pre, closed]}}]
  servos           optional, {joint name: {kp, kv, force, armature}}: simrun's
                   actuated drive (examples/peer_job.rs ... actuated): each
                   named joint's position servo with these gains, its force
                   limited to +-force, this armature — instead of the stiff
                   unlimited servos that stand in for the kinematic drive

The hand: the file's actuators are replaced by one position servo per hinge
or slide joint (kp, kv, no force limit: the kinematic drive's stand-in, "fingers as
stiff position servos") except the joints a kept <equality joint> couples to
another (the coupling drives them); hinge joints no grasp names (a wrist) are
removed, their bodies welded at 0, as simrun holds them exactly (on a stiff
servo the reaction of the closing fingers swung robot16's palm into the object
before the fingers arrived: the object drifted 2.8 mm); the children of every
body that does not move (welded, or a palm mounted on the world) get <exclude>
pairs with it, the parent filter MuJoCo applies only below a moving body
(without them the palm collided with its knuckles; an
armature of 1e6 kg m^2 on the servo instead conditioned the solver badly:
3x slower, rook grasps lost); implicitfast integrator, joint armature,
gravity off, every geom's sliding friction mu (MuJoCo takes the larger of a pair's). The palm body's
frame (`palm_body`, default "palm") is the hand's palm frame. The
object: a free body with the mesh geom at `density` (MuJoCo collides a mesh
as its convex hull). Per grasp: reset, object at object_in_palm, joints at
the pre-grasp; the servo targets follow the smoothstep closing from the
pre-grasp to the closed targets over close_steps, held for settle_steps;
then, from a copy of that state per direction, a force m·a along the
direction on the object for push_steps. A direction holds when the object's
pose relative to the palm body moved less than max_translation and turned
less than max_rotation_deg; with decide_early the same early decisions as
simrun's (over a limit: failed; within rest_fraction of both limits and the
drift over the last window, extrapolated with the margin, staying there:
held).

Output (stdout, JSON): {"mujoco": version, "grasps": [{success, tests:
[{direction, success, translation, rotation_deg, decided_at}],
start_distance}], "time_s": wall time of the grasps (model compile
excluded), "settings": {...}}.
"""

import copy
import hashlib
import json
import math
import os
import struct
import sys
import time

import mujoco
import numpy as np

DIRECTIONS = [
    (1.0, 0.0, 0.0),
    (-1.0, 0.0, 0.0),
    (0.0, 1.0, 0.0),
    (0.0, -1.0, 0.0),
    (0.0, 0.0, 1.0),
    (0.0, 0.0, -1.0),
]


def smoothstep(u):
    return u * u * (3.0 - 2.0 * u)


def read_mesh(path, scale):
    """Triangles (n x 3 x 3, metres after `scale`) of a binary or ASCII STL,
    or an OBJ (v/f lines, polygons fanned)."""
    data = open(path, "rb").read()
    if path.lower().endswith(".obj"):
        vs, tris = [], []
        for line in data.decode().splitlines():
            w = line.split()
            if not w:
                continue
            if w[0] == "v":
                vs.append([float(x) for x in w[1:4]])
            elif w[0] == "f":
                idx = [int(x.split("/")[0]) for x in w[1:]]
                idx = [i - 1 if i > 0 else len(vs) + i for i in idx]
                for k in range(1, len(idx) - 1):
                    tris.append([vs[idx[0]], vs[idx[k]], vs[idx[k + 1]]])
        return np.array(tris, dtype=float) * scale
    n = struct.unpack("<I", data[80:84])[0] if len(data) >= 84 else 0
    if len(data) == 84 + 50 * n:
        t = np.frombuffer(data, dtype=np.uint8, offset=84).reshape(n, 50)
        xyz = t[:, 12:48].copy().view("<f4").reshape(n, 3, 3)
        return xyz.astype(float) * scale
    pts = [
        [float(x) for x in line.split()[1:4]]
        for line in data.decode().splitlines()
        if line.strip().startswith("vertex")
    ]
    return np.array(pts, dtype=float).reshape(-1, 3, 3) * scale


def decompose(job):
    """The CoACD parts of the job's mesh at its scale ([(vertices, faces)],
    metres) and their departure from it (meshcheck.decomposition_deviation),
    cached: the decomposition takes 10-30 s and the measurement a minute for
    the rook."""
    import coacd
    import meshcheck

    threshold = float(job.get("coacd_threshold", 0.02))
    raw = open(job["mesh"], "rb").read()
    version = getattr(coacd, "__version__", "")
    key = hashlib.sha256(raw + repr((job["scale"], threshold, version)).encode()).hexdigest()[:20]
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.join(here, "..", "..", "target", "peer-cache")
    path = os.path.join(root, f"coacd-{key}.json")
    if os.path.exists(path):
        c = json.load(open(path))
        return [(np.array(v), np.array(f)) for v, f in c["parts"]], c["report"]
    tris = read_mesh(job["mesh"], job["scale"])
    verts, inv = np.unique(np.round(tris.reshape(-1, 3), 12), axis=0, return_inverse=True)
    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(verts, inv.reshape(-1, 3)), threshold=threshold, seed=0)
    parts = [(np.asarray(v, dtype=float), np.asarray(f, dtype=int)) for v, f in parts]
    report = {"threshold": threshold, "pieces": len(parts)}
    report.update(meshcheck.decomposition_deviation(tris, parts))
    os.makedirs(root, exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as o:
        json.dump({"parts": [(v.tolist(), f.tolist()) for v, f in parts], "report": report}, o)
    os.replace(tmp, path)
    return parts, report


def hull_inertial(job, p):
    """Mass (kg), centre, principal inertia and its frame of the object as
    the hull case builds it (one mesh geom at the protocol's density)."""
    s = mujoco.MjSpec()
    s.add_mesh(name="m", file=job["mesh"], scale=[job["scale"]] * 3)
    b = s.worldbody.add_body(name="o")
    b.add_freejoint()
    b.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="m", density=p["density"])
    m = s.compile()
    return (
        float(m.body_mass[1]),
        m.body_ipos[1].tolist(),
        m.body_inertia[1].tolist(),
        m.body_iquat[1].tolist(),
    )


# The lever (m) at which a slide's servo and armature equal a hinge's.
SLIDE_LEVER = 0.05


def build(job):
    """The model, the servoed joints' names, and what was built (object
    geometry, welded joints, removed tendons) for the output's settings."""
    p = job["protocol"]
    spec = mujoco.MjSpec.from_file(job["model"])
    if job.get("drop_equalities"):
        for e in list(spec.equalities):
            spec.delete(e)
    for a in list(spec.actuators):
        spec.delete(a)
    spec.option.timestep = p["dt"]
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    cone = job.get("cone", "pyramidal")
    spec.option.cone = (
        mujoco.mjtCone.mjCONE_ELLIPTIC if cone == "elliptic" else mujoco.mjtCone.mjCONE_PYRAMIDAL
    )
    spec.option.noslip_iterations = int(job.get("noslip_iterations", 0))
    # Joints that follow another through a kept <equality joint> coupling are
    # driven by it, not by a servo of their own (a servo holding them at 0
    # would fight the coupling).
    followers = {
        e.name1 for e in spec.equalities if e.type == mujoco.mjtEq.mjEQ_JOINT
    }
    named = set()
    for g in job["grasps"]:
        named.update(g["joints"].keys())
    held = [
        j
        for j in spec.joints
        if j.type in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        and j.name not in named
        and j.name not in followers
    ]
    info = {"held_joints": [j.name for j in held], "held_tendons_removed": 0}
    if held:
        # What refers to a welded joint goes with it: sensors (unused here)
        # and the tendons wrapping it (the Shadow hand's wrist limit
        # tendons), with the equalities on those tendons. Found on the
        # compiled model, whose tendon order is the spec's.
        m0 = spec.compile()
        ids = {m0.joint(j.name).id for j in held}
        gone = set()
        for t in range(m0.ntendon):
            adr, num = m0.tendon_adr[t], m0.tendon_num[t]
            if any(
                m0.wrap_type[w] == mujoco.mjtWrap.mjWRAP_JOINT and m0.wrap_objid[w] in ids
                for w in range(adr, adr + num)
            ):
                gone.add(t)
        for e in list(spec.equalities):
            if e.type == mujoco.mjtEq.mjEQ_TENDON and any(
                m0.tendon(t).name in (e.name1, e.name2) for t in gone
            ):
                spec.delete(e)
        tendons = list(spec.tendons)
        for t in sorted(gone, reverse=True):
            spec.delete(tendons[t])
        for x in list(spec.sensors):
            spec.delete(x)
        info["held_tendons_removed"] = len(gone)
    for j in held:
        b = j.parent
        spec.delete(j)
    # Below a body that does not move (a welded wrist, a palm mounted on the
    # world as in every gripper file read alone) MuJoCo's parent filter does
    # not apply: each such body's children get <exclude> pairs with it, as
    # simrun never collides a link with its parent (robosuite's Panda: its
    # jaws overlap the palm hull by 13 mm at every posture; unfiltered they
    # blew the object 5 m away).
    def static_bodies(b, moving):
        for c in iter_children(b):
            m = moving or len(c.joints) > 0
            if not m:
                yield c
            yield from static_bodies(c, m)

    def iter_children(b):
        c = b.first_body()
        while c is not None:
            yield c
            c = b.next_body(c)

    excluded = 0
    for b in list(static_bodies(spec.worldbody, False)):
        for c in iter_children(b):
            spec.add_exclude(bodyname1=b.name, bodyname2=c.name)
            excluded += 1
    info["static_parent_excludes"] = excluded
    servos = job.get("servos") or {}
    slides = {j.name for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_SLIDE}
    names = []
    for j in spec.joints:
        if j.name in servos:
            j.armature = servos[j.name]["armature"]
        elif j.type == mujoco.mjtJoint.mjJNT_HINGE:
            j.armature = p["armature"]
        elif j.type == mujoco.mjtJoint.mjJNT_SLIDE:
            j.armature = p["armature"] / SLIDE_LEVER**2
        if (
            j.type in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
            and j.name not in followers
        ):
            names.append(j.name)
    for g in spec.geoms:
        g.friction = [p["mu"], g.friction[1], g.friction[2]]
    for n in names:
        a = spec.add_actuator()
        a.name = n + "_servo"
        a.target = n
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        if n in servos:
            sv = servos[n]
            a.set_to_position(kp=sv["kp"], kv=sv["kv"])
            a.forcelimited = 1
            a.forcerange = [-sv["force"], sv["force"]]
        else:
            # A slide gets the hinge's servo and armature seen at a lever of
            # SLIDE_LEVER (kp/L^2, kv/L^2, armature/L^2: the same
            # dimensionless dynamics at the protocol's step). With the
            # hinge's numbers per metre (1000 N/m) a jaw squeezed 1 mm
            # pressed with 1 N and every Panda/Rethink sphere grasp slipped
            # out under the 1.9 N push.
            lever = SLIDE_LEVER**2 if n in slides else 1.0
            a.set_to_position(kp=p["kp"] / lever, kv=p["kv"] / lever)
            a.forcelimited = 0
        a.ctrllimited = 0
    body = spec.worldbody.add_body(name="object")
    body.add_freejoint()
    geometry = job.get("object_geometry", "hull")
    friction = [p["mu"], 0.005, 0.0001]
    if geometry == "coacd":
        mass, ipos, inertia, iquat = hull_inertial(job, p)
        body.explicitinertial = True
        body.mass, body.ipos, body.inertia, body.iquat = mass, ipos, inertia, iquat
        parts, report = decompose(job)
        for i, (v, _) in enumerate(parts):
            spec.add_mesh(name=f"object_part_{i}", uservert=v.reshape(-1).tolist())
            body.add_geom(
                type=mujoco.mjtGeom.mjGEOM_MESH,
                meshname=f"object_part_{i}",
                density=0.0,
                friction=friction,
            )
        info.update(object_geometry="coacd", **report)
    elif geometry == "hull":
        spec.add_mesh(name="object_mesh", file=job["mesh"], scale=[job["scale"]] * 3)
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname="object_mesh",
            density=p["density"],
            friction=friction,
        )
        info.update(object_geometry="hull", pieces=1)
    else:
        raise SystemExit(f"object_geometry: {geometry!r} is neither 'hull' nor 'coacd'")
    model = spec.compile()
    return model, names, info


def pose_of(m, d, body):
    t = np.eye(4)
    t[:3, :3] = d.xmat[body].reshape(3, 3)
    t[:3, 3] = d.xpos[body]
    return t


def motion(a, b):
    rel = np.linalg.inv(a) @ b
    c = max(-1.0, min(1.0, (np.trace(rel[:3, :3]) - 1.0) / 2.0))
    return float(np.linalg.norm(b[:3, 3] - a[:3, 3])), math.degrees(math.acos(c))


def main():
    job = json.load(open(sys.argv[1]))
    p = job["protocol"]
    model, names, info = build(job)
    obj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    palm = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, job.get("palm_body", "palm"))
    obj_jnt = model.body_jntadr[obj]
    obj_q = model.jnt_qposadr[obj_jnt]
    act = {n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n + "_servo") for n in names}
    qadr = {
        n: model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in names
    }
    mass = float(model.body_mass[obj])
    close, settle, push = p["close_steps"], p["settle_steps"], p["push_steps"]
    window = p["rest_window_steps"]
    out = []
    d = mujoco.MjData(model)
    t0 = time.perf_counter()
    for g in job["grasps"]:
        mujoco.mj_resetData(model, d)
        # The object at object_in_palm in the palm body's frame (the palm
        # does not move with the fingers; a hand mounted away from the
        # origin, as gymnasium's Shadow, is placed where it is).
        mujoco.mj_forward(model, d)
        t = pose_of(model, d, palm) @ np.array(g["object_in_palm"], dtype=float)
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, t[:3, :3].reshape(9).copy())
        d.qpos[obj_q : obj_q + 3] = t[:3, 3]
        d.qpos[obj_q + 3 : obj_q + 7] = q
        pre = {n: 0.0 for n in names}
        closed = {n: 0.0 for n in names}
        for n, (a, b) in g["joints"].items():
            pre[n], closed[n] = a, b
        for n in names:
            d.qpos[qadr[n]] = pre[n]
            d.ctrl[act[n]] = pre[n]
        # Coupled followers start where their coupling puts them.
        for i in range(model.neq):
            if model.eq_type[i] == mujoco.mjtEq.mjEQ_JOINT and model.eq_obj2id[i] >= 0:
                j1 = model.jnt_qposadr[model.eq_obj1id[i]]
                j2 = model.jnt_qposadr[model.eq_obj2id[i]]
                c = model.eq_data[i][:5]
                x = d.qpos[j2]
                d.qpos[j1] = c[0] + c[1] * x + c[2] * x**2 + c[3] * x**3 + c[4] * x**4
        mujoco.mj_forward(model, d)
        # The deepest hand–object penetration at the pre-grasp (m; < 0: none).
        start = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            if obj in (model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]):
                start = max(start, -float(c.dist))
        for k in range(close + settle):
            s = smoothstep(min(1.0, (k + 1) / close))
            for n in names:
                d.ctrl[act[n]] = pre[n] + s * (closed[n] - pre[n])
            mujoco.mj_step(model, d)
        tests = []
        for di in DIRECTIONS:
            e = copy.copy(d)
            s0 = np.linalg.inv(pose_of(model, e, palm)) @ pose_of(model, e, obj)
            e.xfrc_applied[obj, :3] = mass * p["acceleration"] * np.array(di)
            hist = [s0]
            tr, rot, decided, ok = 0.0, 0.0, None, None
            for k in range(push):
                mujoco.mj_step(model, e)
                rel = np.linalg.inv(pose_of(model, e, palm)) @ pose_of(model, e, obj)
                a, b = motion(s0, rel)
                tr, rot = max(tr, a), max(rot, b)
                done = k + 1
                if not p["decide_early"]:
                    continue
                if tr >= p["max_translation"] or rot >= p["max_rotation_deg"]:
                    decided, ok = done * p["dt"], False
                    break
                hist.append(rel)
                if window > 0 and done >= window and done >= p["rest_after_steps"]:
                    wt, wr = motion(hist[done - window], rel)
                    m = p["rest_margin"] * (push - done) / window
                    lt = p["rest_fraction"] * p["max_translation"]
                    lr = p["rest_fraction"] * p["max_rotation_deg"]
                    if tr <= lt and rot <= lr and tr + m * wt < lt and rot + m * wr < lr:
                        decided, ok = done * p["dt"], True
                        break
            if ok is None:
                ok = tr < p["max_translation"] and rot < p["max_rotation_deg"]
            tests.append(
                {
                    "direction": di,
                    "success": bool(ok),
                    "translation": tr,
                    "rotation_deg": rot,
                    "decided_at": decided,
                }
            )
        out.append(
            {"success": all(x["success"] for x in tests), "tests": tests, "start_penetration": start}
        )
    elapsed = time.perf_counter() - t0
    json.dump(
        {
            "mujoco": mujoco.__version__,
            "grasps": out,
            "time_s": elapsed,
            "settings": {
                "integrator": "implicitfast",
                "cone": job.get("cone", "pyramidal"),
                "noslip_iterations": int(job.get("noslip_iterations", 0)),
                "object_mass_kg": mass,
                **info,
                "servos": "actuated drive's" if job.get("servos") else "stiff, unlimited",
            },
        },
        sys.stdout,
    )


if __name__ == "__main__":
    main()
