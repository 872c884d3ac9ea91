"""What an actor is, as one value: `ActorSpec` (torch-free; mlpcpg.policies.build makes the actor).

A spec fixes an actor's architecture and behaviour: its type, input size, time step, fixed
frequency, whether the frequency loss of eq. 5 trains it, and the MLP-CPG keyword options
(`mlpcpg.policies.mlp_cpg.MLPCPGActor`). Every checkpoint and `policy.pt` stores the spec it
was trained with (`to_dict`), and every consumer (training, the PPO models, evaluation, the
figures) builds its actor with
`mlpcpg.policies.build.build_actor(spec)`, so an actor is rebuilt exactly as trained.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

from mlpcpg.contract import OBS_DIM, POLICY_DT
from mlpcpg.settings.actor_bounds import PRUNED_AT

ACTOR_TYPES = ("mlp-cpg", "phase-mlp")


@dataclass(frozen=True)
class ActorSpec:
    """One actor, as trained.

    actor_type: "mlp-cpg" (the paper's MLP-CPG) or "phase-mlp" (the external-clock baseline).
    fixed_frequency: [Hz] the CPG frequency of a fixed-frequency MLP-CPG (None: f is learned),
        or the clock frequency of the phase-mlp baseline.
    frequency_loss: whether the frequency loss of eq. 5 toward f_ref (eq. 6) trains the actor.
    cpg_options: MLPCPGActor keyword options (cpg_init, xi_bound, cpg_start,
        initial_amplitude, learn_coupling, min_frequency, max_frequency; a spec stored before
        an option existed lacks it and builds its default); empty for the baseline.
    dt: [s] the oscillator (or clock) step, one policy step of the env.
    """

    actor_type: str
    fixed_frequency: float | None = None
    frequency_loss: bool = False
    cpg_options: dict[str, Any] = field(default_factory=dict)
    obs_dim: int = OBS_DIM
    dt: float = POLICY_DT

    def __post_init__(self) -> None:
        if self.actor_type not in ACTOR_TYPES:
            raise ValueError(f"unknown actor_type {self.actor_type!r}; allowed: "
                             f"{', '.join(ACTOR_TYPES)}")
        if self.actor_type == "phase-mlp":
            if self.cpg_options:
                raise ValueError("a phase-mlp actor has no CPG options, got "
                                 f"{sorted(self.cpg_options)}")
            if self.fixed_frequency is None or self.frequency_loss:
                raise ValueError("a phase-mlp actor needs its clock frequency and has no "
                                 "frequency loss")
        if self.fixed_frequency is not None and not (
                math.isfinite(self.fixed_frequency) and self.fixed_frequency > 0):
            raise ValueError(f"fixed_frequency must be > 0 Hz or None, got {self.fixed_frequency}")
        if self.fixed_frequency is not None and self.frequency_loss:
            raise ValueError("a fixed-frequency actor cannot train with the frequency loss")
        if not (isinstance(self.obs_dim, int) and self.obs_dim >= 1):
            raise ValueError(f"obs_dim must be an int >= 1, got {self.obs_dim!r}")
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"dt must be > 0 s, got {self.dt!r}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ActorSpec:
        """The spec `to_dict` wrote. Specs written before the phase inputs were fixed to the
        paper's hold `phase_features: wrapped` (what every committed policy used), dropped
        here; any other value names the commit that still builds it."""
        options = dict(data.get("cpg_options", {}))
        features = options.pop("phase_features", "wrapped")
        if features != "wrapped":
            raise ValueError(f"phase_features {features!r} was removed; such an actor is built "
                             f"at commit {PRUNED_AT}")
        return cls(**{**data, "cpg_options": options})
