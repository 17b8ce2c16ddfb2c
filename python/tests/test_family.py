"""merge-v0, roundabout-v0, intersection-v0 through Python: spaces, the reference episodes through the bindings, the
real highway-env (vendored) stepped beside ours on seeds no reference file holds, determinism and bad input."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import sratrl

SHARED = Path(__file__).resolve().parents[2].parent / "shared"
FAMILY = ("merge-v0", "roundabout-v0", "intersection-v0")


@pytest.mark.parametrize("env_id,shape,actions", [("merge-v0", (5, 5), 5), ("roundabout-v0", (5, 5), 5),
                                                  ("intersection-v0", (15, 7), 3)])
def test_spaces_are_highway_envs(env_id, shape, actions):
    env = sratrl.make(env_id)
    assert isinstance(env, sratrl.FamilyEnv) and env_id in sratrl.ids()
    assert env.observation_space.shape == shape and env.action_space.n == actions
    obs, info = env.reset(seed=0)
    assert obs.shape == shape and obs.dtype == np.float32
    assert {"speed", "crashed", "action", "rewards"} <= set(info)


def test_a_reference_episode_through_python_is_bit_identical():
    case = json.loads((SHARED / "reference/family/roundabout-v0_s3_mixed.json").read_text())
    env = sratrl.make("roundabout-v0")
    obs, _ = env.reset(seed=case["seed"])
    np.testing.assert_array_equal(obs, np.asarray(case["initial"]["obs"], np.float32))
    for s in case["steps"]:
        obs, reward, terminated, truncated, info = env.step(s["action"])
        np.testing.assert_array_equal(obs, np.asarray(s["obs"], np.float32))
        assert (reward, terminated, truncated) == (s["reward"], s["terminated"], s["truncated"])
        assert info["rewards"] == s["info_rewards"]


def _glibc_mode_env():
    env = dict(os.environ)
    env.update(NPY_DISABLE_CPU_FEATURES="AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL",
               LD_LIBRARY_PATH="/usr/lib/x86_64-linux-gnu/blas", SDL_VIDEODRIVER="dummy", PYTHONDONTWRITEBYTECODE="1")
    return env


# highway-env config dicts other than the defaults, given to both (highway-env's configure() is a shallow update).
CONFIGS = {
    "merge-v0": {"observation": {"type": "Kinematics", "vehicles_count": 7, "absolute": True}, "collision_reward": -2,
                 "lane_change_reward": -0.2, "reward_speed_range": [22, 28]},
    "roundabout-v0": {"action": {"type": "DiscreteMetaAction", "target_speeds": [0, 5, 10, 15]},
                      "incoming_vehicle_destination": 1, "duration": 8, "normalize_reward": False,
                      "simulation_frequency": 10},
    "intersection-v0": {"spawn_probability": 0.3, "initial_vehicle_count": 6, "destination": "o2", "duration": 9,
                        "observation": {"type": "Kinematics", "vehicles_count": 8,
                                        "features": ["presence", "x", "y", "cos_h", "sin_h"],
                                        "features_range": {"x": [-50, 50], "y": [-50, 50], "vx": [-10, 10],
                                                           "vy": [-10, 10]}}},
}


@pytest.mark.parametrize("env_id,configured", [(e, c) for e in FAMILY for c in (False, True)])
def test_the_real_highway_env_steps_the_same_on_unrecorded_seeds(env_id, configured):
    vendor = SHARED / "vendor"
    if not (vendor / "highway-env-1.12.1").is_dir():
        pytest.skip("../shared/vendor has no highway-env")
    seeds = [101, 2026]  # no reference file holds these
    config = CONFIGS[env_id] if configured else None
    script = Path(__file__).resolve().parents[2] / "tests/oracle/highway_env_family.py"
    run = subprocess.run(["/usr/bin/python3", str(script), env_id, *map(str, seeds), "--vendor", str(vendor),
                          "--config", json.dumps(config)],
                         capture_output=True, text=True, env=_glibc_mode_env(), timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    episodes = json.loads(run.stdout)
    env = sratrl.make(env_id, config=config)
    steps = 0
    for ep in episodes:
        obs, _ = env.reset(seed=ep["seed"])
        np.testing.assert_array_equal(obs, np.asarray(ep["reset_obs"], np.float32))
        for s in ep["steps"]:
            obs, reward, terminated, truncated, info = env.step(s["action"])
            np.testing.assert_array_equal(obs, np.asarray(s["obs"], np.float32), err_msg=f"seed {ep['seed']}")
            assert reward == s["reward"], f"seed {ep['seed']} step {steps}"
            assert (terminated, truncated) == (s["terminated"], s["truncated"])
            assert info["rewards"] == s["rewards"]
            steps += 1
    assert steps >= 10


def test_the_same_seed_gives_the_same_episode_and_no_seed_continues_the_stream():
    def episode(env, seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for a in [1, 3, 0, 1, 4, 2] * 3:
            obs, *_ , info = env.step(a % env.action_space.n)
            out.append(obs)
        return np.stack(out)

    a, b = sratrl.make("intersection-v0"), sratrl.make("intersection-v0")
    np.testing.assert_array_equal(episode(a, 5), episode(b, 5))
    first, _ = a.reset()
    second, _ = b.reset()
    np.testing.assert_array_equal(first, second)  # both continue seed 5's stream
    third, _ = a.reset(seed=6)
    assert not np.array_equal(first, third)


def test_highway_envs_configure_and_config_dict():
    env = sratrl.make("intersection-v0")
    assert env.config["duration"] == 13 and env.config["observation"]["vehicles_count"] == 15
    env.configure({"duration": 5, "observation": {"type": "Kinematics", "vehicles_count": 4}})
    assert env.config["duration"] == 5
    assert env.config["observation"] == {"type": "Kinematics", "vehicles_count": 4}  # replaced whole, as highway-env
    obs, _ = env.reset(seed=0)
    assert obs.shape == (4, 5) and env.observation_space.shape == (4, 5)
    steps = 0
    while True:
        obs, _, terminated, truncated, _ = env.step(1)
        steps += 1
        if terminated or truncated:
            break
    assert steps <= 5
    env.reset(seed=0, options={"config": {"duration": 2}})
    assert env.config["duration"] == 2


def test_bad_input_is_refused_by_name():
    with pytest.raises(KeyError, match="lanes_count"):
        sratrl.make("merge-v0", lanes_count=3)
    with pytest.raises(KeyError, match="duration"):
        sratrl.make("merge-v0", duration=10)  # merge-v0's config has no duration: it ends by position
    with pytest.raises(ValueError, match="OccupancyGrid"):
        sratrl.make("roundabout-v0", observation={"type": "OccupancyGrid"})
    with pytest.raises(ValueError, match="'observation': type null"):
        sratrl.make("roundabout-v0", observation={"vehicles_count": 3})  # configure() replaces the dict: no type
    with pytest.raises(ValueError, match="spawn_probability"):
        sratrl.make("intersection-v0", spawn_probability=1.5)
    with pytest.raises(ValueError, match="target_speeds"):
        sratrl.make("merge-v0", action={"type": "DiscreteMetaAction", "target_speeds": [30, 20]})
    with pytest.raises(ValueError, match="render_mode"):
        sratrl.make("merge-v0", render_mode="rgb_array")
    env = sratrl.make("intersection-v0")
    with pytest.raises(ValueError, match="before reset"):
        env.step(1)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"not in \[0, 3\)"):
        env.step(3)
    with pytest.raises(TypeError):
        env.reset(seed="0")
