"""Per-seed scalar metrics from one evaluation folder (the input of `mlpcpg aggregate`).

Metric names are `<suite>/<quantity>` or `<suite>/<quantity>@<task>`, the task being a
commanded speed [m/s], a trajectory or a robustness scenario:
* sweep/<column>@<v> for measured_speed, cost_of_transport, step_frequency,
  frequency_feedback, step_length_velocity, step_length_touchdown, hip_amplitude,
  knee_amplitude (units of velocity_sweep.csv) and fell (0/1);
* sweep/speed_shortfall@<v> [m/s]: v - measured speed, = v when the robot fell (a robot
  that falls does not track);
* sweep/frequency_speed_slope [Hz per m/s]: least-squares slope of the measured step frequency
  on the measured speed over the commanded speeds > 0 without a fall (NaN below 3 speeds);
* sweep/step_length_<hip|knee>_amplitude_corr: Spearman correlation over the same speeds
  between the touchdown step length and the mean hip-pitch (knee) CPG amplitude;
* sweep/step_length_speed_corr: Spearman correlation over the same speeds between the measured
  speed and the touchdown step length (Fig. 7A). A rank correlation, not a slope: the claim is
  that step length rises with speed, not at what rate; it is unitless, so one threshold (0)
  serves every configuration (a fixed-frequency policy's slope is ~1/f, set by its frequency);
  and an odd speed counts by its rank, not its size. The touchdown step length, not
  step_length_velocity (= measured speed / step frequency), which is built from the speed;
* sweep/frequency_mismatch [Hz]: mean |measured step frequency - MLP frequency f| over the
  same speeds (how well f predicts the real gait frequency);
* sweep/paper_start_<measured_speed|fell>@<v>: the same episodes started from the paper's
  initial CPG distribution, for a policy trained from another (rows with as_trained false);
* trajectory/<column>@<curve> for tracking_error, path_completed, fall_time,
  velocity_tracking_error, fell;
* robustness/<success_rate|no_fall_rate|distance|velocity_tracking_error>@<scenario>: means
  over trials; success_rate by the rule of robustness_scenes.robustness_success (no fall and
  70 % of the commanded distance), no_fall_rate by the rule before it (no fall), kept so that
  earlier results stay comparable; a table from before the new rule is read under both
  (`robustness_trials`);
* robustness/trials@<scenario>: the trials behind them (the count of a rate's Wilson
  interval; a count, not a measurement: the summary tabulates it with the rates, not alone);
* trained/command_vx_max [m/s]: the top of the forward-command range the run trained on, from
  the task in its recorded train config (provenance.json, config.checkpoint_provenance.config;
  InitDistribution.preset); absent when the folder does not record it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from mlpcpg.evaluation.table_files import read_provenance, read_table
from mlpcpg.settings.env_config import InitDistribution
from mlpcpg.settings.robustness_scenes import (
    PROGRESS_FRACTION,
    commanded_distance,
    robustness_success,
)

SWEEP_COLUMNS = ("measured_speed", "cost_of_transport", "step_frequency", "frequency_feedback",
                 "step_length_velocity", "step_length_touchdown", "hip_amplitude",
                 "knee_amplitude", "fell")
TRAJECTORY_COLUMNS = ("tracking_error", "path_completed", "fall_time", "velocity_tracking_error",
                      "fell")
PAPER_START_COLUMNS = ("measured_speed", "fell")
MIN_SPEEDS = 3  # commanded speeds needed for a slope or a correlation
TRAINED_SPEED = "trained/command_vx_max"
SUCCESS_RATE, TRIALS = "robustness/success_rate", "robustness/trials"
NO_FALL_RATE = "robustness/no_fall_rate"
RATES = (SUCCESS_RATE, NO_FALL_RATE)  # robustness rates, read with TRIALS' Wilson intervals


def speed_label(speed: float) -> str:
    return f"{float(speed):g}"


def sweep_metrics(sweep: pd.DataFrame) -> dict[str, float]:
    """The sweep/ metrics of one velocity_sweep.csv (see module docstring)."""
    out: dict[str, float] = {}
    as_trained = (sweep["as_trained"].astype(str).str.lower().isin(("true", "1", "1.0"))
                  if "as_trained" in sweep else pd.Series(True, index=sweep.index))
    for row in sweep[~as_trained].itertuples(index=False):
        for column in PAPER_START_COLUMNS:
            out[f"sweep/paper_start_{column}@{speed_label(row.command_speed)}"] = float(
                getattr(row, column))
    sweep = sweep[as_trained]
    for row in sweep.itertuples(index=False):
        v = speed_label(row.command_speed)
        for column in SWEEP_COLUMNS:
            out[f"sweep/{column}@{v}"] = float(getattr(row, column))
        out[f"sweep/speed_shortfall@{v}"] = (
            float(row.command_speed) if row.fell else row.command_speed - row.measured_speed
        )
    walking = sweep[(sweep["command_speed"] > 0) & ~sweep["fell"].astype(bool)]
    out["sweep/frequency_speed_slope"] = _slope(walking["measured_speed"],
                                                walking["step_frequency"])
    mismatch = (walking["step_frequency"] - walking["frequency_feedback"]).abs().dropna()
    out["sweep/frequency_mismatch"] = float(mismatch.mean()) if len(mismatch) else float("nan")
    for joint in ("hip", "knee"):
        out[f"sweep/step_length_{joint}_amplitude_corr"] = _spearman(
            walking[f"{joint}_amplitude"], walking["step_length_touchdown"])
    out["sweep/step_length_speed_corr"] = _spearman(walking["measured_speed"],
                                                    walking["step_length_touchdown"])
    return out


def _usable(x: pd.Series, y: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    return x[keep], y[keep]


def _slope(x: pd.Series, y: pd.Series) -> float:
    x, y = _usable(x, y)
    if len(x) < MIN_SPEEDS or np.ptp(x) == 0:
        return float("nan")
    return float(np.polyfit(x, y, 1)[0])


def _spearman(x: pd.Series, y: pd.Series) -> float:
    x, y = _usable(x, y)
    if len(x) < MIN_SPEEDS or np.ptp(x) == 0 or np.ptp(y) == 0:
        return float("nan")
    return float(stats.spearmanr(x, y).statistic)


def trajectory_metrics(summary: pd.DataFrame) -> dict[str, float]:
    return {f"trajectory/{column}@{row['trajectory']}": float(row[column])
            for _, row in summary.iterrows() for column in TRAJECTORY_COLUMNS}


def robustness_trials(trials: pd.DataFrame, record: dict | None = None) -> pd.DataFrame:
    """robustness.csv read under the current success rule. A table written before it (no
    `no_fall` column; its `success` meant no fall) gets `no_fall` = that `success`,
    `commanded_distance` from the evaluation's settings in its provenance record `record`
    (robustness_speed x robustness_seconds; without them both are NaN), and
    `success` by robustness_scenes.robustness_success at the recorded or default fraction."""
    if "no_fall" in trials:
        return trials
    settings = (record or {}).get("config", {}).get("settings", {})
    commanded = (commanded_distance(settings["robustness_speed"], settings["robustness_seconds"])
                 if {"robustness_speed", "robustness_seconds"} <= settings.keys()
                 else float("nan"))
    fraction = settings.get("progress_fraction", PROGRESS_FRACTION)
    no_fall = trials["success"].astype(bool)
    success = [robustness_success(not ok, d, commanded, fraction) if np.isfinite(commanded)
               else float("nan") for ok, d in zip(no_fall, trials["distance"], strict=True)]
    return trials.assign(no_fall=no_fall, commanded_distance=commanded, success=success)


def robustness_metrics(trials: pd.DataFrame, record: dict | None = None) -> dict[str, float]:
    """The robustness/ metrics of one robustness.csv (see the module docstring); `record`: the
    evaluation's provenance, to read a table from before the progress rule."""
    out: dict[str, float] = {}
    for scenario, group in robustness_trials(trials, record).groupby("scenario", sort=False):
        out[f"{SUCCESS_RATE}@{scenario}"] = float(group["success"].astype(float).mean())
        out[f"{NO_FALL_RATE}@{scenario}"] = float(group["no_fall"].astype(float).mean())
        out[f"{TRIALS}@{scenario}"] = float(len(group))
        out[f"robustness/distance@{scenario}"] = float(group["distance"].mean())
        out[f"robustness/velocity_tracking_error@{scenario}"] = float(
            group["velocity_tracking_error"].mean())
    return out


