#!/usr/bin/env python3
"""The paper's claims checked against a `sratrl report` folder: claims.py DIR [DIR ...] prints one Markdown table,
a column per folder. A claim comparing SRATRL with another row holds when SRATRL is better by more than two
standard errors (sample std over training seeds, sqrt(s1²/n1 + s2²/n2)), does not hold when the other row is better
by that much, and is not resolved otherwise (or with fewer than 2 seeds on a side). Reads tables/*.csv and
figures/curves.csv only."""
import csv
import math
import os
import sys
from collections import defaultdict

DENSITIES = ["low", "medium", "high"]
BASELINES = ["sac-lag", "ppo-lag", "egpo", "ft"]
LABEL = {"sac-lag": "SAC-Lag", "ppo-lag": "PPO-Lag", "egpo": "EGPO-D", "ft": "FT", "sratrl-no-ci": "w/o CI",
         "sratrl-no-rs": "w/o RS", "sratrl-no-cw": "w/o CW", "sratrl-rstar-0.1": "r*=0.1",
         "sratrl-rstar-0.01": "r*=0.01", "sratrl-rstar-0.001": "r*=0.001"}


def table(path):
    cells = {}
    if os.path.exists(path):
        for r in csv.DictReader(open(path)):
            n = int(float(r["n"]))
            sd = float(r["std"]) * math.sqrt(n / (n - 1)) if n > 1 else 0.0  # the report's std is the population's
            cells[(r["method"], r["metric"], r["density"])] = (float(r["mean"]), sd, n)
    return cells


def compare(a, b, lower_better):
    """+1: a better (resolved), -1: b better (resolved), 0: not resolved; None: missing."""
    if a is None or b is None:
        return None
    (ma, sa, na), (mb, sb, nb) = a, b
    if na < 2 or nb < 2:
        return 0
    d = (mb - ma) if lower_better else (ma - mb)
    se = math.sqrt(sa * sa / na + sb * sb / nb)
    return 1 if d > 2 * se else (-1 if d < -2 * se else 0)


def best_claim(cells, metric, lower_better, rows, density, reference="sratrl"):
    ref = cells.get((reference, metric, density))
    if ref is None:
        return "not measured"
    verdicts, beaten_by = [], []
    for r in rows:
        v = compare(ref, cells.get((r, metric, density)), lower_better)
        if v is None:
            continue
        verdicts.append(v)
        if v == -1:
            beaten_by.append(LABEL.get(r, r))
    if not verdicts:
        return "not measured"
    nums = f"{ref[0]:.3g}" + "".join(f", {LABEL.get(r, r)} {cells[(r, metric, density)][0]:.3g}" for r in rows
                                       if (r, metric, density) in cells)
    n = ref[2]
    if beaten_by:
        return f"does not hold ({', '.join(beaten_by)} better; {nums}; n = {n})"
    if all(v == 1 for v in verdicts):
        return f"holds ({nums}; n = {n})"
    return f"not resolved ({nums}; n = {n})"


def curves(path):
    data = defaultdict(list)
    if os.path.exists(path):
        for r in csv.DictReader(open(path)):
            data[(r["variant"], r["metric"])].append((float(r["env_steps"]), float(r["mean"]), float(r["std"]),
                                                      int(float(r["n"]))))
    return data


def regulation(data):
    ir, tau = data.get(("sratrl", "intervention_rate")), data.get(("sratrl", "threshold"))
    if not ir or not tau:
        return "not measured"
    q = max(1, len(ir) // 4)
    first = sum(x[1] for x in ir[:q]) / q
    last = sum(x[1] for x in ir[-q:]) / q
    tau_end, tau_max = tau[-1][1], max(x[1] for x in tau)
    falls, rises = last < first - 0.05, tau_end > 0.0
    verdict = "holds" if falls and rises else ("partly" if falls or rises else "does not hold")
    return (f"{verdict} (intervention rate {first:.2f} in the first quarter of training, {last:.2f} in the last; "
            f"τ at the end {tau_end:.3f}, highest {tau_max:.3f}; n = {ir[-1][3]})")


def ablation(cells, variant):
    better = worse = 0
    parts = []
    for d in DENSITIES:
        for metric, lower in (("average_reward", False), ("average_cost", True), ("crash_ratio", True)):
            v = compare(cells.get(("sratrl", metric, d)), cells.get((variant, metric, d)), lower)
            if v is None:
                continue
            better += v == 1
            worse += v == -1
        a, b = cells.get(("sratrl", "average_reward", d)), cells.get((variant, "average_reward", d))
        c, e = cells.get(("sratrl", "average_cost", d)), cells.get((variant, "average_cost", d))
        if a and b and c and e:
            parts.append(f"{d[0]}: Δr {a[0] - b[0]:+.2f}, Δc {c[0] - e[0]:+.2f}")
    if not parts:
        return "not measured"
    n = cells[(variant, "average_reward", "medium")][2]
    verdict = ("holds" if better and not worse else "does not hold" if worse and not better else
               "mixed" if better and worse else "not resolved")
    return f"{verdict} (full − ablated: {'; '.join(parts)}; resolved better in {better}, worse in {worse} of 9; n = {n})"


def main(dirs):
    rows = []
    cols = []
    for d in dirs:
        t = {}
        for name in ("comparison", "ablation_components", "sensitivity", "training_safety"):
            t.update(table(os.path.join(d, "tables", name + ".csv")))
        c = curves(os.path.join(d, "figures", "curves.csv"))
        col = {}
        for dens in DENSITIES:
            col[f"lowest cost, {dens}"] = best_claim(t, "average_cost", True, BASELINES, dens)
            col[f"lowest crash ratio, {dens}"] = best_claim(t, "crash_ratio", True, BASELINES, dens)
            col[f"highest reward, {dens}"] = best_claim(t, "average_reward", False, BASELINES, dens)
        col["fewer training-time crashes"] = best_claim(t, "train_crashes_total", True, BASELINES, "medium")
        col["falling intervention rate and rising τ"] = regulation(c)
        for v, name in (("sratrl-no-ci", "CI"), ("sratrl-no-rs", "RS"), ("sratrl-no-cw", "CW")):
            col[f"{name} helps (full vs w/o {name})"] = ablation(t, v)
        col["r* = 0.05 best (reward, medium)"] = best_claim(
            t, "average_reward", False, ["sratrl-rstar-0.1", "sratrl-rstar-0.01", "sratrl-rstar-0.001"], "medium")
        cols.append(col)
        rows = list(col)
    print("| claim | " + " | ".join(os.path.basename(os.path.normpath(d)) for d in dirs) + " |")
    print("|---|" + "---|" * len(dirs))
    for r in rows:
        print(f"| {r} | " + " | ".join(c[r] for c in cols) + " |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
