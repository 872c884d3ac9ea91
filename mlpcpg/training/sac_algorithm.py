"""SAC as the training loop's algorithm, for one run: one environment step per iteration.

The actor's recurrent CPG state is carried from step to step and stored with each transition.
Each iteration collects one transition and runs the updates due (`updates_per_step`, once the
buffer holds more than `learning_starts` transitions): after it with the inline collector, or
while it is collected, for the previous transition, with the process collector
(mlpcpg.rl.collector). A checkpoint holds the networks, optimisers, replay buffer and random
streams; the collector's streams are saved between two episodes, so the loop checkpoints a
single run only there (`checkpoints_at_episode_ends`).

`record` and `log_update` are how a transition and an update's metrics enter a run's state,
here and in a group of runs (mlpcpg.training.group_sac_algorithm).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial

import numpy as np
import torch

from mlpcpg.contract import N_JOINTS
from mlpcpg.divergence import check_finite, check_finite_parameters
from mlpcpg.envs.jueying import make_env
from mlpcpg.policies.build import build_actor
from mlpcpg.rl.collector import Collector, ProcessCollector, Transition, for_run
from mlpcpg.rl.replay import ReplayBuffer
from mlpcpg.rl.sac import SAC
from mlpcpg.seeds import SEED_PLAN, seed_networks, stream_generator
from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.training.run_state import RunState

OPTIMISERS = ("actor_opt", "critic_opt", "alpha_opt")


def record(state: RunState, buffer: ReplayBuffer, transition: Transition) -> None:
    """Store one transition and its log values, and count the step."""
    check_finite(state.step, observation=float(np.sum(transition.next_obs)))
    buffer.add(obs=transition.obs, state=transition.state, action=transition.action,
               reward=transition.reward, next_obs=transition.next_obs,
               next_state=transition.next_state, done=float(transition.terminated))
    state.step += 1
    state.log("train/frequency", transition.frequency)
    for key, value in transition.reward_terms.items():
        state.log(key, value)


def log_update(state: RunState, metrics: dict[str, float]) -> None:
    """Log the metrics of the last update of a step; stop if a loss is not finite."""
    for key, value in metrics.items():
        state.log(key, value)
    check_finite(state.step, **{k: v for k, v in metrics.items() if k.startswith("loss/")})


class SingleSAC:
    """One SAC run of `config`: its env, agent, replay buffer and random streams (module
    docstring; the attributes are mlpcpg.training.loop.Algorithm's)."""

    steps_per_iteration = 1
    checkpoints_at_episode_ends = True
    row_at_end = False

    def __init__(self, config: TrainConfig):
        if config.algo != "sac":
            raise ValueError(f"SingleSAC trains train.algo = sac, got {config.algo!r}")
        if config.device != "cpu":
            raise ValueError(f"train.device {config.device} is for a group of runs: pass --seeds "
                             "(one seed makes a group of one)")
        self.config = config
        self.label = f"{config.configuration} seed {config.seed}"
        torch.set_num_threads(config.threads)
        torch.set_flush_denormal(True)
        seed_networks(config.seed)
        self.actor_spec = config.actor_spec()
        self.env = (make_env(config.task, **config.training_env_overrides())
                    if config.collector == "inline" else None)
        self.eval_env = make_env("forward", **config.env_overrides())
        make_actor = partial(build_actor, self.actor_spec)
        self.actor = make_actor()
        self.actors = [self.actor]
        self.agent = SAC(self.actor, self.actor_spec.obs_dim, N_JOINTS, config.sac,
                         frequency_loss=self.actor_spec.frequency_loss)
        self.buffer = ReplayBuffer(config.replay_capacity, self.actor_spec.obs_dim,
                                   self.actor.state_dim, N_JOINTS)
        self.generator = stream_generator(config.seed, "learner")  # minibatches, update noise
        self.collector: Collector | ProcessCollector = (
            for_run(self.env, self.actor, config.seed) if config.collector == "inline" else
            ProcessCollector(partial(make_env, config.task, **config.training_env_overrides()),
                             make_actor, self.actor, config.seed))
        self.updated = False

    def resume_changes(self, payload: dict) -> list[str]:
        return ["group size"] if "group_size" in payload else []

    def restore(self, payloads: Sequence[dict]) -> None:
        (payload,) = payloads
        self.agent.load_state_dict(payload["agent"])
        for name, state in payload["optimizers"].items():
            getattr(self.agent, name).load_state_dict(state)
        self.buffer.load_state_dict(payload["buffer"])
        torch.set_rng_state(payload["rng"]["networks"])
        self.generator.set_state(payload["rng"]["learner"])
        self.collector.set_rng_state(payload["rng"])
        if self.collector.concurrent:  # the child acts with the restored weights
            self.collector.publish()

    def iterate(self, states: Sequence[RunState]) -> list[tuple[float, int] | None]:
        (state,) = states
        self.collector.begin_step()
        if self.collector.concurrent:
            self._learn_due(state)
        transition = self.collector.end_step()
        record(state, self.buffer, transition)
        if not self.collector.concurrent:
            self._learn_due(state)
        return [transition.episode]

    def _learn_due(self, state: RunState) -> None:
        self.updated = state.step > self.config.learning_starts
        if self.updated:
            self._learn(state)

    def _learn(self, state: RunState) -> None:
        """The updates of this step; the actor's at every `policy_delay`-th update, counted
        from the step (so a resumed run delays as the uninterrupted one)."""
        sac = self.config.sac
        self.agent.scale_learning_rates(sac.learning_rate_scale(state.step, self.config.steps))
        for k in range(sac.updates_per_step):
            batch = self.buffer.sample(sac.batch_size, self.generator)
            metrics = self.agent.update(
                batch, self.agent.draw_noise(sac.batch_size, self.generator),
                update_actor=(state.step * sac.updates_per_step + k) % sac.policy_delay == 0)
        log_update(state, dict(zip(metrics, torch.stack(list(metrics.values())).tolist(),
                                   strict=True)))

    def payloads(self, states: Sequence[RunState]) -> list[dict]:
        check_finite_parameters(self.agent.state_dict(), states[0].step)
        return [{"agent": self.agent.state_dict(),
                 "optimizers": {name: getattr(self.agent, name).state_dict()
                                for name in OPTIMISERS},
                 "buffer": self.buffer.state_dict(),
                 "rng": {"seed_plan": SEED_PLAN, "networks": torch.get_rng_state(),
                         "learner": self.generator.get_state(), **self.collector.rng_state()}}]

    def close(self) -> None:
        self.collector.close()
        for env in (self.env, self.eval_env):
            if env is not None:
                env.close()
