"""Reading the figure inputs: evaluation tables (columns.py), training curves, seed statistics.

Every reader takes only the columns the contract names, checks them, and raises
`FileNotFoundError` / `ValueError` naming the file, so a broken pipeline stops with a clear
message instead of an odd-looking figure.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from mlpcpg.evaluation import statistics
from mlpcpg.evaluation.columns import ID_COLUMNS, TABLES, TRAINING_METRICS
from mlpcpg.figures import style

LEG_NAMES = ("FL", "FR", "RL", "RR")
BOOL_COLUMNS = re.compile(r"^(fell|success|no_fall|as_trained|contact_\w+)$")
TEXT_COLUMNS = ("step_frequency_note", "cpg_start")
RETURN_COLUMN = "train/episode_return"  # sum of rewards of the episodes ending in a log interval


def table_columns(name: str) -> list[str]:
    """Columns of evaluation table `name` (ID columns first, `{leg}` expanded)."""
    if name not in TABLES:
        raise ValueError(f"unknown evaluation table {name!r}; columns.py lists {sorted(TABLES)}")
    columns = list(ID_COLUMNS)
    for column in TABLES[name]:
        columns += [column.format(leg=leg) for leg in LEG_NAMES] if "{leg}" in column else [column]
    return columns


def _as_bool(values: pd.Series) -> pd.Series:
    """True/False, 1/0 or 'true'/'false' as booleans (CSV round trips vary)."""
    if values.dtype == bool:
        return values
    return values.astype(str).str.strip().str.lower().isin(("true", "1", "1.0"))


def read_table(path: Path, columns: Sequence[str]) -> pd.DataFrame:
    """Read `columns` of the CSV at `path`; raise naming the file if it or a column is missing."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"input table not found: {path}")
    header = pd.read_csv(path, nrows=0).columns
    missing = [c for c in columns if c not in header]
    if missing:
        raise ValueError(f"{path} lacks the column(s) {', '.join(missing)}")
    table = pd.read_csv(path, usecols=list(columns))[list(columns)]
    for column in columns:
        if BOOL_COLUMNS.match(column):
            table[column] = _as_bool(table[column])
        elif column in TEXT_COLUMNS:  # an empty note reads back as NaN
            table[column] = table[column].astype(object).where(table[column].notna(), "")\
                .astype(str)
    return table


def read_evaluations(eval_dirs: Sequence[Path], name: str) -> pd.DataFrame:
    """Table `name` of every evaluation folder, stacked (one folder per configuration and seed)."""
    if not eval_dirs:
        raise ValueError(f"no evaluation folders given to read {name} from")
    columns = table_columns(name)
    return pd.concat([read_table(Path(d) / name, columns) for d in eval_dirs], ignore_index=True)


def run_identity(run_dir: Path) -> tuple[str, int]:
    """(configuration, seed) of a training run folder.

    From `run.json` (written at the end of training) if present, else from the pipeline layout
    `.../<configuration>/seed<seed>/`.
    """
    run_dir = Path(run_dir)
    info = run_dir / "run.json"
    if info.is_file():
        record = json.loads(info.read_text())
        return record["config"]["configuration"], int(record["config"]["seed"])
    match = re.fullmatch(r"seed(\d+)", run_dir.name)
    if match is None:
        raise ValueError(
            f"cannot tell the configuration and seed of run folder {run_dir}: it has no run.json "
            "and is not laid out as <configuration>/seed<seed>"
        )
    return run_dir.parent.name, int(match.group(1))


def read_learning_curves(run_dirs: Sequence[Path]) -> pd.DataFrame:
    """Columns configuration, seed, step, episode_return: one row per logged interval that
    ended at least one training episode."""
    if not run_dirs:
        raise ValueError("no training run folders given to read learning curves from")
    curves = []
    for run_dir in run_dirs:
        configuration, seed = run_identity(Path(run_dir))
        table = read_table(Path(run_dir) / TRAINING_METRICS, ["step", RETURN_COLUMN])
        table = table.dropna().rename(columns={RETURN_COLUMN: "episode_return"})
        curves.append(table.assign(configuration=configuration, seed=seed))
    return pd.concat(curves, ignore_index=True)[[*ID_COLUMNS, "step", "episode_return"]]


