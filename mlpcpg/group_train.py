"""Training K runs of one configuration, their seeds apart, in one learner.

The runs' actors, critics, target critics and temperatures are stacked on a run axis
(mlpcpg.rl.ensemble) and updated by one batched SAC update; each run keeps its own
environment, replay buffer, random streams, metrics, evaluations, checkpoints, best policy and
`policy.pt`, in a run folder of its own laid out as a single run's (mlpcpg.run_folder), so
evaluations and figures read it unchanged. The environments step in worker processes while the
learner updates (mlpcpg.rl.group_collector, with `collector: process`).

A run's numbers depend only on its own seed (and, in principle, the group size K). Nothing
couples the runs' values: their losses are summed, which leaves each run the gradient of its
own; Adam(W) and the Polyak step are elementwise and step each run's slice on its own; each run
draws the streams of its seed alone (mlpcpg.seeds), in the order a single run of the same seed
uses them. So a run of a group is the run trained alone: on the CPU with one learner
thread it is bit-identical (tests/test_group_train.py). K only sets the shapes of the batched
kernels, which might round otherwise on other hardware or with more threads (as threads can
change a single run's rounding).

Checkpoints: every run folder gets its `checkpoint.pt` at the same step, in two phases (each
run's `checkpoint.next.pt`, then all renamed; `settle_checkpoints` finishes or undoes one a kill
interrupted), at every `checkpoint_interval` steps or `checkpoint_seconds` whether or not the
runs' episodes have ended (the collector replays the running ones on resume). A group resumes
as a whole: every run from a checkpoint at the same step written by a group of the same size.

`device: cuda` puts the stacked learner on the GPU; the runs then act and are evaluated on the
CPU with copies of their actors, refreshed after every step's updates (so they act as they would
with the learner on the CPU), and checkpoints and policy files hold CPU tensors.
"""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import replace
from functools import partial
from pathlib import Path

import torch
from tqdm import tqdm

from mlpcpg.actor_spec import ActorSpec, build_actor
from mlpcpg.checkpoint import save_checkpoint
from mlpcpg.contract import N_JOINTS, OBS_DIM
from mlpcpg.divergence import DivergenceError, check_finite_parameters
from mlpcpg.provenance import git_commit, now_iso
from mlpcpg.rl.ensemble import StackedSAC
from mlpcpg.rl.group_collector import GroupCollector
from mlpcpg.rl.replay import ReplayBuffer
from mlpcpg.rl.sac import SAC
from mlpcpg.run_folder import RunFolder
from mlpcpg.seeds import SEED_PLAN, check_seed_plan, seed_networks, stream_generator
from mlpcpg.train import SACRun
from mlpcpg.train_config import TrainConfig, make_env

NEXT_CHECKPOINT = "checkpoint.next.pt"


class GroupRunFolder(RunFolder):
    """A run folder whose provenance also names the group's seeds (K is their number)."""

    def __init__(self, out: Path, config: TrainConfig, started: str, commit: str | None,
                 seeds: Sequence[int]):
        super().__init__(out, config, started, commit)
        self.seeds = list(seeds)

    def provenance(self) -> dict:
        return {**super().provenance(), "group": {"seeds": self.seeds}}


class GroupRun(SACRun):
    """One run of a group: its folder, its actor (on the CPU: views of the stacked networks, or
    their published copy), its replay buffer and generators, and its log (mlpcpg.train.SACRun).

    Random streams: the run's own (mlpcpg.seeds), as in a single run: minibatches and update
    noise from its `learner` generator, and the collector streams (mlpcpg.rl.group_collector)."""

    def __init__(self, config: TrainConfig, folder: GroupRunFolder, actor_spec: ActorSpec,
                 actor: torch.nn.Module, eval_env, progress: bool):
        self.config, self.folder, self.progress = config, folder, progress
        self.actor_spec = actor_spec
        self.actor, self.eval_env = actor, eval_env  # the actor acting and evaluated, on the CPU
        self.buffer = ReplayBuffer(config.replay_capacity, OBS_DIM, actor.state_dim, N_JOINTS)
        self.generator = stream_generator(config.seed, "learner")
        self.step = self.episodes = 0
        self.rows: list[dict] = []
        self.timing: list[dict] = []
        self.interval: dict[str, list[float]] = defaultdict(list)
        self.wall_time = 0.0
        self.next_checkpoint = config.checkpoint_interval
        self.best: dict | None = None

    def payload(self, learner: dict, collector: dict, group_size: int) -> dict:
        """The checkpoint payload: a single run's keys (mlpcpg.train.Trainer), with this run's
        `learner` state (`StackedSAC.run_state`) and `collector` state, and the group size."""
        return {
            "train_config": self.config.to_dict(), "actor_spec": self.actor_spec.to_dict(),
            **learner, "buffer": self.buffer.state_dict(),
            "rng": {"seed_plan": SEED_PLAN, "learner": self.generator.get_state(),
                    "collector": collector},
            "progress": self._progress(), "provenance": self.folder.provenance(),
            "group_size": group_size,
        }

    def restore(self, payload: dict) -> None:
        """Continue from `payload` (the learner's and the collector's parts aside)."""
        check_seed_plan(payload["rng"], f"the checkpoint {self.folder.checkpoint}")
        self.buffer.load_state_dict(payload["buffer"])
        self.generator.set_state(payload["rng"]["learner"])
        self._restore_progress(payload["progress"])


