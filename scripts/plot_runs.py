#!/usr/bin/env python3
"""Per-epoch curves of run directories, one panel per metrics.csv column and one line per run, with each run's
limit drawn where one applies (avg_cost: d; cost_estimate: the Q-budget b, both from train.json).
Usage: plot_runs.py OUT.png COLUMN[,COLUMN...] RUN_DIR [RUN_DIR...]. Needs Debian's python3-matplotlib only."""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LIMITS = {"avg_cost": "cost_limit", "cost_estimate": "q_budget"}
BOUNDED = {"threshold", "intervention_rate", "crash_ratio", "eval_crash_ratio", "eta"}
METHODS = {"sratrl": "SRATRL", "sac-lag": "SAC-Lag", "sac": "SAC", "ppo-lag": "PPO-Lag", "egpo": "EGPO-D",
           "ft": "FT"}
TITLES = {"avg_cost": "training episode cost (limit d dashed)", "cost_estimate": "cost estimate J_c (budget b dashed)",
          "multiplier": "multiplier beta", "temperature": "temperature alpha", "intervention_rate": "intervention rate",
          "threshold": "threshold tau", "shaping": "mean shaping beta log pi_T", "eta": "replay mix eta",
          "avg_return": "training episode return", "crash_ratio": "training crash ratio",
          "eval_return": "greedy evaluation return", "eval_cost": "greedy evaluation cost"}


def read_run(path):
    with open(os.path.join(path, "metrics.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(path, "train.json")) as f:
        train = json.load(f)
    return rows, train


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    out, columns, runs = sys.argv[1], sys.argv[2].split(","), sys.argv[3:]
    ncol = min(len(columns), 4)  # rows of at most four panels
    nrow = (len(columns) + ncol - 1) // ncol
    fig, grid = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.4 * nrow), squeeze=False)
    axes = [[ax for row in grid for ax in row][:len(columns)]]
    for ax in [ax for row in grid for ax in row][len(columns):]:
        ax.set_visible(False)
    seen = set()
    for run in runs:
        rows, train = read_run(run)
        steps = [float(r["env_steps"]) for r in rows]
        # The method and seed name a line; the folder only where two runs share both.
        label = f"{METHODS.get(train.get('algo'), train.get('algo', '?'))}, seed {train.get('seed', '?')}"
        if label in seen:
            label += f" ({os.path.basename(os.path.normpath(run))})"
        seen.add(label)
        for ax, col in zip(axes[0], columns):
            line, = ax.plot(steps, [float(r[col]) for r in rows], marker=".", label=label)
            if col in LIMITS and LIMITS[col] in train:
                ax.axhline(float(train[LIMITS[col]]), color=line.get_color(), linestyle="--", linewidth=0.8)
    for ax, col in zip(axes[0], columns):
        values = [abs(y) for line in ax.get_lines() for y in line.get_ydata()]
        # A diverging run would flatten every other line: symlog then, but never on a bounded column (tau, rates),
        # where it left two ticks and hid the values.
        if col not in BOUNDED and values and max(values) > 1e3 * max(1.0, sorted(values)[len(values) // 2]):
            ax.set_yscale("symlog", linthresh=1.0)
        ax.set_title(TITLES.get(col, col), fontsize=9)
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
