#!/usr/bin/python3
"""Estimated wall time of a `sratrl reproduce` programme from measured training speeds.

Reads the job list that `sratrl reproduce ... --dry-run` prints and, for each training job, the seconds per step of
measured runs of the same kind (their timing.csv: the median epoch's wall time over its steps; a kind is the
`--algo`, with the source-task teacher apart). Jobs are then placed stage by stage, longest first, on JOBS workers
(as `reproduce --jobs JOBS` runs them: a stage starts when the previous one ends). Evaluation jobs count
--eval-seconds each. Measure the runs under the conditions the estimate is for (JOBS runs at a time on this machine).

    sratrl reproduce --budget full --dry-run > plan.txt
    python3 bench/programme_estimate.py plan.txt --measured runs/sac-lag_s0 runs/sratrl_s0 ... --jobs 2
"""
import argparse
import collections
import csv
import json
import os
import re
import statistics
import sys
import tomllib


def job_kind(args):
    algo = args[args.index("--algo") + 1]
    scenario = args[args.index("--scenario") + 1]
    return "teacher (source)" if scenario == "source" else algo


def seconds_per_step(run):
    cfg = json.load(open(os.path.join(run, "train.json")))
    rows = list(csv.DictReader(open(os.path.join(run, "timing.csv"))))
    if len(rows) < 2:
        raise SystemExit(f"{run}: timing.csv has {len(rows)} epoch rows; need 2 or more")
    # The median epoch, not the sum: a resumed run may lack early rows, and the last epoch may be partial.
    epoch = statistics.median(float(r["wall_s"]) for r in rows)
    scenario = tomllib.load(open(os.path.join(run, "config.toml"), "rb")).get("scenario")
    kind = "teacher (source)" if scenario == "source" else cfg["algo"]
    return kind, epoch / float(cfg["epoch_steps"])


def parse_plan(path):
    jobs = []
    for line in open(path):
        m = re.match(r"stage (\d+) \| (train|eval) (\S+)(?: \S+)? \| (.*)$", line.strip())
        if not m:
            continue
        stage, what, name, command = int(m[1]), m[2], m[3], m[4].split()
        steps = int(command[command.index("--steps") + 1]) if what == "train" else 0
        jobs.append({"stage": stage, "train": what == "train", "name": name, "args": command, "steps": steps})
    if not jobs:
        raise SystemExit(f"{path}: no job lines (expected the output of `sratrl reproduce --dry-run`)")
    return jobs


def schedule(durations, workers):
    ends = [0.0] * workers
    for d in sorted(durations, reverse=True):
        k = ends.index(min(ends))
        ends[k] += d
    return max(ends)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("plan", help="output of `sratrl reproduce ... --dry-run`")
    p.add_argument("--measured", nargs="+", required=True, help="run directories with train.json and timing.csv")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--eval-seconds", type=float, default=0.0, help="wall time of one evaluation job")
    a = p.parse_args()
    speeds = collections.defaultdict(list)
    for run in a.measured:
        kind, s = seconds_per_step(run)
        speeds[kind].append(s)
    jobs = parse_plan(a.plan)
    per_kind = collections.defaultdict(lambda: [0, 0.0])
    stages = collections.defaultdict(list)
    missing = set()
    for j in jobs:
        if not j["train"]:
            stages[j["stage"]].append(a.eval_seconds)
            continue
        kind = job_kind(j["args"])
        if j["steps"] <= 1:  # the initial students: one step, no training
            stages[j["stage"]].append(0.0)
            continue
        if kind not in speeds:
            missing.add(kind)
            stages[j["stage"]].append(0.0)
            continue
        d = j["steps"] * statistics.median(speeds[kind])
        per_kind[kind][0] += 1
        per_kind[kind][1] += d
        stages[j["stage"]].append(d)
    if missing:
        sys.exit(f"no measured run for: {', '.join(sorted(missing))} (add one to --measured)")
    print("| kind | measured runs | s per step (median) | jobs | job-hours |")
    print("|---|---|---|---|---|")
    for kind, (n, total) in sorted(per_kind.items()):
        print(f"| {kind} | {len(speeds[kind])} | {statistics.median(speeds[kind]) * 1e3:.2f} ms | {n} | "
              f"{total / 3600:.1f} |")
    evals = sum(1 for j in jobs if not j["train"])
    wall = sum(schedule(d, a.jobs) for _, d in sorted(stages.items()))
    busy = sum(sum(d) for d in stages.values())
    print(f"\n{sum(n for n, _ in per_kind.values())} training jobs (more than one step), {evals} evaluation jobs at {a.eval_seconds:g} s; "
          f"{busy / 3600:.1f} job-hours; estimated wall time with --jobs {a.jobs}: {wall / 3600:.1f} h")


if __name__ == "__main__":
    main()
