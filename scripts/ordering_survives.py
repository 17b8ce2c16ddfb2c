#!/usr/bin/python3
"""Whether the methods' ordering at one budget survives at another (issue #28: "whether the ordering at 1e5
survives at 5e5"). Usage:
  scripts/ordering_survives.py REFERENCE CANDIDATE --methods sratrl,sac-lag,ft [--ref-seeds 0,1,2] [--seeds 0]
For every metric and density: the methods ranked by the reference's mean over --ref-seeds, by the reference's
runs of the candidate's seeds alone (the same training seeds, so a change of rank there is the budget's, not the
draw's), and by the candidate; then how many method pairs keep their order. Metrics as compare_programmes.py
(higher reward, velocity and goal share rank first; lower cost and crash ratio). Markdown on stdout."""
import argparse
import itertools
import os
import statistics as st

from compare_programmes import DENSITIES, METRICS, evaluation

LOWER_IS_BETTER = {"average_cost", "crash_ratio"}
LABEL = {"sratrl": "SRATRL", "sac-lag": "SAC-Lag", "ppo-lag": "PPO-Lag", "egpo": "EGPO-D", "ft": "FT"}


def cell(folder, method, seeds, density, metric):
    return st.mean(evaluation(folder, method, s, density)[metric]["mean"] for s in seeds)


def ranking(values, metric):
    """Methods best first; ties keep the given order."""
    return sorted(values, key=lambda m: values[m] if metric in LOWER_IS_BETTER else -values[m])


def kept_pairs(a, b):
    """Method pairs ordered the same way (ties count as kept only when tied in both)."""
    kept = total = 0
    for x, y in itertools.combinations(a, 2):
        total += 1
        kept += (a[x] - a[y]) * (b[x] - b[y]) > 0 or (a[x] == a[y] and b[x] == b[y])
    return kept, total


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("reference")
    p.add_argument("candidate")
    p.add_argument("--methods", required=True)
    p.add_argument("--ref-seeds", default="0,1,2")
    p.add_argument("--seeds", default="0")
    a = p.parse_args()
    methods = a.methods.split(",")
    ref_seeds = [int(s) for s in a.ref_seeds.split(",")]
    seeds = [int(s) for s in a.seeds.split(",")]
    ref_name, cand_name = (os.path.basename(os.path.normpath(f)) for f in (a.reference, a.candidate))
    same = "seed " + a.seeds if len(seeds) == 1 else "seeds " + a.seeds
    print(f"| metric | density | {ref_name}, seeds {a.ref_seeds} | {ref_name}, {same} | {cand_name}, {same} | "
          f"pairs kept ({same}) |")
    print("|---|---|---|---|---|---|")
    kept_all = total_all = 0
    for metric, label, digits in METRICS:
        for d in DENSITIES:
            ref = {m: cell(a.reference, m, ref_seeds, d, metric) for m in methods}
            ref_same = {m: cell(a.reference, m, seeds, d, metric) for m in methods}
            cand = {m: cell(a.candidate, m, seeds, d, metric) for m in methods}
            show = lambda v: " > ".join(f"{LABEL.get(m, m)} {v[m]:.{digits}f}" for m in ranking(v, metric))
            kept, total = kept_pairs(ref_same, cand)
            kept_all += kept
            total_all += total
            print(f"| {label} | {d} | {show(ref)} | {show(ref_same)} | {show(cand)} | {kept}/{total} |")
    print(f"\nMethod pairs in the same order at both budgets ({same}), over every metric and density: "
          f"{kept_all}/{total_all}. Each ranking is best first.")


if __name__ == "__main__":
    main()
