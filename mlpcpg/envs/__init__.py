"""Simulation environments."""

from mlpcpg.envs.config import EnvConfig, InitDistribution
from mlpcpg.envs.jueying import JueyingEnv

__all__ = ["EnvConfig", "InitDistribution", "JueyingEnv"]
