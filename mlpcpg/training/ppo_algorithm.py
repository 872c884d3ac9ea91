"""rsl-rl's PPO as the training loop's algorithm: one `OnPolicyRunner.learn` iteration each.

An iteration is a rollout of `num_steps_per_env` steps in each of `num_envs` environments
(stepped by `workers` processes), then PPO's epochs over it: `steps_per_iteration` env steps.
The loop logs, evaluates and checkpoints at the first iteration boundary at or after each
multiple of its intervals, and the budget `steps` is rounded up to whole iterations (so the
last iteration always writes a row, `row_at_end`).

The run folder is a SAC run's: `metrics.csv` (per log interval: episode return and length,
every reward term, PPO's losses with eq. 4-6, learning rate, action std, frequency mean/std,
and at each evaluation `eval/*`), `best_policy.pt`, `checkpoint.pt` (actor, critic, optimiser,
learning rate, random streams, the loop's progress) and `policy.pt` (the actor, read by
`mlpcpg.checkpoint.load_policy` like SAC's). Their `train_config` is the shared TrainConfig
with `algo: ppo` and the PPO settings in `ppo` (its SAC-only fields unused).

Resume: `checkpoint.pt` is written at an iteration boundary, where episodes are still running;
their physics state is not saved, so a resumed run starts a new episode in every environment
(on the saved random streams). A resumed run is therefore deterministic but not identical to
one that was never stopped.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial

import torch

from mlpcpg.divergence import check_finite, check_finite_parameters
from mlpcpg.envs.jueying import make_env
from mlpcpg.envs.vec_env import JueyingVecEnv
from mlpcpg.rl.ppo.cpg_env import CPGStateEnv
from mlpcpg.rl.ppo.runner_config import make_runner, runner_config
from mlpcpg.seeds import SEED_PLAN, seed_networks, stream_generator, stream_seed
from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.training.run_state import RunState


class PPO:
    """One PPO run of `config`: its vectorised env and rsl-rl runner (module docstring; the
    attributes are mlpcpg.training.loop.Algorithm's)."""

    checkpoints_at_episode_ends = False
    row_at_end = True
    updated = True  # every iteration learns

    def __init__(self, config: TrainConfig):
        if config.algo != "ppo":
            raise ValueError(f"PPO trains train.algo = ppo, got {config.algo!r}")
        self.config, ppo = config, config.ppo
        self.label = f"{config.configuration} seed {config.seed} (ppo)"
        self.steps_per_iteration = ppo.steps_per_iteration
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
            self.runner = make_runner(self.env, runner_config(self.actor_spec, ppo))
            self.alg = self.runner.alg
            self.actors = [self.alg.get_policy().actor]
            self.eval_env = make_env("forward", **config.env_overrides())
        except BaseException:
            self.env.close()  # the worker processes
            raise

    def resume_changes(self, payload: dict) -> list[str]:
        return [] if payload.get("algo") == "ppo" else ["algo (not a PPO checkpoint)"]

    def restore(self, payloads: Sequence[dict]) -> None:
        (payload,) = payloads
        self.alg.load(payload["algorithm"], None, strict=True)  # models, optimiser, lr
        torch.set_rng_state(payload["rng"]["networks"])
        self.generator.set_state(payload["rng"]["cpg_start"])
        self.env.reset(payload["rng"]["envs"])  # new episodes (module docstring)

    def iterate(self, states: Sequence[RunState]) -> list[tuple[float, int] | None]:
        """One runner iteration; its env log (episode returns and lengths among it, counted
        here), losses, learning rate and action std into the run's state."""
        (state,) = states
        self.runner.learn(num_learning_iterations=1)
        state.step += self.steps_per_iteration
        for key, values in self.env.drain_log().items():
            state.interval[key].extend(values)
            if key == "train/episode_return":
                state.episodes += len(values)
        losses = {f"loss/{k}": v for k, v in self.alg.last_losses.items()}
        check_finite(state.step, **losses)
        for key, value in losses.items():
            state.log(key, value)
        state.log("learning_rate", self.alg.learning_rate)
        state.log("action_std", self.alg.get_policy().output_std.mean().item())
        return [None]

    def payloads(self, states: Sequence[RunState]) -> list[dict]:
        algorithm = self.alg.save()
        check_finite_parameters(algorithm["actor_state_dict"], states[0].step)
        return [{"algo": "ppo", "actor": self.actors[0].state_dict(), "algorithm": algorithm,
                 "rng": {"seed_plan": SEED_PLAN, "networks": torch.get_rng_state(),
                         "cpg_start": self.generator.get_state(),
                         "envs": self.env.env.rng_states()}}]

    def close(self) -> None:
        self.env.close()
        self.eval_env.close()
