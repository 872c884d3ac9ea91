"""Experience collection for a group of K runs trained in one learner
(mlpcpg.training.group_sac_algorithm).

Each run acts in the learner's process with its own actor (its views of the stacked networks)
through its own `Collector`, with its own action-noise and CPG-state generators; the physics
of the K environments runs in `workers` processes (mlpcpg.envs.vec_env's blocks; 0: in the
learner's process). `begin_step` sends the K actions and `end_step` gathers the K transitions,
so with `concurrent` the learner updates while the workers step, in the lockstep of
mlpcpg.rl.collector.ProcessCollector: transition t of a run is collected with the weights
after the updates of step t - 1, which saw the data up to transition t - 2. How the envs are
spread over workers does not change any number.

Random streams of run k: the collector streams of a single run of its seed (mlpcpg.rl.collector
.for_run, mlpcpg.seeds): its environment's `np_random`, seeded with the run's `env` stream at
the first reset, and the generators of its initial CPG states and action noise.

Checkpoints may fall inside the runs' episodes: each run's state holds its running episode's
start (the seed, or its environment's random state before that reset) and its actions so far,
and `set_state` replays them in fresh environments, which reproduces the episode exactly (the
simulation is deterministic, and an episode does not depend on the ones before it); the replayed
observation is checked against the saved one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from torch import nn

from mlpcpg.envs.jueying import JueyingEnv
from mlpcpg.envs.vec_env import LocalBlock, WorkerBlock
from mlpcpg.rl.collector import Transition, for_run

#: One env step as a worker returns it: next observation, reward, terminated, truncated, the
#: reward terms, and for an episode that ended, (first observation of the next episode, the
#: environment's random state before that reset).
StepReply = tuple[np.ndarray, float, bool, bool, dict[str, float],
                  tuple[np.ndarray, dict] | None]


def _step(env: JueyingEnv, action: np.ndarray) -> StepReply:
    obs, reward, terminated, truncated, info = env.step(action)
    terms = {k: float(v) for k, v in info.items() if k.startswith("reward/")}
    reset = None
    if terminated or truncated:
        before = env.np_random.bit_generator.state
        reset = (env.reset()[0], before)
    return obs, reward, terminated, truncated, terms, reset


def _replay(env: JueyingEnv, start: dict[str, Any], actions: np.ndarray) -> np.ndarray:
    """Begin the episode `start` describes and apply `actions`; returns the observation."""
    if "seed" in start:
        obs = env.reset(seed=start["seed"])[0]
    else:
        env.np_random.bit_generator.state = start["rng"]
        obs = env.reset()[0]
    for i, action in enumerate(actions):
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            raise RuntimeError(f"a replayed episode ended at its action {i + 1} of "
                               f"{len(actions)}: the simulation is not deterministic")
    return obs


def serve(envs: Sequence[JueyingEnv], command: str, argument: Any) -> Any:
    """A worker's requests: "step" (argument: actions (k, 12); replies: `StepReply` each) and
    "replay" (argument: (start, actions) each; replies: the observation each reaches)."""
    if command == "step":
        return [_step(env, action) for env, action in zip(envs, argument, strict=True)]
    if command == "replay":
        return [_replay(env, *episode) for env, episode in zip(envs, argument, strict=True)]
    raise ValueError(f"unknown group collector request {command!r}")


class GroupCollector:
    """The K runs' collection (module docstring). `actors[k]` acts for run k, of seed
    `run_seeds[k]`; `make_env` is a picklable callable building one environment."""

    def __init__(self, make_env: Callable[[], JueyingEnv], actors: Sequence[nn.Module],
                 run_seeds: Sequence[int], workers: int, concurrent: bool):
        self.concurrent = concurrent
        self.collectors = [for_run(None, actor, seed)
                           for actor, seed in zip(actors, run_seeds, strict=True)]
        seeds = [collector.env_seed for collector in self.collectors]
        blocks = np.array_split(np.arange(len(seeds)), max(workers, 1))
        self._sizes = [len(block) for block in blocks]
        block_seeds = [[int(seeds[i]) for i in block] for block in blocks]
        self._blocks: list[LocalBlock | WorkerBlock] = (
            [LocalBlock(make_env, block_seeds[0], serve)] if workers == 0
            else [WorkerBlock(make_env, s, w, serve) for w, s in enumerate(block_seeds)])
        try:
            first = np.concatenate([block.recv()[1] for block in self._blocks])
        except BaseException:
            self.close()
            raise
        self._first_obs: list[np.ndarray | None] = list(first)  # of the episode to begin
        self._starts: list[dict[str, Any]] = [{"seed": int(seed)} for seed in seeds]
        self._actions: list[list[np.ndarray]] = [[] for _ in seeds]

    def begin_step(self) -> None:
        """Start every run's next environment step, with its actor's current weights."""
        actions = []
        for k, collector in enumerate(self.collectors):
            if not collector.in_episode:
                collector.begin_episode(self._first_obs[k])
                self._first_obs[k] = None
            actions.append(collector.act())
            self._actions[k].append(actions[-1])
        self._send("step", actions)

    def end_step(self) -> list[Transition]:
        """Wait for the steps begun by `begin_step`; returns each run's transition."""
        transitions = []
        for k, (obs, reward, terminated, truncated, terms, reset) in enumerate(self._receive()):
            transitions.append(self.collectors[k].record(obs, reward, terminated, truncated,
                                                         terms))
            if reset is not None:
                self._first_obs[k], rng = reset
                self._starts[k], self._actions[k] = {"rng": rng}, []
        return transitions

    def state(self) -> list[dict[str, Any]]:
        """Each run's collection state between two steps (for its checkpoint)."""
        return [{**collector.episode_state(), "first_obs": self._first_obs[k],
                 "episode_start": self._starts[k],
                 "episode_actions": np.array(self._actions[k], dtype=np.float32).reshape(-1, 12)}
                for k, collector in enumerate(self.collectors)]

    def set_state(self, states: Sequence[dict[str, Any]]) -> None:
        """Continue from `state()`: replay each run's running episode (module docstring)."""
        self._send("replay", [(s["episode_start"], s["episode_actions"]) for s in states])
        for k, (state, obs) in enumerate(zip(states, self._receive(), strict=True)):
            expected = state["obs"] if state["first_obs"] is None else state["first_obs"]
            if not np.array_equal(obs, expected):
                raise RuntimeError(f"run {k}'s replayed episode did not reach its saved "
                                   "observation: the simulation is not deterministic")
            self.collectors[k].set_episode_state(state)
            self._first_obs[k], self._starts[k] = state["first_obs"], state["episode_start"]
            self._actions[k] = list(state["episode_actions"])

    def _send(self, command: str, per_env: list) -> None:
        start = 0
        for block, size in zip(self._blocks, self._sizes, strict=True):
            block.send((command, per_env[start:start + size]))
            start += size

    def _receive(self) -> list:
        return [reply for block in self._blocks for reply in block.recv()]

    def close(self) -> None:
        for block in self._blocks:
            block.close()
        self._blocks = []
