"""The single env: the same episodes as the CLI, Gymnasium semantics, spaces, info, errors."""

import json
import subprocess
import sys

import numpy as np
import pytest

import sratrl


def cli_episode(cli, tmp_path, scenario, seed, policy="random", extra=()):
    out = tmp_path / f"{scenario}_{seed}.json"
    subprocess.run([cli, "rollout", "--scenario", scenario, "--policy", policy, "--episodes", "1", "--seed", str(seed),
                    "--json-out", str(out), *extra], check=True, capture_output=True)
    return json.loads(out.read_text())


@pytest.mark.parametrize("scenario,density", [("lanechange", "high"), ("highway-v0", None), ("source", None)])
def test_same_seed_gives_the_cli_episode_bit_for_bit(cli, tmp_path, scenario, density):
    extra = ("--density", density) if density else ()
    rec = cli_episode(cli, tmp_path, scenario, 11, extra=extra)
    env = sratrl.make(scenario, density=density)
    env.reset(seed=11)
    steps = rec["steps"]
    assert len(steps) >= 2
    np.testing.assert_array_equal(env.vehicles(), np.array(steps[0]["vehicles"], dtype=float))
    for s in steps[1:]:
        _, reward, terminated, truncated, info = env.step(s["action"])
        assert (reward, info["cost"], terminated, truncated) == (s["reward"], s["cost"], s["terminated"],
                                                                  s["truncated"])
        np.testing.assert_array_equal(env.vehicles(), np.array(s["vehicles"], dtype=float))
    assert terminated or truncated


def test_same_seed_same_episode_and_another_seed_another():
    def episode(seed):
        env = sratrl.make("lanechange")
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for a in [3, 1, 2, 1, 4, 0, 1, 1]:
            out.append(env.step(a)[0])
        return np.array(out)

    np.testing.assert_array_equal(episode(5), episode(5))
    assert not np.array_equal(episode(5), episode(6))


def test_reset_without_seed_continues_the_stream_and_first_reset_is_random():
    env = sratrl.make("lanechange")
    a, _ = env.reset(seed=3)
    b, _ = env.reset()
    env2 = sratrl.make("lanechange")
    env2.reset(seed=3)
    np.testing.assert_array_equal(b, env2.reset()[0])
    assert not np.array_equal(a, b)
    firsts = {sratrl.make("lanechange").reset()[0].tobytes() for _ in range(4)}
    assert len(firsts) > 1


@pytest.mark.parametrize("scenario", sratrl._core.scenario_names())  # (the family's info is highway-env's: test_family)
def test_random_agent_observations_lie_in_the_space_and_info_is_complete(scenario):
    env = sratrl.make(scenario)
    env.action_space.seed(0)
    lo, hi = env.reward_range
    episodes = 0
    obs, info = env.reset(seed=0)
    for _ in range(300):
        assert env.observation_space.contains(obs), obs
        a = env.action_space.sample()
        assert env.action_space.contains(a)
        obs, reward, terminated, truncated, info = env.step(a)
        assert lo - 1e-9 <= reward <= hi + 1e-9
        assert 0.0 <= info["cost"] <= 1.0
        assert {"speed", "crashed", "offroad", "lane", "target_lane", "on_goal_lane", "cost", "rewards", "time",
                "step"} <= info.keys()
        assert info["step"] <= env.max_episode_steps
        if terminated or truncated:
            assert truncated == (info["step"] >= env.max_episode_steps) or terminated
            episodes += 1
            obs, info = env.reset()
    assert episodes >= 3


def test_reward_terms_are_named_for_the_reward():
    assert set(sratrl.make("lanechange").reset(seed=0)[1]["rewards"]) == {"safety", "efficiency", "goal"}
    assert set(sratrl.make("highway-v0").reset(seed=0)[1]["rewards"]) == {
        "collision_reward", "right_lane_reward", "high_speed_reward", "on_road_reward"}


def test_lanechange_reward_is_the_weighted_sum_of_its_terms_on_crashing_steps_too():
    env = sratrl.make("lanechange", density="high")
    crashes = 0
    for seed in range(20):
        env.reset(seed=seed)
        terminated = truncated = False
        while not (terminated or truncated):
            _, reward, terminated, truncated, info = env.step(3)  # FASTER into the traffic ahead
            r = info["rewards"]
            assert r["safety"] == (-1.0 if info["crashed"] else 0.0)
            assert reward == pytest.approx(1.0 * r["safety"] + 0.4 * r["efficiency"] + 0.6 * r["goal"], abs=1e-12)
            crashes += info["crashed"]
    assert crashes > 0, "the property must be checked on crashing steps"


