"""Fig. 8: joint phase, step frequency and foot contact pattern at each gait speed.

Input: `gait.csv` of the shown configuration (Adaptive Curve in the paper), one run (the lowest
seed unless `seed` is given). One column of panels per commanded speed in the table (1, 2, 3,
4 m/s in the paper), showing its last `window_s` seconds, where the gait is steady.
"""

from __future__ import annotations

import string
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from mlpcpg.contract import POLICY_DT
from mlpcpg.figures import style
from mlpcpg.figures.figure_inputs import one_seed, rows_of, shown_configuration
from mlpcpg.figures.panels import legend_below, say_why_empty

NOTE_WIDTH = 34  # characters per line of a panel's note


def break_wraps(time: np.ndarray, phase: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Insert NaN between samples where a wrapped phase jumps by more than pi, so the plotted
    line does not draw the 2 pi -> 0 wrap as a vertical stroke."""
    jumps = np.flatnonzero(np.abs(np.diff(phase)) > np.pi) + 1
    return (np.insert(time.astype(float), jumps, np.nan),
            np.insert(phase.astype(float), jumps, np.nan))


def contact_intervals(time: np.ndarray, contact: np.ndarray) -> list[tuple[float, float]]:
    """(start [s], duration [s]) of every run of consecutive contact samples; each sample
    stands for one sampling interval."""
    dt = float(np.median(np.diff(time))) if len(time) > 1 else 0.0
    edges = np.diff(np.concatenate([[0], contact.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(float(time[s]), (e - s) * dt) for s, e in zip(starts, ends, strict=True)]


def gait_column(phase_ax: Axes, contact_ax: Axes, rows: pd.DataFrame) -> None:
    """Hip-pitch CPG phase of each leg (top) and its stance intervals (bottom)."""
    time = rows["time"].to_numpy(float) - float(rows["time"].iloc[0])
    for k, leg in enumerate(style.LEGS):
        c = style.LEG_COLORS[leg]
        phase_ax.plot(*break_wraps(time, rows[f"phase_{leg}"].to_numpy(float)), color=c,
                      linestyle=style.LEG_LINESTYLES[leg], label=leg)
        contact_ax.broken_barh(contact_intervals(time, rows[f"contact_{leg}"].to_numpy()),
                               (k - 0.4, 0.8), color=c)
    phase_ax.set_ylim(0.0, 2 * np.pi)
    phase_ax.set_yticks([0.0, np.pi, 2 * np.pi], ["0", r"$\pi$", r"$2\pi$"])
    contact_ax.set_yticks(range(len(style.LEGS)), style.LEGS)
    contact_ax.set_ylim(len(style.LEGS) - 0.5, -0.5)
    contact_ax.set_xlabel("time [s]")


def gait_notes(rows: pd.DataFrame, steady: pd.DataFrame, window_s: float) -> str:
    """What a reader must know about one speed's panel: a fall, a short steady window, why
    the step frequency is missing (wrapped to the panel's width)."""
    notes = []
    fell = float(rows["fell_time"].iloc[0])
    seconds = len(steady) * POLICY_DT  # one row of gait.csv is one policy step
    if steady.empty:
        notes.append("no steady window")
    elif seconds < window_s - 1e-6:
        notes.append(f"only {seconds:.2f} s of steady walking")
    if np.isfinite(fell):
        notes.append(f"fell at {fell:.2f} s")
    note = str(rows["step_frequency_note"].iloc[0])
    if note and not np.isfinite(float(rows["step_frequency"].iloc[0])):
        notes.append(note)
    return "\n".join(textwrap.fill(n, NOTE_WIDTH) for n in dict.fromkeys(notes))


def figure_8(out_dir: Path, gait: pd.DataFrame, seed: int | None = None,
             configuration: str | None = None, window_s: float = 2.0) -> list[Path]:
    """Fig. 8 (double column), of `configuration` (default: `shown_configuration`)."""
    configuration = configuration or shown_configuration(gait, "gait.csv")
    run = one_seed(rows_of(gait, configuration, "gait.csv"), seed)
    speeds = sorted(run["command_speed"].unique())
    with style.paper_style():
        fig = style.new_figure(style.DOUBLE_COLUMN, 2.6)
        axes = fig.subplots(2, len(speeds), squeeze=False,
                            gridspec_kw={"height_ratios": (1.4, 1.0)})
        for column, (speed, letter) in enumerate(zip(speeds, string.ascii_uppercase,
                                                     strict=False)):
            rows = run[run["command_speed"] == speed]
            steady = rows[np.isfinite(rows["time"].to_numpy(float))]
            frequency = float(rows["step_frequency"].iloc[0])
            text = f"{frequency:.1f} Hz step frequency" if np.isfinite(frequency) \
                else "step frequency n/a"
            style.panel_letter(axes[0, column], letter, f"{speed:g} m/s: {text}")
            notes = gait_notes(rows, steady, window_s)
            if steady.empty:
                for ax in axes[:, column]:
                    ax.set_xticks([])
                    ax.set_yticks([])
                say_why_empty(axes[0, column], notes)
                continue
            shown = steady[steady["time"] >= steady["time"].max() - window_s]
            gait_column(axes[0, column], axes[1, column], shown)
            axes[1, column].set_xlim(0.0, window_s)
            axes[0, column].set_xlim(0.0, window_s)
            if notes:
                axes[0, column].text(0.02, 0.97, notes, transform=axes[0, column].transAxes,
                                     ha="left", va="top", fontsize=5, color="0.2",
                                     bbox={"facecolor": "white", "alpha": 0.8, "linewidth": 0})
        axes[0, 0].set_ylabel("hip CPG phase [rad]")
        axes[1, 0].set_ylabel("stance")
        legend_below(fig, [axes[0, 0]], ncol=len(style.LEGS))
        fig.suptitle(style.label(configuration), fontsize=7)
        return style.save_figure(fig, out_dir, "fig8_phase")
