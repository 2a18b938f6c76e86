"""Plot the height of tower blocks over a run of the 16-block tower, from a
states file (docs/states.md) — the way one would compare grasplab with
another simulator or feed a learning pipeline.

    simrun scenes/tower.ron --no-render --states out/tower_states.npz
    python python/examples/tower_heights.py out/tower_states.npz [block_3 block_7 ...]

Reads the file with `grasplab.load_states` (JSON Lines or .npz; a `.npz` is
also readable with `numpy.load` alone). Prints, per block, its height at the
start and the end and the highest it went (scene units: cm), and with
matplotlib installed writes `<states>_heights.png` beside the file; without
it, says so and prints the table only.
"""

import sys
from pathlib import Path

import grasplab


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    path = Path(argv[1])
    s = grasplab.load_states(path)
    names = [str(n) for n in s["body_names"]]
    wanted = argv[2:] or [n for n in names if n.startswith("block_")][:4]
    missing = [n for n in wanted if n not in names]
    if missing:
        print(f"{path}: no body named {missing} (bodies: {names})")
        return 2
    t = s["time"]
    z = {n: s["position"][:, names.index(n), 2] for n in wanted}
    print(f"{path}: {len(t)} samples over {t[-1]:.2f} s")
    print(f"{'body':<12}{'z start':>10}{'z end':>10}{'z max':>10}")
    for n, h in z.items():
        print(f"{n:<12}{h[0]:>10.2f}{h[-1]:>10.2f}{h.max():>10.2f}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot written (pip install matplotlib)")
        return 0
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for n, h in z.items():
        ax.plot(t, h, label=n)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("height of the block's centre (scene units)")
    ax.set_title("tower: block heights over the run")
    ax.legend()
    ax.grid(alpha=0.3)
    out = path.with_name(path.stem + "_heights.png")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