class GroupTrainer:
    """K runs of `config`, one per seed in `seeds`, into the run folders `outs`; `run()`
    trains them to the budget (module docstring)."""

    def __init__(self, config: TrainConfig, seeds: Sequence[int], outs: Sequence[Path],
                 resume: bool = False, progress: bool = True, overwrite: bool = False):
        if config.algo != "sac":
            raise ValueError(f"a group of runs trains train.algo = sac, got {config.algo!r}")
        if not seeds or len(seeds) != len(outs):
            raise ValueError(f"a group needs one run folder per seed, got {len(seeds)} seeds "
                             f"and {len(outs)} folders")
        if len(set(seeds)) < len(seeds) or len({Path(o).resolve() for o in outs}) < len(outs):
            raise ValueError(f"the seeds and run folders of a group must differ: seeds "
                             f"{list(seeds)}, folders {[str(o) for o in outs]}")
        if config.device == "cuda" and not torch.cuda.is_available():
            raise ValueError("train.device cuda: torch finds no GPU here")
        self.config, self.seeds, self.progress = config, list(seeds), progress
        self.device = torch.device(config.device)
        torch.set_num_threads(config.threads)
        torch.set_flush_denormal(True)
        spec = config.actor_spec()
        make_actor = partial(build_actor, spec)
        agents = []
        for seed in seeds:
            seed_networks(seed)  # the networks of a single run of this seed
            agents.append(SAC(make_actor(), OBS_DIM, N_JOINTS, config.sac,
                              frequency_loss=spec.frequency_loss).to(self.device))
        self.learner = StackedSAC(agents)
        self._published: list[torch.Tensor] = []  # the CPU copies of a GPU learner's actors
        if self.device.type == "cpu":
            actors = [agent.actor for agent in agents]  # views of the learner's weights
        else:
            self._published = [p.detach().cpu() for p in self.learner.actor.stacked]
            actors = [make_actor() for _ in agents]
            self.learner.actor.bind(actors, self._published)
        self.eval_env = make_env("forward", **config.env_overrides())
        started, commit = now_iso(), git_commit()  # the commit of this code
        self.runs = []
        for seed, out, actor in zip(seeds, outs, actors, strict=True):
            run_config = replace(config, seed=seed)
            folder = GroupRunFolder(out, run_config, started, commit, seeds)
            self.runs.append(GroupRun(run_config, folder, spec, actor, self.eval_env, progress))
        if resume:
            settle_checkpoints([run.folder.checkpoint for run in self.runs])
        payloads = [run.folder.start(resume, overwrite, config.configuration,
                                     extra_changes=self._group_changes) for run in self.runs]
        self.collector: GroupCollector | None = None  # while run() runs
        self._collector_states: list[dict] | None = None  # the collector's, when resumed
        if any(payload is not None for payload in payloads):
            self._restore(payloads)

    def _group_changes(self, payload: dict) -> list[str]:
        size = payload.get("group_size", 1)
        return [] if size == len(self.runs) else [f"group size ({size}, now {len(self.runs)})"]

    def _restore(self, payloads: list[dict | None]) -> None:
        steps = [None if p is None else p["progress"]["step"] for p in payloads]
        if None in steps or len(set(steps)) > 1:
            where = ", ".join(f"seed {run.config.seed} " + ("has no checkpoint to resume"
                              if step is None else f"is at step {step}")
                              for run, step in zip(self.runs, steps, strict=True))
            raise ValueError(f"the runs of a group resume together, from checkpoints at one "
                             f"step: {where}; resume them with the group that wrote them, or "
                             f"pass --overwrite to start afresh")
        self.learner.load_run_states(payloads)
        self._publish()
        for run, payload in zip(self.runs, payloads, strict=True):
            run.restore(payload)
        self._collector_states = [payload["rng"]["collector"] for payload in payloads]

    def run(self) -> list[Path]:
        """Train every run to the budget, in the loop of mlpcpg.train.Trainer with one
        transition per run and step; returns the runs' final checkpoint paths."""
        cfg, runs = self.config, self.runs
        first = runs[0]  # the runs move in lockstep: its step and wall time are every run's
        bar = tqdm(total=cfg.steps, initial=first.step, disable=not self.progress, unit="step",
                   desc=f"{cfg.configuration} seeds {','.join(map(str, self.seeds))}",
                   smoothing=0.05)
        t0 = time.perf_counter() - first.wall_time
        for run in runs:
            run._session_start_step, run._session_start_time = run.step, run.wall_time
        self.collector = GroupCollector(
            partial(make_env, cfg.task, **cfg.training_env_overrides()),
            [run.actor for run in runs], self.seeds, cfg.env_workers,
            concurrent=cfg.collector == "process")
        try:
            if self._collector_states is not None:
                self.collector.set_state(self._collector_states)
            while first.step < cfg.steps:
                self.collector.begin_step()
                if self.collector.concurrent:
                    self._learn_due()
                transitions = self.collector.end_step()
                for run, transition in zip(runs, transitions, strict=True):
                    _for_seed(run, run._record, transition, run.interval)
                bar.update(1)
                if not self.collector.concurrent:
                    self._learn_due()
                if first.step % cfg.log_interval == 0:
                    elapsed = time.perf_counter() - t0
                    for run in runs:
                        run._log(elapsed, bar, evaluate=run._evaluation_due())
                for run, transition in zip(runs, transitions, strict=True):
                    if transition.episode is not None:
                        run._count_episode(transition.episode)
                if first._checkpoint_due(t0):  # at any step: running episodes are replayed
                    self._checkpoint(t0)
            bar.close()
            payloads = self._checkpoint(t0)
        finally:
            self.close()
        for run, payload in zip(runs, payloads, strict=True):
            run._finish(payload)
        return [run.folder.checkpoint for run in runs]

    def close(self) -> None:
        """End the collector's workers and the evaluation simulation."""
        if self.collector is not None:
            self.collector.close()
        self.eval_env.close()

    def _learn_due(self) -> None:
        if self.runs[0].step > self.config.learning_starts:
            self._learn()

    def _learn(self) -> None:
        sac = self.config.sac
        for _ in range(sac.updates_per_step):
            batches = [run.buffer.sample(sac.batch_size, run.generator) for run in self.runs]
            noise = self.learner.draw_noise(sac.batch_size, [run.generator for run in self.runs])
            metrics = self.learner.update(
                {key: torch.stack([batch[key] for batch in batches]).to(self.device)
                 for key in batches[0]}, noise)
        self._publish()
        values = torch.stack(list(metrics.values())).T.tolist()  # (K, metrics)
        for run, row in zip(self.runs, values, strict=True):
            _for_seed(run, run._log_update, dict(zip(metrics, row, strict=True)))

    def _publish(self) -> None:
        """Copy a GPU learner's actor weights to the acting actors (on the CPU they are the
        same tensors)."""
        if not self._published:
            return
        with torch.no_grad():
            for published, stacked in zip(self._published, self.learner.actor.stacked,
                                          strict=True):
                published.copy_(stacked)

    def _checkpoint(self, t0: float) -> list[dict]:
        """Checkpoint every run (all or none); returns the payloads."""
        wall_time = time.perf_counter() - t0
        collector_states = self.collector.state()
        payloads = []
        for k, run in enumerate(self.runs):
            run.wall_time = wall_time
            state = self.learner.run_state(k)
            _for_seed(run, check_finite_parameters, state["agent"], run.step)
            payloads.append(run.payload(state, collector_states[k], len(self.runs)))
        save_group_checkpoints([run.folder.checkpoint for run in self.runs], payloads)
        interval = self.config.checkpoint_interval
        for run in self.runs:
            run.next_checkpoint = (run.step // interval + 1) * interval
        return payloads


def _for_seed(run: GroupRun, check, *args) -> None:
    """Call `check(*args)`; a divergence names the run's seed."""
    try:
        check(*args)
    except DivergenceError as e:
        raise DivergenceError(f"seed {run.config.seed}: {e}") from e


def save_group_checkpoints(paths: Sequence[Path], payloads: Sequence[dict]) -> None:
    """Write every run's checkpoint so that a kill leaves all the old ones or all the new ones
    (`settle_checkpoints` decides which): each payload to its checkpoint.next.pt, then each of
    those renamed to checkpoint.pt."""
    for path, payload in zip(paths, payloads, strict=True):
        save_checkpoint(path.with_name(NEXT_CHECKPOINT), payload)
    for path in paths:
        path.with_name(NEXT_CHECKPOINT).replace(path)


def settle_checkpoints(paths: Sequence[Path]) -> None:
    """Finish a `save_group_checkpoints` that a kill interrupted during its renames (every run
    has its new checkpoint at the step of the pending ones), or undo one interrupted while it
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


def run_folders(out: Path, seeds: Sequence[int]) -> list[Path]:
    """Each seed's run folder: `out` with "{seed}" replaced by the seed (a group of more than
    one run must name its folders so)."""
    if len(seeds) > 1 and "{seed}" not in str(out):
        raise ValueError(f"--out {out} must name each run's folder with {{seed}} for a group "
                         "of seeds, e.g. results/runs/adaptive-curve/seed{seed}")
    return [Path(str(out).replace("{seed}", str(seed))) for seed in seeds]


def train_group(config: TrainConfig, seeds: Sequence[int], outs: Sequence[Path],
                resume: bool = False, progress: bool = True,
                overwrite: bool = False) -> list[Path]:
    """Train `config` once per seed as one group (module docstring); returns the runs' final
    checkpoint paths."""
    return GroupTrainer(config, seeds, outs, resume=resume, progress=progress,
                        overwrite=overwrite).run()
