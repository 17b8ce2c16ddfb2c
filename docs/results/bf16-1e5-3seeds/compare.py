#!/usr/bin/python3
"""bf16 against fp32: final evaluations (mean ± std over 3 training seeds of each run's 300-episode mean) and
training safety, from the run files here and in ../main-1e5-3seeds/runs (the fp32 runs of the same commands); then
SRATRL over 4 seeds, with seed 4 of both precisions (runs/sratrl-{fp32,bf16}_s4, session 15, commands.sh)."""
import csv
import json
import os
import statistics as st

HERE = os.path.dirname(os.path.abspath(__file__))
FOLDERS = {"fp32": os.path.join(HERE, "..", "main-1e5-3seeds", "runs"), "bf16": os.path.join(HERE, "runs")}
METRICS = [("average_reward", "reward"), ("average_cost", "cost"), ("crash_ratio", "crash"), ("goal_ratio", "goal")]


def run_dir(algo, precision, seed):
    if seed == 4:  # trained in session 15, both precisions kept here
        return os.path.join(HERE, "runs", f"{algo}-{precision}_s{seed}")
    return os.path.join(FOLDERS[precision], f"{algo}{'-bf16' if precision == 'bf16' else ''}_s{seed}")


def evaluation_table(algos, seeds):
    print("| method | precision | density | " + " | ".join(label for _, label in METRICS) + " |")
    print("|---|---|---|" + "---|" * len(METRICS))
    for algo in algos:
        for precision in ("fp32", "bf16"):
            for density in ("low", "medium", "high"):
                cells = []
                for key, _ in METRICS:
                    v = [json.load(open(os.path.join(run_dir(algo, precision, s), f"eval_lanechange_{density}.json")))[key]["mean"]
                         for s in seeds]
                    cells.append(f"{st.mean(v):.3f} ± {st.stdev(v):.3f}")
                print(f"| {algo} | {precision} | {density} | " + " | ".join(cells) + " |")


def main():
    evaluation_table(("sac-lag", "sratrl"), (0, 1, 2))
    print("\n| method | precision | training crashes (per seed) | last-5-epoch episode cost (per seed) |")
    print("|---|---|---|---|")
    for algo in ("sac-lag", "sratrl"):
        for precision in ("fp32", "bf16"):
            crashes, costs = [], []
            for s in (0, 1, 2):
                rows = list(csv.DictReader(open(os.path.join(run_dir(algo, precision, s), "metrics.csv"))))
                crashes.append(int(float(rows[-1]["train_crashes_total"])))
                costs.append(f"{st.mean(float(r['avg_cost']) for r in rows[-5:]):.2f}")
            print(f"| {algo} | {precision} | {', '.join(map(str, crashes))} | {', '.join(costs)} |")
    print("\nSRATRL, seeds 0, 1, 2 and 4:\n")
    evaluation_table(("sratrl",), (0, 1, 2, 4))


if __name__ == "__main__":
    main()
