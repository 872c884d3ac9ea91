"""`mlpcpg aggregate`: across-seed tables from many evaluation folders.

per_seed.csv holds every metric of every (configuration, seed) (metrics.py) plus the
stratified group metrics below, as the mean of their members. summary.csv/.md give per
configuration and metric the number of seeds, IQM and mean with 95 % stratified-bootstrap
intervals (statistics.py); a plain metric is one stratum, a group metric has one stratum per
member (one of the paper's four robustness tests, trajectory, low commanded speed; the graded
robustness scenes are metrics of their own, in no group). summary.md gives each seed's
robustness success rate (no fall and 70 % of the commanded distance) and no-fall rate (the
rule before it) as successes/trials with its Wilson 95 % interval (the trial counts,
robustness/trials@<scenario>, are in per_seed.csv, not summarised). claims.csv/.md judge the
section IV claims from these data (claims.py).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from mlpcpg.evaluation import claims, statistics
from mlpcpg.evaluation.columns import PER_SEED_COLUMNS, SUMMARY_COLUMNS
from mlpcpg.evaluation.locomotion import POWER_MODEL
from mlpcpg.evaluation.metrics import NO_FALL_RATE, RATES, SUCCESS_RATE, TRIALS, folder_metrics
from mlpcpg.evaluation.table_files import read_provenance
from mlpcpg.io import atomic_write_json, atomic_write_text
from mlpcpg.provenance import now_iso, provenance
from mlpcpg.settings.robustness_scenes import PAPER_SCENES

LOW_SPEED_MAX = 1.0  # [m/s] commanded speeds in (0, LOW_SPEED_MAX] are the "low speeds"


def _low_speed_cot(metric: str) -> bool:
    base, _, task = metric.partition("@")
    return (base == "sweep/cost_of_transport" and task not in ("", "low")
            and 0 < float(task) <= LOW_SPEED_MAX)


def _any_task_of(base: str) -> Callable[[str], bool]:
    """Predicate: the metric is `base@<task>` for some task."""
    return lambda metric: metric.startswith(f"{base}@")


def _paper_scene_of(base: str) -> Callable[[str], bool]:
    """Predicate: the metric is `base@<scene>` for one of the paper's four robustness tests
    (the graded terrain scenes are not members: a group keeps the meaning it had before)."""
    return lambda metric: metric.partition("@")[::2] in {(base, s) for s in PAPER_SCENES}


#: Group metric -> which per-task metrics are its strata.
GROUPS: dict[str, Callable[[str], bool]] = {
    "sweep/cost_of_transport@low": _low_speed_cot,
    **{base: _paper_scene_of(base) for base in (
        SUCCESS_RATE, NO_FALL_RATE, "robustness/velocity_tracking_error")},
    **{base: _any_task_of(base) for base in (
        "trajectory/tracking_error", "trajectory/path_completed",
        "trajectory/velocity_tracking_error",
    )},
}


def per_seed_table(folders: Sequence[Path]) -> pd.DataFrame:
    """Long table (configuration, seed, metric, value) of all folders; ValueError when two
    folders hold the same configuration and seed."""
    rows, seen = [], {}
    for folder in folders:
        configuration, seed, values = folder_metrics(folder)
        if (configuration, seed) in seen:
            raise ValueError(f"configuration {configuration!r} seed {seed} is evaluated twice: "
                             f"{seen[configuration, seed]} and {folder}")
        seen[configuration, seed] = folder
        for group, member in GROUPS.items():
            members = [v for m, v in values.items() if member(m)]
            if members:
                values[group] = float(np.nanmean(members)) if np.isfinite(members).any() \
                    else float("nan")
        rows += [{"configuration": configuration, "seed": seed, "metric": m, "value": v}
                 for m, v in values.items()]
    return pd.DataFrame(rows, columns=list(PER_SEED_COLUMNS))


def strata(per_seed: pd.DataFrame, configuration: str, metric: str) -> list[np.ndarray]:
    """Per-seed values of `metric` for one configuration, one array per stratum."""
    own = per_seed[per_seed["configuration"] == configuration]
    members = [metric]
    if metric in GROUPS:
        members = sorted(m for m in own["metric"].unique() if GROUPS[metric](m))
    return [own.loc[own["metric"] == m, "value"].to_numpy(dtype=float) for m in members]


def summary_table(per_seed: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for (configuration, metric), group in per_seed.groupby(["configuration", "metric"],
                                                           sort=True):
        if metric.startswith(f"{TRIALS}@"):
            continue
        parts = strata(per_seed, configuration, metric)
        est_iqm = statistics.estimate(parts, statistics.iqm)
        est_mean = statistics.estimate(parts, statistics.mean)
        finite = group[np.isfinite(group["value"].to_numpy(dtype=float))]
        rows.append({
            "configuration": configuration, "metric": metric, "n_seeds": est_iqm.n,
            "iqm": est_iqm.value, "iqm_ci_low": est_iqm.ci_low, "iqm_ci_high": est_iqm.ci_high,
            "mean": est_mean.value, "mean_ci_low": est_mean.ci_low,
            "mean_ci_high": est_mean.ci_high, "strata": len(parts),
            "seeds": " ".join(str(s) for s in sorted(finite["seed"])),
        })
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))


def _fmt(value: float, low: float, high: float) -> str:
    return statistics.Estimate(value, low, high, 0).format()


def _per_seed_cells(own: pd.DataFrame, metric: str) -> str:
    """The per-seed values of `metric` in one configuration's rows `own` of the per-seed
    table, "seed: value" each; a robustness success or no-fall rate (metrics.RATES) as
    "seed: successes/trials [Wilson 95 % interval]" where its trial count is there."""
    values = own[own["metric"] == metric].sort_values("seed")
    trials: dict[int, float] = {}
    base, _, scene = metric.partition("@")
    if base in RATES and scene:
        counts = own[own["metric"] == f"{TRIALS}@{scene}"]
        trials = dict(zip(counts["seed"], counts["value"], strict=True))
    cells = []
    for seed, value in zip(values["seed"], values["value"], strict=True):
        n = int(trials.get(seed, 0))
        cells.append(f"{seed}: " + (statistics.format_rate(round(value * n), n)
                                    if n and np.isfinite(value) else f"{value:.3g}"))
    return ", ".join(cells)


def summary_markdown(summary: pd.DataFrame, per_seed: pd.DataFrame) -> str:
    lines = [
        "# Evaluation summary across seeds", "",
        f"IQM (25 % trimmed mean) and mean with {statistics.CONFIDENCE:.0%} stratified "
        f"percentile-bootstrap intervals (scipy.stats.bootstrap, {statistics.N_RESAMPLES} "
        f"resamples, random_state={statistics.RANDOM_STATE}); n = seeds with a finite value. "
        f"Per seed, a robustness success rate reads successes/trials [Wilson "
        f"{statistics.CONFIDENCE:.0%} interval]. Power model: {POWER_MODEL}.", "",
    ]
    for configuration, group in summary.groupby("configuration", sort=True):
        seeds = sorted(per_seed.loc[per_seed["configuration"] == configuration, "seed"].unique())
        lines += [f"## {configuration} (n = {len(seeds)} seeds: "
                  f"{', '.join(str(s) for s in seeds)})", "",
                  "| metric | n | IQM [95% CI] | mean [95% CI] | per seed |",
                  "|---|---|---|---|---|"]
        own = per_seed[per_seed["configuration"] == configuration]
        for row in group.itertuples(index=False):
            lines.append(
                f"| {row.metric} | {row.n_seeds} | "
                f"{_fmt(row.iqm, row.iqm_ci_low, row.iqm_ci_high)} | "
                f"{_fmt(row.mean, row.mean_ci_low, row.mean_ci_high)} | "
                f"{_per_seed_cells(own, row.metric)} |")
        lines.append("")
    return "\n".join(lines)


def aggregate(folders: Sequence[Path], out: Path) -> list[Path]:
    """Write summary.csv/.md, per_seed.csv, claims.csv/.md and provenance.json into `out`
    (the provenance lists every evaluation folder read, with its own provenance record)."""
    if not folders:
        raise ValueError("no evaluation folders given")
    started = now_iso()
    per_seed = per_seed_table(folders)
    summary = summary_table(per_seed)
    verdicts = claims.judge(per_seed)
    out = Path(out)
    return [
        atomic_write_text(out / "summary.csv", summary.to_csv(index=False)),
        atomic_write_text(out / "summary.md", summary_markdown(summary, per_seed)),
        atomic_write_text(out / "per_seed.csv", per_seed.to_csv(index=False)),
        atomic_write_text(out / "claims.csv", verdicts.to_csv(index=False)),
        atomic_write_text(out / "claims.md", claims.markdown(verdicts, per_seed)),
        atomic_write_json(out / "provenance.json", {
            **provenance({"evals": [str(f) for f in folders]}, None, started),
            "sources": {str(f): read_provenance(f) for f in folders},
        }),
    ]
