"""Training runs compared by their learning curves against environment steps and against wall
time (not a paper figure: SAC against rsl-rl-lib's PPO on the same work, or any other runs).

Each run folder holds `metrics.csv` (the in-training deterministic evaluations, columns
`eval/...`), `timing.csv` (wall time [s] at each logged step) and `run.json` (its config). The
evaluation's wall time is interpolated from `timing.csv` at the evaluation's step.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from mlpcpg.figures.style import DOUBLE_COLUMN, new_figure, panel_letter, paper_style, save_figure

#: The in-training evaluation metrics drawn, one row of panels each: column -> axis label.
METRICS = {
    "eval/distance_m": "distance in 10 s [m]",
    "eval/length_s": "survival [s]",
    "eval/walk_success_rate": "walk rate",
}
#: Drawn as one more row where every run has it (`mlpcpg train --eval-yaw-rate`).
TURNING_METRIC = {"eval/yaw_tracked_rate": "turns tracked"}


def run_label(folder: Path) -> str:
    """"<algo> <configuration> seed <seed>" from the run's run.json (runs older than the PPO
    trainer name no algo: they are SAC runs)."""
    config = json.loads((Path(folder) / "run.json").read_text())["config"]
    algo = config.get("algo", "sac")
    return f"{algo.upper()} {config['configuration']} seed {config['seed']}"


def learning_curve(folder: Path) -> pd.DataFrame:
    """The run's evaluations: step, wall time [h], every METRICS column and, where the run
    evaluated turning, TURNING_METRIC's."""
    folder = Path(folder)
    metrics = pd.read_csv(folder / "metrics.csv")
    missing = [column for column in METRICS if column not in metrics]
    if missing:
        raise ValueError(f"{folder / 'metrics.csv'} has no column {', '.join(missing)}: no "
                         "in-training evaluations")
    columns = ["step", *METRICS, *(c for c in TURNING_METRIC if c in metrics)]
    evals = metrics.dropna(subset=["eval/length_s"])[columns].reset_index(drop=True)
    timing = pd.read_csv(folder / "timing.csv")
    evals["wall_time_h"] = np.interp(evals["step"], timing["step"], timing["wall_time_s"]) / 3600
    return evals


#: Runs whose last evaluations lie further apart than this factor in environment steps (PPO
#: collects many more samples per hour than SAC) are drawn on a log step axis.
LOG_STEP_AXIS_RATIO = 4.0


def step_axis_scale(curves: Sequence[pd.DataFrame]) -> str:
    """"log" where the runs' last evaluated steps differ by more than LOG_STEP_AXIS_RATIO,
    so that the shorter runs are not squeezed into the left edge; else "linear"."""
    last = [float(curve["step"].iloc[-1]) for curve in curves if len(curve)]
    return "log" if last and max(last) > LOG_STEP_AXIS_RATIO * min(last) else "linear"


def trainer_comparison(runs: Sequence[Path], out_dir: Path,
                       name: str = "trainer_comparison") -> list[Path]:
    """One row of panels per METRICS entry (and TURNING_METRIC's where every run has it):
    against environment steps (left; a log axis where `step_axis_scale` says so) and against
    wall time (right), one line per run; written as `out_dir/name.png` and `.pdf`."""
    if not runs:
        raise ValueError("no runs given")
    curves = {run_label(run): learning_curve(run) for run in runs}
    rows = {**METRICS, **{column: label for column, label in TURNING_METRIC.items()
                          if all(column in curve for curve in curves.values())}}
    step_scale = step_axis_scale(list(curves.values()))
    with paper_style():
        fig = new_figure(DOUBLE_COLUMN, 1.6 * len(rows))
        axes = fig.subplots(len(rows), 2, squeeze=False)
        for row, (column, ylabel) in enumerate(rows.items()):
            for col, (x, xlabel) in enumerate((("step", "environment steps"),
                                               ("wall_time_h", "wall time [h]"))):
                ax = axes[row, col]
                for label, curve in curves.items():
                    ax.plot(curve[x], curve[column], marker=".", markersize=3, label=label)
                if x == "step":
                    ax.set_xscale(step_scale)
                ax.set_xlabel(xlabel)
                ax.set_ylabel(ylabel)
                panel_letter(ax, chr(ord("A") + 2 * row + col))
        axes[0, 0].legend(loc="best")
        return save_figure(fig, out_dir, name)
