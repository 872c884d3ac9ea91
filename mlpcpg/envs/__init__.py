"""Simulation environments.

`EnvConfig` and `InitDistribution` load at once; `JueyingEnv` (PyBullet, the filters) loads on
first use, so settings that name an env config do not pay for the physics.
"""

from mlpcpg.envs.config import EnvConfig, InitDistribution

__all__ = ["EnvConfig", "InitDistribution", "JueyingEnv"]


def __getattr__(name: str):
    if name == "JueyingEnv":
        from mlpcpg.envs.jueying import JueyingEnv

        return JueyingEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