def test_numpy_values_are_accepted_as_overrides():
    env = sratrl.make("lanechange", lanes=np.int64(3), target_speeds=np.array([5.0, 10.0, 15.0]), w_g=np.float32(0.5),
                      offroad_terminal=np.bool_(False))
    assert "lanes = 3" in env.config and "target_speeds = [5.0, 10.0, 15.0]" in env.config
    assert "w_g = 0.5" in env.config and "offroad_terminal = false" in env.config


def test_overrides_reach_the_config():
    env = sratrl.make("lanechange", density="low", duration=12, target_speeds=[5.0, 10.0, 15.0], offroad_terminal=False)
    assert env.max_episode_steps == 12
    assert "target_speeds = [5.0, 10.0, 15.0]" in env.config
    assert 'density = "low"' in env.config
    env.reset(seed=0)
    for _ in range(10):
        info = env.step(1)[4]
    assert info["speed"] == pytest.approx(15.0, abs=0.5)  # tracks the top target speed, 15 m/s


def test_bad_arguments_raise_python_errors_naming_the_key():
    with pytest.raises(KeyError, match="no-such-scenario"):
        sratrl.make("no-such-scenario")
    with pytest.raises(KeyError, match="lanez"):
        sratrl.make("lanechange", lanez=3)
    with pytest.raises(ValueError, match="lanes"):
        sratrl.make("lanechange", lanes=-3)
    with pytest.raises(ValueError, match="lanes"):
        sratrl.make("lanechange", lanes="many")
    with pytest.raises(ValueError, match="density"):
        sratrl.make("lanechange", density="crowded")
    with pytest.raises(ValueError, match="render_mode"):
        sratrl.make("lanechange", render_mode="human")
    env = sratrl.make("lanechange")
    with pytest.raises(ValueError, match="reset"):
        env.step(1)
    env.reset(seed=0)
    for bad in (5, -1):
        with pytest.raises(ValueError, match="outside"):
            env.step(bad)
    for bad in (1.5, "1", None, True):
        with pytest.raises(TypeError):
            env.step(bad)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=2**64)
    with pytest.raises(TypeError):
        env.reset(seed="0")
    with pytest.raises(KeyError, match="bogus"):
        env.reset(seed=0, options={"bogus": 1})
    env.step(np.int64(1))  # still usable after the errors


def test_render_returns_a_frame_with_the_ego_drawn_in_its_colour():
    env = sratrl.make("lanechange", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (150, 600, 3) and frame.dtype == np.uint8
    # The ego's centre is at 30 % of the width, on its lane's centre line.
    lane = env.vehicles()[0, 4]
    y = int(round(18 + (150 - 18) / 2 + (lane * 5.0 - 1.5 * 5.0) * 5.5))
    np.testing.assert_array_equal(frame[y, 180], [50, 200, 0])
    np.testing.assert_array_equal(frame, env.render())
    env.render_size = (8, 150)
    with pytest.raises(ValueError, match="render size"):
        env.render()
    with pytest.warns(UserWarning, match="render_mode"):
        assert sratrl.make("lanechange").render() is None


def test_a_crashed_ego_keeps_the_egos_colour_under_a_red_cross():
    env = sratrl.make("lanechange", density="high", render_mode="rgb_array")
    env.reset(seed=1)
    for _ in range(30):
        _, _, terminated, truncated, info = env.step(3)  # FASTER into traffic
        if terminated:
            break
    assert info["crashed"]
    lane_y = env.vehicles()[0, 1]
    y = int(round(18 + (150 - 18) / 2 + (lane_y - 1.5 * 5.0) * 5.5))
    # Beside the centre, off the cross drawn over it: the ego's green (a still must tell which car is the ego).
    frame = env.render()
    np.testing.assert_array_equal(frame[y, 186], [50, 200, 0])
    assert (frame[y - 12:y + 13, 170:210] == [204, 0, 0]).all(axis=-1).any(), "the red cross marks the crash"


def test_importing_the_package_does_not_load_libtorch():
    code = "import sratrl; sratrl.make('lanechange').reset(seed=0); print(open('/proc/self/maps').read())"
    maps = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert "_core" in maps and "libtorch" not in maps


def test_cli_render_of_a_recording_equals_env_render_at_every_step(cli, tmp_path):
    """One drawing: `sratrl render --substeps 1` of a recorded episode and Env.render() replaying it."""
    import matplotlib.image

    rec = cli_episode(cli, tmp_path, "lanechange", 4, policy="keep-right")
    subprocess.run([cli, "render", str(tmp_path / "lanechange_4.json"), "--substeps", "1", "--out",
                    str(tmp_path / "frames")], check=True, capture_output=True)
    env = sratrl.make("lanechange", render_mode="rgb_array")
    env.reset(seed=4)
    for k, s in enumerate(rec["steps"]):
        if k > 0:
            env.step(s["action"])
        png = matplotlib.image.imread(str(tmp_path / "frames" / f"frame_{k:05d}.png"))
        np.testing.assert_array_equal(env.render(), np.round(png[..., :3] * 255).astype(np.uint8))
