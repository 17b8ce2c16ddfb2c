"""load_policy: a trained run rolled in the Python env gives `sratrl eval`'s numbers (examples/python_eval.py)."""

import csv
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import sratrl

pytestmark = pytest.mark.skipif(os.environ.get("SRATRL_WITH_TORCH") == "OFF",
                                reason="this build has no `sratrl train` (SRATRL_WITH_TORCH=OFF)")

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python_eval.py"


@pytest.fixture(scope="module")
def run(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("policy") / "run"
    subprocess.run([cli, "train", "--algo", "sac", "--steps", "600", "--update-after", "100", "--epoch-steps", "300",
                    "--eval-episodes", "1", "--hidden", "32", "--seed", "3", "--out", str(d)], check=True,
                   capture_output=True)
    subprocess.run([cli, "export", "--run", str(d), "--out", str(d / "policy.pt")], check=True, capture_output=True)
    return d


def test_python_rollout_of_a_trained_policy_equals_sratrl_eval(cli, run):
    ev = subprocess.run([cli, "eval", "--run", str(run), "--episodes", "4", "--out", str(run / "ev")], check=True,
                        capture_output=True, text=True).stdout
    # Per episode, exactly: the same env seeds, greedy actions, and sums in the same order.
    policy, env = sratrl.load_policy(str(run)), sratrl.make("lanechange", density="medium")
    rows = list(csv.DictReader(open(run / "ev.csv")))
    assert len(rows) == 12
    for row in rows:
        obs, _ = env.reset(seed=int(row["episode_seed"]))
        ret = cost = speed = 0.0
        steps = 0
        while True:
            obs, r, terminated, truncated, info = env.step(policy.act(obs))
            ret, cost, speed, steps = ret + r, cost + info["cost"], speed + info["speed"], steps + 1
            if terminated or truncated:
                break
        assert (ret, cost, speed / steps, steps, int(info["crashed"])) == (
            float(row["return"]), float(row["cost"]), float(row["velocity"]), int(row["steps"]), int(row["crashed"]))
    # The example prints the four metrics in the CLI's words and precision.
    env_vars = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    out = subprocess.run([sys.executable, str(EXAMPLE), str(run), "medium", "4"], check=True, capture_output=True,
                         text=True, env=env_vars).stdout.strip()
    assert out.startswith("reward ") and out in ev, (out, ev)


def test_policy_batches_and_single_observations_agree(run):
    policy = sratrl.load_policy(str(run / "policy.pt"))
    env = sratrl.make("lanechange")
    obs = np.stack([env.reset(seed=s)[0] for s in range(6)])
    p = policy.probabilities(obs)
    assert p.shape == (6, 5) and np.allclose(p.sum(axis=1), 1.0, atol=1e-6)
    np.testing.assert_array_equal(policy.act(obs), p.argmax(axis=1))
    assert policy.act(obs[2]) == int(p[2].argmax()) and isinstance(policy.act(obs[2]), int)


def test_load_policy_errors_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="sratrl export"):
        sratrl.load_policy(str(tmp_path))
    with pytest.raises(FileNotFoundError, match="nope.pt"):
        sratrl.load_policy(str(tmp_path / "nope.pt"))
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a torchscript file")
    with pytest.raises(ValueError, match="bad.pt"):
        sratrl.load_policy(str(bad))


def test_policy_reads_a_vector_envs_read_only_arrays_without_warning_and_names_a_wrong_shape(run):
    import warnings

    policy = sratrl.load_policy(str(run))
    v = sratrl.VectorEnv(2, seed=0)
    obs, _ = v.reset()
    assert not obs.flags.writeable
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        actions = policy.act(obs)
    assert actions.shape == (2,)
    with pytest.raises(ValueError, match="of 25 values each"):
        policy.act(np.zeros((3, 4), dtype=np.float32))
