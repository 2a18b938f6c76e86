"""Close the Three Finger hand on a sphere with a force-feedback rule written
in Python, then lift it (grasplab.Simulation; scenes/control/grip_sphere.ron).

The rule, per finger: while no link of the finger touches the sphere, curl
its three joints together at `speed` rad/s; once it touches, change the curl
in proportion to the error between the target normal force and the measured
one (the contact forces the simulation reports per link and touching body).
The palm then rises 10 units in 1 s with the rule still running. The sphere
is held by friction alone: a target force too small to carry its weight
(μ = 1, three contacts: each needs more than a third of m·g) lets it slip.

Run: python python/examples/force_feedback.py [target_force]
Units are the scene's: cm, g, s (forces g·cm/s²; the sphere weighs ≈ 3.5e5).
"""

import sys
from pathlib import Path

import numpy as np

import grasplab

SCENE = Path(__file__).resolve().parents[2] / "scenes" / "control" / "grip_sphere.ron"
FINGERS = ("finger1", "finger2", "finger3")


def finger_forces(obs, body="sphere"):
    """Normal contact force magnitude on each finger from `body`."""
    out = {f: 0.0 for f in FINGERS}
    for link, other, force in obs["contacts"]:
        finger = link.split("/")[0]
        if other == body and finger in out:
            out[finger] += float(np.linalg.norm(force))
    return out


def grip_and_lift(target_force=3e5, scene=SCENE, gain=2e-7, speed=1.0, open_angle=-0.3,
                  palm_height=21.1, lift=10.0):
    """Runs the control loop; returns what a test or a plot needs."""
    sim = grasplab.Simulation(str(scene))
    dt = sim.dt
    sphere = sim.body("sphere")
    start = sim.observe()
    palm = start["palm"].copy()
    z_top = palm[2, 3]
    curl = {f: open_angle for f in FINGERS}
    targets = lambda: {f: [c, c, c] for f, c in curl.items()}  # noqa: E731
    # 1. Descend with the fingers opened, in 1 s.
    n = round(1.0 / dt)
    for k in range(n):
        p = palm.copy()
        p[2, 3] = z_top + (palm_height - z_top) * (k + 1) / n
        sim.step(palm=p, joint_targets=targets())
    palm = sim.observe()["palm"].copy()
    history = []

    def control():
        forces = finger_forces(sim.observe())
        for f in FINGERS:
            if forces[f] <= 0.0:
                curl[f] += speed * dt
            else:
                curl[f] += gain * (target_force - forces[f]) * dt
        history.append((sim.time, forces))

    # 2. Close under force feedback for 1.5 s.
    for _ in range(round(1.5 / dt)):
        control()
        sim.step(joint_targets=targets())
    closed = sim.observe()
    z0 = closed["poses"][sphere][2, 3]
    # 3. Lift, the rule still running, then hold for 0.5 s.
    for k in range(n):
        control()
        p = palm.copy()
        p[2, 3] += lift * (k + 1) / n
        sim.step(palm=p, joint_targets=targets())
    for _ in range(round(0.5 / dt)):
        control()
        sim.step(joint_targets=targets())
    end = sim.observe()
    return {
        "sim": sim,
        "rise": end["poses"][sphere][2, 3] - z0,
        "palm_rise": end["palm"][2, 3] - palm[2, 3],
        "closed_forces": finger_forces(closed),
        "end_forces": finger_forces(end),
        "curl": dict(curl),
        "history": history,
        "end": end,
    }


if __name__ == "__main__":
    target = float(sys.argv[1]) if len(sys.argv) > 1 else 3e5
    r = grip_and_lift(target)
    print(f"target force {target:.3g}: the sphere rose {r['rise']:.2f} of the palm's {r['palm_rise']:.2f}")
    print("forces at the end:", {f: round(v) for f, v in r["end_forces"].items()})
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        t = [h[0] for h in r["history"]]
        for f in FINGERS:
            plt.plot(t, [h[1][f] for h in r["history"]], label=f)
        plt.axhline(target, color="k", lw=0.5)
        plt.xlabel("time (s)")
        plt.ylabel("normal force on the sphere (g·cm/s²)")
        plt.legend()
        plt.savefig("force_feedback.png", dpi=120)
        print("wrote force_feedback.png")
    except ImportError:
        print("(matplotlib is not installed: no plot)")
