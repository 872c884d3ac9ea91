"""Where a training run is, for the people waiting on it: `progress.json` and a log line.

A run reports at its heartbeat (`Heartbeat`: every HEARTBEAT_STEPS environment steps or
HEARTBEAT_S seconds, whichever comes first) and at every evaluation. The speed and ETA are
measured from where the updates started in this process (or where it started, when it resumed
a run that was already learning): before that the run is `warming up`, collecting with the
initial policy far faster than it will learn, and has no ETA. `progress.json` also names the
process (`pid`, `host`) and when it was written (`updated`), so that a reader can tell a run
whose process is gone.
"""

from __future__ import annotations

import math
import os
import socket
from typing import TYPE_CHECKING

from mlpcpg.provenance import now_iso

if TYPE_CHECKING:
    from mlpcpg.settings.train_config import TrainConfig

HEARTBEAT_S = 30.0  # [s] of wall time between two reports, at most
HEARTBEAT_STEPS = 1000  # [env steps] between two reports, at most
WARMING_UP, LEARNING = "warming up", "learning"


class Heartbeat:
    """When a run reports (module docstring), and its speed. Times are [s] of the run's
    training clock; the run starts (or resumes) this process at `step`, `elapsed`."""

    def __init__(self, step: int, elapsed: float, every_s: float = HEARTBEAT_S,
                 every_steps: int = HEARTBEAT_STEPS):
        self.every_s, self.every_steps = every_s, every_steps
        self.session = self.last = (step, elapsed)
        self.learning_since: tuple[int, float] | None = None

    def updating_since(self, step: int, elapsed: float) -> None:
        """The iteration that began at `step`, `elapsed` updated the networks (the first such
        call marks where the learning phase's speed is measured from)."""
        if self.learning_since is None:
            self.learning_since = (step, elapsed)

    def due(self, step: int, elapsed: float) -> bool:
        return step - self.last[0] >= self.every_steps or elapsed - self.last[1] >= self.every_s

    def beat(self, step: int, elapsed: float) -> tuple[str, float]:
        """Report now: the phase (WARMING_UP or LEARNING) and the speed [env steps/s] of it
        (in the learning phase, from its start; nan while it cannot be measured yet)."""
        self.last = (step, elapsed)
        since = self.learning_since
        if since is not None and step > since[0]:
            return LEARNING, speed(step - since[0], elapsed - since[1])
        return WARMING_UP, speed(step - self.session[0], elapsed - self.session[1])


def speed(steps: int, seconds: float) -> float:
    """Environment steps per second (nan for no time)."""
    return steps / seconds if seconds > 0 else math.nan


def progress_record(config: TrainConfig, step: int, phase: str, steps_per_s: float,
                    last_eval: dict | None) -> dict:
    """What `progress.json` holds: where a run is, how fast it goes in which phase (the ETA
    only when learning, module docstring), its last evaluation, and which process wrote it."""
    remaining = config.steps - step
    eta = (0.0 if remaining <= 0 else remaining / steps_per_s
           if phase == LEARNING and steps_per_s > 0 else math.nan)
    record = {"configuration": config.configuration, "seed": config.seed, "algo": config.algo,
              "step": step, "steps": config.steps, "phase": phase,
              "steps_per_s": round(steps_per_s, 2) if math.isfinite(steps_per_s) else None,
              "eta_s": round(eta, 1) if math.isfinite(eta) else None, "updated": now_iso(),
              "pid": os.getpid(), "host": socket.gethostname()}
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
    """One readable line of a progress record (one written before the phases were recorded
    reads as learning)."""
    rate = record["steps_per_s"]
    text = (f"{record['configuration']} seed {record['seed']}: step {record['step']:,} / "
            f"{record['steps']:,} ({100 * record['step'] / record['steps']:.0f} %), "
            + (f"{rate:.1f} steps/s, " if rate is not None else ""))
    if record.get("phase", LEARNING) == WARMING_UP:
        text += "warming up (no ETA before the updates start)"
    else:
        text += f"ETA {format_duration(record['eta_s'])}"
    if "eval_step" in record:
        text += (f"; eval at {record['eval_step']:,}: survives {record['eval_survival_s']:.1f}"
                 f" s, {record['eval_distance_m']:.2f} m, walks {record['eval_walk_rate']:.0%}")
    if "eval_yaw_tracked_rate" in record:
        pos, neg = record["eval_yaw_rates"]
        text += (f", turns {pos:+.2f} / {neg:+.2f} rad/s (tracked "
                 f"{record['eval_yaw_tracked_rate']:.0%})")
    return text
