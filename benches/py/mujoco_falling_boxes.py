"""scenes/falling_boxes.ron (thesis Fig. 6.7) in MuJoCo, the peer of
`cargo bench --bench tower`'s falling-boxes rows: 500 unit boxes (5 x 5 x 20,
spacing 1.1, the lowest at z = 4, density 1) dropped onto a static sphere of
radius 25 centred at z = -22, a floor whose top is at z = -47; units cm,
g = 981, dt 1/120 s, 1440 steps (12 s), friction 0.5, 4 solver iterations
(Newton), with MuJoCo's sleeping off or on. The floor is a plane (MuJoCo
lets boxes tunnel through a 2-unit box floor at the impact speed, measured
here).

SETTINGS (optional): "pyramidal" (MuJoCo's default cones, as above) or
"elliptic-noslip" (elliptic cones and 2 noslip iterations: the settings
under which MuJoCo holds a box on a slope below the friction angle as
Coulomb friction and rapier do — benches/py/mujoco_incline.py; with
pyramidal cones the box creeps at 20 degrees and slides at 25).

Usage: python mujoco_falling_boxes.py REPS [SETTINGS]  ->  JSON on stdout:
{"mujoco", "settings", "rows": [{"sleep", "wall_s": [..], "median_s", "lowest_z",
"max_speed", "on_cap": [boxes above z = -40 at 1, 2, .., 12 s]}]}
"""

import json
import statistics
import sys
import time

import mujoco


SETTINGS = {
    "pyramidal": "",
    "elliptic-noslip": 'cone="elliptic" noslip_iterations="2"',
}


def xml(sleep, settings="pyramidal"):
    boxes = []
    for i in range(5):
        for j in range(5):
            for k in range(20):
                x, y, z = -2.2 + 1.1 * i, -2.2 + 1.1 * j, 4.0 + 1.1 * k
                boxes.append(
                    f'<body pos="{x} {y} {z}"><freejoint/>'
                    f'<geom type="box" size="0.5 0.5 0.5" density="1"/></body>'
                )
    flag = '<flag sleep="enable"/>' if sleep else ""
    return f"""<mujoco>
  <option timestep="{1 / 120}" gravity="0 0 -981" iterations="4" solver="Newton" {SETTINGS[settings]}>{flag}</option>
  <default><geom friction="0.5 0.005 0.0001"/></default>
  <worldbody>
    <geom type="plane" size="200 200 1" pos="0 0 -47"/>
    <geom type="sphere" size="25" pos="0 0 -22"/>
    {''.join(boxes)}
  </worldbody>
</mujoco>"""


def main():
    reps = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    settings = sys.argv[2] if len(sys.argv) > 2 else "pyramidal"
    rows = []
    for sleep in (False, True):
        m = mujoco.MjModel.from_xml_string(xml(sleep, settings))
        walls = []
        for _ in range(reps):
            d = mujoco.MjData(m)
            t0 = time.perf_counter()
            mujoco.mj_step(m, d, nstep=1440)
            walls.append(time.perf_counter() - t0)
        # Where the boxes are over time (a run of its own, not timed).
        d = mujoco.MjData(m)
        on_cap = []
        for _ in range(12):
            mujoco.mj_step(m, d, nstep=120)
            on_cap.append(int((d.xpos[1:, 2] > -40.0).sum()))
        z = d.xpos[1:, 2]
        v = d.cvel[1:, 3:]
        rows.append(
            {
                "sleep": sleep,
                "wall_s": walls,
                "median_s": statistics.median(walls),
                "lowest_z": float(z.min()),
                "max_speed": float((v * v).sum(axis=1).max() ** 0.5),
                "on_cap": on_cap,
            }
        )
    json.dump({"mujoco": mujoco.__version__, "settings": settings, "rows": rows}, sys.stdout)


if __name__ == "__main__":
    main()
