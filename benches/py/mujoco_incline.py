"""The incline case of src/physics/known.rs (`Incline`) in MuJoCo: a unit
box (density 1) resting face down on a plane, gravity 981 cm/s² turned by
the slope angle about y, friction 0.5 (friction angle 26.57°), dt 1/120 s,
4 iterations (Newton), as the falling-boxes bench sets MuJoCo; once with its
cones (pyramidal) and once with elliptic cones and 2 noslip iterations.
Coulomb friction holds the box below the friction angle and lets it slide at
g (sin θ − μ cos θ) above.

Also the cap case of `BoxOnCap`: the unit box resting face down on a static
sphere of radius 25 at angle_deg from its top (no floor), with the angle of
its centre from the top after each second.

Usage: python mujoco_incline.py  ->  JSON on stdout:
{"mujoco", "rows": [{"settings", "angle_deg", "duration_s", "displacement", "speed",
"acceleration", "expected_acceleration"}],
"cap": [{"settings", "angle_deg", "angles": [deg at 1, 2, .. 10 s]}],
"column": [{"settings", "count", "moved_sideways", "turned_deg", "top"}]}   (cm, s, degrees)

And the column case of `Column`: `count` unit boxes aligned one above the
other 0.1 apart, the lowest 50 above the floor (a plane), let fall for 3 s;
by symmetry the column lands and stands (no sideways motion, no turn).
"""

import json
import math
import sys

import mujoco

SETTINGS = {
    "pyramidal": 'cone="pyramidal"',
    "elliptic, noslip 2": 'cone="elliptic" noslip_iterations="2"',
}


def run(angle_deg, settings, duration):
    th = math.radians(angle_deg)
    g = (981.0 * math.sin(th), 0.0, -981.0 * math.cos(th))
    xml = f"""<mujoco>
  <option timestep="{1 / 120}" gravity="{g[0]} {g[1]} {g[2]}" iterations="4" solver="Newton" {SETTINGS[settings]}/>
  <default><geom friction="0.5 0.005 0.0001"/></default>
  <worldbody>
    <geom type="plane" size="500 50 1"/>
    <body pos="0 0 0.5"><freejoint/><geom type="box" size="0.5 0.5 0.5" density="1"/></body>
  </worldbody>
</mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    x0 = float(d.xpos[1, 0])
    n = round(duration * 120)
    v_mid = 0.0
    for k in range(n):
        mujoco.mj_step(m, d)
        if k + 1 == n // 2:
            v_mid = float(d.qvel[0])
    v = d.qvel[:3]
    return {
        "settings": settings,
        "angle_deg": angle_deg,
        "duration_s": duration,
        "displacement": float(d.xpos[1, 0]) - x0,
        "speed": float((v * v).sum() ** 0.5),
        "acceleration": (float(d.qvel[0]) - v_mid) / ((n - n // 2) / 120),
        "expected_acceleration": max(0.0, 981.0 * (math.sin(th) - 0.5 * math.cos(th))),
    }


def cap(angle_deg, settings, seconds=10):
    t = math.radians(angle_deg)
    c = 25.5
    xml = f"""<mujoco>
  <option timestep="{1 / 120}" gravity="0 0 -981" iterations="4" solver="Newton" {SETTINGS[settings]}/>
  <default><geom friction="0.5 0.005 0.0001"/></default>
  <worldbody>
    <geom type="sphere" size="25"/>
    <body pos="{c * math.sin(t)} 0 {c * math.cos(t)}" quat="{math.cos(t / 2)} 0 {math.sin(t / 2)} 0">
      <freejoint/><geom type="box" size="0.5 0.5 0.5" density="1"/>
    </body>
  </worldbody>
</mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    angles = []
    for _ in range(seconds):
        mujoco.mj_step(m, d, nstep=120)
        p = d.xpos[1]
        angles.append(math.degrees(math.atan2(math.hypot(p[0], p[1]), p[2])))
    return {"settings": settings, "angle_deg": angle_deg, "angles": angles}


def column(count, settings, gap=0.1, drop=50.0, seconds=3.0):
    boxes = "".join(
        f'<body pos="0 0 {drop + 0.5 + k * (1.0 + gap)}"><freejoint/>'
        f'<geom type="box" size="0.5 0.5 0.5" density="1"/></body>'
        for k in range(count)
    )
    xml = f"""<mujoco>
  <option timestep="{1 / 120}" gravity="0 0 -981" iterations="4" solver="Newton" {SETTINGS[settings]}/>
  <default><geom friction="0.5 0.005 0.0001"/></default>
  <worldbody>
    <geom type="plane" size="200 200 1"/>
    {boxes}
  </worldbody>
</mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, nstep=round(seconds * 120))
    moved, turned, top = 0.0, 0.0, -math.inf
    for b in range(1, count + 1):
        p = d.xpos[b]
        r = d.xmat[b]
        moved = max(moved, math.hypot(p[0], p[1]))
        tr = r[0] + r[4] + r[8]
        turned = max(turned, math.degrees(math.acos(max(-1.0, min(1.0, (tr - 1.0) / 2.0)))))
        top = max(top, p[2])
    return {"settings": settings, "count": count, "moved_sideways": moved, "turned_deg": turned, "top": top}


def main():
    rows = []
    for s in SETTINGS:
        for a in (10.0, 20.0, 25.0):
            rows.append(run(a, s, 5.0))
        for a in (30.0, 40.0):
            rows.append(run(a, s, 1.0))
    caps = [cap(a, s) for s in SETTINGS for a in (5.0, 10.0, 15.0, 20.0)]
    columns = [column(n, s) for s in SETTINGS for n in (1, 2, 5, 20)]
    json.dump({"mujoco": mujoco.__version__, "rows": rows, "cap": caps, "column": columns}, sys.stdout)


if __name__ == "__main__":
    main()
