"""Settings of the section IV evaluations: every duration, speed and trial count, validated.

Defaults are the documented evaluation protocol; small values (2 s episodes, 2 trials) make a
CI smoke run. Each field's `help` metadata is its `mlpcpg evaluate --<field-name>` help text.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from mlpcpg.envs.config import EnvConfig, InitDistribution
from mlpcpg.envs.jueying import JueyingEnv

GAIT_SPEEDS = (1.0, 2.0, 3.0, 4.0)  # [m/s] Fig. 9
POLICY_DT = EnvConfig().policy_dt  # [s] 25 Hz: the evaluation envs keep the default rates


def _option(default: float | int, help_text: str) -> float | int:
    return field(default=default, metadata={"help": help_text})


@dataclass(frozen=True)
class EvalSettings:
    """Evaluation protocol. Every episode starts at rest with mild joint noise (the `forward`
    initial-state preset: std 0.1 rad around the nominal pose) and random CPG states."""

    seed: int = _option(0, "evaluation seed: initial states, bump terrains, cube throws")
    speed_step: float = _option(0.5, "[m/s] step of the velocity sweep from 0 to --max-speed")
    max_speed: float = _option(4.0, "[m/s] top commanded forward speed of sweep and ramp")
    sweep_seconds: float = _option(10.0, "[s] episode length per sweep speed")
    warmup_seconds: float = _option(3.0, "[s] start-up discarded before steady-state statistics")
    frequency_window_seconds: float = _option(4.0, "[s] spectrogram window, steady state")
    ramp_seconds: float = _option(20.0, "[s] duration of the 0 -> max-speed command ramp")
    ramp_hold_seconds: float = _option(5.0, "[s] hold at max-speed after the ramp")
    sliding_window_seconds: float = _option(3.0, "[s] sliding spectrogram window of the ramp")
    trajectory_seconds: float = _option(35.0, "[s] episode length per followed trajectory")
    target_speed: float = _option(0.6, "[m/s] speed of the moving target along its curve")
    robustness_seconds: float = _option(10.0, "[s] episode length per robustness trial")
    robustness_speed: float = _option(1.0, "[m/s] forward command in the robustness trials")
    trials: int = _option(10, "trials per robustness scenario (different seeds)")

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type == "int" or isinstance(value, bool):
                minimum = 0 if f.name == "seed" else 1
                if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
                    raise ValueError(f"eval.{f.name} must be an integer >= {minimum}, "
                                     f"got {value!r}")
            elif not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"eval.{f.name} must be a finite number > 0, got {value!r}")
        if self.warmup_seconds >= self.sweep_seconds:
            raise ValueError(
                f"eval.warmup_seconds ({self.warmup_seconds}) must be shorter than "
                f"eval.sweep_seconds ({self.sweep_seconds})"
            )

    @property
    def sweep_speeds(self) -> tuple[float, ...]:
        """Commanded forward speeds [m/s]: 0, speed_step, ... up to max_speed inclusive."""
        n = math.floor(self.max_speed / self.speed_step + 1e-9)
        return tuple(round(float(v), 6) for v in np.arange(n + 1) * self.speed_step)


def make_env(seconds: float, **overrides) -> JueyingEnv:
    """An evaluation environment: episodes of `seconds`, started at rest (`forward` preset);
    `overrides` are EnvConfig fields (terrain, terrain_seed, cube_interval_s, payload_kg)."""
    return JueyingEnv(EnvConfig(episode_seconds=seconds,
                                init=InitDistribution.preset("forward"), **overrides))
