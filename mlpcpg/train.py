"""Training loop: SAC on the quadruped with a stateless MLP-CPG (or baseline) actor.

The loop carries the actor's recurrent CPG state from step to step and stores it with each
transition. It logs per-interval metrics (episode return, every reward term, losses,
temperature, frequency, saturation of the bounded outputs; identical for the same config and
seed), evaluates the deterministic policy at intervals (keeping the actor of the best
evaluation), and writes an atomic checkpoint (networks, optimisers, replay buffer, RNG states)
at the first episode boundary after every `checkpoint_interval` steps, so a killed run resumes
exactly where the checkpoint left it. The files are those of mlpcpg.run_folder.
"""

from __future__ import annotations

import time
from collections import defaultdict
from functools import partial
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from mlpcpg.actor_spec import build_actor
from mlpcpg.checkpoint import save_checkpoint
from mlpcpg.contract import N_JOINTS, OBS_DIM
from mlpcpg.divergence import check_finite, check_finite_parameters
from mlpcpg.provenance import git_commit, now_iso
from mlpcpg.rl.collector import Collector, ProcessCollector, Transition, for_run
from mlpcpg.rl.replay import ReplayBuffer
from mlpcpg.rl.sac import SAC
from mlpcpg.run_folder import IntervalLog, RunFolder
from mlpcpg.seeds import SEED_PLAN, check_seed_plan, seed_networks, stream_generator
from mlpcpg.train_config import TrainConfig, make_env


class SACRun(IntervalLog):
    """What a SAC run keeps besides its networks, alone (`Trainer`) or in a group
    (mlpcpg.group_train): `buffer`, `step`, `episodes`, the interval log, `wall_time`,
    `next_checkpoint`; how a transition and an update's metrics enter them, and how they are
    checkpointed."""

    def _record(self, transition: Transition, interval: dict[str, list[float]]) -> None:
        """Store one transition and its log values, and count the step."""
        check_finite(self.step, observation=float(np.sum(transition.next_obs)))
        self.buffer.add(obs=transition.obs, state=transition.state, action=transition.action,
                        reward=transition.reward, next_obs=transition.next_obs,
                        next_state=transition.next_state, done=float(transition.terminated))
        self.step += 1
        interval["train/frequency"].append(transition.frequency)
        for k, v in transition.reward_terms.items():
            interval[k].append(v)

    def _count_episode(self, episode: tuple[float, int]) -> None:
        """Count an episode that ended, with its (return, length in steps); after the log row
        of its last step (its values go into the next row)."""
        self.episodes += 1
        self.interval["train/episode_return"].append(episode[0])
        self.interval["train/episode_length"].append(episode[1])

    def _log_update(self, metrics: dict[str, float]) -> None:
        """Log the metrics of the last update of a step; stop if a loss is not finite."""
        for k, v in metrics.items():
            self.interval[k].append(v)
        check_finite(self.step, **{k: v for k, v in metrics.items() if k.startswith("loss/")})

    def _evaluation_due(self) -> bool:
        """Whether the log row of this step includes an evaluation."""
        return self.step % self.config.eval_interval == 0 or self.step == self.config.steps

    def _checkpoint_due(self, t0: float) -> bool:
        """Whether a checkpoint is due: `checkpoint_interval` steps or `checkpoint_seconds`
        since the last (the run's clock started at `t0`, less its earlier sessions)."""
        return self.step >= self.next_checkpoint or \
            time.perf_counter() - t0 - self.wall_time >= self.config.checkpoint_seconds

    def _finish(self, payload: dict) -> None:
        """The run folder's final files, from the final checkpoint's payload."""
        self.folder.finish(payload, self.rows, self.timing, self.step, self.episodes,
                           self.wall_time)

    def _progress(self) -> dict:
        return {"step": self.step, "episodes": self.episodes, "rows": self.rows,
                "timing": self.timing, "interval": dict(self.interval),
                "wall_time": self.wall_time, "next_checkpoint": self.next_checkpoint,
                "started": self.folder.started, "best": self.best}

    def _restore_progress(self, progress: dict) -> None:
        self.step, self.episodes = progress["step"], progress["episodes"]
        # `timing` and `interval` were added to format version 1 during its development
        self.rows, self.timing = progress["rows"], progress.get("timing", [])
        self.interval = defaultdict(list, progress.get("interval", {}))
        self.wall_time, self.next_checkpoint = progress["wall_time"], progress["next_checkpoint"]
        self.folder.started = progress["started"]
        self.best = progress.get("best")


