"""K SAC runs of one configuration, their seeds apart, as the training loop's algorithm.

The runs' actors, critics, target critics and temperatures are stacked on a run axis
(mlpcpg.rl.ensemble) and updated by one batched SAC update; each run keeps its own
environment, replay buffer, random streams, and (the loop's) metrics, evaluations,
checkpoints, best policy and `policy.pt`, in a run folder of its own laid out as a single
run's, so evaluations and figures read it unchanged. The environments step in worker
processes while the learner updates (mlpcpg.rl.group_collector, with `collector: process`).

A run's numbers depend only on its own seed (and, in principle, the group size K). Nothing
couples the runs' values: their losses are summed, which leaves each run the gradient of its
own; Adam(W) and the Polyak step are elementwise and step each run's slice on its own; each run
draws the streams of its seed alone (mlpcpg.seeds), in the order a single run of the same seed
uses them. So a run of a group is the run trained alone: on the CPU with one learner
thread it is bit-identical (tests/test_group_train.py). K only sets the shapes of the batched
kernels, which might round otherwise on other hardware or with more threads (as threads can
change a single run's rounding).

Checkpoints may fall inside the runs' episodes (the collector replays the running ones on
resume), so the loop checkpoints a group at any step. A group resumes as a whole: every run
from a checkpoint at the same step written by a group of the same size.

`device: cuda` puts the stacked learner on the GPU; the runs then act and are evaluated on the
CPU with copies of their actors, refreshed after every step's updates (so they act as they would
with the learner on the CPU), and checkpoints and policy files hold CPU tensors.

What is measured and what is not (docs/performance.md): that a grouped run is bit-identical to
the same seed trained alone (CPU, one learner thread; tests/test_group_train.py), and its
throughput on the 2-core machine: a group of 6 reached 0.69x (one learner thread) and 0.67x
(two) the env steps per second of two single runs side by side on the idle machine
(tests/benchmarks/test_bench_group.py), 1.2x on a loaded one, so the pipeline trains one run per
job and no reference run was trained in a group. Not measured: the 2x target on a machine
with more cores, and `device: cuda`, which has never run on a GPU.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial

import torch

from mlpcpg.contract import N_JOINTS
from mlpcpg.divergence import DivergenceError, check_finite_parameters
from mlpcpg.envs.jueying import make_env
from mlpcpg.policies.build import build_actor
from mlpcpg.rl.ensemble import StackedSAC
from mlpcpg.rl.group_collector import GroupCollector
from mlpcpg.rl.replay import ReplayBuffer
from mlpcpg.rl.sac import SAC
from mlpcpg.seeds import SEED_PLAN, seed_networks, stream_generator
from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.training.run_state import RunState
from mlpcpg.training.sac_algorithm import log_update, record


class GroupSAC:
    """K runs of `config`, one per seed in `seeds` (module docstring; the attributes are
    mlpcpg.training.loop.Algorithm's). Run k draws the random streams of a single run of its
    seed: minibatches and update noise from its `learner` generator, and the collector streams
    (mlpcpg.rl.group_collector)."""

    steps_per_iteration = 1
    checkpoints_at_episode_ends = False
    row_at_end = False

    def __init__(self, config: TrainConfig, seeds: Sequence[int]):
        if config.algo != "sac":
            raise ValueError(f"a group of runs trains train.algo = sac, got {config.algo!r}")
        if config.action_filter_start:
            raise ValueError("train.action_filter_start: a group of runs does not keep the "
                             "ramp's clock across a resume; train such runs one per process")
        if config.device == "cuda" and not torch.cuda.is_available():
            raise ValueError("train.device cuda: torch finds no GPU here")
        self.config, self.seeds = config, list(seeds)
        self.label = f"{config.configuration} seeds {','.join(map(str, seeds))}"
        self.device = torch.device(config.device)
        torch.set_num_threads(config.threads)
        torch.set_flush_denormal(True)
        self.actor_spec = config.actor_spec()
        make_actor = partial(build_actor, self.actor_spec)
        agents = []
        for seed in seeds:
            seed_networks(seed)  # the networks of a single run of this seed
            agents.append(SAC(make_actor(), self.actor_spec.obs_dim, N_JOINTS, config.sac,
                              frequency_loss=self.actor_spec.frequency_loss).to(self.device))
        self.learner = StackedSAC(agents)
        self._published: list[torch.Tensor] = []  # the CPU copies of a GPU learner's actors
        if self.device.type == "cpu":
            self.actors = [agent.actor for agent in agents]  # views of the learner's weights
        else:
            self._published = [p.detach().cpu() for p in self.learner.actor.stacked]
            self.actors = [make_actor() for _ in agents]
            self.learner.actor.bind(self.actors, self._published)
        self.eval_env = make_env("forward", **config.env_overrides())
        obs_dim = self.actor_spec.obs_dim
        self.buffers = [ReplayBuffer(config.replay_capacity, obs_dim, actor.state_dim, N_JOINTS)
                        for actor in self.actors]
        self.generators = [stream_generator(seed, "learner") for seed in seeds]
        try:
            self.collector = GroupCollector(
                partial(make_env, config.task, **config.training_env_overrides()),
                self.actors, self.seeds, config.env_workers,
                concurrent=config.collector == "process")
        except BaseException:
            self.eval_env.close()
            raise
        self.updated = False

    def resume_changes(self, payload: dict) -> list[str]:
        size = payload.get("group_size", 1)
        return [] if size == len(self.seeds) else [f"group size ({size}, now {len(self.seeds)})"]

    def restore(self, payloads: Sequence[dict]) -> None:
        self.learner.load_run_states(payloads)
        self._publish()
        for buffer, generator, payload in zip(self.buffers, self.generators, payloads,
                                              strict=True):
            buffer.load_state_dict(payload["buffer"])
            generator.set_state(payload["rng"]["learner"])
        self.collector.set_state([payload["rng"]["collector"] for payload in payloads])

    def iterate(self, states: Sequence[RunState]) -> list[tuple[float, int] | None]:
        self.collector.begin_step()
        if self.collector.concurrent:
            self._learn_due(states)
        transitions = self.collector.end_step()
        for seed, state, buffer, transition in zip(self.seeds, states, self.buffers,
                                                   transitions, strict=True):
            _for_seed(seed, record, state, buffer, transition)
        if not self.collector.concurrent:
            self._learn_due(states)
        return [transition.episode for transition in transitions]

    def _learn_due(self, states: Sequence[RunState]) -> None:
        self.updated = states[0].step > self.config.learning_starts
        if self.updated:
            self._learn(states)

    def _learn(self, states: Sequence[RunState]) -> None:
        sac = self.config.sac
        self.learner.scale_learning_rates(sac.learning_rate_scale(states[0].step,
                                                                  self.config.steps))
        for _ in range(sac.updates_per_step):
            batches = [buffer.sample(sac.batch_size, generator)
                       for buffer, generator in zip(self.buffers, self.generators, strict=True)]
            noise = self.learner.draw_noise(sac.batch_size, self.generators)
            metrics = self.learner.update(
                {key: torch.stack([batch[key] for batch in batches]).to(self.device)
                 for key in batches[0]}, noise)
        self._publish()
        values = torch.stack(list(metrics.values())).T.tolist()  # (K, metrics)
        for seed, state, row in zip(self.seeds, states, values, strict=True):
            _for_seed(seed, log_update, state, dict(zip(metrics, row, strict=True)))

    def _publish(self) -> None:
        """Copy a GPU learner's actor weights to the acting actors (on the CPU they are the
        same tensors)."""
        if not self._published:
            return
        with torch.no_grad():
            for published, stacked in zip(self._published, self.learner.actor.stacked,
                                          strict=True):
                published.copy_(stacked)

    def payloads(self, states: Sequence[RunState]) -> list[dict]:
        """Each run's: its `learner` state (`StackedSAC.run_state`: a single run's `agent` and
        `optimizers`), replay buffer, streams and collection state, and the group size."""
        collector_states = self.collector.state()
        payloads = []
        for k, (seed, state) in enumerate(zip(self.seeds, states, strict=True)):
            learner = self.learner.run_state(k)
            _for_seed(seed, check_finite_parameters, learner["agent"], state.step)
            payloads.append({**learner, "buffer": self.buffers[k].state_dict(),
                             "rng": {"seed_plan": SEED_PLAN,
                                     "learner": self.generators[k].get_state(),
                                     "collector": collector_states[k]},
                             "group_size": len(self.seeds)})
        return payloads

    def close(self) -> None:
        """End the collector's workers and the evaluation simulation."""
        self.collector.close()
        self.eval_env.close()


def _for_seed(seed: int, check, *args) -> None:
    """Call `check(*args)`; a divergence names the run's seed."""
    try:
        check(*args)
    except DivergenceError as e:
        raise DivergenceError(f"seed {seed}: {e}") from e
