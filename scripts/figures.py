#!/usr/bin/env python3
"""Draws the report's figures from FIGURES_DIR/curves.csv (written by `sratrl report`): training curves with a
mean +- std band over seeds (Figs. 4-6 of the paper), the intervention rate of SRATRL vs EGPO-D (Fig. 8) and the
r* sensitivity (Fig. 7). Usage: figures.py FIGURES_DIR. Needs Debian's python3-matplotlib only."""
import csv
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
          "intervention_rate": "Intervention rate", "threshold": "Threshold tau"}


def load(path):
    data = defaultdict(lambda: ([], [], []))  # (variant, metric) -> steps, mean, std
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            steps, mean, std = data[(row["variant"], row["metric"])]
            steps.append(float(row["env_steps"]))
            mean.append(float(row["mean"]))
            std.append(float(row["std"]))
    return data


def panel(ax, data, variants, metric, labels=LABELS):
    drawn = False
    for v in variants:
        if (v, metric) not in data:
            continue
        steps, mean, std = data[(v, metric)]
        line, = ax.plot(steps, mean, label=labels.get(v, v))
        ax.fill_between(steps, [m - s for m, s in zip(mean, std)], [m + s for m, s in zip(mean, std)],
                        color=line.get_color(), alpha=0.2)
        drawn = True
    ax.set_xlabel("environment steps")
    ax.set_title(TITLES.get(metric, metric))
    ax.grid(alpha=0.3)
    return drawn


def figure(out, name, data, variants, metrics, labels=LABELS):
    if not any((v, m) in data for v in variants for m in metrics):
        return
    fig, axes = plt.subplots(1, len(metrics), figsize=(5 * len(metrics), 3.8), squeeze=False)
    for ax, metric in zip(axes[0], metrics):
        panel(ax, data, variants, metric, labels)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(f"{out}/{name}.{ext}", dpi=120)
    plt.close(fig)


def main():
    out = sys.argv[1]
    data = load(f"{out}/curves.csv")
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
