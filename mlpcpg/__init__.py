"""mlpcpg: a replication harness for MLP-CPG quadruped locomotion."""

from importlib.metadata import PackageNotFoundError, version

import gymnasium as gym

try:
    __version__ = version("mlpcpg")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

ENV_ID = "mlpcpg/Jueying-v0"

if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="mlpcpg.envs.jueying:JueyingEnv")