def shown_configuration(table: pd.DataFrame, source: str,
                        preferred: str = "adaptive-curve") -> str:
    """The configuration a one-configuration figure shows: `preferred` (the paper's choice)
    when `table` has it, else the first present in the paper's order, so that a figure draws
    what was evaluated (its title names the configuration)."""
    present = style.ordered(table["configuration"].unique())
    if not present:
        raise ValueError(f"{source} holds no rows")
    return preferred if preferred in present else present[0]


def rows_of(table: pd.DataFrame, configuration: str, source: str) -> pd.DataFrame:
    """The rows of one configuration; raise naming `source` if there are none."""
    rows = table[table["configuration"] == configuration]
    if rows.empty:
        found = ", ".join(sorted(table["configuration"].unique())) or "none"
        raise ValueError(f"{source} holds no rows of configuration {configuration!r} "
                         f"(found: {found})")
    return rows


def one_seed(rows: pd.DataFrame, seed: int | None) -> pd.DataFrame:
    """The rows of `seed`, or of the lowest seed present when `seed` is None.

    Time series (velocity ramp, gait, trajectories) are shown for one run, not averaged:
    averaging would wash out the oscillations the panels are about.
    """
    chosen = int(rows["seed"].min()) if seed is None else seed
    picked = rows[rows["seed"] == chosen]
    if picked.empty:
        raise ValueError(f"no rows of seed {seed} (seeds present: {sorted(rows['seed'].unique())})")
    return picked


def seed_statistics(table: pd.DataFrame, by: str, value: str) -> pd.DataFrame:
    """Across-seed IQM of `value` at each `by`, with its 95 % bootstrap interval, as the
    tables report it (mlpcpg.evaluation.statistics: interquartile mean, percentile bootstrap).

    Over the seeds that have a finite value; with a single seed the interval collapses to the
    value. Columns: `by`, iqm, low, high, n.
    """
    rows = []
    for key, group in table.groupby(by, sort=True):
        est = statistics.estimate([group[value].to_numpy(dtype=float)], statistics.iqm)
        low, high = (est.ci_low, est.ci_high) if est.n > 1 else (est.value, est.value)
        rows.append({by: key, "iqm": est.value, "low": low, "high": high, "n": est.n})
    return pd.DataFrame(rows, columns=[by, "iqm", "low", "high", "n"])


def common_grid_curves(curves: pd.DataFrame, x: str, y: str) -> pd.DataFrame:
    """Each seed's curve `y(x)` linearly interpolated onto the union of the logged `x` within
    the range all seeds cover (runs may log at different steps or stop at different lengths)."""
    seeds = [g.sort_values(x) for _, g in curves.groupby("seed")]
    low = max(float(g[x].min()) for g in seeds)
    high = min(float(g[x].max()) for g in seeds)
    grid = np.unique(curves[x].to_numpy(dtype=float))
    grid = grid[(grid >= low) & (grid <= high)]
    return pd.concat([
        pd.DataFrame({"seed": g["seed"].iloc[0], x: grid,
                      y: np.interp(grid, g[x].to_numpy(float), g[y].to_numpy(float))})
        for g in seeds
    ], ignore_index=True)


def without_falls(sweep: pd.DataFrame) -> pd.DataFrame:
    """The velocity sweep with every measurement of a run that fell set to NaN: a fall leaves
    no steady state to measure, so such points are left out of the curves."""
    measured = [c for c in table_columns("velocity_sweep.csv")
                if c not in (*ID_COLUMNS, "command_speed", "fell", "fell_time", "as_trained",
                             *TEXT_COLUMNS)]
    sweep = sweep.copy()
    sweep.loc[sweep["fell"], measured] = np.nan
    return sweep
