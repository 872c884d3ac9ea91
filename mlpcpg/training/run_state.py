"""One run's bookkeeping, which the training loop owns: where the run is and what it logged."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field


@dataclass
class RunState:
    """Where one run is, as its checkpoint's `progress` holds it (`to_checkpoint`).

    started: ISO time at which the run first started (its provenance).
    next_checkpoint: [env steps] the step from which the next checkpoint is due.
    step: [env steps] steps taken, of 0.04 s each.
    episodes: episodes whose return entered the log.
    rows: the rows of metrics.csv (deterministic for a config and seed).
    timing: the rows of timing.csv (wall-clock speed; differs between runs).
    interval: the values logged since the last row, by metric name (a row holds their means).
    wall_time: [s] the run's training time over all its sessions, at its last checkpoint.
    best: step, walk_success_rate, distance_m (and yaw_tracked_rate) of best_policy.pt; None
        before the first evaluation.
    """

    started: str
    next_checkpoint: int
    step: int = 0
    episodes: int = 0
    rows: list[dict] = field(default_factory=list)
    timing: list[dict] = field(default_factory=list)
    interval: defaultdict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    wall_time: float = 0.0
    best: dict | None = None

    def log(self, key: str, value: float) -> None:
        """Add a value to the next row's mean of `key`."""
        self.interval[key].append(value)

    def count_episode(self, episode: tuple[float, int]) -> None:
        """Count an episode that ended, with its (return, length in steps)."""
        self.episodes += 1
        self.log("train/episode_return", episode[0])
        self.log("train/episode_length", episode[1])

    def checkpointed(self, wall_time: float, checkpoint_interval: int) -> None:
        """The run checkpoints now, `wall_time` [s] into its training: the next checkpoint is
        due at the next multiple of `checkpoint_interval` steps."""
        self.wall_time = wall_time
        self.next_checkpoint = (self.step // checkpoint_interval + 1) * checkpoint_interval

    def to_checkpoint(self) -> dict:
        return {"step": self.step, "episodes": self.episodes, "rows": self.rows,
                "timing": self.timing, "interval": dict(self.interval),
                "wall_time": self.wall_time, "next_checkpoint": self.next_checkpoint,
                "started": self.started, "best": self.best}

    @classmethod
    def from_checkpoint(cls, progress: dict, checkpoint_interval: int) -> RunState:
        """The state a checkpoint's `progress` holds, from every trainer that wrote format
        version 1: SAC's wrote `timing` and `interval` only later in its development, and PPO's
        (before the one training loop) no `next_checkpoint`, and counted an interval's episodes
        at its log row, so the episodes in its `interval` are counted here."""
        interval = defaultdict(list, progress.get("interval", {}))
        episodes = progress["episodes"]
        if "next_checkpoint" not in progress:
            episodes += len(interval.get("train/episode_return", []))
        step = progress["step"]
        return cls(started=progress["started"], step=step, episodes=episodes,
                   next_checkpoint=progress.get(
                       "next_checkpoint", (step // checkpoint_interval + 1) * checkpoint_interval),
                   rows=progress["rows"], timing=progress.get("timing", []), interval=interval,
                   wall_time=progress["wall_time"], best=progress.get("best"))
