#!/usr/bin/env python3
"""Velocity against episode cost per density from `sratrl calibrate --json-out` files: the expert's caution sweep
as a line (each point labelled with its cost weight w), the other scripted drivers as markers (labelled with their
crash ratio), and the paper's Table II rows overlaid (stars, labelled with the paper's crash ratio). Files of a second scenario (e.g. the previous task) are drawn in grey for comparison.
Usage: calibration_figure.py OUT.png FILE.json [FILE.json ...]. Needs Debian's python3-matplotlib only."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DENSITIES = ["low", "medium", "high"]
# Paper Table II: (velocity m/s, episode cost, crash ratio) per density.
PAPER = {
    "SRATRL": [(21.97, 0.09, 0.01), (21.80, 0.11, 0.01), (21.30, 0.16, 0.02)],
    "SAC-Lag": [(21.37, 1.92, 0.06), (20.76, 1.69, 0.08), (20.46, 1.84, 0.09)],
    "PPO-Lag": [(20.38, 0.64, 0.05), (20.31, 0.68, 0.05), (20.18, 0.85, 0.06)],
    "EGPO": [(21.13, 0.55, 0.01), (20.66, 0.60, 0.03), (20.80, 0.67, 0.04)],
    "FT": [(20.63, 0.68, 0.02), (20.48, 0.84, 0.03), (19.64, 0.99, 0.05)],
}
MARKERS = {"idle": "s", "random": "x", "keep-right": "v"}


def main(out, files):
    docs = [json.load(open(f)) for f in files]
    scenarios = list(dict.fromkeys(d["scenario"] for d in docs))
    fig, axes = plt.subplots(1, 3, figsize=(15, 5.6), sharey=True)
    for ax, density in zip(axes, DENSITIES):
        for d in (d for d in docs if d["density"] == density):
            main_scenario = d["scenario"] == scenarios[0]
            colour = "tab:blue" if main_scenario else "0.6"
            expert = [p for p in d["points"] if p["driver"] == "expert"]
            ax.plot([p["cost"] for p in expert], [p["velocity"] for p in expert], "o-", color=colour,
                    label=f"expert over its cost weight w ({d['scenario']})")
            for i, p in enumerate(expert):
                if i % 2 == 0 or i == len(expert) - 1:  # every other label: the cautious end crowds
                    ax.annotate(f"w={p['caution']:g}", (p["cost"], p["velocity"]), fontsize=7, color=colour,
                                xytext=(2, 4), textcoords="offset points")
            for p in d["points"]:
                if p["driver"] in MARKERS:
                    ax.plot(p["cost"], p["velocity"], MARKERS[p["driver"]], color=colour, ms=7,
                            label=f"{p['driver']} ({d['scenario']})")
                    ax.annotate(f"crash {p['crash']:.2f}", (p["cost"], p["velocity"]), fontsize=6, color=colour,
                                xytext=(4, -8), textcoords="offset points")
        k = DENSITIES.index(density)
        for i, (method, rows) in enumerate(PAPER.items()):
            v, c, crash = rows[k]
            ax.plot(c, v, "*", ms=12, color=f"C{i + 1}", label=f"paper: {method}")
            ax.annotate(f"{crash:.2f}", (c, v), fontsize=6, color=f"C{i + 1}", xytext=(5, 2),
                        textcoords="offset points")
        ax.set_title(f"{density} density")
        ax.set_xlabel("episode cost (summed THW cost)")
        ax.set_xscale("symlog", linthresh=0.1)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("mean velocity [m/s]")
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle("Task frontier without training: velocity vs episode cost of the scripted drivers (300 episodes "
                 "each), the paper's Table II rows as stars (small numbers: crash ratios)")
    fig.tight_layout(rect=(0, 0.2, 1, 0.95))
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
