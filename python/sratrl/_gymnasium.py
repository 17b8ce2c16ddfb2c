"""Gymnasium registration: an adapter with the real gymnasium.Env base and spaces (its env checker asks for them)."""

from __future__ import annotations

import gymnasium
import numpy as np

from . import _core
from .env import Env


class GymnasiumEnv(gymnasium.Env):
    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, id: str, render_mode=None, **kwargs):
        self._env = Env(id, render_mode=render_mode, **kwargs)
        self.render_mode = render_mode
        self.action_space = gymnasium.spaces.Discrete(_core.num_actions)
        self.observation_space = gymnasium.spaces.Box(-1.0, 1.0, self._env.observation_space.shape, np.float32)
        self.metadata = self._env.metadata

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self._env.reset(seed=seed, options=options)

    def step(self, action):
        return self._env.step(action)

    def render(self):
        return self._env.render()


class GymnasiumFamilyEnv(GymnasiumEnv):
    """merge-v0, roundabout-v0, intersection-v0 with Gymnasium's own base class and spaces (highway-env's Box)."""

    metadata = {"render_modes": []}

    def __init__(self, id: str, render_mode=None, **kwargs):
        from .family import FamilyEnv

        self._env = FamilyEnv(id, render_mode=render_mode, **kwargs)
        self.render_mode = render_mode
        self._spaces()

    def _spaces(self):
        self.action_space = gymnasium.spaces.Discrete(self._env.action_space.n)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, self._env.observation_space.shape, np.float32)
        self.metadata = self._env.metadata

    def reset(self, *, seed=None, options=None):
        out = super().reset(seed=seed, options=options)
        self._spaces()  # (a configure() takes effect at the reset, spaces included)
        return out

    def render(self):
        return None


def register(namespace: str) -> list:
    out = []
    for scenario in _core.scenario_names():
        env_id = f"{namespace}/{scenario}"
        gymnasium.register(id=env_id, entry_point=GymnasiumEnv, kwargs={"id": scenario})
        out.append(env_id)
    for family in _core.family_names():
        env_id = f"{namespace}/{family}"
        gymnasium.register(id=env_id, entry_point=GymnasiumFamilyEnv, kwargs={"id": family})
        out.append(env_id)
    return out
