"""Training loop: SAC on the quadruped with a stateless MLP-CPG (or baseline) actor.

The loop carries the actor's recurrent CPG state from step to step and stores it with each
transition. It logs per-interval metrics to `metrics.csv` (episode return, every reward term,
losses, temperature, frequency; identical for the same config and seed) and wall-clock speed to
`timing.csv`, evaluates the deterministic policy at intervals (keeping the actor of the best
evaluation as `best_policy.pt`: highest walk success rate, then distance), and writes an
atomic checkpoint (`checkpoint.pt`: networks, optimisers, replay buffer, RNG states) at the
first episode boundary after every `checkpoint_interval` steps, so a killed run resumes exactly
where the checkpoint left it. At the end it writes `policy.pt` (the actor only, small, what the
evaluations read) and `run.json` (provenance and wall time).
"""

from __future__ import annotations

import csv
import io
import math
import os
import sys
import time
from collections import defaultdict
from dataclasses import asdict, dataclass, field, fields
from functools import partial
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from mlpcpg.checkpoint import load_checkpoint, policy_payload, save_checkpoint
from mlpcpg.configurations import get_configuration
from mlpcpg.envs.config import TASKS, EnvConfig, InitDistribution
from mlpcpg.envs.jueying import OBS_DIM, JueyingEnv
from mlpcpg.evaluation.rollout import SELECTION_SEED, evaluate_walking
from mlpcpg.io import atomic_write_json, atomic_write_text
from mlpcpg.policies.mlp_cpg import (
    CPG_INITS,
    CPG_STARTS,
    INITIAL_AMPLITUDE,
    PHASE_FEATURES,
    XI_BOUND,
    check_initial_amplitude,
)
from mlpcpg.provenance import git_commit, now_iso, provenance
from mlpcpg.rl.collector import COLLECTORS, Collector, ProcessCollector, Transition
from mlpcpg.rl.replay import ReplayBuffer
from mlpcpg.rl.sac import SAC, SACConfig


class DivergenceError(RuntimeError):
    """A loss, parameter or observation became NaN or inf."""


