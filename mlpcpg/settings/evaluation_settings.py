"""Settings of the section IV evaluations: every duration, speed and trial count, validated.

Defaults are the documented evaluation protocol; small values (2 s episodes, 2 trials) make a
CI smoke run. Each field is an `mlpcpg evaluate --<field-name>` option (settings.options). Like
every settings module, this one loads neither torch nor the physics at import, so the command
line parses (and `--help` answers) at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mlpcpg.settings.options import option, validate
from mlpcpg.settings.robustness_scenes import PROGRESS_FRACTION, SCENE_SETS

SUITES = ("sweep", "ramp", "gait", "trajectory", "robustness", "interpret")

GAIT_SPEEDS = (1.0, 2.0, 3.0, 4.0)  # [m/s] Fig. 8


@dataclass(frozen=True)
class EvalSettings:
    """Evaluation protocol. Every episode starts at rest with mild joint noise (the `forward`
    initial-state preset: std 0.1 rad around the nominal pose) and random CPG states."""

    seed: int = option(0, "evaluation seed: initial states, bump terrains, cube throws", ge=0)
    speed_step: float = option(0.5, "[m/s] step of the velocity sweep from 0 to --max-speed", gt=0)
    max_speed: float = option(4.0, "[m/s] top commanded forward speed of sweep and ramp", gt=0)
    sweep_seconds: float = option(10.0, "[s] episode length per sweep speed", gt=0)
    warmup_seconds: float = option(3.0, "[s] start-up discarded before steady-state statistics",
                                   gt=0)
    frequency_window_seconds: float = option(4.0, "[s] spectrogram window, steady state", gt=0)
    ramp_seconds: float = option(20.0, "[s] duration of the 0 -> max-speed command ramp", gt=0)
    ramp_hold_seconds: float = option(5.0, "[s] hold at max-speed after the ramp", gt=0)
    sliding_window_seconds: float = option(3.0, "[s] sliding spectrogram window of the ramp", gt=0)
    trajectory_seconds: float = option(35.0, "[s] episode length per followed trajectory", gt=0)
    target_speed: float = option(0.6, "[m/s] speed of the moving target along its curve", gt=0)
    robustness_seconds: float = option(10.0, "[s] episode length per robustness trial", gt=0)
    robustness_speed: float = option(1.0, "[m/s] forward command in the robustness trials", gt=0)
    trials: int = option(20, "trials per robustness scenario (different seeds; each success "
                         "rate is reported with its Wilson interval)", ge=1)
    robustness_scenes: str = option(
        "all", "robustness scenes to run: paper (the paper's four tests), graded (flat, block "
        "and smooth-bump fields of 0.02, 0.05 and 0.1 m, the 0.05 m stairs; not from the "
        "paper) or all (mlpcpg/settings/robustness_scenes.py)", choices=tuple(SCENE_SETS))
    progress_fraction: float = option(
        PROGRESS_FRACTION, "fraction of the commanded distance (robustness speed x seconds) a "
        "robustness trial must cover, besides not falling, to succeed", gt=0, le=1)

    def __post_init__(self) -> None:
        validate(self, "eval")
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
