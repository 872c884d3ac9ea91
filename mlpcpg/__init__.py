"""mlpcpg: a replication harness for MLP-CPG quadruped locomotion.

`mlpcpg.ENV_ID` names the gymnasium env (`gym.make(mlpcpg.ENV_ID)`); reading it registers the
env. Gymnasium and the package metadata load on first use, not with the package, so that
`mlpcpg status` and a refused `mlpcpg train` flag answer at once.
"""

from typing import Any

_ENV_ID = "mlpcpg/Jueying-v0"


def __getattr__(name: str) -> Any:
    if name == "ENV_ID":
        import gymnasium as gym

        if _ENV_ID not in gym.registry:
            gym.register(id=_ENV_ID, entry_point="mlpcpg.envs.jueying:JueyingEnv")
        return _ENV_ID
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            return version("mlpcpg")
        except PackageNotFoundError:  # running from a source tree without installation
            return "0.0.0+unknown"
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
