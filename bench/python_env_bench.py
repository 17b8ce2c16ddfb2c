#!/usr/bin/env python3
"""What the Python binding costs per env step, by same-process A/B: the same random actions from the same seed
stepped by the C++ loop alone (Env._step_loop) and through the Python API, alternating, median of repeats.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_env_bench.py [--steps 20000] [--repeats 7] [--envs 16]

Targets (issue #14): binding <= 2 us per single-env step; VectorEnv(16) >= 80 % of the C++ batched rate.
Prints one JSON object last.
"""

import argparse
import json
import statistics
import time

import numpy as np

import sratrl


def single(args, actions):
    env = sratrl.make(args.scenario)
    cpp, py = [], []
    for _ in range(args.repeats):
        env.reset(seed=args.seed)
        cpp.append(env._env._step_loop(actions))
        env.reset(seed=args.seed)
        step, reset = env.step, env.reset
        t0 = time.perf_counter()
        for a in actions.tolist():
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                reset()
        py.append(time.perf_counter() - t0)
    n = len(actions)
    over = [(p - c) / n * 1e6 for p, c in zip(py, cpp)]
    return {"cpp_steps_per_s": n / statistics.median(cpp), "python_steps_per_s": n / statistics.median(py),
            "binding_us_per_step": statistics.median(over), "all_binding_us": over}


def vector(args, actions):
    steps = len(actions) // args.envs
    acts = actions[: steps * args.envs].reshape(steps, args.envs)
    venv = sratrl.VectorEnv(args.envs, args.scenario, seed=args.seed, threads=args.threads)
    cpp, py = [], []
    for _ in range(args.repeats):
        venv.reset(seed=args.seed)
        cpp.append(venv._env._step_loop(acts))
        venv.reset(seed=args.seed)
        step = venv.step
        t0 = time.perf_counter()
        for a in acts:
            step(a)
        py.append(time.perf_counter() - t0)
    n = steps * args.envs
    return {"envs": args.envs, "threads": args.threads, "cpp_steps_per_s": n / statistics.median(cpp),
            "python_steps_per_s": n / statistics.median(py),
            "python_over_cpp": statistics.median(c / p for p, c in zip(py, cpp))}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="lanechange")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    actions = np.random.default_rng(args.seed).integers(0, 5, size=args.steps).astype(np.int32)
    out = {"scenario": args.scenario, "steps": args.steps, "repeats": args.repeats,
           "single": single(args, actions), "vector": vector(args, actions)}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
