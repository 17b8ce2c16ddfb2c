"""Trained policies exported by ``sratrl export`` (TorchScript), for numpy observations. Needs python3-torch."""

from __future__ import annotations

import os

import numpy as np


class Policy:
    """A trained actor: ``probabilities(obs)`` (B x 5) and ``act(obs)`` (B greedy actions, the argmax, as
    ``sratrl eval`` takes them). ``obs`` is one observation (M x 5) or a batch (B x M x 5)."""

    def __init__(self, module, torch):
        self._module = module
        self._torch = torch
        # The observation width the policy reads: its first layer's weight is [hidden, width].
        self._obs_width = int(next(module.parameters()).shape[1])

    def _forward(self, method, obs):
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim not in (2, 3) or obs.shape[-1] * obs.shape[-2] != self._obs_width:
            raise ValueError(f"obs must be one observation (M x 5) or a batch (B x M x 5) of {self._obs_width} values "
                             f"each, as the policy was trained on; got shape {obs.shape}")
        single = obs.ndim == 2
        # A copy where numpy's array is read-only (a VectorEnv's views): torch.from_numpy warns on those.
        batch = np.array(obs.reshape(1 if single else obs.shape[0], -1), copy=not obs.flags.writeable, order="C")
        with self._torch.no_grad():
            out = getattr(self._module, method)(self._torch.from_numpy(batch)).numpy()
        return out[0] if single else out

    def probabilities(self, obs) -> np.ndarray:
        return self._forward("probabilities", obs)

    def act(self, obs):
        """Greedy action(s): an int for one observation, an int64 array for a batch."""
        a = self._forward("act", obs)
        return int(a) if np.ndim(a) == 0 else a

    __call__ = act


def load_policy(path: str, threads: int | None = 1) -> Policy:
    """Loads ``policy.pt`` (from ``sratrl export --run RUN --out RUN/policy.pt``) or a run directory holding one.
    ``threads`` sets torch's intra-op threads (1, as ``sratrl eval``, gives the same actions; None leaves it)."""
    try:
        import torch
    except ImportError as e:  # pragma: no cover - python3-torch is installed where the tests run
        raise ImportError("sratrl.load_policy needs PyTorch (Debian: apt-get install python3-torch)") from e
    if os.path.isdir(path):
        pt = os.path.join(path, "policy.pt")
        if not os.path.exists(pt):
            raise FileNotFoundError(f"{path} has no policy.pt: run `sratrl export --run {path} --out {pt}` first")
        path = pt
    if not os.path.exists(path):
        raise FileNotFoundError(f"no such policy file: {path}")
    if threads is not None:
        torch.set_num_threads(threads)
    try:
        module = torch.jit.load(path, map_location="cpu")
    except RuntimeError as e:
        raise ValueError(f"{path} is not a policy exported by `sratrl export`: {str(e).splitlines()[0]}") from e
    if not hasattr(module, "probabilities") or not hasattr(module, "act"):
        raise ValueError(f"{path} is a TorchScript file but not a policy exported by `sratrl export`")
    return Policy(module, torch)
