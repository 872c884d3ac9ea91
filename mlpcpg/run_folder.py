"""The run folder every trainer (SAC, PPO) writes, and what reads and exports it.

    checkpoint.pt    rolling training checkpoint (atomic; what `--resume` continues from)
    best_policy.pt   the actor of the best in-training evaluation (selection_score)
    policy.pt        the final actor (small: what evaluations and figures read)
    metrics.csv      one row per log interval (deterministic for a config and seed)
    timing.csv       wall-clock speed (kept apart: it differs between runs)
    progress.json    where the run is (what `mlpcpg status` tabulates)
    run.json         provenance, steps, episodes, wall time (written at the end); with
                     `resumed_under_other_arithmetic`, every resumption of the run under
                     other arithmetic than its checkpoint's (mlpcpg.provenance.arithmetic)
"""

from __future__ import annotations

import csv
import io
import math
import os
import sys
from pathlib import Path

import numpy as np

from mlpcpg.checkpoint import load_checkpoint, policy_payload, save_checkpoint
from mlpcpg.evaluation.rollout import evaluate_turning, evaluate_walking
from mlpcpg.io import atomic_write_json, atomic_write_text
from mlpcpg.provenance import (
    RESUMED_KEY,
    WALL_TIME_KEY,
    arithmetic,
    arithmetic_changes,
    now_iso,
    provenance,
)
from mlpcpg.seeds import selection_seed
from mlpcpg.train_config import RETIRED_KEYS, TrainConfig

#: Settings that may change between a run and its resumption: threads, the wall-time checkpoint
#: period and PPO's and a group's worker counts (machine facts), and the budget `steps`, which a
#: resumed run may extend (the first `steps` of a run do not depend on its budget), but not cut
#: below the checkpoint's step.
RESUMABLE_ACROSS = ("threads", "checkpoint_seconds", "steps", "ppo.workers", "env_workers")


