"""Reference step frequency of eq. 6 (Fig. 5)."""

from __future__ import annotations

import numpy as np
import torch

ANIMAL_A, ANIMAL_B = 1.314, 0.762  # f = a + b ln v, Maes et al. 2008
CURVE_A, CURVE_B, CURVE_C = 1.066, 0.876, 0.289  # eq. 6, through (almost) the origin


def animal_frequency(speed):
    """Step frequency [Hz] of the animal-data curve at `speed` [m/s] > 0."""
    return ANIMAL_A + ANIMAL_B * np.log(speed)


def reference_frequency(speed):
    """f_ref [Hz] of eq. 6 at `speed` = |(v_x_hat, v_y_hat)| [m/s], floored at 0 Hz.

    Works on floats, numpy arrays and torch tensors.
    """
    if isinstance(speed, torch.Tensor):
        return (CURVE_A + CURVE_B * torch.log(speed + CURVE_C)).clamp(min=0.0)
    return np.maximum(CURVE_A + CURVE_B * np.log(np.asarray(speed) + CURVE_C), 0.0)
