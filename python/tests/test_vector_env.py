"""VectorEnv: equal to N single envs, SAME_STEP autoreset, views without copies, errors."""

import numpy as np
import pytest

import sratrl


def test_vector_env_equals_n_single_envs_with_same_step_autoreset():
    n, seed, steps = 4, 10, 80
    venv = sratrl.VectorEnv(n, "lanechange", seed=seed, threads=2, density="high")
    singles = [sratrl.make("lanechange", density="high") for _ in range(n)]
    obs, info = venv.reset()
    expect = [e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack(expect))
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(steps):
        actions = rng.integers(0, 5, size=n)
        obs, reward, terminated, truncated, info = venv.step(actions)
        for i, e in enumerate(singles):
            o, r, te, tr, inf = e.step(int(actions[i]))
            assert (reward[i], info["cost"][i], terminated[i], truncated[i]) == (r, inf["cost"], te, tr)
            assert (info["lane"][i], info["speed"][i], info["crashed"][i]) == (inf["lane"], inf["speed"],
                                                                              inf["crashed"])
            assert info["_final_obs"][i] == (te or tr)
            if te or tr:
                ended += 1
                np.testing.assert_array_equal(info["final_obs"][i], o)
                o, _ = e.reset()
            np.testing.assert_array_equal(obs[i], o)
    assert ended >= n  # autoreset exercised


def test_arrays_are_read_only_views_updated_in_place_unless_copy_is_asked():
    venv = sratrl.VectorEnv(3, "lanechange", seed=0)
    obs0, _ = venv.reset()
    before = obs0.copy()
    obs1, *_ = venv.step(np.ones(3, dtype=np.int64))
    assert obs1 is obs0 and not obs0.flags.writeable
    assert not np.array_equal(before, obs1)
    with pytest.raises(ValueError):
        obs1[0, 0, 0] = 2.0
    copied = sratrl.VectorEnv(3, "lanechange", seed=0, copy=True)
    a, _ = copied.reset()
    b, *_ = copied.step([1, 1, 1])
    assert a is not b and a.flags.writeable
    np.testing.assert_array_equal(a, before)


def test_reset_with_a_seed_restarts_the_same_episodes():
    venv = sratrl.VectorEnv(2, "lanechange", seed=4)
    first = venv.reset()[0].copy()
    venv.step([3, 3])
    np.testing.assert_array_equal(venv.reset(seed=4)[0], first)
    assert not np.array_equal(venv.reset(seed=5)[0], first)


def test_vector_env_bad_arguments():
    with pytest.raises(ValueError, match="num_envs"):
        sratrl.VectorEnv(0, "lanechange", seed=0)
    with pytest.raises(KeyError, match="nope"):
        sratrl.VectorEnv(2, "lanechange", seed=0, nope=1)
    venv = sratrl.VectorEnv(2, "lanechange", seed=0)
    with pytest.raises(ValueError, match="reset"):
        venv.step([1, 1])
    venv.reset()
    with pytest.raises(ValueError, match="shape"):
        venv.step([1, 1, 1])
    with pytest.raises(ValueError, match="outside"):
        venv.step([1, 7])
    with pytest.raises(TypeError, match="integer"):
        venv.step(np.array([1.0, 1.0]))
    venv.step(np.array([1, 1], dtype=np.uint8))