class RunFolder:
    """The files of one run in `out` (module docstring), for a trainer of `config`."""

    def __init__(self, out: Path, config: TrainConfig, started: str, commit: str | None):
        self.out, self.config, self.started, self.commit = Path(out), config, started, commit
        try:
            self.out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise PermissionError(f"output directory is not writable: {self.out} ({e})") from e
        if not os.access(self.out, os.W_OK):
            raise PermissionError(f"output directory is not writable: {self.out}")
        self.checkpoint = self.out / "checkpoint.pt"
        self.best_policy = self.out / "best_policy.pt"
        self.resumed_under_other_arithmetic: list[dict] = []  # RESUMED_KEY of the provenance

    def provenance(self) -> dict:
        return {**provenance(self.config.to_dict(), self.config.seed, self.started,
                             self.commit),
                RESUMED_KEY: self.resumed_under_other_arithmetic}

    def start(self, resume: bool, overwrite: bool, expected_configuration: str,
              extra_changes=None) -> dict | None:
        """How a run begins in this folder: the checkpoint's payload if `resume` finds one
        that continues this run, else None (a fresh start). A folder that already holds a run
        is refused unless `resume` or `overwrite` is given; a checkpoint written with other
        settings (or `extra_changes(payload)`, a list of reasons) is moved aside to
        checkpoint.stale.pt."""
        held = [name for name in ("checkpoint.pt", "run.json") if (self.out / name).exists()]
        if held and not (resume or overwrite):
            raise ValueError(f"{self.out} already holds a run ({', '.join(held)}); pass "
                             "--resume to continue it or --overwrite to start afresh")
        if not resume:
            return None
        if not self.checkpoint.exists():
            print(f"mlpcpg train: no checkpoint in {self.out}: starting fresh", file=sys.stderr)
            return None
        payload = load_checkpoint(self.checkpoint, expected_configuration)
        changed = changed_settings(payload["train_config"], self.config.to_dict())
        if extra_changes is not None:
            changed += extra_changes(payload)
        if payload["progress"]["step"] > self.config.steps:
            changed.append("steps (below the checkpoint's step)")
        if not changed:
            print(f"mlpcpg train: resuming {self.checkpoint} at step "
                  f"{payload['progress']['step']}", file=sys.stderr)
            self._note_arithmetic(payload)
            return payload
        stale = self.checkpoint.with_name("checkpoint.stale.pt")
        self.checkpoint.replace(stale)
        print(f"mlpcpg train: {self.checkpoint} was written with other settings "
              f"({', '.join(changed)}); moved to {stale.name}, starting afresh",
              file=sys.stderr)
        return None

    def _note_arithmetic(self, payload: dict) -> None:
        """Warn on stderr, and add to the run's RESUMED_KEY list (kept from the checkpoint),
        when the checkpoint `payload` being resumed was written under other arithmetic than
        this process's, or under arithmetic it did not record: the continuation is valid, but
        its numbers may differ in their last bits from an uninterrupted run's, and then
        (rollouts are chaotic) in their episodes."""
        recorded = payload.get("provenance", {})
        self.resumed_under_other_arithmetic = list(recorded.get(RESUMED_KEY, []))
        before = recorded.get("arithmetic")
        if before is None:
            changes = ["the checkpoint's arithmetic is unknown (written before it was recorded)"]
            print(f"mlpcpg train: the arithmetic of {self.checkpoint} is unknown (written "
                  "before it was recorded): the continuation may not be bit-identical to an "
                  "uninterrupted run", file=sys.stderr)
        else:
            changes = arithmetic_changes(before, arithmetic())
            if not changes:
                return
            print(f"mlpcpg train: WARNING: {self.checkpoint} was written under other "
                  f"arithmetic ({'; '.join(changes)}). The continuation is valid, but no "
                  "longer bit-identical to an uninterrupted run (recorded in run.json, "
                  f"{RESUMED_KEY})", file=sys.stderr)
        self.resumed_under_other_arithmetic.append(
            {"step": payload["progress"]["step"], "changes": changes,
             "checkpoint_arithmetic": before})

    def write_metrics(self, rows: list[dict], timing: list[dict]) -> None:
        write_csv(self.out / "metrics.csv", rows)
        write_csv(self.out / "timing.csv", timing)

    def keep_best(self, best: dict | None, report: dict[str, float], step: int, elapsed: float,
                  actor_spec: dict, actor_state: dict) -> dict | None:
        """Write the actor as `best_policy.pt` if this evaluation beats `best`, every earlier
        one of the run (`selection_score`); returns the best so far (step, walk_success_rate,
        distance_m and, with the turning evaluation, yaw_tracked_rate)."""
        if best is not None and selection_score(report) <= selection_score(best):
            return best
        save_checkpoint(self.best_policy, policy_payload({
            "train_config": self.config.to_dict(), "actor_spec": actor_spec,
            # copies: the actor of a run in a group holds views of the group's stacked
            # weights, which torch.save would write whole
            "actor": {name: value.clone() for name, value in actor_state.items()},
            "provenance": self.provenance(),
            "progress": {"step": step, "wall_time": elapsed},
        }))
        return {"step": step, **{key: report[key] for key in SELECTION_KEYS if key in report}}

    def report_progress(self, step: int, steps_per_s: float, rows: list[dict],
                        print_line: bool) -> None:
        """Write `progress.json` and, if `print_line`, its readable line (a job's log)."""
        last_eval = next((row for row in reversed(rows) if "eval/length_s" in row), None)
        record = progress_record(self.config, step, steps_per_s, last_eval)
        atomic_write_json(self.out / "progress.json", record)
        if print_line:
            print(format_progress(record), flush=True)

    def finish(self, payload: dict, rows: list[dict], timing: list[dict], step: int,
               episodes: int, wall_time: float) -> None:
        """The end of a run: `policy.pt` from the final checkpoint payload, the metrics, and
        `run.json`."""
        save_checkpoint(self.out / "policy.pt", policy_payload(payload))
        self.write_metrics(rows, timing)
        atomic_write_json(self.out / "run.json",
                          run_record(self.provenance(), step, episodes, wall_time))