class Trainer(SACRun):
    """Owns the env, agent, buffer and RNGs of one run; `run()` trains to the budget."""

    def __init__(self, config: TrainConfig, out: Path, resume: bool = False,
                 progress: bool = True, overwrite: bool = False):
        if config.algo != "sac":
            raise ValueError(f"Trainer trains train.algo = sac, got {config.algo!r} (use train())")
        if config.device != "cpu":
            raise ValueError(f"train.device {config.device} is for a group of runs: pass --seeds "
                             "(one seed makes a group of one)")
        self.config, self.progress = config, progress
        self.folder = RunFolder(out, config, now_iso(), git_commit())  # commit of this code
        self.checkpoint_path = self.folder.checkpoint
        torch.set_num_threads(config.threads)
        torch.set_flush_denormal(True)
        seed_networks(config.seed)
        self.actor_spec = config.actor_spec()
        self.env = (make_env(config.task, **config.training_env_overrides())
                    if config.collector == "inline" else None)
        self.eval_env = make_env("forward", **config.env_overrides())
        self.make_actor = partial(build_actor, self.actor_spec)
        self.actor = self.make_actor()
        self.agent = SAC(self.actor, OBS_DIM, N_JOINTS, config.sac,
                         frequency_loss=self.actor_spec.frequency_loss)
        self.buffer = ReplayBuffer(config.replay_capacity, OBS_DIM, self.actor.state_dim,
                                   N_JOINTS)
        self.generator = stream_generator(config.seed, "learner")  # minibatches, update noise
        self.step = 0
        self.episodes = 0
        self.rows: list[dict] = []  # metrics.csv: deterministic for a given config and seed
        self.timing: list[dict] = []  # timing.csv: wall-clock speed, differs between runs
        self.interval: dict[str, list[float]] = defaultdict(list)  # values since the last row
        self.wall_time = 0.0
        self.next_checkpoint = config.checkpoint_interval
        self.best: dict | None = None  # step, walk_success_rate, distance_m of best_policy.pt
        self.collector: Collector | ProcessCollector | None = None  # while run() runs
        self._collector_rng: dict | None = None  # the collector's, when resumed
        payload = self.folder.start(resume, overwrite, config.configuration,
                                    extra_changes=lambda saved: ["group size"]
                                    if "group_size" in saved else [])
        if payload is not None:
            self._restore(payload)

    # ------------------------------------------------------------------ checkpointing
    def _payload(self) -> dict:
        return {
            "train_config": self.config.to_dict(),
            "actor_spec": self.actor_spec.to_dict(),
            "agent": self.agent.state_dict(),
            "optimizers": {name: getattr(self.agent, name).state_dict()
                           for name in ("actor_opt", "critic_opt", "alpha_opt")},
            "buffer": self.buffer.state_dict(),
            "rng": {"seed_plan": SEED_PLAN, "networks": torch.get_rng_state(),
                    "learner": self.generator.get_state(),
                    **(self.collector.rng_state() if self.collector is not None
                       else self._collector_rng or {})},
            "progress": self._progress(),
            "provenance": self.folder.provenance(),
        }

    def save(self) -> dict:
        """Write the rolling checkpoint, never over the last good one with broken weights;
        returns what was written."""
        check_finite_parameters(self.agent.state_dict(), self.step)
        payload = self._payload()
        save_checkpoint(self.checkpoint_path, payload)
        return payload

    def _restore(self, payload: dict) -> None:
        check_seed_plan(payload["rng"], f"the checkpoint {self.checkpoint_path}")
        self.agent.load_state_dict(payload["agent"])
        for name, state in payload["optimizers"].items():
            getattr(self.agent, name).load_state_dict(state)
        self.buffer.load_state_dict(payload["buffer"])
        torch.set_rng_state(payload["rng"]["networks"])
        self.generator.set_state(payload["rng"]["learner"])
        self._collector_rng = payload["rng"]  # handed to the collector when the run starts
        self._restore_progress(payload["progress"])

    # ------------------------------------------------------------------ loop
    def _make_collector(self) -> Collector | ProcessCollector:
        cfg = self.config
        if cfg.collector == "inline":
            collector: Collector | ProcessCollector = for_run(self.env, self.actor, cfg.seed)
        else:
            collector = ProcessCollector(
                partial(make_env, cfg.task, **cfg.training_env_overrides()),
                self.make_actor, self.actor, cfg.seed)
        if self._collector_rng is not None:
            collector.set_rng_state(self._collector_rng)
        return collector

    def run(self) -> Path:
        """Train to the budget. Each iteration collects one transition and runs the updates
        due: after it (inline collector), or while it is collected, for the previous
        transition (process collector, see mlpcpg.rl.collector)."""
        cfg, interval = self.config, self.interval
        bar = tqdm(total=cfg.steps, initial=self.step, disable=not self.progress,
                   desc=f"{cfg.configuration} seed {cfg.seed}", unit="step", smoothing=0.05)
        t0 = time.perf_counter() - self.wall_time
        self._session_start_step, self._session_start_time = self.step, self.wall_time
        self.collector = self._make_collector()
        try:
            while self.step < cfg.steps:
                self.collector.begin_step()
                if self.collector.concurrent:
                    self._learn_due()
                transition = self.collector.end_step()
                self._record(transition, interval)
                bar.update(1)
                if not self.collector.concurrent:
                    self._learn_due()
                if self.step % cfg.log_interval == 0:
                    self._log(time.perf_counter() - t0, bar, evaluate=self._evaluation_due())
                if transition.episode is not None:
                    self._count_episode(transition.episode)
                    if self._checkpoint_due(t0):
                        self._checkpoint(t0)
            bar.close()
            payload = self._checkpoint(t0)
        finally:
            self.close()
        self._finish(payload)
        return self.checkpoint_path

    def close(self) -> None:
        """End the collector and the simulations (the run is over, or failed)."""
        if self.collector is not None:
            self.collector.close()
        for env in (self.env, self.eval_env):
            if env is not None:
                env.close()

    def _checkpoint(self, t0: float) -> dict:
        self.wall_time = time.perf_counter() - t0
        payload = self.save()
        self.next_checkpoint = (self.step // self.config.checkpoint_interval + 1) * \
            self.config.checkpoint_interval
        return payload

    def _learn_due(self) -> None:
        if self.step > self.config.learning_starts:
            self._learn()

    def _learn(self) -> None:
        """The updates of this step; the actor's at every `policy_delay`-th update, counted
        from the step (so a resumed run delays as the uninterrupted one)."""
        sac = self.config.sac
        for k in range(sac.updates_per_step):
            batch = self.buffer.sample(sac.batch_size, self.generator)
            metrics = self.agent.update(
                batch, self.agent.draw_noise(sac.batch_size, self.generator),
                update_actor=(self.step * sac.updates_per_step + k) % sac.policy_delay == 0)
        self._log_update(dict(zip(metrics, torch.stack(list(metrics.values())).tolist(),
                                  strict=True)))


def train(config: TrainConfig, out: Path, resume: bool = False, progress: bool = True,
          overwrite: bool = False) -> Path:
    """Train one configuration and seed with `config.algo` (SAC, or rsl-rl's PPO) into `out`
    (continuing its checkpoint with `resume`; replacing a run there only with `overwrite`);
    returns the final checkpoint path."""
    if config.algo == "ppo":
        from mlpcpg.rl.ppo.train import train_ppo  # imports rsl-rl, and this module

        return train_ppo(config, out, resume=resume, progress=progress, overwrite=overwrite)
    return Trainer(config, out, resume=resume, progress=progress, overwrite=overwrite).run()
