"""The one function that builds an actor from its `ActorSpec` (mlpcpg.settings.actor_spec).

Every consumer (training, the PPO models, checkpoints, evaluation, the figures) builds its
actor here, so an actor is rebuilt exactly as trained.
"""

from __future__ import annotations

from torch import nn

from mlpcpg.policies.mlp_cpg import MLPCPGActor
from mlpcpg.policies.phase_mlp import PhaseMLPActor
from mlpcpg.settings.actor_spec import ActorSpec


def build_actor(spec: ActorSpec) -> nn.Module:
    """A freshly initialised actor of `spec` (torch's global RNG draws its weights)."""
    if spec.actor_type == "mlp-cpg":
        return MLPCPGActor(spec.obs_dim, fixed_frequency=spec.fixed_frequency, dt=spec.dt,
                           **spec.cpg_options)
    return PhaseMLPActor(spec.obs_dim, clock_frequency=spec.fixed_frequency, dt=spec.dt)
