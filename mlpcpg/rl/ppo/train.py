"""Training with rsl-rl's PPO: the run folder of mlpcpg/train.py, from an on-policy learner.

Each iteration is one `OnPolicyRunner.learn` iteration: a rollout of `num_steps_per_env` steps
in each of `num_envs` environments (stepped by `workers` processes), then PPO's epochs over it.
Between iterations the loop logs, evaluates and checkpoints on the env-step counts of
`TrainConfig` (`log_interval`, `eval_interval`, `checkpoint_interval`), each at the first
iteration boundary at or after a multiple; the budget `steps` is rounded up to whole iterations.

The run folder is that of the SAC trainer: `metrics.csv` (per log interval: episode return and
length, every reward term, PPO's losses with eq. 4-6, learning rate, action std, frequency
mean/std, and at each evaluation the deterministic walking check `eval/*` of
mlpcpg.evaluation.rollout.evaluate_walking; identical for the same config and seed),
`timing.csv` (wall-clock speed), `best_policy.pt`, `checkpoint.pt` (atomic: actor, critic,
optimiser, learning rate, random streams, logging state), and at the end `policy.pt` (the
actor, read by `mlpcpg.checkpoint.load_policy` like SAC's) and `run.json`. Their
`train_config` is the shared TrainConfig with `algo: ppo` and the PPO settings in `ppo` (its
SAC-only fields unused).

Resume: `checkpoint.pt` is written at an iteration boundary, where episodes are still running;
their physics state is not saved, so a resumed run starts a new episode in every environment
(on the saved random streams). A resumed run is therefore deterministic but not identical to
one that was never stopped.
"""

from __future__ import annotations

import time
from collections import defaultdict
from functools import partial
from pathlib import Path

import torch
from rsl_rl.runners import OnPolicyRunner
from tqdm import tqdm

from mlpcpg.checkpoint import save_checkpoint
from mlpcpg.divergence import DivergenceError, check_finite
from mlpcpg.envs.vec_env import JueyingVecEnv
from mlpcpg.provenance import git_commit, now_iso
from mlpcpg.rl.ppo.config import runner_config
from mlpcpg.rl.ppo.cpg_env import CPGStateEnv
from mlpcpg.run_folder import IntervalLog, RunFolder
from mlpcpg.seeds import SEED_PLAN, check_seed_plan, seed_networks, stream_generator, stream_seed
from mlpcpg.train_config import TrainConfig, make_env


def make_runner(env: CPGStateEnv, cfg: dict) -> OnPolicyRunner:
    """rsl-rl's OnPolicyRunner on `env` (no rsl-rl log folder), with the env bound to the
    actor the runner built, so that it advances the CPG state with the trained weights."""
    runner = OnPolicyRunner(env, cfg, log_dir=None, device="cpu")
    env.bind(runner.alg.get_policy().actor)
    return runner