def trained_metrics(record: dict | None) -> dict[str, float]:
    """trained/command_vx_max [m/s] of an evaluation's provenance record (see the module
    docstring); empty when the record holds no train config with a task."""
    run = ((record or {}).get("config", {}).get("checkpoint_provenance") or {}).get("config")
    task = (run or {}).get("task")
    if task is None:
        return {}
    return {TRAINED_SPEED: float(InitDistribution.preset(task).command_vx[1])}


def folder_metrics(folder: Path) -> tuple[str, int, dict[str, float]]:
    """(configuration, training seed, metrics) of one evaluation folder. Raises ValueError
    for a missing folder, one with no evaluation tables, or mixed configurations/seeds."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"evaluation folder not found: {folder}")
    tables = {name: read_table(folder, name) for name in
              ("velocity_sweep.csv", "trajectory_summary.csv", "robustness.csv")}
    present = {name: t for name, t in tables.items() if t is not None and len(t)}
    if not present:
        raise ValueError(f"{folder} holds none of velocity_sweep.csv, trajectory_summary.csv, "
                         "robustness.csv: is it an `mlpcpg evaluate` output folder?")
    ids = pd.concat([t[["configuration", "seed"]] for t in present.values()]).drop_duplicates()
    if len(ids) != 1:
        raise ValueError(f"{folder} mixes configurations/seeds: {ids.to_dict('records')}")
    record = read_provenance(folder)
    metrics = trained_metrics(record)
    if "velocity_sweep.csv" in present:
        metrics |= sweep_metrics(present["velocity_sweep.csv"])
    if "trajectory_summary.csv" in present:
        metrics |= trajectory_metrics(present["trajectory_summary.csv"])
    if "robustness.csv" in present:
        metrics |= robustness_metrics(present["robustness.csv"], record)
    return str(ids["configuration"].iloc[0]), int(ids["seed"].iloc[0]), metrics
