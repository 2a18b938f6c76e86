"""The pinched-ball case (`grasplab::physics::known::PinchedBall`) in MuJoCo,
under several contact settings: a ball (radius r, density rho) between two
pads (2 m tall) free to slide along x only, each pressed with a constant force N;
gravity off; friction mu; after `settle` a force F along +z on the ball.
Rigid Coulomb answer: no motion while F <= 2 mu N, else acceleration
(F - 2 mu N) / m.

Input: a JSON file {"case": {radius, density, normal_force, mu, dt,
solver_iterations, settle}, "pushes": [[F, duration]...]}. Output (stdout,
JSON): one row per setting and push: displacement (m), the acceleration
over the push's second half (velocity change / time), the expected one.
"""

import json
import sys

import mujoco

SETTINGS = [
    ("pyramidal, condim 3", "pyramidal", 3, 0),
    ("elliptic, condim 3", "elliptic", 3, 0),
    ("elliptic, condim 3, 2 noslip iterations", "elliptic", 3, 2),
    ("elliptic, condim 6, 2 noslip iterations", "elliptic", 6, 2),
]


def xml(c, cone, condim, noslip):
    r = c["radius"]
    h = [0.01, 4 * r, 1.0]
    mu = c["mu"]
    pads = ""
    for s, name in ((1, "padp"), (-1, "padn")):
        pads += f"""
    <body name="{name}" pos="{s * (r + h[0])} 0 0">
      <joint name="{name}_x" type="slide" axis="1 0 0"/>
      <geom type="box" size="{h[0]} {h[1]} {h[2]}" density="{c['density']}"
            condim="{condim}" friction="{mu} 0.005 0.0001"/>
    </body>"""
    return f"""<mujoco>
  <option timestep="{c['dt']}" gravity="0 0 0" integrator="implicitfast"
          cone="{cone}" noslip_iterations="{noslip}"/>
  <worldbody>
    <body name="ball">
      <freejoint/>
      <geom type="sphere" size="{r}" density="{c['density']}" condim="{condim}"
            friction="{mu} 0.005 0.0001"/>
    </body>{pads}
  </worldbody>
</mujoco>"""


def run(c, cone, condim, noslip, push, duration):
    m = mujoco.MjModel.from_xml_string(xml(c, cone, condim, noslip))
    d = mujoco.MjData(m)
    ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ball")
    pp = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "padp")
    pn = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "padn")
    d.xfrc_applied[pp, 0] = -c["normal_force"]
    d.xfrc_applied[pn, 0] = c["normal_force"]
    for _ in range(round(c["settle"] / c["dt"])):
        mujoco.mj_step(m, d)
    z0 = float(d.xpos[ball][2])
    d.xfrc_applied[ball, 2] = push
    n = round(duration / c["dt"])
    v_mid = 0.0
    for k in range(n):
        mujoco.mj_step(m, d)
        if k + 1 == n // 2:
            v_mid = float(d.qvel[2])
    disp = float(d.xpos[ball][2]) - z0
    mass = float(m.body_mass[ball])
    return {
        "displacement": disp,
        # Over the push's second half: past the onset of sliding.
        "acceleration": (float(d.qvel[2]) - v_mid) / ((n - n // 2) * c["dt"]),
        "expected_acceleration": max(0.0, push - 2 * c["mu"] * c["normal_force"]) / mass,
        "mass": mass,
    }


def main():
    job = json.load(open(sys.argv[1]))
    c = job["case"]
    rows = []
    for name, cone, condim, noslip in SETTINGS:
        for f, duration in job["pushes"]:
            r = run(c, cone, condim, noslip, f, duration)
            r.update({"setting": name, "push": f, "duration": duration})
            rows.append(r)
    json.dump({"mujoco": mujoco.__version__, "rows": rows}, sys.stdout)


if __name__ == "__main__":
    main()
