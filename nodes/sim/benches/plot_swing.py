"""Draws the unactuated swings that `step_vs_mujoco` wrote with BRACO_SWING_CSV=DIR:
braco, MuJoCo RK4 and MuJoCo Euler, one panel per joint (needs matplotlib).

    BRACO_SWING_CSV=/tmp/swing cargo bench -p braco-sim --bench step_vs_mujoco
    python nodes/sim/benches/plot_swing.py /tmp/swing/ur5_swing.csv docs/img/ur5_swing.png
"""

import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    src, dst = sys.argv[1], sys.argv[2]
    with open(src) as f:
        rows = list(csv.DictReader(f))
    time = [float(r["time"]) for r in rows]
    dof = sum(1 for k in rows[0] if k.startswith("braco_q"))
    fig, axes = plt.subplots(dof, 1, figsize=(8, 1.6 * dof), sharex=True)
    styles = [("mujoco_rk4", "MuJoCo RK4", "black", "-"), ("mujoco_euler", "MuJoCo Euler", "tab:orange", "--"), ("braco", "braco (rapier)", "tab:blue", "-")]
    for k, ax in enumerate(axes, start=1):
        for run, label, color, line in styles:
            ax.plot(time, [float(r[f"{run}_q{k}"]) for r in rows], line, color=color, label=label, linewidth=1.2)
        ax.set_ylabel(f"q{k} (rad)")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=3)
    axes[-1].set_xlabel("time (s), dt = 1 ms, no actuation")
    fig.suptitle(src.rsplit("/", 1)[-1].replace("_swing.csv", "") + ": the same swing in three integrators")
    fig.tight_layout()
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main()
