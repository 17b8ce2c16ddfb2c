#!/usr/bin/env python3
"""Draws the report's figures from FIGURES_DIR/curves.csv (written by `sratrl report`): training curves with a
mean +- std band over seeds (Figs. 4-6 of the paper), the intervention rate of SRATRL vs EGPO-D (Fig. 8) and the
r* sensitivity (Fig. 7). Usage: figures.py FIGURES_DIR. Needs Debian's python3-matplotlib only."""
import csv
import functools
import glob
import os
import re
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {
    "sratrl": "SRATRL", "sac-lag": "SAC-Lag", "ppo-lag": "PPO-Lag", "egpo": "EGPO-D", "ft": "FT",
    "sratrl-no-ci": "w/o CI", "sratrl-no-ci-rs": "w/o CI and RS", "sratrl-no-ci-rs-cw": "w/o CI, RS and CW",
    "sratrl-no-rs": "w/o RS", "sratrl-no-cw": "w/o CW", "sratrl-rstar-0.1": "r* = 0.1",
    "sratrl-rstar-0.01": "r* = 0.01", "sratrl-rstar-0.001": "r* = 0.001", "sratrl-rstar-0.3": "r* = 0.3",
}
TITLES = {"avg_return": "Average reward", "avg_cost": "Average cost", "crash_ratio": "Crash ratio",
          "intervention_rate": "Intervention rate", "threshold": "Threshold \u03c4"}
# The y-axis of each metric: what one value is, with its unit (the training episodes of each epoch).
YLABELS = {"avg_return": "return per episode (reward summed)", "avg_cost": "cost per episode (THW cost summed)",
           "crash_ratio": "share of episodes that crash", "intervention_rate": "share of steps the teacher drives",
           "threshold": "\u03c4 (cost threshold, unitless)"}
# Variants that have a threshold tau (SRATRL's latch); EGPO-D has none and gets no line in that panel.
HAS_TAU = ("sratrl",)


def load(path):
    data = defaultdict(lambda: ([], [], []))  # (variant, metric) -> steps, mean, std
    seeds = {}  # variant -> number of seeds averaged
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            steps, mean, std = data[(row["variant"], row["metric"])]
            steps.append(float(row["env_steps"]))
            mean.append(float(row["mean"]))
            std.append(float(row["std"]))
            seeds[row["variant"]] = int(row.get("n") or 1)
    return data, seeds


def task_of(out, variant):
    """(scenario, density) the variant trained on, from its first run's config.toml (FIGURES_DIR/../runs)."""
    for cfg in sorted(glob.glob(os.path.join(out, "..", "runs", f"{variant}_s*", "config.toml"))):
        text = open(cfg).read()
        found = [re.search(rf'^{k} = "([^"]*)"', text, re.M) for k in ("scenario", "density")]
        if all(found):
            return found[0].group(1), found[1].group(1)
    return None


def panel(ax, data, variants, metric, labels=LABELS):
    drawn = False
    for v in variants:
        if (v, metric) not in data or (metric == "threshold" and not v.startswith(HAS_TAU)):
            continue
        steps, mean, std = data[(v, metric)]
        line, = ax.plot(steps, mean, label=labels.get(v, v))
        ax.fill_between(steps, [m - s for m, s in zip(mean, std)], [m + s for m, s in zip(mean, std)],
                        color=line.get_color(), alpha=0.2)
        drawn = True
    ax.set_xlabel("environment steps")
    ax.set_ylabel(YLABELS.get(metric, metric), fontsize=8)
    if metric in ("threshold", "intervention_rate", "crash_ratio"):
        ax.set_ylim(-0.02, 1.02)  # the whole range of a share or of tau, so a flat line still reads as its value
    ax.set_title(TITLES.get(metric, metric))
    ax.grid(alpha=0.3)
    return drawn


def draw(out, name, data, variants, metrics, labels=LABELS, seeds=None):
    if not any((v, m) in data for v in variants for m in metrics):
        return
    fig, axes = plt.subplots(1, len(metrics), figsize=(5 * len(metrics), 4.1), squeeze=False)
    for ax, metric in zip(axes[0], metrics):
        panel(ax, data, variants, metric, labels)
    axes[0][0].legend(fontsize=8)
    drawn = [v for v in variants if any((v, m) in data for m in metrics)]
    counts = sorted({(seeds or {}).get(v, 1) for v in drawn})
    task = next((t for t in (task_of(out, v) for v in drawn) if t), None)
    where = f"{task[0]}, density {task[1]}: " if task else ""
    fig.suptitle(f"{where}training episodes per epoch; lines: mean over {'/'.join(map(str, counts))} seeds, "
                 "shading: \u00b1 1 std over the seeds", fontsize=9)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(f"{out}/{name}.{ext}", dpi=120)
    plt.close(fig)


def main():
    out = sys.argv[1]
    data, seeds = load(f"{out}/curves.csv")
    figure = functools.partial(draw, seeds=seeds)
    curves = ["avg_return", "avg_cost", "crash_ratio"]
    figure(out, "comparison", data, ["sratrl", "sac-lag", "ppo-lag", "egpo", "ft"], curves)
    figure(out, "ablation_progressive", data, ["sratrl", "sratrl-no-ci", "sratrl-no-ci-rs", "sratrl-no-ci-rs-cw"],
           curves)
    figure(out, "ablation_components", data, ["sratrl", "sratrl-no-ci", "sratrl-no-rs", "sratrl-no-cw"], curves)
    figure(out, "intervention", data, ["sratrl", "sratrl-rstar-0.3", "egpo"], ["intervention_rate", "threshold"])
    sens = dict(LABELS, sratrl="r* = 0.05")
    figure(out, "sensitivity", data,
           ["sratrl-rstar-0.3", "sratrl-rstar-0.1", "sratrl", "sratrl-rstar-0.01", "sratrl-rstar-0.001"],
           ["avg_return", "avg_cost"], sens)


if __name__ == "__main__":
    main()
