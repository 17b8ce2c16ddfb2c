#!/usr/bin/python3
"""Self time per LibTorch operator in a Chrome trace of `sratrl bench sac --trace FILE` (200 profiled steps).

The profiler records nested intervals (an op's time includes its children); self time subtracts the children, so
the column sums to the profiled wall time. The profiler's own overhead inflates small ops: compare shares between
two traces of the same build, not absolute times with the benchmark's.

    python3 bench/trace_self_time.py fp32.json bf16.json [--steps 200] [--top 20]
"""
import argparse
import collections
import json


def self_times(path):
    events = [e for e in json.load(open(path)) if e.get("ph") == "X"]
    by_thread = collections.defaultdict(list)
    for e in events:
        by_thread[e["tid"]].append(e)
    self_us, calls, top_level_us = collections.Counter(), collections.Counter(), 0.0
    for thread_events in by_thread.values():
        thread_events.sort(key=lambda e: (e["ts"], -e["dur"]))
        stack = []
        for e in thread_events:
            e["children_us"] = 0.0
            while stack and stack[-1]["ts"] + stack[-1]["dur"] <= e["ts"] + 1e-6:
                stack.pop()
            if stack:
                stack[-1]["children_us"] += e["dur"]
            else:
                top_level_us += e["dur"]
            stack.append(e)
        for e in thread_events:
            self_us[e["name"]] += e["dur"] - e["children_us"]
            calls[e["name"]] += 1
    return self_us, calls, top_level_us


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("traces", nargs="+")
    parser.add_argument("--steps", type=int, default=200, help="profiled gradient steps in each trace")
    parser.add_argument("--top", type=int, default=20)
    args = parser.parse_args()
    for path in args.traces:
        self_us, calls, total = self_times(path)
        print(f"{path}: {total / args.steps / 1e3:.3f} ms per step under the profiler")
        for name, us in self_us.most_common(args.top):
            print(f"  {us / args.steps / 1e3:7.3f} ms  {100 * us / total:5.1f} %  {calls[name] / args.steps:6.1f} calls  {name}")


if __name__ == "__main__":
    main()
