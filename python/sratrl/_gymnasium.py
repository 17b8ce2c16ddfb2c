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


def register(namespace: str) -> list:
    out = []
    for scenario in _core.scenario_names():
        env_id = f"{namespace}/{scenario}"
        gymnasium.register(id=env_id, entry_point=GymnasiumEnv, kwargs={"id": scenario})
        out.append(env_id)
    return out
