"""Panel helpers shared by the figures: one way to draw a seed band, a sweep, a time series."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from mlpcpg.figures import style
from mlpcpg.figures.figure_inputs import seed_statistics


def band_line(ax: Axes, x: np.ndarray, statistics: pd.DataFrame, configuration: str,
              marker: str | None = None) -> None:
    """Across-seed IQM as a line and its bootstrap interval as a translucent band."""
    c = style.color(configuration)
    ax.plot(x, statistics["iqm"], color=c, marker=marker, markersize=2.5,
            label=style.label(configuration))
    ax.fill_between(x, statistics["low"], statistics["high"], color=c, alpha=0.2, linewidth=0)


def compared(present) -> list[str]:
    """The configurations a comparison panel accounts for: the paper's four and every one
    present in the tables, in the paper's order."""
    return style.ordered({*style.PAPER_CONFIGURATIONS, *present})


MISSING = ": "  # a legend label with it names a configuration the panel has no data of


def mark_missing(ax: Axes, configuration: str, why: str = "no data") -> None:
    """A legend entry naming a configuration the panel has no data of (an empty line); the
    panel's own legend lists these (`missing_legend`), the figure's lists what is drawn."""
    ax.plot([], [], color=style.color(configuration), linestyle=":",
            label=f"{style.label(configuration)}{MISSING}{why}")


def missing_legend(ax: Axes, extra: Sequence = (), loc: str = "best") -> None:
    """The panel's legend: the configurations it lacks, after any `extra` handles."""
    handles = [*extra, *(h for h in ax.get_lines() if MISSING in str(h.get_label()))]
    if handles:
        ax.legend(handles=handles, loc=loc, fontsize=5, handlelength=1.2)


def say_why_empty(ax: Axes, why: str) -> None:
    """A panel without data says so in its middle."""
    ax.text(0.5, 0.5, why, transform=ax.transAxes, ha="center", va="center", color="0.3",
            wrap=True)


def keep_min_span(ax: Axes, span: float) -> None:
    """Widen the y axis around its centre to at least `span`, so that a difference smaller
    than the measurement's resolution does not fill the panel."""
    low, high = ax.get_ylim()
    if high - low < span:
        centre = (low + high) / 2
        ax.set_ylim(centre - span / 2, centre + span / 2)


def sweep_panel(ax: Axes, sweep: pd.DataFrame, x: str, y: str, xlabel: str,
                ylabel: str, min_span: float = 0.0) -> list[str]:
    """`y` against `x` over the commanded speeds of the velocity sweep, per configuration.

    At each commanded speed the across-seed IQM of `y` (with its bootstrap band) is drawn at
    the across-seed IQM of `x`. A configuration without finite values of `x` and `y` (not
    evaluated, fell at every speed, or no CPG amplitude for the baseline) is named in the
    legend as missing; a panel with none at all says so. Returns the configurations drawn.
    """
    drawn = []
    for configuration in compared(sweep["configuration"]):
        rows = sweep[sweep["configuration"] == configuration]
        if rows.empty:
            mark_missing(ax, configuration, "not evaluated")
            continue
        ys = seed_statistics(rows, "command_speed", y)
        xs = seed_statistics(rows, "command_speed", x)
        keep = np.isfinite(ys["iqm"].to_numpy()) & np.isfinite(xs["iqm"].to_numpy())
        if not keep.any():
            mark_missing(ax, configuration, _why_no_points(rows, x, y))
            continue
        order = np.argsort(xs["iqm"].to_numpy()[keep])
        band_line(ax, xs["iqm"].to_numpy()[keep][order], ys[keep].iloc[order], configuration,
                  marker="o")
        drawn.append(configuration)
    if not drawn:
        say_why_empty(ax, "no configuration walked a steady state\nwithout falling")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if min_span:
        keep_min_span(ax, min_span)
    missing_legend(ax)
    return drawn


def _why_no_points(rows: pd.DataFrame, x: str, y: str) -> str:
    for column in (x, y):
        if column.endswith("_amplitude") and rows[column].isna().all():
            return "no CPG"
    return "fell at every speed or no reliable value"


def series_panel(ax: Axes, runs: dict[str, pd.DataFrame], y: str, ylabel: str,
                 emphasis: dict | None = None, with_label: bool = True) -> list[str]:
    """Column `y` over `time` [s] for one run per configuration; a run without finite values
    is named in the legend as missing (when `with_label`).

    `emphasis` overrides the line style (e.g. thick translucent for a feedback signal).
    Returns the configurations drawn.
    """
    drawn = []
    for configuration, run in runs.items():
        if not np.isfinite(run[y].to_numpy(dtype=float)).any():
            if with_label:
                mark_missing(ax, configuration, "no CPG" if y.endswith("_amplitude")
                             else "no reliable value")
            continue
        ax.plot(run["time"], run[y], color=style.color(configuration),
                label=style.label(configuration) if with_label else None, **(emphasis or {}))
        drawn.append(configuration)
    ax.set_ylabel(ylabel)
    if with_label:
        missing_legend(ax)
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
            if MISSING not in text:
                handles.setdefault(text, handle)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=ncol)
