#!/usr/bin/env python3
"""How close each `sratrl report` folder comes to the behaviour the paper reports, for choosing between readings of
its update cadence (issue #28, section 5): paper_behaviour.py DIR [DIR ...] prints three Markdown tables, a column
per folder.

1. Orderings: per metric and density, the share of method pairs that the folder orders as the paper's Table II
   does (Kendall concordance; pairs tied in the paper left out), over the five methods and over the four baselines
   alone (the claims about SRATRL are claims.py's). Absolute values are not comparable (the paper gives neither
   its episode length nor its reward weights), orderings are.
2. Curve shape: the training step at which the seeds' mean greedy return first covers 90 % of its rise from the
   first epoch to the last, per method (the paper: curves that "gradually improve" over 5e5 steps); "no rise" where
   the last epoch's return is not above the first's.
3. Training-time crashes in the first 1e5 steps and in the whole run, per method (the paper: SRATRL the fewest).
Reads tables/comparison.csv and runs/<method>_s<k>/metrics.csv."""
import csv
import glob
import itertools
import os
import re
import sys
from statistics import mean

DENSITIES = ["low", "medium", "high"]
METHODS = ["sratrl", "sac-lag", "ppo-lag", "egpo", "ft"]
LABEL = {"sratrl": "SRATRL", "sac-lag": "SAC-Lag", "ppo-lag": "PPO-Lag", "egpo": "EGPO-D", "ft": "FT"}
# The paper's Table II (paper/000_b2c16e8f2aa85627.txt, lines 629-633): low, medium, high.
PAPER = {
    "sratrl": {"average_reward": [48.01, 47.34, 46.03], "average_cost": [0.09, 0.11, 0.16],
               "crash_ratio": [0.01, 0.01, 0.02], "average_velocity": [21.97, 21.80, 21.30]},
    "sac-lag": {"average_reward": [45.34, 43.57, 43.16], "average_cost": [1.92, 1.69, 1.84],
                "crash_ratio": [0.06, 0.08, 0.09], "average_velocity": [21.37, 20.76, 20.46]},
    "ppo-lag": {"average_reward": [42.99, 42.54, 42.16], "average_cost": [0.64, 0.68, 0.85],
                "crash_ratio": [0.05, 0.05, 0.06], "average_velocity": [20.38, 20.31, 20.18]},
    "egpo": {"average_reward": [45.76, 44.55, 44.29], "average_cost": [0.55, 0.60, 0.67],
             "crash_ratio": [0.01, 0.03, 0.04], "average_velocity": [21.13, 20.66, 20.80]},
    "ft": {"average_reward": [44.65, 44.62, 43.65], "average_cost": [0.68, 0.84, 0.99],
           "crash_ratio": [0.02, 0.03, 0.05], "average_velocity": [20.63, 20.48, 19.64]},
}
METRICS = [("average_reward", "reward"), ("average_cost", "cost"), ("crash_ratio", "crash ratio"),
           ("average_velocity", "velocity")]


def means(folder):
    path = os.path.join(folder, "tables", "comparison.csv")
    if not os.path.exists(path):
        sys.exit(f"paper_behaviour.py: {path} not found (run `sratrl report {folder}` first)")
    return {(r["method"], r["metric"], r["density"]): float(r["mean"]) for r in csv.DictReader(open(path))}


def concordance(cells, metric, methods):
    """(concordant, comparable) pairs over every density."""
    agree = total = 0
    for d, density in enumerate(DENSITIES):
        for a, b in itertools.combinations(methods, 2):
            pa, pb = PAPER[a][metric][d], PAPER[b][metric][d]
            ma, mb = cells.get((a, metric, density)), cells.get((b, metric, density))
            if pa == pb or ma is None or mb is None:
                continue
            total += 1
            agree += (pa - pb) * (ma - mb) > 0
    return agree, total


def seed_curves(folder, method):
    """metrics.csv rows of each training seed of `method` (runs/<method>_s<k>, not its variants)."""
    paths = sorted(glob.glob(os.path.join(folder, "runs", f"{method}_s[0-9]*", "metrics.csv")))
    return [list(csv.DictReader(open(p))) for p in paths
            if re.fullmatch(rf"{re.escape(method)}_s\d+", os.path.basename(os.path.dirname(p)))]


def curve_reach(folder, method, share=0.9):
    rows = seed_curves(folder, method)
    if not rows:
        return None
    n = min(len(r) for r in rows)
    steps = [int(rows[0][i]["env_steps"]) for i in range(n)]
    ret = [mean(float(r[i]["eval_return"]) for r in rows) for i in range(n)]
    rise = ret[-1] - ret[0]
    reach = next(s for s, v in zip(steps, ret) if v - ret[0] >= share * rise) if rise > 0 else None
    return reach, steps[-1], len(rows)


def training_crashes(folder, method, within=100000):
    """Mean over seeds of the training crashes in the first `within` steps and in the whole run."""
    runs = seed_curves(folder, method)
    first = [max(float(r["train_crashes_total"]) for r in rows if int(r["env_steps"]) <= within) for rows in runs]
    whole = [float(rows[-1]["train_crashes_total"]) for rows in runs]
    return (mean(first), mean(whole), int(runs[0][-1]["env_steps"])) if runs else None


def main():
    folders = sys.argv[1:]
    if not folders:
        sys.exit(__doc__)
    cells = [means(f) for f in folders]
    names = [os.path.basename(os.path.normpath(f)) for f in folders]
    print("Orderings as in the paper's Table II (concordant / comparable method pairs over the three densities):\n")
    print("| metric | " + " | ".join(names) + " |")
    print("|---" * (len(names) + 1) + "|")
    for methods, what in [(METHODS, "all five"), (METHODS[1:], "baselines")]:
        totals = [[0, 0] for _ in folders]
        for metric, label in METRICS:
            row = []
            for k, c in enumerate(cells):
                a, t = concordance(c, metric, methods)
                totals[k][0] += a
                totals[k][1] += t
                row.append(f"{a}/{t}")
            print(f"| {label} ({what}) | " + " | ".join(row) + " |")
        print(f"| **every metric ({what})** | " +
              " | ".join(f"**{a}/{t} = {a / t:.2f}**" if t else "—" for a, t in totals) + " |")
    print("\nStep at which the mean greedy return covers 90 % of its rise (of the run's last step; seeds):\n")
    print("| method | " + " | ".join(names) + " |")
    print("|---" * (len(names) + 1) + "|")
    for m in METHODS:
        row = []
        for f in folders:
            r = curve_reach(f, m)
            if r is None:
                row.append("—")
            elif r[0] is None:
                row.append(f"no rise by {r[1]:,} (n = {r[2]})")
            else:
                row.append(f"{r[0]:,} of {r[1]:,} ({r[0] / r[1]:.0%}; n = {r[2]})")
        print(f"| {LABEL[m]} | " + " | ".join(row) + " |")
    print("\nTraining-time crashes in the first 1e5 environment steps, and in the whole run (mean over seeds):\n")
    print("| method | " + " | ".join(names) + " |")
    print("|---" * (len(names) + 1) + "|")
    for m in METHODS:
        row = [training_crashes(f, m) for f in folders]
        print(f"| {LABEL[m]} | " + " | ".join(f"{v[0]:,.0f}; {v[1]:,.0f} in {v[2]:,}" if v else "—" for v in row) + " |")

if __name__ == "__main__":
    main()
