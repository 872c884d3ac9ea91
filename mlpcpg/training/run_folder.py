"""The run folder the training loop writes (one per run), and what reads and exports it.

    checkpoint.pt    rolling training checkpoint (atomic; what `--resume` continues from)
    best_policy.pt   the actor of the best in-training evaluation (selection_score)
    policy.pt        the final actor (small: what evaluations and figures read)
    metrics.csv      one row per log interval (deterministic for a config and seed)
    events.out.tfevents.*  the same rows as TensorBoard scalars (`tensorboard --logdir`)
    timing.csv       wall-clock speed (kept apart: it differs between runs)
    progress.json    where the run is (what `mlpcpg status` tabulates; mlpcpg.training.progress)
    run.json         provenance, steps, episodes, wall time (written at the end); with
                     `resumed_under_other_arithmetic`, every resumption of the run under
                     other arithmetic than its checkpoint's (mlpcpg.provenance.arithmetic)

The runs of one loop checkpoint together (`save_checkpoints`): each run's checkpoint.next.pt,
then all renamed, so that a kill leaves every run's old checkpoint or every run's new one
(`settle_checkpoints` finishes or undoes a write a kill interrupted).
"""

from __future__ import annotations

import csv
import io
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import torch

from mlpcpg.checkpoint import load_checkpoint, policy_payload, save_checkpoint
from mlpcpg.io import atomic_write_json, atomic_write_text
from mlpcpg.provenance import (
    RESUMED_KEY,
    WALL_TIME_KEY,
    arithmetic,
    arithmetic_changes,
    provenance,
)
from mlpcpg.settings.train_config import NEUTRAL, RETIRED_KEYS, TrainConfig
from mlpcpg.training.progress import format_progress, progress_record
from mlpcpg.training.run_state import RunState

NEXT_CHECKPOINT = "checkpoint.next.pt"
EVENTS_PREFIX = "events.out.tfevents."  # TensorBoard's event file names

#: Settings that may change between a run and its resumption: threads, the wall-time checkpoint
#: period and PPO's and a group's worker counts (machine facts), and the budget `steps`, which a
#: resumed run may extend (the first `steps` of a run do not depend on its budget), but not cut
#: below the checkpoint's step.
RESUMABLE_ACROSS = ("threads", "checkpoint_seconds", "steps", "ppo.workers", "env_workers")


class RunFolder:
    """The files of one run in `out` (module docstring), for a run of `config` that started
    at `started` (ISO time) from the code of `commit`; of a group of runs in one learner, whose
    seeds `group_seeds` its provenance names; with TensorBoard events if `tensorboard`."""

    def __init__(self, out: Path, config: TrainConfig, started: str, commit: str | None,
                 group_seeds: Sequence[int] | None = None, tensorboard: bool = True):
        self.out, self.config, self.started, self.commit = Path(out), config, started, commit
        self.group_seeds = None if group_seeds is None else list(group_seeds)
        self.tensorboard = tensorboard
        self._events = None  # the SummaryWriter, from the first row
        self._purge_step: int | None = None  # a resumed run's events after it are replaced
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
        record = {**provenance(self.config.to_dict(), self.config.seed, self.started,
                               self.commit),
                  RESUMED_KEY: self.resumed_under_other_arithmetic}
        if self.group_seeds is not None:
            record["group"] = {"seeds": self.group_seeds}
        return record

    def start(self, resume: bool, overwrite: bool, expected_configuration: str,
              extra_changes=None) -> dict | None:
        """How a run begins in this folder: the checkpoint's payload if `resume` finds one
        that continues this run, else None (a fresh start). A folder that already holds a run
        is refused unless `resume` or `overwrite` is given; a checkpoint written with other
        settings (or `extra_changes(payload)`, a list of reasons) is moved aside to
        checkpoint.stale.pt. A fresh start removes the event files of an earlier run."""
        payload = self._start(resume, overwrite, expected_configuration, extra_changes)
        if payload is None:
            for events in self.out.glob(EVENTS_PREFIX + "*"):
                events.unlink()
        else:
            self._purge_step = payload["progress"]["step"] + 1
        return payload

    def _start(self, resume: bool, overwrite: bool, expected_configuration: str,
               extra_changes) -> dict | None:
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
        """metrics.csv and timing.csv, and the last row of `rows` as TensorBoard scalars."""
        write_csv(self.out / "metrics.csv", rows)
        write_csv(self.out / "timing.csv", timing)
        if self.tensorboard and rows:
            if self._events is None:
                from torch.utils.tensorboard import SummaryWriter  # tensorboard loads here

                self._events = SummaryWriter(self.out, purge_step=self._purge_step)
            row = rows[-1]
            for key, value in row.items():
                if key != "step":
                    self._events.add_scalar(key, value, row["step"])
            self._events.flush()  # visible while the run trains

    def close(self) -> None:
        """Close the event file (the run is over, or failed)."""
        if self._events is not None:
            self._events.close()
            self._events = None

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

    def report_progress(self, step: int, phase: str, steps_per_s: float, rows: list[dict],
                        print_line: bool) -> None:
        """Write `progress.json` and, if `print_line`, its readable line (a job's log), for a
        run at `step` going `steps_per_s` [env steps/s] in `phase` (mlpcpg.training.progress)."""
        last_eval = next((row for row in reversed(rows) if "eval/length_s" in row), None)
        record = progress_record(self.config, step, phase, steps_per_s, last_eval)
        atomic_write_json(self.out / "progress.json", record)
        if print_line:
            print(format_progress(record), flush=True)

    def finish(self, payload: dict, state: RunState) -> None:
        """The end of a run: `policy.pt` from the final checkpoint payload, the metrics (a
        run resumed from its final checkpoint logs no row), and `run.json`."""
        save_checkpoint(self.out / "policy.pt", policy_payload(payload))
        write_csv(self.out / "metrics.csv", state.rows)
        write_csv(self.out / "timing.csv", state.timing)
        atomic_write_json(self.out / "run.json", run_record(
            self.provenance(), state.step, state.episodes, state.wall_time))


