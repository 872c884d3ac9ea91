"""The policy configurations compared in the paper, by name (section IV-A).

Each name maps to an actor and whether the frequency loss of eq. 5 toward f_ref (eq. 6) is on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from torch import nn

from mlpcpg.policies.mlp_cpg import MLPCPGActor
from mlpcpg.policies.phase_mlp import PhaseMLPActor


@dataclass(frozen=True)
class PolicyConfiguration:
    name: str
    description: str
    actor_type: str  # "mlp-cpg" or "phase-mlp"
    fixed_frequency: float | None = None  # [Hz]
    frequency_loss: bool = False

    def make_actor(self, obs_dim: int, **cpg_options: Any) -> nn.Module:
        """A freshly initialised actor. `cpg_options` are MLPCPGActor's keyword options
        (cpg_init, phase_features, xi_bound, cpg_start, initial_amplitude, learn_coupling; see
        mlpcpg.policies.mlp_cpg); the external-phase baseline has none and ignores them."""
        if self.actor_type == "mlp-cpg":
            return MLPCPGActor(obs_dim, fixed_frequency=self.fixed_frequency, **cpg_options)
        return PhaseMLPActor(obs_dim)


CONFIGURATIONS: dict[str, PolicyConfiguration] = {
    c.name: c
    for c in (
        PolicyConfiguration("fixed-1.5hz", "Fixed 1.5Hz: CPG frequency fixed to 1.5 Hz",
                            "mlp-cpg", fixed_frequency=1.5),
        PolicyConfiguration("fixed-3hz", "Fixed 3.0Hz: CPG frequency fixed to 3 Hz",
                            "mlp-cpg", fixed_frequency=3.0),
        PolicyConfiguration("fixed-2hz", "Fixed 2.0Hz (not from the paper): the baseline's "
                            "clock frequency, a step of the walking campaign", "mlp-cpg",
                            fixed_frequency=2.0),
        PolicyConfiguration("adaptive-curve", "Adaptive Curve: f learned, tracks f_ref (eq. 6)",
                            "mlp-cpg", frequency_loss=True),
        PolicyConfiguration("adaptive-free", "Adaptive Free: f learned, no prior", "mlp-cpg"),
        PolicyConfiguration("baseline-phase-mlp", "MLP with an external 2 Hz phase clock",
                            "phase-mlp"),
    )
}


def get_configuration(name: str) -> PolicyConfiguration:
    if name not in CONFIGURATIONS:
        raise ValueError(
            f"unknown configuration {name!r}; allowed: {', '.join(CONFIGURATIONS)}"
        )
    return CONFIGURATIONS[name]
