"""Episodes of the real highway-env (the vendored, unmodified 1.12.1) for the family oracle test
(python/tests/test_family.py): merge-v0, roundabout-v0, intersection-v0 stepped with seeded random actions,
printed as JSON (obs as float32 values, reward, flags, info's reward terms). Run in glibc mode (numpy's SVML off,
the reference BLAS) so that C++ can match it bit for bit; one env per process (intersection-v0 changes
IDMVehicle's class attributes).

Usage: highway_env_family.py ENV SEED [SEED ...] --vendor DIR [--steps N] [--config JSON]
"""
import argparse
import json
import sys


def main():
    p = argparse.ArgumentParser()
    p.add_argument("env")
    p.add_argument("seeds", type=int, nargs="+")
    p.add_argument("--vendor", required=True)
    p.add_argument("--steps", type=int, default=20)
    p.add_argument("--config", default="null", help="a config dict for gym.make(ENV, config=...)")
    a = p.parse_args()
    sys.path[:0] = [f"{a.vendor}/gymnasium-1.4.0", f"{a.vendor}/highway-env-1.12.1", f"{a.vendor}/stubs"]
    import gymnasium as gym
    import highway_env  # noqa: F401
    import numpy as np

    out = []
    env = gym.make(a.env, config=json.loads(a.config))
    for seed in a.seeds:
        actions = np.random.default_rng(10_000 + seed)  # the test's action stream, not the env's
        obs, _ = env.reset(seed=seed)
        episode = {"seed": seed, "reset_obs": np.asarray(obs, np.float64).tolist(), "steps": []}
        for _ in range(a.steps):
            action = int(actions.integers(env.action_space.n))
            obs, reward, terminated, truncated, info = env.step(action)
            episode["steps"].append({"action": action, "obs": np.asarray(obs, np.float64).tolist(),
                                     "reward": float(reward), "terminated": bool(terminated),
                                     "truncated": bool(truncated),
                                     "rewards": {k: float(v) for k, v in info["rewards"].items()}})
            if terminated or truncated:
                break
        out.append(episode)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