#: What `best_policy.pt` is chosen on, from an in-training evaluation report.
SELECTION_KEYS = ("walk_success_rate", "yaw_tracked_rate", "distance_m")


def selection_score(report: dict) -> tuple[float, float]:
    """(walk success rate plus, where the turning evaluation ran, its tracked rate; then mean
    distance along the initial heading [m]): the larger, the better the policy."""
    return (report["walk_success_rate"] + report.get("yaw_tracked_rate", 0.0),
            report["distance_m"])


def changed_settings(saved: dict, current: dict) -> list[str]:
    """Names of the settings (other than RESUMABLE_ACROSS) that differ, e.g. ['sac.discount']."""
    def flat(d: dict, prefix: str = "") -> dict:
        out = {}
        for k, v in d.items():
            out.update(flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {prefix + k: v})
        return out
    # a setting added after the checkpoint was written reads as its default, and one retired
    # since (RETIRED_KEYS) is ignored where the code now does what it did (NEUTRAL)
    retired = {key if group == "train" else f"{group}.{key}": (key, commit)
               for group, keys in RETIRED_KEYS.items() for key, commit in keys.items()}
    a = {k: v for k, v in {**flat(TrainConfig().to_dict()), **flat(saved)}.items()
         if k not in retired
         or (retired[k][1] is not None and v != NEUTRAL.get(retired[k][0]))}
    b = flat(current)
    return sorted(k for k in a.keys() | b.keys()
                  if k not in RESUMABLE_ACROSS and a.get(k) != b.get(k))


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


def save_checkpoints(paths: Sequence[Path], payloads: Sequence[dict]) -> None:
    """Write every run's checkpoint so that a kill leaves all the old ones or all the new ones
    (`settle_checkpoints` decides which): each payload to its checkpoint.next.pt, then each of
    those renamed to checkpoint.pt."""
    for path, payload in zip(paths, payloads, strict=True):
        save_checkpoint(path.with_name(NEXT_CHECKPOINT), payload)
    for path in paths:
        path.with_name(NEXT_CHECKPOINT).replace(path)


def settle_checkpoints(paths: Sequence[Path]) -> None:
    """Finish a `save_checkpoints` that a kill interrupted during its renames (every run has
    its new checkpoint at the step of the pending ones), or undo one interrupted while it
    wrote them (the pending ones are removed)."""
    pending = [path for path in paths if path.with_name(NEXT_CHECKPOINT).exists()]
    if not pending:
        return
    step = _checkpoint_step(pending[0].with_name(NEXT_CHECKPOINT))
    complete = all(path in pending or _checkpoint_step(path) == step for path in paths)
    for path in pending:
        if complete:
            path.with_name(NEXT_CHECKPOINT).replace(path)
        else:
            path.with_name(NEXT_CHECKPOINT).unlink()


def _checkpoint_step(path: Path) -> int | None:
    """The step of a checkpoint, read without loading its tensors; None if there is none."""
    try:
        return torch.load(path, mmap=True, weights_only=False)["progress"]["step"]
    except (OSError, RuntimeError, KeyError, EOFError):
        return None
