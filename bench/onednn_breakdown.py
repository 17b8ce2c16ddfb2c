#!/usr/bin/python3
"""Time per oneDNN primitive of the native engine, from oneDNN's own execution log:

    ONEDNN_VERBOSE=1 sratrl bench sac --engine native --seconds 1 --repeats 1 > verbose.txt
    python3 bench/onednn_breakdown.py verbose.txt [--skip 0.2]

Groups the `onednn_verbose,exec` lines by primitive, implementation, problem shape and the operands' layouts or
post-ops, and prints each group's share of the primitives' total time, its count and mean. The first `--skip` share
of the lines (warm-up: the first pass of each primitive creates its kernels) is left out. The verbose mode's own
cost inflates the times a little (compare shares, not absolute times with the benchmark's).
"""
import argparse
import collections


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("log")
    ap.add_argument("--skip", type=float, default=0.2, help="share of the first exec lines to leave out")
    args = ap.parse_args()
    rows = [line.strip().split(",") for line in open(args.log) if line.startswith("onednn_verbose,exec")]
    rows = rows[int(len(rows) * args.skip):]
    groups = collections.defaultdict(lambda: [0, 0.0])
    for r in rows:
        text = ",".join(r)
        layout = "weights transposed" if "wei_f32::blocked:ba" in text or "wei_bf16::blocked:ba" in text else (
            "source transposed" if ":blocked:ba" in text.split("wei_")[0] else "")
        key = (r[3], r[4], r[-2], "relu" if "eltwise_relu" in text else "", layout)
        groups[key][0] += 1
        groups[key][1] += float(r[-1])
    total = sum(ms for _, ms in groups.values())
    print(f"{'share':>6} {'count':>6} {'mean us':>8}  primitive / implementation / shape / post-op / layout")
    for key, (n, ms) in sorted(groups.items(), key=lambda kv: -kv[1][1]):
        print(f"{100 * ms / total:5.1f}% {n:6d} {1000 * ms / n:8.1f}  {' / '.join(k for k in key if k)}")
    print(f"total {total:.1f} ms over {len(rows)} executions")


if __name__ == "__main__":
    main()