class PPOTrainer(IntervalLog):
    """Owns the vectorised env, the runner and the logs of one run; `run()` trains."""

    def __init__(self, config: TrainConfig, out: Path, resume: bool = False,
                 progress: bool = True, overwrite: bool = False):
        if config.algo != "ppo":
            raise ValueError(f"PPOTrainer trains train.algo = ppo, got {config.algo!r}")
        ppo = config.ppo
        self.config, self.ppo, self.progress = config, ppo, progress
        self.folder = RunFolder(out, config, now_iso(), git_commit())
        self.checkpoint_path = self.folder.checkpoint
        torch.set_num_threads(config.threads)
        torch.set_flush_denormal(True)
        seed_networks(config.seed)  # also rsl-rl's action sampling
        self.actor_spec = config.actor_spec()
        self.generator = stream_generator(config.seed, "cpg_start")
        make_physics = partial(make_env, config.task, **config.training_env_overrides())
        physics = JueyingVecEnv(make_physics, ppo.num_envs, ppo.workers,
                                seed=stream_seed(config.seed, "env"))
        self.env = CPGStateEnv(physics, self.actor_spec, self.generator)
        try:
            self._build(resume, overwrite)
        except BaseException:
            self.env.close()  # the worker processes
            raise

    def _build(self, resume: bool, overwrite: bool) -> None:
        """The runner, the evaluation env and the logging state, restored when resuming."""
        config, ppo, overrides = self.config, self.ppo, self.config.env_overrides()
        self.runner = make_runner(self.env, runner_config(self.actor_spec, ppo))
        self.alg = self.runner.alg
        self.actor = self.alg.get_policy().actor
        self.eval_env = make_env("forward", **overrides)
        self.step = self.iteration = self.episodes = 0
        self.rows: list[dict] = []  # metrics.csv: deterministic for a given config and seed
        self.timing: list[dict] = []  # timing.csv: wall-clock speed
        self.interval: dict[str, list[float]] = defaultdict(list)  # values since the last row
        self.wall_time = 0.0
        self.best: dict | None = None  # step, walk_success_rate, distance_m of best_policy.pt
        self._session_start_step = self._session_start_time = 0
        payload = self.folder.start(resume, overwrite, config.configuration,
                                    extra_changes=lambda p: (
                                        [] if p.get("algo") == "ppo"
                                        else ["algo (not a PPO checkpoint)"]))
        if payload is not None:
            self._restore(payload)

    # ------------------------------------------------------------------ checkpointing
    def _payload(self) -> dict:
        return {
            "algo": "ppo", "train_config": self.config.to_dict(),
            "actor_spec": self.actor_spec.to_dict(),
            "actor": self.actor.state_dict(), "algorithm": self.alg.save(),
            "rng": {"seed_plan": SEED_PLAN, "networks": torch.get_rng_state(),
                    "cpg_start": self.generator.get_state(),
                    "envs": self.env.env.rng_states()},
            "progress": {"step": self.step, "iteration": self.iteration,
                         "episodes": self.episodes, "rows": self.rows, "timing": self.timing,
                         "interval": dict(self.interval), "wall_time": self.wall_time,
                         "started": self.folder.started, "best": self.best},
            "provenance": self.folder.provenance(),
        }

    def _checkpoint(self, t0: float) -> dict:
        """Write the rolling checkpoint, never over the last good one with broken weights."""
        self.wall_time = time.perf_counter() - t0
        for name, value in self.alg.save()["actor_state_dict"].items():
            if value.is_floating_point() and not torch.isfinite(value).all():
                raise DivergenceError(f"parameter {name} is not finite at step {self.step}; "
                                      "the run stopped, the last good checkpoint is kept")
        payload = self._payload()
        save_checkpoint(self.checkpoint_path, payload)
        return payload

    def _restore(self, payload: dict) -> None:
        check_seed_plan(payload["rng"], f"the checkpoint {self.checkpoint_path}")
        self.alg.load(payload["algorithm"], None, strict=True)  # models, optimiser, lr
        torch.set_rng_state(payload["rng"]["networks"])
        self.generator.set_state(payload["rng"]["cpg_start"])
        self.env.reset(payload["rng"]["envs"])  # new episodes (module docstring)
        progress = payload["progress"]
        self.step, self.iteration = progress["step"], progress["iteration"]
        self.episodes, self.rows, self.timing = \
            progress["episodes"], progress["rows"], progress["timing"]
        self.interval = defaultdict(list, progress["interval"])
        self.wall_time, self.folder.started, self.best = \
            progress["wall_time"], progress["started"], progress["best"]

    # ------------------------------------------------------------------ loop
    def run(self) -> Path:
        """Train to the budget; returns the checkpoint path."""
        cfg, per_iteration = self.config, self.ppo.steps_per_iteration
        bar = tqdm(total=cfg.steps, initial=self.step, disable=not self.progress,
                   desc=f"{cfg.configuration} seed {cfg.seed} (ppo)", unit="step",
                   smoothing=0.05)
        t0 = time.perf_counter() - self.wall_time
        self._session_start_step, self._session_start_time = self.step, self.wall_time
        try:
            while self.step < cfg.steps:
                self.runner.learn(num_learning_iterations=1)
                self.step += per_iteration
                self.iteration += 1
                bar.update(per_iteration)
                self._record()
                last = self.step >= cfg.steps
                if self._crossed(cfg.log_interval) or last:
                    self.episodes += len(self.interval.get("train/episode_return", []))
                    self._log(time.perf_counter() - t0, bar, evaluate=(
                        self._crossed(cfg.eval_interval) or last))
                if self._crossed(cfg.checkpoint_interval) and not last:
                    self._checkpoint(t0)
            bar.close()
            payload = self._checkpoint(t0)
        finally:
            self.env.close()
            self.eval_env.close()
        self.folder.finish(payload, self.rows, self.timing, self.step, self.episodes,
                           self.wall_time)
        return self.checkpoint_path

    def _crossed(self, every: int) -> bool:
        """Whether the last iteration reached or passed a multiple of `every` steps."""
        return self.step // every > (self.step - self.ppo.steps_per_iteration) // every

    def _record(self) -> None:
        """Take the iteration's env log and losses into the interval's values."""
        interval = self.interval
        for key, values in self.env.drain_log().items():
            interval[key].extend(values)
        losses = {f"loss/{k}": v for k, v in self.alg.last_losses.items()}
        check_finite(self.step, **losses)
        for key, value in losses.items():
            interval[key].append(value)
        interval["learning_rate"].append(self.alg.learning_rate)
        interval["action_std"].append(self.alg.get_policy().output_std.mean().item())


def train_ppo(config: TrainConfig, out: Path, resume: bool = False,
              progress: bool = True, overwrite: bool = False) -> Path:
    """Train one configuration and seed with rsl-rl's PPO (`config.algo` = "ppo", settings
    in `config.ppo`); returns the checkpoint path."""
    return PPOTrainer(config, out, resume=resume, progress=progress, overwrite=overwrite).run()