@dataclass(frozen=True)
class TrainConfig:
    """One training run. Budgets are in environment (policy) steps of 0.04 s."""

    configuration: str = "adaptive-curve"  # see mlpcpg.configurations.CONFIGURATIONS
    seed: int = 0
    steps: int = 200_000  # environment steps
    task: str = "forward"  # "paper": section III-H distributions; "forward": 1 m/s forward
    learning_starts: int = 5_000  # steps collected with the initial policy before updates
    replay_capacity: int = 1_000_000
    log_interval: int = 1_000
    eval_interval: int = 10_000
    eval_episodes: int = 5
    checkpoint_interval: int = 10_000
    threads: int = 1
    cpg_init: str = "zero"  # MLP-CPG initial coupling/phase bias: "zero" or "trot"
    phase_features: str = "wrapped"  # MLP-CPG phase inputs: "wrapped" (paper) or "sincos"
    xi_bound: float = XI_BOUND  # [rad/s] MLP-CPG phase feedback bound
    cpg_start: str = "paper"  # MLP-CPG initial CPG state: "paper" (random phases) or "locked"
    initial_amplitude: float = INITIAL_AMPLITUDE  # MLP-CPG untrained hip/knee amplitude
    learn_coupling: bool = True  # MLP-CPG: train eps and phi (paper) or hold them at cpg_init
    filters: bool = True  # the Butterworth observation and action filters of Fig. 4
    collector: str = "inline"  # "process": collect beside the learner (mlpcpg.rl.collector)
    sac: SACConfig = field(default_factory=SACConfig)

    def __post_init__(self) -> None:
        get_configuration(self.configuration)
        if self.task not in TASKS:
            raise ValueError(f"unknown task {self.task!r}; allowed: {', '.join(TASKS)}")
        if self.collector not in COLLECTORS:
            raise ValueError(f"train.collector must be one of {', '.join(COLLECTORS)}, "
                             f"got {self.collector!r}")
        if self.phase_features not in PHASE_FEATURES:
            raise ValueError(f"train.phase_features must be one of {', '.join(PHASE_FEATURES)}, "
                             f"got {self.phase_features!r}")
        if isinstance(self.xi_bound, bool) or not isinstance(self.xi_bound, int | float) or \
                not (math.isfinite(self.xi_bound) and self.xi_bound > 0):
            raise ValueError(f"train.xi_bound must be a finite number > 0 [rad/s], got "
                             f"{self.xi_bound!r}")
        if self.cpg_init not in CPG_INITS:
            raise ValueError(f"train.cpg_init must be one of {', '.join(CPG_INITS)}, "
                             f"got {self.cpg_init!r}")
        if self.cpg_start not in CPG_STARTS:
            raise ValueError(f"train.cpg_start must be one of {', '.join(CPG_STARTS)}, "
                             f"got {self.cpg_start!r}")
        for name in ("learn_coupling", "filters"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"train.{name} must be true or false, got "
                                 f"{getattr(self, name)!r}")
        check_initial_amplitude(self.initial_amplitude, "train.initial_amplitude")
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("configuration", "task", "sac", "seed", "cpg_init", "phase_features",
                          "xi_bound", "collector", "cpg_start", "initial_amplitude",
                          "learn_coupling", "filters"):
                continue
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f"train.{f.name} must be an integer, got {value!r}")
            minimum = 0 if f.name == "learning_starts" else 1
            if value < minimum:
                raise ValueError(f"train.{f.name} must be >= {minimum}, got {value}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"train.seed must be an integer >= 0, got {self.seed!r}")

    def to_dict(self) -> dict:
        return asdict(self)

    def actor_options(self) -> dict:
        """The MLP-CPG actor's keyword options (see MLPCPGActor)."""
        return {name: getattr(self, name) for name in ACTOR_OPTIONS}

    def env_overrides(self) -> dict:
        """EnvConfig fields this run changes from the defaults (the filters)."""
        return {} if self.filters else {"observation_filter_hz": None, "action_filter_hz": None}

    @classmethod
    def from_dict(cls, data: dict) -> TrainConfig:
        """Build from plain data (a YAML/JSON config); unknown keys fail with their name."""
        data = dict(data)
        sac = dict(data.pop("sac", {}))
        for keys, where, allowed in ((data, "train", cls), (sac, "sac", SACConfig)):
            names = {f.name for f in fields(allowed)}
            unknown = sorted(set(keys) - names)
            if unknown:
                raise ValueError(f"unknown {where} config key(s) {unknown}; allowed: "
                                 f"{', '.join(sorted(names))}")
        return cls(**data, sac=SACConfig(**sac))


#: TrainConfig fields that are MLPCPGActor keyword options.
ACTOR_OPTIONS = ("cpg_init", "phase_features", "xi_bound", "cpg_start", "initial_amplitude",
                 "learn_coupling")


def make_env(task: str, **overrides) -> JueyingEnv:
    """The environment of `task`, with EnvConfig fields overridden (TrainConfig.env_overrides)."""
    return JueyingEnv(EnvConfig(init=InitDistribution.preset(task), **overrides))


def _check_finite(step: int, **values: float) -> None:
    for name, value in values.items():
        if not math.isfinite(value):
            raise DivergenceError(
                f"{name} became {value} at step {step}; the run stopped, the last good "
                f"checkpoint is kept"
            )


class Trainer:
    """Owns the env, agent, buffer and RNGs of one run; `run()` trains to the budget."""

    def __init__(self, config: TrainConfig, out: Path, resume: bool = False,
                 progress: bool = True):
        self.config, self.out, self.progress = config, Path(out), progress
        try:
            self.out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise PermissionError(f"output directory is not writable: {self.out} ({e})") from e
        if not os.access(self.out, os.W_OK):
            raise PermissionError(f"output directory is not writable: {self.out}")
        self.checkpoint_path = self.out / "checkpoint.pt"
        self.best_policy_path = self.out / "best_policy.pt"
        self.metrics_path = self.out / "metrics.csv"
        torch.set_num_threads(config.threads)
        torch.set_flush_denormal(True)
        torch.manual_seed(config.seed)
        self.policy = get_configuration(config.configuration)
        overrides = config.env_overrides()
        self.env = make_env(config.task, **overrides) if config.collector == "inline" else None
        self.eval_env = make_env("forward", **overrides)
        self.make_actor = partial(self.policy.make_actor, OBS_DIM, **config.actor_options())
        self.actor = self.make_actor()
        sac_config = SACConfig(**{**asdict(config.sac),
                                  "use_frequency_loss": self.policy.frequency_loss})
        self.agent = SAC(self.actor, OBS_DIM, 12, sac_config)
        self.buffer = ReplayBuffer(config.replay_capacity, OBS_DIM, self.actor.state_dim, 12)
        self.generator = torch.Generator().manual_seed(config.seed)
        self.step = 0
        self.episodes = 0
        self.rows: list[dict] = []  # metrics.csv: deterministic for a given config and seed
        self.timing: list[dict] = []  # timing.csv: wall-clock speed, differs between runs
        self.interval: dict[str, list[float]] = defaultdict(list)  # values since the last row
        self.started = now_iso()
        self.commit = git_commit()  # of the code this process runs
        self.wall_time = 0.0
        self.next_checkpoint = config.checkpoint_interval
        self.best: dict | None = None  # step, walk_success_rate, distance_m of best_policy.pt
        self.collector: Collector | ProcessCollector | None = None  # while run() runs
        self._collector_rng: dict | None = None  # the collector's, when resumed
        if resume and self.checkpoint_path.exists():
            payload = load_checkpoint(self.checkpoint_path, config.configuration)
            changed = _changed_settings(payload["train_config"], config.to_dict())
            if payload["progress"]["step"] > config.steps:
                changed.append("steps (below the checkpoint's step)")
            if changed:
                stale = self.checkpoint_path.with_name("checkpoint.stale.pt")
                self.checkpoint_path.replace(stale)
                print(f"mlpcpg train: {self.checkpoint_path} was written with other settings "
                      f"({', '.join(changed)}); moved to {stale.name}, starting afresh",
                      file=sys.stderr)
            else:
                self._restore(payload)

    # ------------------------------------------------------------------ checkpointing
    def _payload(self) -> dict:
        return {
            "train_config": self.config.to_dict(),
            "actor_type": self.policy.actor_type,
            "agent": self.agent.state_dict(),
            "optimizers": {name: getattr(self.agent, name).state_dict()
                           for name in ("actor_opt", "critic_opt", "alpha_opt")},
            "buffer": self.buffer.state_dict(),
            "rng": {"torch": torch.get_rng_state(), "generator": self.generator.get_state(),
                    **(self.collector.rng_state() if self.collector is not None
                       else self._collector_rng or {})},
            "progress": {"step": self.step, "episodes": self.episodes, "rows": self.rows,
                         "timing": self.timing, "interval": dict(self.interval),
                         "wall_time": self.wall_time, "next_checkpoint": self.next_checkpoint,
                         "started": self.started, "best": self.best},
            "provenance": provenance(self.config.to_dict(), self.config.seed, self.started,
                                     self.commit),
        }

    def save(self) -> dict:
        """Write the rolling checkpoint, never over the last good one with broken weights;
        returns what was written."""
        for name, value in self.agent.state_dict().items():
            if value.is_floating_point() and not torch.isfinite(value).all():
                raise DivergenceError(
                    f"parameter {name} is not finite at step {self.step}; the run stopped, "
                    "the last good checkpoint is kept"
                )
        payload = self._payload()
        save_checkpoint(self.checkpoint_path, payload)
        return payload

    def _restore(self, payload: dict) -> None:
        self.agent.load_state_dict(payload["agent"])
        for name, state in payload["optimizers"].items():
            getattr(self.agent, name).load_state_dict(state)
        self.buffer.load_state_dict(payload["buffer"])
        torch.set_rng_state(payload["rng"]["torch"])
        self.generator.set_state(payload["rng"]["generator"])
        self._collector_rng = payload["rng"]  # handed to the collector when the run starts
        progress = payload["progress"]
        self.step, self.episodes = progress["step"], progress["episodes"]
        # `timing` and `interval` were added to format version 1 during its development
        self.rows, self.timing = progress["rows"], progress.get("timing", [])
        self.interval = defaultdict(list, progress.get("interval", {}))
        self.wall_time, self.next_checkpoint = progress["wall_time"], progress["next_checkpoint"]
        self.started = progress["started"]
        self.best = progress.get("best")

    # ------------------------------------------------------------------ logging
    def _write_metrics(self) -> None:
        _write_csv(self.metrics_path, self.rows)
        _write_csv(self.out / "timing.csv", self.timing)

    # ------------------------------------------------------------------ loop
    def _make_collector(self) -> Collector | ProcessCollector:
        cfg = self.config
        if cfg.collector == "inline":
            collector: Collector | ProcessCollector = Collector(
                self.env, self.actor, self.generator, cfg.seed)
        else:
            collector = ProcessCollector(
                partial(make_env, cfg.task, **cfg.env_overrides()),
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
        self.collector = self._make_collector()
        try:
            while self.step < cfg.steps:
                self.collector.begin_step()
                if self.collector.concurrent:
                    self._learn_due(interval)
                transition = self.collector.end_step()
                self._record(transition, interval)
                bar.update(1)
                if not self.collector.concurrent:
                    self._learn_due(interval)
                if self.step % cfg.log_interval == 0:
                    self._log(interval, time.perf_counter() - t0, bar)
                if transition.episode is not None:
                    self.episodes += 1
                    interval["train/episode_return"].append(transition.episode[0])
                    interval["train/episode_length"].append(transition.episode[1])
                    if self.step >= self.next_checkpoint:
                        self._checkpoint(t0)
            bar.close()
            payload = self._checkpoint(t0)
        finally:
            self.collector.close()
        save_checkpoint(self.out / "policy.pt", policy_payload(payload))
        self._write_metrics()
        record = provenance(cfg.to_dict(), cfg.seed, self.started, self.commit)
        atomic_write_json(self.out / "run.json",
                          run_record(record, self.step, self.episodes, self.wall_time))
        return self.checkpoint_path

    def _record(self, transition: Transition, interval: dict[str, list[float]]) -> None:
        """Store one transition and its log values, and count the step."""
        _check_finite(self.step, observation=float(np.sum(transition.next_obs)))
        self.buffer.add(obs=transition.obs, state=transition.state, action=transition.action,
                        reward=transition.reward, next_obs=transition.next_obs,
                        next_state=transition.next_state, done=float(transition.terminated))
        self.step += 1
        interval["train/frequency"].append(transition.frequency)
        for k, v in transition.reward_terms.items():
            interval[k].append(v)

    def _checkpoint(self, t0: float) -> dict:
        self.wall_time = time.perf_counter() - t0
        payload = self.save()
        self.next_checkpoint = (self.step // self.config.checkpoint_interval + 1) * \
            self.config.checkpoint_interval
        return payload

    def _learn_due(self, interval: dict[str, list[float]]) -> None:
        if self.step > self.config.learning_starts:
            self._learn(interval)

    def _learn(self, interval: dict[str, list[float]]) -> None:
        cfg = self.config
        for _ in range(cfg.sac.updates_per_step):
            metrics = self.agent.update(self.buffer.sample(cfg.sac.batch_size, self.generator))
        values = torch.stack(list(metrics.values())).tolist()
        for k, v in zip(metrics, values, strict=True):
            interval[k].append(v)
        _check_finite(self.step, **{k: v for k, v in zip(metrics, values, strict=True)
                                    if k.startswith("loss/")})

    def _keep_best(self, report: dict[str, float], elapsed: float) -> None:
        """Write the actor as `best_policy.pt` if this evaluation beats every earlier one of
        the run (walk success rate first, then mean distance along the initial heading)."""
        score = (report["walk_success_rate"], report["distance_m"])
        if self.best is not None and score <= (self.best["walk_success_rate"],
                                               self.best["distance_m"]):
            return
        self.best = {"step": self.step, "walk_success_rate": score[0], "distance_m": score[1]}
        save_checkpoint(self.best_policy_path, policy_payload({
            "train_config": self.config.to_dict(), "actor_type": self.policy.actor_type,
            "actor": self.actor.state_dict(),
            "provenance": provenance(self.config.to_dict(), self.config.seed, self.started,
                                     self.commit),
            "progress": {"step": self.step, "wall_time": elapsed},
        }))

    def _log(self, interval: dict[str, list[float]], elapsed: float, bar: tqdm) -> None:
        cfg = self.config
        self.timing.append({"step": self.step, "wall_time_s": round(elapsed, 2),
                            "steps_per_s": round(self.step / max(elapsed, 1e-9), 2)})
        row: dict[str, float | int | str] = {"step": self.step, "episodes": self.episodes}
        for k, v in interval.items():
            row[k] = float(np.mean(v))
        if "train/frequency" in interval:
            row["train/frequency_std"] = float(np.std(interval["train/frequency"]))
        if self.step % cfg.eval_interval == 0 or self.step == cfg.steps:
            report = evaluate_walking(self.actor, self.eval_env, cfg.eval_episodes,
                                      seed=SELECTION_SEED + cfg.seed)
            row.update({f"eval/{k}": v for k, v in report.items()})
            self._keep_best(report, elapsed)
        interval.clear()
        self.rows.append(row)
        self._write_metrics()
        bar.set_postfix({k.split("/")[-1]: f"{row[k]:.2f}" for k in
                         ("train/episode_return", "eval/distance_m") if k in row})


#: Settings that may change between a run and its resumption: threads (a machine fact) and the
#: budget `steps`, which a resumed run may extend (the first `steps` of a run do not depend on
#: its budget), but not cut below the checkpoint's step.
RESUMABLE_ACROSS = ("threads", "steps")


def _changed_settings(saved: dict, current: dict) -> list[str]:
    """Names of the settings (other than machine facts) that differ, e.g. ['steps']."""
    def flat(d: dict, prefix: str = "") -> dict:
        out = {}
        for k, v in d.items():
            out.update(flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {prefix + k: v})
        return out
    # a setting added after the checkpoint was written reads as its default
    a, b = {**flat(TrainConfig().to_dict()), **flat(saved)}, flat(current)
    return sorted(k for k in a.keys() | b.keys()
                  if k not in RESUMABLE_ACROSS and a.get(k) != b.get(k))


def run_record(provenance_record: dict, steps: int, episodes: int, wall_time_s: float) -> dict:
    """What `run.json` holds: the run's provenance and how far it got."""
    return {**provenance_record, "steps": steps, "episodes": episodes,
            "wall_time_s": wall_time_s}


def export_policy(checkpoint: Path, out: Path) -> Path:
    """Write the actor of a training checkpoint as a small `policy.pt` (what evaluations read),
    with the checkpoint's config, provenance and step; beside it, when `out` is in another
    folder, the checkpoint's `metrics.csv` and `timing.csv` rows up to that step and its
    `run.json`, so that folder reads as a run folder (figures' learning curves)."""
    payload = load_checkpoint(checkpoint)
    if "agent" not in payload:
        raise ValueError(f"{checkpoint} is not a training checkpoint (it holds no agent)")
    save_checkpoint(out, policy_payload(payload))
    progress = payload["progress"]
    folder = Path(out).parent
    if folder.resolve() != Path(checkpoint).resolve().parent:
        _write_csv(folder / "metrics.csv", progress["rows"])
        _write_csv(folder / "timing.csv", progress.get("timing", []))
        atomic_write_json(folder / "run.json", run_record(
            payload["provenance"], progress["step"], progress["episodes"],
            progress["wall_time"]))
    return Path(out)


def _write_csv(path: Path, rows: list[dict]) -> None:
    keys: list[str] = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=keys)
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())


def train(config: TrainConfig, out: Path, resume: bool = False, progress: bool = True) -> Path:
    """Train one configuration and seed; returns the final checkpoint path."""
    return Trainer(config, out, resume=resume, progress=progress).run()
