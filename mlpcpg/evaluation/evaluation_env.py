"""The environment and actor of an evaluation: the env the policy trained in, started at rest.

`evaluation_env` is every evaluation's environment (built by the one env factory,
mlpcpg.envs.jueying.make_env), in the environment a checkpoint's policy trained in
(mlpcpg.settings.train_config.trained_env); `initial_cpg` and `cpg_start` read and set where an
actor's episodes start its CPG.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from mlpcpg.envs.jueying import JueyingEnv, make_env

if TYPE_CHECKING:
    from torch import nn


def initial_cpg(actor: nn.Module) -> str:
    """The actor's initial CPG state distribution (`cpg_start`: paper or locked), or `none`
    for an actor without a CPG."""
    return str(getattr(actor, "cpg_start", "none"))


@contextmanager
def cpg_start(actor: nn.Module, start: str) -> Iterator[nn.Module]:
    """The actor with its episodes started from initial CPG distribution `start`, restored
    on exit."""
    trained = actor.cpg_start
    actor.cpg_start = start
    try:
        yield actor
    finally:
        actor.cpg_start = trained


def evaluation_env(seconds: float, trained: dict | None = None, **overrides) -> JueyingEnv:
    """An evaluation environment: episodes of `seconds`, started at rest (`forward` preset),
    in the environment the policy trained in (`trained`: EnvConfig overrides,
    settings.train_config.trained_env);
    `overrides` are the scenario's EnvConfig fields (terrain, terrain_seed, cube_interval_s,
    payload_kg)."""
    return make_env("forward", episode_seconds=seconds, **{**(trained or {}), **overrides})
