"""Fig. 9: trajectory following (A1-A4) and velocity tracking along the way (B1-B4).

Inputs: `trajectory.csv` and `trajectory_summary.csv` of the shown configuration (Adaptive
Curve in the paper), one run (the lowest seed unless `seed` is given). One column per
trajectory, in the order the table lists them. The B panels show the bounded command of
section IV-D (dashed) against the measured heading-frame velocity and yaw rate.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from mlpcpg.figures import style
from mlpcpg.figures.figure_inputs import one_seed, rows_of, shown_configuration
from mlpcpg.figures.panels import legend_below, tracking_panel

TRACKED = (  # (command column, measured column, axis label)
    ("command_vx", "vx", "$v_x$ [m/s]"),
    ("command_vy", "vy", "$v_y$ [m/s]"),
    ("command_yaw_rate", "yaw_rate", r"$\omega_{yaw}$ [rad/s]"),
)


def result_text(result: pd.Series) -> str:
    """Tracking error while the target moved, share of the path completed, first fall."""
    fell = float(result["fall_time"])
    return (f"error {result['tracking_error']:.2f} m, {100 * result['path_completed']:.0f} % "
            f"of path\n" + (f"fell at {fell:.1f} s" if np.isfinite(fell) else "no fall"))


def figure_9(out_dir: Path, trajectory: pd.DataFrame, summary: pd.DataFrame,
              seed: int | None = None, configuration: str | None = None) -> list[Path]:
    """Fig. 9 (double column): path on top, the three tracked velocities below it, of
    `configuration` (default: `shown_configuration`)."""
    configuration = configuration or shown_configuration(trajectory, "trajectory.csv")
    run = one_seed(rows_of(trajectory, configuration, "trajectory.csv"), seed)
    results = one_seed(rows_of(summary, configuration, "trajectory_summary.csv"),
                       int(run["seed"].iloc[0])).set_index("trajectory")
    names = list(dict.fromkeys(run["trajectory"]))
    missing = [n for n in names if n not in results.index]
    if missing:
        raise ValueError(f"trajectory_summary.csv lacks the trajectories {', '.join(missing)}")
    c = style.color(configuration)
    with style.paper_style():
        fig = style.new_figure(style.DOUBLE_COLUMN, 5.2)
        axes = fig.subplots(1 + len(TRACKED), len(names), squeeze=False,
                            gridspec_kw={"height_ratios": (2.4, *[1.0] * len(TRACKED))})
        for column, name in enumerate(names, start=1):
            rows = run[run["trajectory"] == name]
            path_ax, *velocity_axes = axes[:, column - 1]
            path_ax.plot(rows["target_x"], rows["target_y"], label="target",
                         **style.TARGET_STYLE)
            path_ax.plot(rows["x"], rows["y"], color=c, label="measured")
            path_ax.set_aspect("equal", adjustable="datalim")
            path_ax.set_xlabel("x [m]")
            path_ax.set_ylabel("y [m]")
            style.panel_letter(path_ax, f"A{column}",
                               f"{name.replace('_', ' ')}\n{result_text(results.loc[name])}")
            for ax, (command, measured, ylabel) in zip(velocity_axes, TRACKED, strict=True):
                tracking_panel(ax, rows["time"].to_numpy(), rows[command].to_numpy(),
                               rows[measured].to_numpy(), c, ylabel)
            for ax in velocity_axes[1:]:
                ax.sharex(velocity_axes[0])
            style.panel_letter(velocity_axes[0], f"B{column}")
            velocity_axes[-1].set_xlabel("time [s]")
        legend_below(fig, [axes[0, 0]], ncol=2)
        fig.suptitle(style.label(configuration), fontsize=7)
        return style.save_figure(fig, out_dir, "fig9_trajectory_following")
