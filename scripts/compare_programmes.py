#!/usr/bin/python3
"""Two programmes' runs of the same commands side by side (an engine or a precision against the reference):
per method and density the final greedy evaluation over training seeds, whether the candidate's seed mean lies
inside the reference's seed range and whether the two differ at the 95 % level (Student t over training seeds), the
training-time crashes and the training rate. Usage:
  scripts/compare_programmes.py REFERENCE CANDIDATE --methods sratrl,sac-lag [--seeds 0,1,2] [--labels torch,native]
REFERENCE and CANDIDATE are programme folders (each with runs/METHOD_sSEED/eval_SCENARIO_DENSITY.json). Markdown on
stdout; the counts on the last lines. With 3 seeds a side, a candidate of the same distribution falls outside the
reference's range in about 37 % of continuous cells (simulated), and differs at the 95 % level in 5 %."""
import argparse
import csv
import glob
import json
import os
import statistics as st
import sys

METRICS = [("average_reward", "reward", 2), ("average_velocity", "velocity m/s", 2), ("average_cost", "cost", 2),
           ("crash_ratio", "crash", 3), ("goal_ratio", "goal", 2)]
DENSITIES = ("low", "medium", "high")
T975 = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45, 7: 2.36, 8: 2.31, 9: 2.26, 10: 2.23}


def differs(a, b):
    """Two-sided Student t (pooled variance) at the 95 % level; equal constant samples do not differ."""
    df = len(a) + len(b) - 2
    pooled = ((len(a) - 1) * st.variance(a) + (len(b) - 1) * st.variance(b)) / df
    gap = abs(st.mean(a) - st.mean(b))
    if pooled == 0:
        return gap > 0
    return gap / (pooled * (1 / len(a) + 1 / len(b))) ** 0.5 > T975.get(df, 2.0)


def evaluation(folder, method, seed, density):
    found = glob.glob(os.path.join(folder, "runs", f"{method}_s{seed}", f"eval_*_{density}.json"))
    if len(found) != 1:
        sys.exit(f"compare_programmes: {folder}: expected one {density} evaluation of {method}_s{seed}, found {len(found)}")
    with open(found[0]) as f:
        return json.load(f)


def training(folder, method, seed):
    """(training crashes, median gradient steps per second over the epochs) of one run."""
    run = os.path.join(folder, "runs", f"{method}_s{seed}")
    with open(os.path.join(run, "metrics.csv")) as f:
        crashes = int(float(list(csv.DictReader(f))[-1]["train_crashes_total"]))
    with open(os.path.join(run, "timing.csv")) as f:
        rate = st.median(float(r["grad_steps_per_s"]) for r in csv.DictReader(f))
    return crashes, rate


def spread(values, digits):
    sd = st.stdev(values) if len(values) > 1 else 0.0
    return f"{st.mean(values):.{digits}f} ± {sd:.{digits}f} [{min(values):.{digits}f}, {max(values):.{digits}f}]"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("reference")
    p.add_argument("candidate")
    p.add_argument("--methods", required=True)
    p.add_argument("--seeds", default="0,1,2")
    p.add_argument("--labels", default="reference,candidate")
    a = p.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    labels = a.labels.split(",")
    folders = [a.reference, a.candidate]
    outside = cells = different = 0
    print("Final greedy evaluation, mean ± std [min, max] over training seeds " + ", ".join(map(str, seeds)) +
          " of each run's evaluation mean; **bold**: the candidate's mean outside the reference's seed range; last"
          " column: the two differ at the 95 % level (Student t).\n")
    print("| method | density | metric | " + " | ".join(labels) + " | differ |")
    print("|---|---|---|---|---|---|")
    for method in a.methods.split(","):
        for density in DENSITIES:
            evals = [[evaluation(f, method, s, density) for s in seeds] for f in folders]
            for key, label, digits in METRICS:
                ref, cand = ([e[key]["mean"] for e in side] for side in evals)
                out = not min(ref) <= st.mean(cand) <= max(ref)
                diff = len(seeds) > 1 and differs(ref, cand)
                outside += out
                different += diff
                cells += 1
                shown = spread(cand, digits)
                print(f"| {method} | {density} | {label} | {spread(ref, digits)} | " +
                      (f"**{shown}**" if out else shown) + f" | {'yes' if diff else 'no'} |")
    print("\n| method | " + " | ".join(f"{l}: training crashes (per seed)" for l in labels) + " | " +
          " | ".join(f"{l}: gradient steps/s (median epoch, per seed)" for l in labels) + " |")
    print("|---|" + "---|" * (2 * len(labels)))
    for method in a.methods.split(","):
        rows = [[training(f, method, s) for s in seeds] for f in folders]
        crashes = [", ".join(str(c) for c, _ in side) for side in rows]
        rates = [", ".join(f"{r:.0f}" for _, r in side) for side in rows]
        print(f"| {method} | " + " | ".join(crashes) + " | " + " | ".join(rates) + " |")
    print(f"\n{cells - outside} of {cells} cells inside the reference's seed range; {outside} outside.")
    print(f"{different} of {cells} cells differ at the 95 % level.")


if __name__ == "__main__":
    main()
