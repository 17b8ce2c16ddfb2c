"""numpy's Generator draws for the C++ port's oracle test (tests/unit/core/rng_numpy_test.cc).

Prints, per seed, the draws of a fixed schedule that interleaves normal(), standard_normal(), integers(),
uniform() and choice(n, k, replace=False), so that the 32-bit buffer, the ziggurat's wedge and tail paths and
Floyd's rejections all meet. Doubles as float.hex (exact). Usage: python3 numpy_draws.py SEED... [--draws N]
"""
import argparse
import json

import numpy as np


def schedule(rng, n):
    out = []
    for k in range(n):
        op = k % 9
        if op in (0, 1, 2, 3):
            out.append(["standard_normal", float(rng.standard_normal()).hex()])
        elif op == 4:
            out.append(["normal(1,5)", float(rng.normal(1.0, 5.0)).hex()])
        elif op == 5:
            out.append(["integers(3)", int(rng.integers(3))])
        elif op == 6:
            out.append(["choice(4,2)", [int(v) for v in rng.choice(range(4), size=2, replace=False)]])
        elif op == 7:
            out.append(["uniform", float(rng.uniform()).hex()])
        else:
            out.append(["choice(10,4)", [int(v) for v in rng.choice(10, 4, replace=False)]])
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("seeds", type=int, nargs="+")
    p.add_argument("--draws", type=int, default=20000)
    a = p.parse_args()
    print(json.dumps({"numpy": np.__version__,
                      "cases": [{"seed": s, "draws": schedule(np.random.default_rng(s), a.draws)} for s in a.seeds]}))


if __name__ == "__main__":
    main()
