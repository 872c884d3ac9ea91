"""Fig. 6: the configurations compared: learning curves, CoT, step frequency, velocity ramp.

Inputs: the training `metrics.csv` of every run (A), `velocity_sweep.csv` (B, C) and
`velocity_ramp.csv` (D1-D6) of every evaluation. A-C show the across-seed IQM and 95 %
bootstrap band; D1-D6 show one run per configuration (the lowest seed unless `seed` is given).
Sweep points of runs that fell are left out (`without_falls`). Every panel accounts for the
paper's four configurations and any other evaluated: one without data is named in the panel's
legend as missing (not trained, not evaluated, fell at every speed, no CPG).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from mlpcpg import robot
from mlpcpg.figures import style
from mlpcpg.figures.figure_inputs import common_grid_curves, one_seed, rows_of, seed_statistics
from mlpcpg.figures.panels import (
    band_line,
    compared,
    legend_below,
    mark_missing,
    missing_legend,
    series_panel,
    sweep_panel,
)
from mlpcpg.rl.frequency import reference_frequency

VELOCITY_LABEL = "velocity [m/s]"
COT_MIN_SPAN = 0.5  # y-axis spans at least this, so small differences do not fill the panel
FREQUENCY_MIN_SPAN = 1.0  # [Hz]


def learning_curve_panel(ax, curves: pd.DataFrame) -> None:
    """Sum of rewards per training episode against environment steps: across-seed IQM and
    bootstrap band; a configuration without a run is named as missing."""
    for configuration in compared(curves["configuration"]):
        rows = curves[curves["configuration"] == configuration]
        if rows.empty:
            mark_missing(ax, configuration, "not trained")
            continue
        grid = common_grid_curves(rows, "step", "episode_return")
        statistics = seed_statistics(grid, "step", "episode_return")
        band_line(ax, statistics["step"].to_numpy(), statistics, configuration)
    missing_legend(ax)
    ax.set_xlabel("environment steps")
    ax.set_ylabel("sum of rewards")
    ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 3))


def ramp_runs(ramp: pd.DataFrame, seed: int | None) -> dict[str, pd.DataFrame]:
    """One velocity-ramp run per configuration, in the paper's order."""
    return {c: one_seed(rows_of(ramp, c, "velocity_ramp.csv"), seed)
            for c in style.ordered(ramp["configuration"])}


def joint_panel(ax, run: pd.DataFrame, prefix: str, limits: dict[str, float], ylabel: str) -> None:
    """Hip roll, hip pitch and knee signals `prefix<joint>` of one leg, with their Table I
    limits as dotted lines."""
    for joint in style.JOINTS:
        c = style.JOINT_COLORS[joint]
        ax.plot(run["time"], run[f"{prefix}{joint}"], color=c, label=style.JOINT_LABELS[joint])
    for limit in sorted(set(limits.values())):
        for sign in (-1, 1):
            ax.axhline(sign * limit, color="0.6", linestyle=":", linewidth=0.6)
    ax.set_ylabel(ylabel)
    ax.legend(loc="upper left", ncol=3)


def figure_6(out_dir: Path, curves: pd.DataFrame, sweep: pd.DataFrame, ramp: pd.DataFrame,
             seed: int | None = None, detail: str = "adaptive-curve") -> list[Path]:
    """Fig. 6 (double column). `detail` is the configuration whose front-left leg D5/D6 show
    (the first evaluated one when it was not evaluated)."""
    runs = ramp_runs(ramp, seed)
    if not runs:
        raise ValueError("velocity_ramp.csv holds no rows")
    if detail not in runs:  # D5/D6 name the configuration they show
        detail = next(iter(runs))
    with style.paper_style():
        fig = style.new_figure(style.DOUBLE_COLUMN, 6.4)
        left, right = fig.subfigures(1, 2, width_ratios=(1.0, 1.25))
        a, b, c = left.subplots(3, 1)
        learning_curve_panel(a, curves)
        sweep_panel(b, sweep, "measured_speed", "cost_of_transport", VELOCITY_LABEL,
                    "cost of transport", min_span=COT_MIN_SPAN)
        top = np.nanmax(sweep["measured_speed"], initial=1.0) if len(sweep) else 1.0
        speed = np.linspace(0.0, max(1.0, float(top)), 100)
        (reference,) = c.plot(speed, reference_frequency(speed), color="0.4", linestyle=":",
                              label="$f_{ref}$ (eq. 6)")  # first: the y axis spans it
        sweep_panel(c, sweep, "measured_speed", "step_frequency", VELOCITY_LABEL,
                    "step frequency [Hz]", min_span=FREQUENCY_MIN_SPAN)
        missing_legend(c, [reference], loc="lower right")
        d = right.subplots(6, 1, sharex=True)
        first = next(iter(runs.values()))
        d[0].plot(first["time"], first["command_speed"], label="target", **style.TARGET_STYLE)
        series_panel(d[0], runs, "measured_speed", VELOCITY_LABEL)
        series_panel(d[1], runs, "frequency_feedback", "step frequency [Hz]",
                     emphasis=style.TRANSLUCENT_THICK, with_label=False)
        series_panel(d[1], runs, "step_frequency", "step frequency [Hz]")
        series_panel(d[2], runs, "knee_amplitude", "knee amplitude")
        series_panel(d[3], runs, "hip_amplitude", "hip amplitude")
        joint_panel(d[4], runs[detail], "tau_", robot.PEAK_TORQUE, "torque [N m]")
        joint_panel(d[5], runs[detail], "qd_", dict.fromkeys(style.JOINTS, robot.PEAK_VELOCITY),
                    "joint velocity [rad/s]")
        d[5].set_xlabel("time [s]")
        for ax, letter in zip((a, b, c), "ABC", strict=True):
            style.panel_letter(ax, letter)
        captions = ("", "thick translucent: MLP output $f$; thin: measured", "", "",
                    f"{style.label(detail)}, front-left leg", "")
        for i, (ax, caption) in enumerate(zip(d, captions, strict=True), start=1):
            style.panel_letter(ax, f"D{i}", caption)
        legend_below(fig, [a, b, *d[:4]], ncol=6)
        return style.save_figure(fig, out_dir, "fig6_compare")
