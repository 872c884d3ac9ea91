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
from functools import partial
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from mlpcpg.checkpoint import load_checkpoint, policy_payload, save_checkpoint
from mlpcpg.configurations import get_configuration
from mlpcpg.envs.jueying import OBS_DIM
from mlpcpg.evaluation.rollout import SELECTION_SEED, evaluate_walking
from mlpcpg.io import atomic_write_json, atomic_write_text
from mlpcpg.provenance import git_commit, now_iso, provenance
from mlpcpg.rl.collector import Collector, ProcessCollector, Transition
from mlpcpg.rl.replay import ReplayBuffer
from mlpcpg.rl.sac import SAC
from mlpcpg.train_config import RETIRED_KEYS, TrainConfig, make_env


class DivergenceError(RuntimeError):
    """A loss, parameter or observation became NaN or inf."""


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
        self.agent = SAC(self.actor, OBS_DIM, 12, config.sac,
                         frequency_loss=self.policy.frequency_loss)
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
        self._session_start_step, self._session_start_time = self.step, self.wall_time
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
        self._report_progress(elapsed, evaluated="eval/length_s" in row)

    def _report_progress(self, elapsed: float, evaluated: bool) -> None:
        """Write `progress.json` (what `mlpcpg status` tabulates) and, without a progress
        bar (as in a pipeline job's log), print one line per evaluation."""
        cfg = self.config
        session_steps = self.step - self._session_start_step
        session_time = elapsed - self._session_start_time
        speed = session_steps / session_time if session_time > 0 else math.nan
        last_eval = next((row for row in reversed(self.rows) if "eval/length_s" in row), None)
        record = progress_record(cfg, self.step, speed, last_eval)
        atomic_write_json(self.out / "progress.json", record)
        if not self.progress and (evaluated or self.step == cfg.steps):
            print(format_progress(record), flush=True)


#: Settings that may change between a run and its resumption: threads and PPO's worker count
#: (machine facts) and the budget `steps`, which a resumed run may extend (the first `steps` of
#: a run do not depend on its budget), but not cut below the checkpoint's step.
RESUMABLE_ACROSS = ("threads", "steps", "ppo.workers")


def _changed_settings(saved: dict, current: dict) -> list[str]:
    """Names of the settings (other than machine facts) that differ, e.g. ['steps']."""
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
    record = {"configuration": config.configuration, "seed": config.seed, "step": step,
              "steps": config.steps, "steps_per_s": round(steps_per_s, 2),
              "eta_s": round(eta, 1) if math.isfinite(eta) else None, "updated": now_iso()}
    if last_eval is not None:
        record.update({"eval_step": last_eval["step"],
                       "eval_survival_s": last_eval["eval/length_s"],
                       "eval_distance_m": last_eval["eval/distance_m"],
                       "eval_walk_rate": last_eval["eval/walk_success_rate"]})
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
    return text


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
    """Train one configuration and seed with `config.algo` (SAC, or rsl-rl's PPO); returns
    the final checkpoint path."""
    if config.algo == "ppo":
        from mlpcpg.rl.ppo.train import train_ppo  # imports rsl-rl, and this module

        return train_ppo(config, out, resume=resume, progress=progress)
    return Trainer(config, out, resume=resume, progress=progress).run()
