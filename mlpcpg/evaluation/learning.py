"""How fast and how stably a run learned to walk, from its in-training evaluations.

A run's metrics.csv has one row per log interval; the rows with an evaluation carry
`eval/walk_success_rate` and `eval/fall_rate` (the deterministic policy at 1 m/s, a few
episodes). **Steps to walk** is the step of the first evaluation with walk rate >= 0.8 and fall
rate 0 after which the next three evaluations keep walk rate >= 0.6 and fall rate <= 0.2
(issue 32's definition); a run whose qualifying evaluation is followed by fewer than three
evaluations has not shown it. The wall time to it comes from timing.csv (the same steps).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

WALK, FALL = "eval/walk_success_rate", "eval/fall_rate"
#: the definition's thresholds: (walk rate >=, fall rate <=) at the first evaluation and at
#: each of the CONFIRMATIONS evaluations after it
FIRST, KEPT, CONFIRMATIONS = (0.8, 0.0), (0.6, 0.2), 3


def evaluations(metrics: pd.DataFrame) -> pd.DataFrame:
    """The evaluation rows of a metrics table: step, walk rate, fall rate (in step order)."""
    rows = metrics.dropna(subset=[WALK, FALL])
    return rows[["step", WALK, FALL]].reset_index(drop=True)


def steps_to_walk(metrics: pd.DataFrame) -> int | None:
    """The step at which the run walks by the definition above, or None if it never shows it."""
    evals = evaluations(metrics)
    walks, falls = evals[WALK].to_numpy(), evals[FALL].to_numpy()
    for i in range(len(evals) - CONFIRMATIONS):
        after = slice(i + 1, i + 1 + CONFIRMATIONS)
        if walks[i] >= FIRST[0] and falls[i] <= FIRST[1] and \
                (walks[after] >= KEPT[0]).all() and (falls[after] <= KEPT[1]).all():
            return int(evals["step"][i])
    return None


@dataclass(frozen=True)
class LearningSummary:
    """A run's learning readings (steps, s, rates in [0, 1])."""

    run: str
    steps: int  # the last logged step
    evaluations: int
    steps_to_walk: int | None
    wall_time_to_walk_s: float | None
    worst_fall_rate_after_walking: float | None  # over the evaluations after steps_to_walk
    last_walk_rate: float
    last_fall_rate: float
    wall_time_s: float
    steps_per_s: float  # environment steps per second of wall time, over the whole run

    def row(self) -> dict[str, str]:
        """The summary as a Markdown table row."""
        def minutes(seconds: float | None) -> str:
            return "-" if seconds is None else f"{seconds / 60:.0f}"
        return {
            "run": self.run, "steps": f"{self.steps // 1000}k",
            "steps to walk": "not shown" if self.steps_to_walk is None
            else f"{self.steps_to_walk // 1000}k",
            "wall time to walk [min]": minutes(self.wall_time_to_walk_s),
            "worst fall rate after": "-" if self.worst_fall_rate_after_walking is None
            else f"{self.worst_fall_rate_after_walking:.1f}",
            "last eval walk / fall": f"{self.last_walk_rate:.1f} / {self.last_fall_rate:.1f}",
            "env steps/s": f"{self.steps_per_s:.0f}",
            "wall time [min]": minutes(self.wall_time_s),
        }


def summarise(folder: Path, name: str | None = None) -> LearningSummary:
    """The learning readings of the run in `folder` (its metrics.csv and timing.csv), named
    `name` or by the folder and its parent ("adaptive-curve/seed0")."""
    folder = Path(folder)
    metrics = pd.read_csv(folder / "metrics.csv")
    timing = pd.read_csv(folder / "timing.csv").set_index("step")["wall_time_s"]
    evals = evaluations(metrics)
    if evals.empty:
        raise ValueError(f"{folder / 'metrics.csv'} has no evaluation yet")
    walked = steps_to_walk(metrics)
    after = evals[evals["step"] > walked] if walked is not None else None
    last_step = int(metrics["step"].iloc[-1])
    return LearningSummary(
        run=name or f"{folder.resolve().parent.name}/{folder.name}", steps=last_step,
        evaluations=len(evals),
        steps_to_walk=walked,
        wall_time_to_walk_s=None if walked is None or walked not in timing.index
        else float(timing[walked]),
        worst_fall_rate_after_walking=None if after is None else float(after[FALL].max()),
        last_walk_rate=float(evals[WALK].iloc[-1]), last_fall_rate=float(evals[FALL].iloc[-1]),
        wall_time_s=float(timing.iloc[-1]), steps_per_s=last_step / float(timing.iloc[-1]))


def learning_table(folders: list[Path]) -> str:
    """A Markdown table of the learning readings of the runs in `folders`."""
    rows = [summarise(folder).row() for folder in folders]
    header = list(rows[0])
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(row[column] for column in header) + " |" for row in rows]
    return "\n".join(lines) + "\n"
