"""Make the paper's figures from the pipeline's tables: `make_all_figures`.

Inputs and what happens when they are missing:
* Fig. 2 and Fig. 5 need nothing (the CPG model and eq. 6 themselves).
* Fig. 6 needs evaluation folders and training run folders; Fig. 7, 8 and 9 need evaluation
  folders; Fig. 1 and 10 need a snapshot folder (`mlpcpg snapshots`).
* A figure whose kind of input was not given at all is skipped (reported in
  `FigureReport.skipped`) when no figure list is given; when the figure was asked for by name,
  that is an error. An input that was given but lacks a file, column or configuration is
  always an error naming it: a half-finished pipeline must not pass for a finished one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from mlpcpg.figures.catalog import FIGURE_CATALOG
from mlpcpg.figures.comparison import figure_6
from mlpcpg.figures.cpg_demo import figure_2
from mlpcpg.figures.figure_inputs import read_evaluations, read_learning_curves, without_falls
from mlpcpg.figures.frequency_curve import figure_5
from mlpcpg.figures.gait import figure_8
from mlpcpg.figures.overlays import figure_1, figure_10
from mlpcpg.figures.step_length import figure_7
from mlpcpg.figures.trajectory import figure_9


@dataclass
class FigureInputs:
    """Where the tables are. `seed` picks the run of the one-run panels (None: lowest seed)."""

    evals: Sequence[Path] = ()
    runs: Sequence[Path] = ()
    snapshots: Path | None = None
    seed: int | None = None
    _cache: dict[str, pd.DataFrame] = field(default_factory=dict, repr=False)

    def evaluation(self, name: str) -> pd.DataFrame:
        """Evaluation table `name` of all evaluation folders, read once."""
        if name not in self._cache:
            self._cache[name] = read_evaluations(self.evals, name)
        return self._cache[name]

    def sweep(self) -> pd.DataFrame:
        """The velocity sweep from the initial CPG distribution each policy trained with,
        runs that fell left out (`without_falls`)."""
        sweep = self.evaluation("velocity_sweep.csv")
        return without_falls(sweep[sweep["as_trained"]])


#: How each figure of the catalog (mlpcpg.figures.catalog: name, inputs) is drawn.
FIGURES: dict[str, Callable[[Path, FigureInputs], list[Path]]] = {
    "1": lambda out, i: figure_1(out, i.snapshots),
    "2": lambda out, i: figure_2(out),
    "5": lambda out, i: figure_5(out),
    "6": lambda out, i: figure_6(out, read_learning_curves(i.runs), i.sweep(),
                                 i.evaluation("velocity_ramp.csv"), seed=i.seed),
    "7": lambda out, i: figure_7(out, i.sweep()),
    "8": lambda out, i: figure_8(out, i.evaluation("gait.csv"), seed=i.seed),
    "9": lambda out, i: figure_9(out, i.evaluation("trajectory.csv"),
                                 i.evaluation("trajectory_summary.csv"), seed=i.seed),
    "10": lambda out, i: figure_10(out, i.snapshots),
}


@dataclass
class FigureReport:
    written: list[Path] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)  # figure -> why


def make_all_figures(out_dir: Path, inputs: FigureInputs,
                     figures: Sequence[str] | None = None) -> FigureReport:
    """Write the figures (all, or those named in `figures`, e.g. ["2", "7"]) as PNG and PDF
    into `out_dir`. See the module docstring for how missing inputs are treated."""
    unknown = [f for f in figures or () if f not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figure(s) {', '.join(unknown)}; allowed: {', '.join(FIGURES)}")
    report = FigureReport()
    for name in figures or FIGURES:
        lacking = [need for need in FIGURE_CATALOG[name].needs if not getattr(inputs, need)]
        if lacking:
            why = "needs " + " and ".join(f"--{need}" for need in lacking)
            if figures is not None:
                raise ValueError(f"Fig. {name} {why}")
            report.skipped[name] = why
            continue
        report.written += FIGURES[name](Path(out_dir), inputs)
    return report