#: What `best_policy.pt` is chosen on, from an in-training evaluation report.
SELECTION_KEYS = ("walk_success_rate", "yaw_tracked_rate", "distance_m")


def selection_score(report: dict) -> tuple[float, float]:
    """(walk success rate plus, where the turning evaluation ran, its tracked rate; then mean
    distance along the initial heading [m]): the larger, the better the policy."""
    return (report["walk_success_rate"] + report.get("yaw_tracked_rate", 0.0),
            report["distance_m"])


class IntervalLog:
    """The log both trainers keep, one row per log interval: the means of the values gathered
    since the last row, the deterministic walking evaluation where due (keeping the best
    policy), the metrics files and the progress report.

    A trainer provides `config`, `folder` (RunFolder), `actor_spec` (its ActorSpec),
    `actor`, `eval_env`, `progress` (whether a progress bar shows), `step`, `episodes`, `rows`,
    `timing`, `interval`, `best`, and `_session_start_step` / `_session_start_time` (where this
    process began: its speed is measured from there).
    """

    def _log(self, elapsed: float, bar, evaluate: bool) -> None:
        cfg = self.config
        self.timing.append({"step": self.step, "wall_time_s": round(elapsed, 2),
                            "steps_per_s": round(self.step / max(elapsed, 1e-9), 2)})
        row = log_row(self.step, self.episodes, self.interval)
        if evaluate:
            report = evaluate_walking(self.actor, self.eval_env, cfg.eval_episodes,
                                      seed=selection_seed(cfg.seed))
            if cfg.eval_yaw_rate > 0:
                report.update(evaluate_turning(self.actor, self.eval_env, cfg.eval_episodes,
                                               selection_seed(cfg.seed), cfg.eval_yaw_rate))
            row.update({f"eval/{k}": v for k, v in report.items()})
            self.best = self.folder.keep_best(self.best, report, self.step, elapsed,
                                              self.actor_spec.to_dict(),
                                              self.actor.state_dict())
        self.interval.clear()
        self.rows.append(row)
        self.folder.write_metrics(self.rows, self.timing)
        bar.set_postfix({k.split("/")[-1]: f"{row[k]:.2f}" for k in
                         ("train/episode_return", "eval/distance_m") if k in row})
        self.folder.report_progress(
            self.step, speed(self.step - self._session_start_step,
                             elapsed - self._session_start_time),
            self.rows, print_line=not self.progress and evaluate)


def log_row(step: int, episodes: int, interval: dict[str, list[float]]) -> dict:
    """One metrics.csv row: the mean of every value logged since the last row, and the spread
    of the CPG frequency."""
    row: dict[str, float | int | str] = {"step": step, "episodes": episodes}
    for key, values in interval.items():
        row[key] = float(np.mean(values))
    if "train/frequency" in interval:
        row["train/frequency_std"] = float(np.std(interval["train/frequency"]))
    return row


def changed_settings(saved: dict, current: dict) -> list[str]:
    """Names of the settings (other than RESUMABLE_ACROSS) that differ, e.g. ['sac.discount']."""
    def flat(d: dict, prefix: str = "") -> dict:
        out = {}
        for k, v in d.items():
            out.update(flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {prefix + k: v})
        return out
    # a setting added after the checkpoint was written reads as its default, and one retired
    # since (RETIRED_KEYS) is ignored
    retired = {f"{group}.{key}" for group, keys in RETIRED_KEYS.items() for key in keys}
    a = {k: v for k, v in {**flat(TrainConfig().to_dict()), **flat(saved)}.items()
         if k not in retired}
    b = flat(current)
    return sorted(k for k in a.keys() | b.keys()
                  if k not in RESUMABLE_ACROSS and a.get(k) != b.get(k))


