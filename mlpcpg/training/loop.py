"""The training loop: one for every algorithm, and for one run or a group of runs in one learner.

The loop owns each run's `RunState` and run folder; the `Algorithm` owns the networks, the
collection and the updates. Each iteration the algorithm collects and updates (one
environment step per run for SAC, one rollout and its epochs for PPO) and records what it
logged into the runs' states; then the loop

1. writes a metrics.csv row per run when an iteration reaches or passes a multiple of
   `log_interval` steps (and at the end, for an algorithm whose budget rounds up to whole
   iterations), with the deterministic evaluation when it also reaches a multiple of
   `eval_interval` or the budget, keeping the best policy;
2. reports progress at its heartbeat and at every evaluation (mlpcpg.training.progress);
3. counts the episodes that ended in the iteration (their returns go into the next row);
4. checkpoints every run at once, from `checkpoint_interval` steps or `checkpoint_seconds` of
   wall time since the last checkpoint, where the algorithm can (a single SAC run between two
   episodes, whose physics state it does not save; a group or PPO at any iteration).

The budget `steps` ends the loop with a final checkpoint, each run's `policy.pt` and `run.json`.
A killed run resumes from its checkpoint exactly where it was (PPO: on new episodes,
mlpcpg.training.ppo_algorithm).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from torch import nn
from tqdm import tqdm

from mlpcpg.seeds import check_seed_plan
from mlpcpg.settings.actor_spec import ActorSpec
from mlpcpg.training.progress import Heartbeat
from mlpcpg.training.rows import evaluation, log_row
from mlpcpg.training.run_folder import RunFolder, save_checkpoints, settle_checkpoints
from mlpcpg.training.run_state import RunState

if TYPE_CHECKING:
    from mlpcpg.envs.jueying import JueyingEnv

#: An episode that ended in an iteration: (return, length in env steps).
Episode = tuple[float, int]


class Algorithm(Protocol):
    """What the loop trains: the learner and the collection of one or more runs (run k is the
    k-th of the loop's folders, all of one configuration and budget).

    actor_spec: the runs' actor.
    actors: run k's actor as it acts and is evaluated, on the CPU.
    eval_env: the environment of the in-training evaluations.
    label: the progress bar's description.
    steps_per_iteration: [env steps] of each run in one iteration.
    checkpoints_at_episode_ends: whether a checkpoint must wait for run 0's episode to end.
    row_at_end: whether the last iteration writes a row even off the log interval.
    updated: whether the last iteration updated the networks (the learning phase began).
    """

    actor_spec: ActorSpec
    actors: Sequence[nn.Module]
    eval_env: JueyingEnv
    label: str
    steps_per_iteration: int
    checkpoints_at_episode_ends: bool
    row_at_end: bool
    updated: bool

    def resume_changes(self, payload: dict) -> list[str]:
        """Why a checkpoint `payload` does not continue this algorithm's run (empty: it does)."""

    def restore(self, payloads: Sequence[dict]) -> None:
        """Continue from every run's checkpoint payload (its progress is the loop's)."""

    def iterate(self, states: Sequence[RunState]) -> list[Episode | None]:
        """Collect and update once; count each run's steps and log its values into its state.
        Returns each run's episode that ended in the iteration, if one did and the loop is to
        count it after the row."""

    def payloads(self, states: Sequence[RunState]) -> list[dict]:
        """Each run's checkpoint payload of the algorithm (networks, optimisers, replay, random
        streams); refuses parameters that are not finite."""

    def close(self) -> None:
        """End the collection (worker processes, simulations)."""


class TrainingLoop:
    """Trains `algorithm`'s runs into `folders` (module docstring): continuing their
    checkpoints with `resume`; replacing a run there only with `overwrite`; with a progress bar
    if `progress`, else log lines. `clock` gives seconds of wall time."""

    def __init__(self, algorithm: Algorithm, folders: Sequence[RunFolder], *, resume: bool,
                 overwrite: bool, progress: bool,
                 clock: Callable[[], float] = time.perf_counter):
        self.algorithm, self.folders, self.progress, self.clock = \
            algorithm, list(folders), progress, clock
        self.config = folders[0].config  # configuration, budget and intervals of every run
        try:
            self.states = self._begin(resume, overwrite)
        except BaseException:
            algorithm.close()
            raise

    def _begin(self, resume: bool, overwrite: bool) -> list[RunState]:
        """Every run's state: fresh, or from its checkpoint (all of them, at one step)."""
        folders, interval = self.folders, self.config.checkpoint_interval
        if resume:
            settle_checkpoints([folder.checkpoint for folder in folders])
        payloads = [folder.start(resume, overwrite, self.config.configuration,
                                 extra_changes=self.algorithm.resume_changes)
                    for folder in folders]
        if all(payload is None for payload in payloads):
            return [RunState(started=folder.started, next_checkpoint=interval)
                    for folder in folders]
        steps = [None if p is None else p["progress"]["step"] for p in payloads]
        if None in steps or len(set(steps)) > 1:
            where = ", ".join(f"seed {folder.config.seed} " + (
                "has no checkpoint to resume" if step is None else f"is at step {step}")
                for folder, step in zip(folders, steps, strict=True))
            raise ValueError(f"the runs of a group resume together, from checkpoints at one "
                             f"step: {where}; resume them with the group that wrote them, or "
                             f"pass --overwrite to start afresh")
        for folder, payload in zip(folders, payloads, strict=True):
            check_seed_plan(payload["rng"], f"the checkpoint {folder.checkpoint}")
        self.algorithm.restore(payloads)
        states = [RunState.from_checkpoint(p["progress"], interval) for p in payloads]
        for folder, state in zip(folders, states, strict=True):
            folder.started = state.started
        return states

    @property
    def step(self) -> int:
        """[env steps] where the runs are (they move in lockstep)."""
        return self.states[0].step

    def run(self) -> list[Path]:
        """Train every run to the budget; returns their final checkpoint paths."""
        algorithm, cfg, lead = self.algorithm, self.config, self.states[0]
        bar = tqdm(total=cfg.steps, initial=lead.step, disable=not self.progress,
                   desc=algorithm.label, unit="step", smoothing=0.05)
        t0 = self.clock() - lead.wall_time
        heartbeat = Heartbeat(lead.step, lead.wall_time)
        try:
            while lead.step < cfg.steps:
                before = (lead.step, self.clock() - t0)
                ended = algorithm.iterate(self.states)
                if algorithm.updated:
                    heartbeat.updating_since(*before)
                bar.update(algorithm.steps_per_iteration)
                elapsed, last = self.clock() - t0, lead.step >= cfg.steps
                evaluate = False
                if self._crossed(cfg.log_interval) or (last and algorithm.row_at_end):
                    evaluate = self._crossed(cfg.eval_interval) or last
                    for k in range(len(self.states)):
                        self._row(k, elapsed, bar, evaluate)
                if evaluate or heartbeat.due(lead.step, elapsed):
                    self._report(heartbeat, elapsed)
                for state, episode in zip(self.states, ended, strict=True):
                    if episode is not None:
                        state.count_episode(episode)
                if not last and self._checkpoint_due(t0, ended[0] is not None):
                    self._checkpoint(t0)
            bar.close()
            payloads = self._checkpoint(t0)
        finally:
            algorithm.close()
            for folder in self.folders:
                folder.close()
        for folder, state, payload in zip(self.folders, self.states, payloads, strict=True):
            folder.finish(payload, state)
        return [folder.checkpoint for folder in self.folders]

    def _crossed(self, every: int) -> bool:
        """Whether the last iteration reached or passed a multiple of `every` steps."""
        return self.step // every > (self.step - self.algorithm.steps_per_iteration) // every

    def _row(self, k: int, elapsed: float, bar: tqdm, evaluate: bool) -> None:
        """Run k's metrics.csv row (with its evaluation, keeping the best policy)."""
        state, folder = self.states[k], self.folders[k]
        state.timing.append({"step": state.step, "wall_time_s": round(elapsed, 2),
                             "steps_per_s": round(state.step / max(elapsed, 1e-9), 2)})
        row = log_row(state.step, state.episodes, state.interval)
        if evaluate:
            actor = self.algorithm.actors[k]
            report = evaluation(actor, self.algorithm.eval_env, folder.config)
            row.update({f"eval/{key}": value for key, value in report.items()})
            state.best = folder.keep_best(state.best, report, state.step, elapsed,
                                          self.algorithm.actor_spec.to_dict(),
                                          actor.state_dict())
        state.interval.clear()
        state.rows.append(row)
        folder.write_metrics(state.rows, state.timing)
        bar.set_postfix({key.split("/")[-1]: f"{row[key]:.2f}" for key in
                         ("train/episode_return", "eval/distance_m") if key in row})

    def _report(self, heartbeat: Heartbeat, elapsed: float) -> None:
        phase, steps_per_s = heartbeat.beat(self.step, elapsed)
        for folder, state in zip(self.folders, self.states, strict=True):
            folder.report_progress(state.step, phase, steps_per_s, state.rows,
                                   print_line=not self.progress)

    def _checkpoint_due(self, t0: float, episode_ended: bool) -> bool:
        """Whether to checkpoint now (module docstring, 4.); the runs' clock started at `t0`,
        less their earlier sessions."""
        if self.algorithm.checkpoints_at_episode_ends and not episode_ended:
            return False
        lead = self.states[0]
        return lead.step >= lead.next_checkpoint or \
            self.clock() - t0 - lead.wall_time >= self.config.checkpoint_seconds

    def _checkpoint(self, t0: float) -> list[dict]:
        """Checkpoint every run (all or none); returns the payloads."""
        wall_time = self.clock() - t0
        for state in self.states:
            state.checkpointed(wall_time, self.config.checkpoint_interval)
        payloads = [{"train_config": folder.config.to_dict(),
                     "actor_spec": self.algorithm.actor_spec.to_dict(), **part,
                     "progress": state.to_checkpoint(), "provenance": folder.provenance()}
                    for folder, state, part in zip(self.folders, self.states,
                                                   self.algorithm.payloads(self.states),
                                                   strict=True)]
        save_checkpoints([folder.checkpoint for folder in self.folders], payloads)
        return payloads
