"""The walk checks of trained policies as one table: does each policy walk, hold its heading
and turn when asked (the acceptance check of the walking issue, `mlpcpg walk-check`).

Every policy is checked in the four `WALK_CHECK_MODES`, each 20 episodes of 10 s at 1 m/s by
default: plain (yaw-rate command 0), with heading hold (the yaw-rate command from the heading
error, a bounded P law), and at constant yaw-rate commands of +0.5 and -0.5 rad/s. An episode
walked when the robot covered at least 7 m along its initial heading without falling; a yaw
rate was tracked when the episode's mean measured yaw rate is within 0.2 rad/s of the command.
Every rate is reported with its Wilson 95 % interval (statistics.wilson_interval): the rates
carry over to another machine, the single episodes do not (`EPISODES_NOTE`).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from mlpcpg.evaluation.columns import (
    GAIT_HEADLINE,
    MOTION_SOURCES,
    READING_PREFIX,
    WALK_FREQUENCIES,
)
from mlpcpg.evaluation.statistics import format_rate, wilson_interval
from mlpcpg.io import atomic_write_text

#: Mode name (the file stem of its JSON) -> its `mlpcpg walk-check` options.
WALK_CHECK_MODES: dict[str, str] = {
    "plain": "",
    "heading_hold": "--heading-hold",
    "yaw+0.5": "--yaw-rate 0.5",
    "yaw-0.5": "--yaw-rate -0.5",
}

MODE_TITLES = {"plain": "plain", "heading_hold": "heading hold", "yaw+0.5": "yaw +0.5 rad/s",
               "yaw-0.5": "yaw -0.5 rad/s"}
#: The walk check's means of `schema.MOTION_SOURCES`, read off the heading-hold episodes.
MOTION_TITLE = "std r cos(theta) / std chi / change of chi per step"
#: The walk check's means of `schema.WALK_FREQUENCIES`, read off the heading-hold episodes.
FREQUENCY_TITLE = "oscillators = f + coupling + xi [Hz]"
GAIT_TITLE = ("torque at limit (worst joint type) / change of q-hat per step / q-hat power "
              "above 5 Hz / lowest swing apex p10 [m] / trot coordination")
#: How it walks, from the heading-hold episodes (CSV only): the fraction of steps with a lower
#: leg on the ground and the mean trunk height [m].
GAIT_COLUMNS = ("kneeling", "base_height")
#: What a walk check's per-episode table (its JSON's `episodes`) is worth on another machine.
EPISODES_NOTE = (
    "These episodes are specific to the CPU and software that made them (`arithmetic`: CPU "
    "model, torch's CPU capability, torch, numpy and PyBullet versions, threads): a rollout is "
    "chaotic, so a last-bit difference in one matrix product changes an episode, and another "
    "machine may walk or fall in a given episode otherwise. The rates (`summary`) carry over, "
    "within their Wilson 95 % intervals.")


def _cell(summary: dict) -> str:
    """One mode's result with its Wilson 95 % interval: walked (and for a yaw-rate command,
    tracked and the mean yaw rate)."""
    if _turning(summary):
        return (f"{format_rate(summary['tracked_yaw_rate'], summary['episodes'])} tracked, "
                f"mean {summary['mean_yaw_rate']:+.2f} rad/s")
    return format_rate(summary["walked"], summary["episodes"])


def _turning(summary: dict) -> bool:
    """Whether the check commanded a constant yaw rate (its verdict: the tracked rate)."""
    return not summary["heading_hold"] and summary["commanded_yaw_rate"] != 0.0


def _rate_columns(mode: str, summary: dict) -> dict[str, float]:
    """The CSV columns of one mode's rates: its episodes, and the Wilson 95 % interval of
    its walked (and, where it tracked a yaw rate, tracked) count, as fractions."""
    columns: dict[str, float] = {f"{mode}_episodes": summary["episodes"]}
    for count, key in (("walked", "walked"), ("tracked", "tracked_yaw_rate")):
        if key in summary:
            low, high = wilson_interval(summary[key], summary["episodes"])
            columns |= {f"{mode}_{count}_ci_low": low, f"{mode}_{count}_ci_high": high}
    return columns


def _gait_cell(row: pd.Series) -> str:
    """The headline gait readings (GAIT_HEADLINE) of the heading-hold episodes, or "n/a" for a
    check written before they were measured."""
    values = [row.get(name, float("nan")) for name in GAIT_HEADLINE]
    if all(pd.isna(v) for v in values):
        return "n/a"
    return " / ".join("n/a" if pd.isna(v) else f"{v:.2f}" for v in values)


def _frequency_cell(row: pd.Series) -> str:
    """"oscillators = f + coupling + xi" in Hz, or "n/a" for a check without the readings (one
    written before them, or a policy without a CPG)."""
    values = [row.get(name, float("nan")) for name in WALK_FREQUENCIES]
    if any(pd.isna(v) for v in values):
        return "n/a"
    total, *parts = values
    return f"{total:.2f} = " + " + ".join(f"{v:.2f}" for v in parts)


def walk_check_table(paths: Sequence[Path]) -> pd.DataFrame:
    """One row per policy (configuration, seed), one column per mode found in `paths` (the
    JSON files `mlpcpg walk-check --out` writes, named <mode>.json)."""
    rows: dict[tuple[str, int], dict] = {}
    for path in paths:
        mode = Path(path).stem
        if mode not in WALK_CHECK_MODES:
            raise ValueError(f"walk check {path}: the file name must be one of "
                             f"{', '.join(f'{m}.json' for m in WALK_CHECK_MODES)}")
        summary = json.loads(Path(path).read_text())["summary"]
        key = (summary["configuration"], summary["run_seed"])
        row = rows.setdefault(key, {"configuration": key[0], "seed": key[1],
                                    "step": summary["checkpoint_step"]})
        row[mode] = _cell(summary)
        row[f"{mode}_walked"] = summary["walked"]
        row[f"{mode}_mean_yaw_rate"] = summary["mean_yaw_rate"]
        if "tracked_yaw_rate" in summary:
            row[f"{mode}_tracked"] = summary["tracked_yaw_rate"]
        row |= _rate_columns(mode, summary)
        if mode == "heading_hold":  # NaN in checks written before they were measured
            row.update({name: summary.get(name, float("nan"))
                        for name in (*GAIT_COLUMNS, *MOTION_SOURCES, *WALK_FREQUENCIES,
                                     *GAIT_HEADLINE)})
            row.update({name: value for name, value in summary.items()
                        if name.startswith(READING_PREFIX)})
    if not rows:
        raise ValueError("no walk checks given")
    return pd.DataFrame(sorted(rows.values(), key=lambda r: (r["configuration"], r["seed"])))


def walk_check_markdown(table: pd.DataFrame) -> str:
    """walk_checks.md: one readable cell per mode and policy."""
    modes = [mode for mode in WALK_CHECK_MODES if mode in table]
    motion = "heading_hold" in modes
    lines = ["# Walk checks", "",
             "Walked: at least 7 m along the initial heading per 1 m/s of commanded speed in a "
             "10 s episode, without falling. Tracked: the episode's mean measured yaw rate "
             "within 0.2 rad/s of the command (`mlpcpg walk-check`). Rates: episodes walked "
             "(tracked) / episodes [Wilson 95 % interval]; they carry over to another machine, "
             "the single episodes of each check's JSON do not (its `episodes_note`)."
             + (f" Last columns, from the heading-hold episodes: {MOTION_TITLE} (pre-tanh "
                "units), what moves the joints, the oscillators or the setpoint feedback chi; "
                f"{FREQUENCY_TITLE}, the oscillators' mean frequency and its parts in eq. 1; "
                f"{GAIT_TITLE} (mlpcpg/evaluation/gait_readings.py)."
                if motion else ""), "",
             "| configuration | seed | step | " + " | ".join(MODE_TITLES[m] for m in modes)
             + (f" | {MOTION_TITLE} | {FREQUENCY_TITLE} | {GAIT_TITLE}" if motion else "")
             + " |",
             "|---" * (3 + len(modes) + 3 * motion) + "|"]
    for _, row in table.iterrows():
        cells = [str(row[key]) for key in ("configuration", "seed", "step", *modes)]
        if motion:
            cells.append(" / ".join(f"{row[name]:.2f}" for name in MOTION_SOURCES))
            cells.append(_frequency_cell(row))
            cells.append(_gait_cell(row))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_walk_check_table(paths: Sequence[Path], out: Path) -> list[Path]:
    """`walk_check_table` as `out` (walk_check_markdown) and beside it as CSV (every number);
    returns both paths."""
    table = walk_check_table(paths)
    modes = [mode for mode in WALK_CHECK_MODES if mode in table]
    return [atomic_write_text(out, walk_check_markdown(table)),
            atomic_write_text(out.with_suffix(".csv"),
                              table.drop(columns=modes).to_csv(index=False))]