def progress_record(config: TrainConfig, step: int, steps_per_s: float,
                    last_eval: dict | None) -> dict:
    """What `progress.json` holds: where a run is, how fast it goes, its last evaluation."""
    remaining = config.steps - step
    eta = remaining / steps_per_s if steps_per_s > 0 else math.nan
    record = {"configuration": config.configuration, "seed": config.seed, "algo": config.algo,
              "step": step, "steps": config.steps, "steps_per_s": round(steps_per_s, 2),
              "eta_s": round(eta, 1) if math.isfinite(eta) else None, "updated": now_iso()}
    if last_eval is not None:
        record.update({"eval_step": last_eval["step"],
                       "eval_survival_s": last_eval["eval/length_s"],
                       "eval_distance_m": last_eval["eval/distance_m"],
                       "eval_walk_rate": last_eval["eval/walk_success_rate"]})
        if "eval/yaw_tracked_rate" in last_eval:
            record.update({"eval_yaw_tracked_rate": last_eval["eval/yaw_tracked_rate"],
                           "eval_yaw_rates": [last_eval["eval/yaw_rate_pos"],
                                              last_eval["eval/yaw_rate_neg"]]})
    return record


def format_duration(seconds: float | None) -> str:
    """"1:05 h" for 3900 s; "?" when unknown."""
    if seconds is None:
        return "?"
    minutes = round(seconds / 60)
    return f"{minutes // 60}:{minutes % 60:02d} h"


def format_progress(record: dict) -> str:
    """One readable line of a progress record."""
    text = (f"{record['configuration']} seed {record['seed']}: step {record['step']:,} / "
            f"{record['steps']:,} ({100 * record['step'] / record['steps']:.0f} %), "
            f"{record['steps_per_s']:.1f} steps/s, ETA {format_duration(record['eta_s'])}")
    if "eval_step" in record:
        text += (f"; eval at {record['eval_step']:,}: survives {record['eval_survival_s']:.1f}"
                 f" s, {record['eval_distance_m']:.2f} m, walks {record['eval_walk_rate']:.0%}")
    if "eval_yaw_tracked_rate" in record:
        pos, neg = record["eval_yaw_rates"]
        text += (f", turns {pos:+.2f} / {neg:+.2f} rad/s (tracked "
                 f"{record['eval_yaw_tracked_rate']:.0%})")
    return text


def run_record(provenance_record: dict, steps: int, episodes: int, wall_time_s: float) -> dict:
    """What `run.json` holds: the run's provenance and how far it got."""
    return {**provenance_record, "steps": steps, "episodes": episodes,
            WALL_TIME_KEY: wall_time_s}


def export_policy(checkpoint: Path, out: Path) -> Path:
    """Write the actor of a training checkpoint as a small `policy.pt` (what evaluations read),
    with the checkpoint's config, provenance and step; beside it, when `out` is in another
    folder, the checkpoint's `metrics.csv` and `timing.csv` rows up to that step and its
    `run.json`, so that folder reads as a run folder (figures' learning curves)."""
    payload = load_checkpoint(checkpoint)
    if "agent" not in payload and payload.get("algo") != "ppo":
        raise ValueError(f"{checkpoint} is not a training checkpoint (it holds no agent)")
    save_checkpoint(out, policy_payload(payload))
    progress = payload["progress"]
    folder = Path(out).parent
    if folder.resolve() != Path(checkpoint).resolve().parent:
        write_csv(folder / "metrics.csv", progress["rows"])
        write_csv(folder / "timing.csv", progress.get("timing", []))
        atomic_write_json(folder / "run.json", run_record(
            payload["provenance"], progress["step"], progress["episodes"],
            progress["wall_time"]))
    return Path(out)


def write_csv(path: Path, rows: list[dict], first_columns: tuple[str, ...] = ("step",)) -> None:
    """Rows as CSV with plain newlines; the header is written even before the first row
    (then just `first_columns`), so a run shorter than one log interval still reads."""
    keys: list[str] = [] if rows else list(first_columns)
    for row in rows:
        keys += [k for k in row if k not in keys]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=keys, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())


def speed(steps: int, seconds: float) -> float:
    """Environment steps per second (nan for no time)."""
    return steps / seconds if seconds > 0 else math.nan
