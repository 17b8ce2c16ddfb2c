"""highway-env's merge-v0, roundabout-v0 and intersection-v0 on the C++ network simulator, with Gymnasium's API.

Observations, rewards, ``info`` and episode ends are highway-env's for its default configs, bit for bit (the
reference files of shared/reference/family; docs/scenarios.md).
"""

from __future__ import annotations

import json
import secrets

import numpy as np

from . import _core
from .env import _Closable
from .spaces import Box, Discrete

FAMILY_IDS = tuple(_core.family_names())


class FamilyEnv(_Closable):
    """``reset(seed, options) -> (obs, info)``, ``step(a) -> (obs, reward, terminated, truncated, info)``.

    ``info`` has highway-env's ``speed``, ``crashed``, ``action`` and ``rewards`` (the reward's terms), and ``time``.
    The action set is the env's (5 meta-actions; intersection-v0: 0 SLOWER, 1 IDLE, 2 FASTER).

    Configuration is highway-env's: ``config=`` (or top-level keys as keywords) at construction, ``configure(dict)``
    before a ``reset()``, ``config`` as the dict. As in highway-env a nested ``observation`` / ``action`` dict
    replaces the whole dict (give its ``type``). A key the env does not have, or a value not modelled (another
    observation or action type, other vehicles than IDMVehicle), raises KeyError / ValueError naming it.
    """

    metadata = {"render_modes": []}

    def __init__(self, id: str = "merge-v0", render_mode=None, config: dict | None = None, **keys):
        if id not in FAMILY_IDS:
            raise KeyError(f"{id!r} is not one of {', '.join(FAMILY_IDS)}")
        if render_mode is not None:
            raise ValueError(f"render_mode must be None for {id} (its drawing is not there yet), got {render_mode!r}")
        if config is not None and not isinstance(config, dict):
            raise TypeError(f"config must be a dict, got {type(config).__name__}")
        self.id = id
        self.render_mode = None
        delta = {**(config or {}), **keys}
        _check_keys(id, delta)
        self._env = _core.FamilyEnv(id, _dumps(delta))
        self._define_spaces()
        self.spec = None
        self._seeded = False

    @property
    def unwrapped(self) -> "FamilyEnv":
        return self

    @property
    def config(self) -> dict:
        """highway-env's config dict (a copy: change it through configure())."""
        return json.loads(self._env.config_json)

    def configure(self, config: dict) -> None:
        """highway-env's configure(): the keys of ``config`` replace the current ones at the next reset()."""
        if not isinstance(config, dict):
            raise TypeError(f"configure() takes a dict, got {type(config).__name__}")
        _check_keys(self.id, config)
        self._env.configure(_dumps(config))

    @property
    def max_episode_steps(self):
        """Truncation in policy steps (None for merge-v0, which ends by position)."""
        n = self._env.max_episode_steps
        return None if n < 0 else n

    def reset(self, *, seed=None, options=None):
        """New episode (``options={"config": {...}}`` configures first, as highway-env): with a seed the generator is re-seeded as highway-env's; without one the first reset draws
        a seed from the operating system and later ones continue the stream."""
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
        if options:
            unknown = sorted(set(options) - {"config"})
            if unknown:
                raise KeyError(f"unknown reset option(s) {unknown}: highway-env's reset takes 'config'")
            self.configure(options["config"])
        if seed is None and not self._seeded:
            seed = secrets.randbits(63)
        out = self._env.reset(seed)
        if seed is not None:
            self._seeded = True
        self._define_spaces()
        return out

    def _define_spaces(self):
        rows, cols = self._env.obs_shape
        self.action_space = Discrete(self._env.num_actions)
        self.observation_space = Box(-np.inf, np.inf, (rows, cols), np.float32)  # highway-env's Kinematics space
        self.metadata = {**FamilyEnv.metadata, "render_fps": self._env.policy_frequency}

    def step(self, action):
        return self._env.step(int(action))

    def vehicles(self) -> list:
        """Every vehicle now as a dict: uid, ego, x, y, heading, speed, lane, target_lane, crashed."""
        return self._env.vehicles()

    def __repr__(self) -> str:
        return f"<sratrl.FamilyEnv {self.id}>"


def _dumps(config: dict) -> str:
    def plain(x):  # numpy scalars and arrays as Python values
        return x.tolist() if hasattr(x, "tolist") else str(x)

    try:
        return json.dumps(config, default=plain, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise ValueError(f"config: {e}") from None


def _check_keys(env_id: str, delta: dict) -> None:
    known = json.loads(_core.family_default_config(env_id))
    unknown = sorted(set(delta) - set(known))
    if unknown:
        raise KeyError(f"unknown config key(s) {unknown} for {env_id} (its keys: {', '.join(known)})")
