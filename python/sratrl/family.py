"""highway-env's merge-v0, roundabout-v0 and intersection-v0 on the C++ network simulator, with Gymnasium's API.

Observations, rewards, ``info`` and episode ends are highway-env's for its default configs, bit for bit (the
reference files of shared/reference/family; docs/scenarios.md).
"""

from __future__ import annotations

import secrets

import numpy as np

from . import _core
from .spaces import Box, Discrete

FAMILY_IDS = tuple(_core.family_names())


class FamilyEnv:
    """``reset(seed, options) -> (obs, info)``, ``step(a) -> (obs, reward, terminated, truncated, info)``.

    ``info`` has highway-env's ``speed``, ``crashed``, ``action`` and ``rewards`` (the reward's terms), and ``time``.
    The action set is the env's (5 meta-actions; intersection-v0: 0 SLOWER, 1 IDLE, 2 FASTER).
    """

    metadata = {"render_modes": []}

    def __init__(self, id: str = "merge-v0", render_mode=None, **config):
        if id not in FAMILY_IDS:
            raise KeyError(f"{id!r} is not one of {', '.join(FAMILY_IDS)}")
        if config:
            raise KeyError(f"unknown config key(s) {sorted(config)}: {id} runs highway-env's default config")
        if render_mode is not None:
            raise ValueError(f"render_mode must be None for {id} (its drawing is not there yet), got {render_mode!r}")
        self.id = id
        self.render_mode = None
        self._env = _core.FamilyEnv(id)
        rows, cols = self._env.obs_shape
        self.action_space = Discrete(self._env.num_actions)
        self.observation_space = Box(-np.inf, np.inf, (rows, cols), np.float32)  # highway-env's Kinematics space
        self.metadata = {**FamilyEnv.metadata, "render_fps": self._env.policy_frequency}
        self.spec = None
        self._seeded = False

    @property
    def unwrapped(self) -> "FamilyEnv":
        return self

    @property
    def max_episode_steps(self):
        """Truncation in policy steps (None for merge-v0, which ends by position)."""
        n = self._env.max_episode_steps
        return None if n < 0 else n

    def reset(self, *, seed=None, options=None):
        """New episode: with a seed the generator is re-seeded as highway-env's; without one the first reset draws
        a seed from the operating system and later ones continue the stream."""
        if options is not None and (not isinstance(options, dict) or options):
            raise KeyError(f"unknown reset option(s): {options!r}")
        if seed is None and not self._seeded:
            seed = secrets.randbits(63)
        out = self._env.reset(seed)
        if seed is not None:
            self._seeded = True
        return out

    def step(self, action):
        return self._env.step(int(action))

    def vehicles(self) -> list:
        """Every vehicle now as a dict: uid, ego, x, y, heading, speed, lane, target_lane, crashed."""
        return self._env.vehicles()

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self) -> str:
        return f"<sratrl.FamilyEnv {self.id}>"
