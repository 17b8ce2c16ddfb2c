"""sratrl: a highway-env-compatible traffic simulator in C++ with Gymnasium's API.

    import sratrl
    env = sratrl.make("lanechange", density="medium")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

See README.md (Python) for installing, the vector env and loading trained policies.
"""

from . import _core, spaces
from .env import ACTIONS, Env, VectorEnv, make
from .family import FamilyEnv
from .policy import Policy, load_policy
from .spaces import Box, Discrete, MultiDiscrete

__version__ = _core.__version__
__all__ = ["ACTIONS", "Box", "Discrete", "Env", "FamilyEnv", "VectorEnv", "config_keys", "ids", "load_policy", "make", "MultiDiscrete", "Policy",
           "register_gymnasium",
           "spaces"]


def ids():
    """The registered scenario ids (highway-v0, highway-fast-v0, lanechange, source, ..., merge-v0,
    roundabout-v0, intersection-v0)."""
    return list(_core.scenario_names()) + list(_core.family_names())


def config_keys():
    """Every config key make() accepts as a keyword."""
    return list(_core.config_keys())


def register_gymnasium(namespace: str = "sratrl") -> list:
    """Registers every scenario with Gymnasium as ``sratrl/<id>`` so that ``gymnasium.make("sratrl/lanechange")``
    works; returns the registered ids. Needs ``gymnasium`` importable (this package itself does not)."""
    try:
        import gymnasium  # noqa: F401
    except ModuleNotFoundError as e:
        raise ModuleNotFoundError("sratrl.register_gymnasium() needs the gymnasium package, which is not installed "
                                  "(it is not a Debian package: pip install gymnasium); sratrl.make() works "
                                  "without it") from e
    from ._gymnasium import register

    return register(namespace)
