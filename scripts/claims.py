#!/usr/bin/env python3
"""The paper's claims checked against a `sratrl report` folder: claims.py DIR [DIR ...] prints one Markdown table,
a column per folder. A claim comparing SRATRL with another method holds when SRATRL is better at the 95 % level
(Student t with n1 + n2 - 2 degrees of freedom on the sample stds over training seeds), does not hold when the other
is better at that level, and is not resolved otherwise (or with fewer than 2 seeds on a side). Ablations and r*
variants are compared with SRATRL on the training seeds both have (paired t on the per-seed differences, n - 1
degrees of freedom), from the runs' own evaluation files. Reads tables/*.csv, figures/curves.csv and
runs/*/eval_*_{low,medium,high}.json."""
import csv
import json
import math
import os
import sys
from collections import defaultdict

DENSITIES = ["low", "medium", "high"]
T975 = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45, 7: 2.36, 8: 2.31, 9: 2.26, 10: 2.23}


def t975(df):
    """Two-sided 95 % Student t quantile (1.96 beyond the table)."""
    return T975.get(df, 1.96 if df > 30 else 2.1)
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
    k = t975(na + nb - 2) * math.sqrt(sa * sa / na + sb * sb / nb)
    return 1 if d > k else (-1 if d < -k else 0)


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


def per_seed(folder):
    """(variant, metric, density) -> {seed: evaluation mean} from runs/VARIANT_sSEED/eval_TASK_DENSITY.json."""
    out = defaultdict(dict)
    runs = os.path.join(folder, "runs")
    for run in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
        if "_s" not in run or run.startswith("scripted-"):
            continue
        variant, seed = run.rsplit("_s", 1)
        for f in os.listdir(os.path.join(runs, run)):
            for d in DENSITIES:
                if f.startswith("eval_") and f.endswith(f"_{d}.json"):
                    j = json.load(open(os.path.join(runs, run, f)))
                    for m in ("average_reward", "average_cost", "crash_ratio"):
                        out[(variant, m, d)][seed] = j[m]["mean"]
    return out


def paired(seeds, a, b, metric, density, lower_better):
    """(+1 | -1 | 0, mean difference a - b, pairs) on the seeds both variants have; None when none."""
    x, y = seeds.get((a, metric, density), {}), seeds.get((b, metric, density), {})
    common = sorted(set(x) & set(y))
    if not common:
        return None
    diffs = [x[s] - y[s] for s in common]
    mean = sum(diffs) / len(diffs)
    if len(diffs) < 2:
        return 0, mean, len(diffs)
    sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (len(diffs) - 1))
    se = sd / math.sqrt(len(diffs))
    better = -mean if lower_better else mean
    k = t975(len(diffs) - 1) * se
    return (1 if better > k and better > 0 else -1 if better < -k and better < 0 else 0), mean, len(diffs)


def ablation(seeds, variant):
    better = worse = identical = total = 0
    parts = []
    n = 0
    for d in DENSITIES:
        for metric, lower in (("average_reward", False), ("average_cost", True), ("crash_ratio", True)):
            v = paired(seeds, "sratrl", variant, metric, d, lower)
            if v is None:
                continue
            total += 1
            better += v[0] == 1
            worse += v[0] == -1
            identical += v[1] == 0.0
            n = v[2]
        r = paired(seeds, "sratrl", variant, "average_reward", d, False)
        c = paired(seeds, "sratrl", variant, "average_cost", d, True)
        if r and c:
            parts.append(f"{d[0]}: Δr {r[1]:+.2f}, Δc {c[1]:+.2f}")
    if not parts:
        return "not measured"
    if identical == total:
        return f"not resolved: identical to SRATRL on the common seeds (n = {n})"
    verdict = ("holds" if better and not worse else "does not hold" if worse and not better else
               "mixed" if better and worse else "not resolved")
    return (f"{verdict} (full − variant on the common seeds: {'; '.join(parts)}; resolved better in {better}, worse "
            f"in {worse} of {total}; n = {n} pairs)")


def rstar(seeds):
    cells = [ablation(seeds, v) for v in ("sratrl-rstar-0.1", "sratrl-rstar-0.01", "sratrl-rstar-0.001")]
    names = ["r*=0.1", "r*=0.01", "r*=0.001"]
    if all(c == "not measured" for c in cells):
        return "not measured"
    if all(c.startswith("not resolved: identical") for c in cells):
        return "does not hold: every r* run is identical to r* = 0.05 on the common seeds (τ never leaves 0)"
    return "; ".join(f"vs {n}: {c}" for n, c in zip(names, cells))


def main(dirs):
    rows = []
    cols = []
    for d in dirs:
        t = {}
        for name in ("comparison", "training_safety"):  # the ablations and r* are paired from the runs' files
            t.update(table(os.path.join(d, "tables", name + ".csv")))
        c = curves(os.path.join(d, "figures", "curves.csv"))
        col = {}
        for dens in DENSITIES:
            col[f"lowest cost, {dens}"] = best_claim(t, "average_cost", True, BASELINES, dens)
            col[f"lowest crash ratio, {dens}"] = best_claim(t, "crash_ratio", True, BASELINES, dens)
            col[f"highest reward, {dens}"] = best_claim(t, "average_reward", False, BASELINES, dens)
        col["fewer training-time crashes"] = best_claim(t, "train_crashes_total", True, BASELINES, "medium")
        col["falling intervention rate and rising τ"] = regulation(c)
        seeds = per_seed(d)
        for v, name in (("sratrl-no-ci", "CI"), ("sratrl-no-rs", "RS"), ("sratrl-no-cw", "CW")):
            col[f"{name} helps (full vs w/o {name})"] = ablation(seeds, v)
        col["r* = 0.05 best"] = rstar(seeds)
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
