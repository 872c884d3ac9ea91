"""Panel helpers shared by the figures: one way to draw a seed band, a sweep, a time series."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from mlpcpg.figures import style
from mlpcpg.figures.tables import seed_statistics


def band_line(ax: Axes, x: np.ndarray, statistics: pd.DataFrame, configuration: str,
              marker: str | None = None) -> None:
    """Across-seed mean as a line and its confidence interval as a translucent band."""
    c = style.color(configuration)
    ax.plot(x, statistics["mean"], color=c, marker=marker, markersize=2.5,
            label=style.label(configuration))
    ax.fill_between(x, statistics["low"], statistics["high"], color=c, alpha=0.2, linewidth=0)


def sweep_panel(ax: Axes, sweep: pd.DataFrame, x: str, y: str, xlabel: str,
                ylabel: str) -> list[str]:
    """`y` against `x` over the commanded speeds of the velocity sweep, per configuration.

    At each commanded speed the across-seed mean of `y` (with its confidence band) is drawn
    at the across-seed mean of `x`. Configurations without finite values of `x` or `y`
    (CPG quantities of the baseline) are skipped. Returns the configurations drawn.
    """
    drawn = []
    for configuration in style.ordered(sweep["configuration"]):
        rows = sweep[sweep["configuration"] == configuration]
        ys = seed_statistics(rows, "command_speed", y)
        xs = seed_statistics(rows, "command_speed", x)
        keep = np.isfinite(ys["mean"].to_numpy()) & np.isfinite(xs["mean"].to_numpy())
        if not keep.any():
            continue
        order = np.argsort(xs["mean"].to_numpy()[keep])
        band_line(ax, xs["mean"].to_numpy()[keep][order], ys[keep].iloc[order], configuration,
                  marker="o")
        drawn.append(configuration)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return drawn


def series_panel(ax: Axes, runs: dict[str, pd.DataFrame], y: str, ylabel: str,
                 emphasis: dict | None = None, with_label: bool = True) -> list[str]:
    """Column `y` over `time` [s] for one run per configuration; all-NaN runs are skipped.

    `emphasis` overrides the line style (e.g. thick translucent for a feedback signal).
    Returns the configurations drawn.
    """
    drawn = []
    for configuration, run in runs.items():
        if not np.isfinite(run[y].to_numpy(dtype=float)).any():
            continue
        ax.plot(run["time"], run[y], color=style.color(configuration),
                label=style.label(configuration) if with_label else None, **(emphasis or {}))
        drawn.append(configuration)
    ax.set_ylabel(ylabel)
    return drawn


def tracking_panel(ax: Axes, time: np.ndarray, target: np.ndarray, measured: np.ndarray,
                   measured_color: str, ylabel: str, measured_label: str = "measured") -> None:
    """A commanded signal (dashed black) and the measured one (solid) over time [s]."""
    ax.plot(time, target, label="target", **style.TARGET_STYLE)
    ax.plot(time, measured, color=measured_color, label=measured_label)
    ax.set_ylabel(ylabel)


def legend_below(fig, axes: Sequence[Axes], ncol: int = 5) -> None:
    """One legend for the figure, from the labelled lines of `axes`, without duplicates."""
    handles: dict[str, object] = {}
    for ax in axes:
        for handle, text in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(text, handle)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=ncol)
