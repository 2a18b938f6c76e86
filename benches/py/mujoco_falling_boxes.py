"""scenes/falling_boxes.ron (thesis Fig. 6.7) in MuJoCo, the peer of
`cargo bench --bench tower`'s falling-boxes rows: 500 unit boxes (5 x 5 x 20,
spacing 1.1, the lowest at z = 4, density 1) dropped onto a static sphere of
radius 25 centred at z = -22, a floor whose top is at z = -47; units cm,
g = 981, dt 1/120 s, 1440 steps (12 s), friction 0.5, 4 solver iterations
(Newton), with MuJoCo's sleeping off or on. The floor is a plane (MuJoCo
lets boxes tunnel through a 2-unit box floor at the impact speed, measured
here).

Usage: python mujoco_falling_boxes.py REPS  ->  JSON on stdout:
{"mujoco", "rows": [{"sleep", "wall_s": [..], "median_s", "lowest_z", "max_speed"}]}
"""

import json
import statistics
import sys
import time

import mujoco


def xml(sleep):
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
  <option timestep="{1 / 120}" gravity="0 0 -981" iterations="4" solver="Newton">{flag}</option>
  <default><geom friction="0.5 0.005 0.0001"/></default>
  <worldbody>
    <geom type="plane" size="200 200 1" pos="0 0 -47"/>
    <geom type="sphere" size="25" pos="0 0 -22"/>
    {''.join(boxes)}
  </worldbody>
</mujoco>"""


def main():
    reps = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    rows = []
    for sleep in (False, True):
        m = mujoco.MjModel.from_xml_string(xml(sleep))
        walls = []
        for _ in range(reps):
            d = mujoco.MjData(m)
            t0 = time.perf_counter()
            mujoco.mj_step(m, d, nstep=1440)
            walls.append(time.perf_counter() - t0)
        z = d.xpos[1:, 2]
        v = d.cvel[1:, 3:]
        rows.append(
            {
                "sleep": sleep,
                "wall_s": walls,
                "median_s": statistics.median(walls),
                "lowest_z": float(z.min()),
                "max_speed": float((v * v).sum(axis=1).max() ** 0.5),
            }
        )
    json.dump({"mujoco": mujoco.__version__, "rows": rows}, sys.stdout)


if __name__ == "__main__":
    main()
