"""Gymnasium conformance without Gymnasium (not a Debian package): the rules of its env checker
(gymnasium.utils.env_checker.check_env and its passive checker) and of its vector API (1.x, SAME_STEP autoreset),
asserted on sratrl.Env and sratrl.VectorEnv."""

import sys
import warnings

import numpy as np
import pytest

import sratrl


def _check_obs(obs, space):
    assert isinstance(obs, np.ndarray)
    assert obs.dtype == space.dtype, "the observation's dtype is the space's"
    assert obs.shape == space.shape
    assert space.contains(obs), "every observation lies in observation_space"


# --- check_env: spaces, reset, step ----------------------------------------------------------------------------

def test_reset_returns_an_observation_of_the_space_and_an_info_dict():
    env = sratrl.make("lanechange")
    obs, info = env.reset(seed=0)
    _check_obs(obs, env.observation_space)
    assert isinstance(info, dict)
    for options in (None, {}):
        env.reset(options=options)
    with pytest.raises(KeyError):
        env.reset(options={"nope": 1})


def test_reset_with_a_seed_is_deterministic_and_seeds_np_random():
    """check_reset_seed: the same seed gives the same observation and the same env.np_random state."""
    env = sratrl.make("lanechange")
    obs1, _ = env.reset(seed=123)
    draw1 = env.np_random.integers(1 << 30, size=4)
    env.step(1)
    obs2, _ = env.reset(seed=123)
    draw2 = env.np_random.integers(1 << 30, size=4)
    np.testing.assert_array_equal(obs1, obs2)
    np.testing.assert_array_equal(draw1, draw2)
    assert env.np_random_seed == 123
    obs3, _ = env.reset(seed=124)
    assert not np.array_equal(obs1, obs3)
    # Without a seed the generator continues (a new episode, not the first one again).
    env.reset(seed=5)
    first = env.step(3)[0]
    env.reset()
    assert not np.array_equal(first, env.step(3)[0])


def test_step_returns_the_five_tuple_with_gymnasiums_types():
    env = sratrl.make("lanechange", density="high")
    env.action_space.seed(0)
    env.reset(seed=1)
    terminated = truncated = False
    steps = 0
    while not (terminated or truncated):
        out = env.step(env.action_space.sample())
        assert isinstance(out, tuple) and len(out) == 5
        obs, reward, terminated, truncated, info = out
        _check_obs(obs, env.observation_space)
        assert isinstance(reward, (float, np.floating)) and np.isfinite(reward)
        assert isinstance(terminated, (bool, np.bool_)) and isinstance(truncated, (bool, np.bool_))
        assert isinstance(info, dict)
        steps += 1
    assert steps <= env.max_episode_steps


def test_step_before_reset_raises_and_after_the_end_warns():
    env = sratrl.make("lanechange")
    with pytest.raises(ValueError, match="reset"):
        env.step(1)
    env.reset(seed=0)
    terminated = truncated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, _ = env.step(3)
    with pytest.warns(UserWarning, match="after the episode ended"):
        env.step(1)
    env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env.step(1)  # a new episode: no warning


def test_actions_outside_the_space_are_refused():
    env = sratrl.make("lanechange")
    env.reset(seed=0)
    assert 4 in env.action_space and 5 not in env.action_space
    with pytest.raises((ValueError, TypeError)):
        env.step(5)
    with pytest.raises((ValueError, TypeError)):
        env.step(1.5)


def test_spaces_sample_deterministically_from_their_own_seed():
    a, b = sratrl.make("lanechange"), sratrl.make("lanechange")
    a.action_space.seed(7)
    b.action_space.seed(7)
    assert [a.action_space.sample() for _ in range(20)] == [b.action_space.sample() for _ in range(20)]
    assert a.observation_space.contains(a.observation_space.sample())


def test_metadata_render_mode_spec_unwrapped_and_close():
    env = sratrl.make("lanechange", render_mode="rgb_array")
    assert env.render_mode in env.metadata["render_modes"]
    assert env.metadata["render_fps"] > 0
    assert env.spec is None and env.unwrapped is env
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    env.close()
    env.close()  # idempotent
    with pytest.raises(ValueError):
        sratrl.make("lanechange", render_mode="human")


def test_a_subclass_that_overrides_step_is_called():
    class Shaped(sratrl.Env):
        def step(self, action):
            obs, reward, terminated, truncated, info = super().step(action)
            return obs, reward + 100.0, terminated, truncated, info

    env, plain = Shaped("lanechange"), sratrl.make("lanechange")
    env.reset(seed=4)
    plain.reset(seed=4)
    assert env.step(1)[1] == pytest.approx(plain.step(1)[1] + 100.0)


def test_register_gymnasium_without_gymnasium_says_what_is_missing(monkeypatch):
    monkeypatch.setitem(sys.modules, "gymnasium", None)  # makes `import gymnasium` fail
    with pytest.raises(ModuleNotFoundError, match="needs the gymnasium package"):
        sratrl.register_gymnasium()


# --- the vector API ---------------------------------------------------------------------------------------------

def test_vector_env_spaces_and_metadata():
    v = sratrl.VectorEnv(3, seed=0)
    assert v.single_action_space == sratrl.Discrete(5)
    assert v.action_space == sratrl.MultiDiscrete([5, 5, 5])
    assert v.action_space.contains(v.action_space.sample())
    assert v.observation_space.shape == (3, *v.single_observation_space.shape)
    assert str(v.metadata["autoreset_mode"]).lower().replace("_", "").endswith("samestep")
    assert v.spec is None
    obs, _ = v.reset()
    _check_obs(obs, v.observation_space)


def test_vector_reset_with_a_seed_list_seeds_each_env_as_a_single_env():
    seeds = [11, 3, 29]
    v = sratrl.VectorEnv(3, seed=0)
    obs, _ = v.reset(seed=seeds)
    for i, s in enumerate(seeds):
        np.testing.assert_array_equal(obs[i], sratrl.make("lanechange").reset(seed=s)[0])
    with pytest.raises(ValueError, match="3 seeds"):
        v.reset(seed=[1, 2])
    # None in the list: that env is not reseeded (its episode continues its own generator).
    v.reset(seed=[11, None, None])
    np.testing.assert_array_equal(v.reset(seed=[11, None, None])[0][0], obs[0])


def test_vector_info_has_a_mask_per_key_and_final_info_where_episodes_ended():
    v = sratrl.VectorEnv(4, seed=2, density="high")
    _, info = v.reset()
    for k in ("cost", "crashed", "speed", "lane"):
        assert info["_" + k].dtype == bool and info["_" + k].all()
    ended = 0
    for _ in range(60):
        _, _, term, trunc, info = v.step(np.full(4, 3))
        done = term | trunc
        np.testing.assert_array_equal(info["_final_obs"], done)
        np.testing.assert_array_equal(info["_final_info"], done)
        fi = info["final_info"]
        np.testing.assert_array_equal(fi["_crashed"], done)
        for i in np.flatnonzero(done):
            assert fi["crashed"][i] == term[i], "a crash is what terminates these episodes"
        ended += int(done.sum())
    assert ended > 0


def test_vector_render_gives_one_frame_per_env():
    v = sratrl.VectorEnv(2, seed=0, render_mode="rgb_array")
    v.reset()
    frames = v.render()
    assert isinstance(frames, tuple) and len(frames) == 2
    assert all(f.dtype == np.uint8 and f.shape[2] == 3 for f in frames)
    with pytest.warns(UserWarning):
        sratrl.VectorEnv(1, seed=0).render()
