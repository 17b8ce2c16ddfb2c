"""Gymnasium-shaped single and vector environments over the C++ simulator."""

from __future__ import annotations

import secrets
import warnings

import numpy as np

from . import _core
from .spaces import Box, Discrete, MultiDiscrete

ACTIONS = ("LANE_LEFT", "IDLE", "LANE_RIGHT", "FASTER", "SLOWER")


def _overrides(density, overrides):
    if density is not None:
        overrides = {"density": density, **overrides}
    return overrides


def _check_options(options):
    if options is None:
        return
    if not isinstance(options, dict):
        raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
    if options:
        raise KeyError(f"unknown reset option(s) {sorted(options)}: sratrl envs take none")


def _check_render_mode(render_mode):
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")


def _without_render_mode():
    warnings.warn("render() without render_mode='rgb_array' returns None", stacklevel=3)


class _Closable:
    """close() (nothing to release: the C++ object goes with the Python one) and the context-manager protocol."""

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Env(_Closable):
    """One environment with Gymnasium's API: ``reset(seed, options) -> (obs, info)``,
    ``step(a) -> (obs, reward, terminated, truncated, info)``.

    ``info`` has ``cost`` (THW cost of the step, in [0, 1]), ``crashed``, ``offroad``, ``lane``, ``target_lane``,
    ``on_goal_lane``, ``speed`` [m/s], ``time`` [s], ``step`` and ``rewards`` (the reward's terms by name).
    Observations are M x 5 float32 rows (presence, x, y, vx, vy), normalised to [-1, 1] (highway-env Kinematics).
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, id: str = "lanechange", render_mode=None, density=None, **overrides):
        _check_render_mode(render_mode)
        self.id = id
        self.render_mode = render_mode
        self._env = _core.Env(id, _overrides(density, overrides))
        rows = self._env.obs_rows
        self.action_space = Discrete(_core.num_actions)
        self.observation_space = Box(-1.0, 1.0, (rows, _core.obs_features), np.float32)
        self.reward_range = self._env.reward_range
        self.metadata = {**Env.metadata, "render_fps": self._env.policy_frequency}
        self.spec = None
        self._seeded = False
        self.render_size = (600, 150)
        self.render_scale = 5.5
        self._np_random = None
        self._np_random_seed = None
        # The C++ method itself, bound to this instance: one Python frame less per step (~0.1 us); not where a
        # subclass overrides step (an instance attribute would shadow its method).
        if type(self).step is Env.step:
            self.step = self._env.step

    @property
    def np_random(self) -> np.random.Generator:
        """Gymnasium's per-env generator for the agent's own use (seeded by reset(seed=...)); the simulator's
        randomness is the C++ generator, which reset(seed) seeds the same way."""
        if self._np_random is None:
            self._np_random_seed = secrets.randbits(63)
            self._np_random = np.random.default_rng(self._np_random_seed)
        return self._np_random

    @np_random.setter
    def np_random(self, value: np.random.Generator):
        self._np_random = value
        self._np_random_seed = -1  # Gymnasium's value for "set by hand"

    @property
    def np_random_seed(self) -> int:
        if self._np_random_seed is None:
            _ = self.np_random
        return self._np_random_seed

    @property
    def unwrapped(self) -> "Env":
        return self

    @property
    def max_episode_steps(self) -> int:
        return self._env.max_episode_steps

    @property
    def config(self) -> str:
        """The resolved configuration as TOML (what `sratrl scenario print` shows)."""
        return self._env.config_toml

    def reset(self, *, seed=None, options=None):
        """New episode. With a seed the generator is re-seeded; without one the first reset draws a seed from the
        operating system (as Gymnasium) and later ones continue the stream."""
        _check_options(options)
        if seed is None and not self._seeded:
            seed = secrets.randbits(63)
        out = self._env.reset(seed)  # (validates the seed)
        if seed is not None:
            self._seeded = True
            self._np_random_seed = int(seed)
            self._np_random = np.random.default_rng(int(seed))
        return out

    def step(self, action):
        """(obs, reward, terminated, truncated, info); replaced in __init__ by the C++ method it calls."""
        return self._env.step(action)

    def render(self):
        """An H x W x 3 uint8 frame of the current state (render_mode='rgb_array'); None otherwise."""
        if self.render_mode is None:
            _without_render_mode()
            return None
        w, h = self.render_size
        return self._env.render(w, h, self.render_scale, True)

    def vehicles(self) -> np.ndarray:
        """Every vehicle now, one row each (the ego first): x, y, heading, speed, lane, target_lane, crashed."""
        return self._env.vehicles()

    def __repr__(self) -> str:
        return f"<sratrl.Env {self.id}>"


def make(id: str = "lanechange", render_mode=None, density=None, **overrides) -> Env:
    """``sratrl.make("lanechange", density="medium", duration=20)``: a registered scenario (``sratrl.ids()``)
    with config keys overridden by name (``sratrl.config_keys()``). Unknown ids and keys raise KeyError, bad
    values ValueError, both naming the key. merge-v0, roundabout-v0 and intersection-v0 give a FamilyEnv (highway-env's
    default config)."""
    if id in _core.family_names():
        from .family import FamilyEnv

        if density is not None:
            raise KeyError(f"density: {id} has no density presets")
        return FamilyEnv(id, render_mode=render_mode, **overrides)
    return Env(id, render_mode=render_mode, density=density, **overrides)


class VectorEnv(_Closable):
    """N environments stepped together on C++ worker threads (Gymnasium 1.x vector API, ``SAME_STEP`` autoreset:
    an env whose episode ends is reset inside the same ``step``; the returned observation is the new episode's
    first and the ended episode's last one is in ``info["final_obs"]`` where ``info["_final_obs"]`` is true).

    Env i is seeded with seed + i at the first reset (EnvPool's convention). The arrays returned by ``reset`` and
    ``step`` are read-only views of the C++ buffers, updated in place by the next call (no copy per step); pass
    ``copy=True`` for fresh arrays each step.
    """

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": "SameStep"}

    def __init__(self, num_envs: int, id: str = "lanechange", seed=None, threads=None, density=None,
                 copy: bool = False, render_mode=None, **overrides):
        if threads is None:
            import os

            threads = max(1, min(num_envs, len(os.sched_getaffinity(0))))
        self.num_envs = num_envs
        self.id = id
        self._seed = secrets.randbits(63) if seed is None else seed
        self._env = _core.VectorEnv(id, num_envs, self._seed, threads, _overrides(density, overrides))
        self._copy = copy
        self._buf = self._env.buffers()
        rows = self._env.obs_rows
        _check_render_mode(render_mode)
        self.render_mode = render_mode
        self.render_size = (600, 150)
        self.render_scale = 5.5
        self.spec = None
        self.metadata = {**VectorEnv.metadata, "render_fps": self._env.policy_frequency}
        try:  # Gymnasium's enum where Gymnasium is installed, its value otherwise
            from gymnasium.vector import AutoresetMode

            self.metadata["autoreset_mode"] = AutoresetMode.SAME_STEP
        except ImportError:
            pass
        self.single_action_space = Discrete(_core.num_actions)
        self.action_space = MultiDiscrete(np.full(num_envs, _core.num_actions))
        self.single_observation_space = Box(-1.0, 1.0, (rows, _core.obs_features), np.float32)
        self.observation_space = Box(-1.0, 1.0, (num_envs, rows, _core.obs_features), np.float32)
        b = self._buf
        every = np.ones(num_envs, dtype=bool)
        every.flags.writeable = False
        step_info = {
            "cost": b["cost"], "crashed": b["crashed"], "offroad": b["offroad"], "lane": b["lane"],
            "target_lane": b["target_lane"], "on_goal_lane": b["on_goal_lane"], "speed": b["speed"],
        }
        # Gymnasium's vector info: each key with its mask "_key" of the envs that have it (all of them here).
        self._reset_info = {**step_info, **{"_" + k: every for k in step_info}}
        final_info = {**step_info, **{"_" + k: b["done"] for k in step_info}}
        self._info = {**self._reset_info, "final_obs": b["final_obs"], "_final_obs": b["done"],
                      "final_info": final_info, "_final_info": b["done"]}
        self._step_out = (b["obs"], b["reward"], b["terminated"], b["truncated"], self._info)
        self._started = False

    def reset(self, *, seed=None, options=None):
        _check_options(options)
        if seed is None and not self._started:
            seed = self._seed
        if isinstance(seed, (list, tuple)) and len(seed) != self.num_envs:
            raise ValueError(f"reset(seed=[...]) needs {self.num_envs} seeds (one per env), got {len(seed)}")
        self._env.reset(list(seed) if isinstance(seed, tuple) else seed)
        self._started = True
        info = self._reset_info
        return (self._buf["obs"].copy(), _copy_dict(info)) if self._copy else (self._buf["obs"], info)

    def step(self, actions):
        self._env.step(np.asarray(actions))
        if self._copy:
            obs, rew, term, trunc, info = self._step_out
            return obs.copy(), rew.copy(), term.copy(), trunc.copy(), _copy_dict(info)
        return self._step_out


    def render(self):
        """One H x W x 3 uint8 frame per env (render_mode='rgb_array'), as a tuple; None otherwise."""
        if self.render_mode is None:
            _without_render_mode()
            return None
        w, h = self.render_size
        return tuple(self._env.render(i, w, h, self.render_scale) for i in range(self.num_envs))


def _copy_dict(d):
    return {k: (_copy_dict(v) if isinstance(v, dict) else v.copy()) for k, v in d.items()}
