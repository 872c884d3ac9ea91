"""Sensor noise on the robot's part of the observation, for training (not from the paper).

Uniform noise, legged_gym's per-quantity half-widths (its `noise_scales`, noise level 1) times
a level: the policy learns from readings as a real robot's sensors give them. The commands and
the observed action filter state are exact; the reward reads the true state.
"""

from __future__ import annotations

import numpy as np

from mlpcpg.contract import (
    ANGULAR_VELOCITY,
    BASE_VELOCITY,
    GRAVITY,
    JOINT_ANGLES,
    JOINT_VELOCITIES,
    OBS_ROBOT_DIM,
)

#: Half-width of the noise at level 1 per observed quantity (legged_gym's defaults).
HALF_WIDTHS = (
    (BASE_VELOCITY, 0.1),  # [m/s]
    (ANGULAR_VELOCITY, 0.2),  # [rad/s]
    (GRAVITY, 0.05),  # [1] components of the unit gravity direction
    (JOINT_ANGLES, 0.01),  # [rad]
    (JOINT_VELOCITIES, 1.5),  # [rad/s]
)


def half_widths(level: float) -> np.ndarray:
    """The noise half-width of each of the OBS_ROBOT_DIM robot observation entries at `level`."""
    widths = np.zeros(OBS_ROBOT_DIM)
    for part, width in HALF_WIDTHS:
        widths[part] = width * level
    return widths


class ObservationNoise:
    """Adds U(-w, w) to each robot observation entry, w = half_widths(level); none at level 0
    (and then no random numbers are drawn)."""

    def __init__(self, level: float):
        self.widths = half_widths(level) if level else None

    def apply(self, robot_obs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        if self.widths is None:
            return robot_obs
        return robot_obs + rng.uniform(-1.0, 1.0, OBS_ROBOT_DIM) * self.widths
