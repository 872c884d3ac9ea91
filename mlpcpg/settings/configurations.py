"""The policy configurations compared in the paper, by name (section IV-A).

Each name maps to an actor type, its fixed frequency and whether the frequency loss of eq. 5
toward f_ref (eq. 6) is on; with a run's MLP-CPG options it gives the run's `ActorSpec`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from mlpcpg.contract import OBS_DIM
from mlpcpg.settings.actor_spec import ActorSpec


@dataclass(frozen=True)
class PolicyConfiguration:
    name: str
    description: str
    actor_type: str  # mlpcpg.settings.actor_spec.ACTOR_TYPES
    fixed_frequency: float | None = None  # [Hz] CPG frequency (None: learned) or clock
    frequency_loss: bool = False

    def spec(self, obs_dim: int = OBS_DIM, **cpg_options: Any) -> ActorSpec:
        """The actor of this configuration, observing `obs_dim` values (mlpcpg.contract).
        `cpg_options` are MLPCPGActor's keyword options (TrainConfig.actor_options()); the
        external-phase baseline has none and drops them."""
        return ActorSpec(self.actor_type, self.fixed_frequency, self.frequency_loss,
                         cpg_options if self.actor_type == "mlp-cpg" else {}, obs_dim)


CONFIGURATIONS: dict[str, PolicyConfiguration] = {
    c.name: c
    for c in (
        PolicyConfiguration("fixed-1.5hz", "Fixed 1.5Hz: CPG frequency fixed to 1.5 Hz",
                            "mlp-cpg", fixed_frequency=1.5),
        PolicyConfiguration("fixed-3hz", "Fixed 3.0Hz: CPG frequency fixed to 3 Hz",
                            "mlp-cpg", fixed_frequency=3.0),
        PolicyConfiguration("adaptive-curve", "Adaptive Curve: f learned, tracks f_ref (eq. 6)",
                            "mlp-cpg", frequency_loss=True),
        PolicyConfiguration("adaptive-free", "Adaptive Free: f learned, no prior", "mlp-cpg"),
        PolicyConfiguration("baseline-phase-mlp", "MLP with an external 2 Hz phase clock",
                            "phase-mlp", fixed_frequency=2.0),
    )
}
#: Configurations no new run uses (mlpcpg.settings.train_config.RETIRED_VALUES) whose committed
#: policies predate the stored actor spec: `stored_actor_spec` rebuilds their actor from here
#: (fixed-2hz: results/reference/walking/fixed-2hz-*, docs/campaign.md).
RETIRED_CONFIGURATIONS: dict[str, PolicyConfiguration] = {
    "fixed-2hz": PolicyConfiguration("fixed-2hz", "Fixed 2.0Hz (not from the paper): the "
                                     "baseline's clock frequency, a step of the walking "
                                     "campaign", "mlp-cpg", fixed_frequency=2.0),
}
