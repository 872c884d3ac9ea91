"""Fig. 7: step length against velocity (A) and against the hip (B) and knee (C) CPG amplitude.

Input: `velocity_sweep.csv` of every evaluation; across-seed IQM and 95 % bootstrap band at
each commanded speed, runs that fell left out. The step length drawn is `STEP_LENGTH`, the mean
distance between successive touchdowns of a foot (a direct measurement; `step_length_velocity`
= speed / step frequency is its model-based twin). Every panel accounts for the paper's four
configurations and any other evaluated: one without data (not evaluated, fell at every speed,
or, for the baseline in B and C, no CPG amplitude) is named in the panel's legend as missing.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from mlpcpg.figures import style
from mlpcpg.figures.panels import legend_below, sweep_panel

STEP_LENGTH = "step_length_touchdown"
STEP_LENGTH_LABEL = "step length [m]"
STEP_LENGTH_MIN_SPAN = 0.1  # [m] the y axis spans at least this (footprints are 25 Hz samples)


def figure_7(out_dir: Path, sweep: pd.DataFrame) -> list[Path]:
    """Fig. 7 (double column, three panels in a row)."""
    with style.paper_style():
        fig = style.new_figure(style.DOUBLE_COLUMN, 2.3)
        axes = fig.subplots(1, 3)
        for ax, (x, xlabel), letter in zip(axes, (
            ("measured_speed", "velocity [m/s]"),
            ("hip_amplitude", "hip CPG amplitude $r$"),
            ("knee_amplitude", "knee CPG amplitude $r$"),
        ), "ABC", strict=True):
            sweep_panel(ax, sweep, x, STEP_LENGTH, xlabel, STEP_LENGTH_LABEL,
                        min_span=STEP_LENGTH_MIN_SPAN)
            style.panel_letter(ax, letter)
        legend_below(fig, axes)
        return style.save_figure(fig, out_dir, "fig7_step_length")
