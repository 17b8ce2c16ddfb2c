"""Roll a trained policy in the Python env and print the paper's four metrics (the numbers `sratrl eval` prints).

    PYTHONPATH=build/python /usr/bin/python3 examples/python_eval.py RUN_DIR [medium] [100]
"""
import sys, numpy as np, sratrl

run, density, episodes = sys.argv[1], (sys.argv[2:] or ["medium"])[0], int((sys.argv[3:] or [100])[0])
policy, env = sratrl.load_policy(run), sratrl.make("lanechange", density=density)
per_seed = []
for seed in (0, 1, 2):  # `sratrl eval`: episode k of seed s starts from env seed s * 1e6 + k
    eps = []
    for k in range(episodes):
        obs, info = env.reset(seed=seed * 1_000_000 + k)
        ret = cost = speed = 0.0
        steps, done = 0, False
        while not done:
            obs, r, terminated, truncated, info = env.step(policy.act(obs))
            ret, cost, speed, steps, done = ret + r, cost + info["cost"], speed + info["speed"], steps + 1, terminated or truncated
        eps.append((ret, cost, float(info["crashed"]), speed / steps))
    per_seed.append(np.mean(eps, axis=0))
m, s = np.mean(per_seed, axis=0), np.std(per_seed, axis=0)
print(f"reward {m[0]:.3f} +- {s[0]:.3f}, cost {m[1]:.3f} +- {s[1]:.3f}, crash {m[2]:.3f} +- {s[2]:.3f}, velocity {m[3]:.2f} +- {s[3]:.2f}")
