"""The spaces behave like gymnasium.spaces.Discrete / Box; register_gymnasium against a stand-in module."""

import sys
import types

import numpy as np
import pytest

import sratrl
from sratrl.spaces import Box, Discrete


def test_discrete_samples_are_seeded_and_contained():
    d = Discrete(5, seed=3)
    xs = [d.sample() for _ in range(200)]
    assert all(isinstance(x, np.int64) and d.contains(x) for x in xs)
    assert set(xs) == {0, 1, 2, 3, 4}
    assert xs == [Discrete(5, seed=3).sample() for _ in range(1)] + xs[1:]
    assert not d.contains(5) and not d.contains(-1) and not d.contains(1.0) and not d.contains(True)
    assert d.contains(np.array(2)) and 3 in d
    mask = np.array([0, 0, 1, 0, 0], dtype=np.int8)
    assert all(d.sample(mask) == 2 for _ in range(10))
    assert d == Discrete(5) and d != Discrete(4)


def test_box_bounds_shape_and_dtype():
    b = Box(-1.0, 1.0, (5, 5), np.float32, seed=0)
    s = b.sample()
    assert s.shape == (5, 5) and s.dtype == np.float32 and b.contains(s)
    assert not b.contains(np.full((5, 5), 1.5, np.float32))
    assert not b.contains(np.zeros((4, 5), np.float32))
    assert not b.contains(np.zeros((5, 5), np.float64))  # float64 does not cast to float32 safely
    np.testing.assert_array_equal(Box(-1.0, 1.0, (2,), seed=7).sample(), Box(-1.0, 1.0, (2,), seed=7).sample())
    with pytest.raises(ValueError):
        Box(1.0, -1.0, (2,))


def test_register_gymnasium_registers_every_scenario_with_real_base_classes(monkeypatch):
    registry = {}

    class FakeEnv:
        def reset(self, *, seed=None, options=None):
            self.seeded = seed

    fake = types.ModuleType("gymnasium")
    fake.Env = FakeEnv
    fake.register = lambda id, entry_point, kwargs: registry.__setitem__(id, (entry_point, kwargs))
    fake.spaces = types.SimpleNamespace(Discrete=lambda n: ("Discrete", n),
                                        Box=lambda lo, hi, shape, dtype: ("Box", lo, hi, shape, dtype))
    monkeypatch.setitem(sys.modules, "gymnasium", fake)
    monkeypatch.delitem(sys.modules, "sratrl._gymnasium", raising=False)
    ids = sratrl.register_gymnasium()
    assert ids == [f"sratrl/{s}" for s in sratrl.ids()]
    entry, kwargs = registry["sratrl/lanechange"]
    env = entry(**kwargs, render_mode="rgb_array", density="low")
    assert isinstance(env, FakeEnv)
    assert env.action_space == ("Discrete", 5) and env.observation_space[3] == (5, 5)
    obs, info = env.reset(seed=1)
    np.testing.assert_array_equal(obs, sratrl.make("lanechange", density="low").reset(seed=1)[0])
    assert env.render().shape == (150, 600, 3)
