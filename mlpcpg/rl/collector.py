"""Experience collection: the actor stepping the environment, in this process or beside it.

`Collector` runs the policy in the calling process and is what a serial training loop uses:
each transition is collected with the weights of the latest update.

`ProcessCollector` runs the same `Collector` in a child process, so that a training loop can
update the networks on one core while the child steps the physics on the other. The two
advance in lockstep, one environment step at a time: while the child collects transition t
with the weights published after the updates of step t - 1, the learner runs the updates of
step t - 1 (on the replay buffer up to transition t - 1), then publishes its weights once the
child has returned transition t. The staleness is therefore bounded and fixed: the acting
weights have seen the data up to transition t - 2 instead of t - 1, one environment step
(40 ms) behind the serial loop, and a run is as deterministic as the serial one. Both draw the
run's collector streams (`for_run`: action noise, initial CPG states, the env's, mlpcpg.seeds),
so that the two collectors differ only in the weights they act with.
"""

from __future__ import annotations

import multiprocessing
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from torch import nn

from mlpcpg.child_process import stop_child
from mlpcpg.policies.base import sample_squashed
from mlpcpg.seeds import stream_generator, stream_seed


@dataclass
class Transition:
    """One environment step as the replay buffer and the training log need it.

    `state` and `next_state` are the actor's recurrent (CPG) state before and after the step;
    `terminated` is the early-termination flag (not the time limit); `episode` holds
    (return, length in steps) when this step ended the episode by termination or time limit.
    """

    obs: np.ndarray
    state: np.ndarray
    action: np.ndarray
    reward: float
    next_obs: np.ndarray
    next_state: np.ndarray
    terminated: bool
    frequency: float  # [Hz] the CPG frequency the actor chose
    reward_terms: dict[str, float] = field(default_factory=dict)
    episode: tuple[float, int] | None = None


class Collector:
    """Steps `env` with `actor` (sampling from its tanh-Gaussian), resetting episodes as needed.

    `step` is `act`, the env step and `record`; where another process steps the environment
    (mlpcpg.rl.group_collector), `env` is None and the caller passes each episode's first
    observation to `begin_episode` and each env step's result to `record`.

    Random streams: action noise comes from `noise_generator`, initial CPG states from
    `generator`, and the environment's from its own `np_random` (seeded with `env_seed` at the
    first reset unless `env_seed` is None). `for_run` builds one with a run's streams.
    """

    concurrent = False

    def __init__(self, env, actor: nn.Module, generator: torch.Generator,
                 noise_generator: torch.Generator, env_seed: int | None):
        self.env, self.actor, self.generator = env, actor, generator
        self.noise_generator = noise_generator
        self.env_seed = env_seed  # where another process steps the env, it seeds it with this
        self._reset_seed = env_seed
        self._obs: np.ndarray | None = None
        self._state: torch.Tensor | None = None
        self._return, self._length = 0.0, 0

    def step(self) -> Transition:
        if self._obs is None:
            obs, _ = self.env.reset(seed=self._reset_seed)
            self._reset_seed = None
            self.begin_episode(obs)
        return self.record(*self.env.step(self.act()))

    @property
    def in_episode(self) -> bool:
        return self._obs is not None

    def begin_episode(self, obs: np.ndarray) -> None:
        """Start an episode at its first observation: draw the initial CPG state."""
        self._obs = obs
        self._state = self.actor.initial_state(1, self.generator)
        self._return, self._length = 0.0, 0

    def act(self) -> np.ndarray:
        """The action (12,) sampled for the current observation (kept for `record`)."""
        with torch.no_grad():
            self._out = self.actor(torch.as_tensor(self._obs).unsqueeze(0), self._state)
            noise = torch.randn(self._out.mean.shape, generator=self.noise_generator)
            action, _ = sample_squashed(self._out.mean, self._out.log_std, noise)
        self._action = action[0].numpy()
        return self._action

    def record(self, next_obs: np.ndarray, reward: float, terminated: bool, truncated: bool,
               info: dict[str, Any]) -> Transition:
        """The transition of the last `act`, given what the env step returned; the episode
        ends with it if it `terminated` or was `truncated`."""
        obs, state, out = self._obs, self._state, self._out
        self._return += reward
        self._length += 1
        transition = Transition(
            obs=obs, state=state[0].numpy(), action=self._action, reward=float(reward),
            next_obs=next_obs, next_state=out.next_state[0].numpy(), terminated=terminated,
            frequency=float(out.frequency[0, 0]),
            reward_terms={k: float(v) for k, v in info.items() if k.startswith("reward/")},
        )
        if terminated or truncated:
            transition.episode = (self._return, self._length)
            self._obs = None
        else:
            self._obs, self._state = next_obs, out.next_state
        return transition

    def episode_state(self) -> dict[str, Any]:
        """Where the running episode is (observation, CPG state, return and length so far),
        and the generators' states; None values outside an episode."""
        return {"obs": self._obs, "state": self._state, "return": self._return,
                "length": self._length, "generator": self.generator.get_state(),
                "noise_generator": self.noise_generator.get_state()}

    def set_episode_state(self, state: dict[str, Any]) -> None:
        """Continue from an `episode_state`."""
        self._obs, self._state = state["obs"], state["state"]
        self._return, self._length = state["return"], state["length"]
        self.generator.set_state(state["generator"])
        self.noise_generator.set_state(state["noise_generator"])

    # The lockstep interface of ProcessCollector: here collection happens at `end_step`.
    def begin_step(self) -> None:
        pass

    def end_step(self) -> Transition:
        return self.step()

    def rng_state(self) -> dict[str, Any]:
        """The collector's random streams, saved at an episode boundary."""
        return {"env": self.env.np_random.bit_generator.state,
                "env_lifetime_steps": self.env.unwrapped.lifetime_steps,
                "cpg_start": self.generator.get_state(),
                "action_noise": self.noise_generator.get_state()}

    def set_rng_state(self, state: dict[str, Any]) -> None:
        """Restore a state saved at an episode boundary; the next step starts an episode."""
        self.env.reset(seed=0)  # creates np_random; its state is replaced next
        self.env.np_random.bit_generator.state = state["env"]
        # the clock of the action filter's ramp (checkpoints before it: only runs without one)
        self.env.unwrapped.lifetime_steps = state.get("env_lifetime_steps", 0)
        self.generator.set_state(state["cpg_start"])
        self.noise_generator.set_state(state["action_noise"])
        self._reset_seed, self._obs = None, None

    def close(self) -> None:
        pass


def for_run(env, actor: nn.Module, run_seed: int) -> Collector:
    """A `Collector` drawing the collector streams of the run `run_seed` (mlpcpg.seeds)."""
    return Collector(env, actor, stream_generator(run_seed, "cpg_start"),
                     stream_generator(run_seed, "action_noise"), stream_seed(run_seed, "env"))


def _child_main(connection, make_env, make_actor, weights: torch.Tensor, seed: int) -> None:
    """The child process: a `Collector` whose actor parameters live in the shared `weights`."""
    torch.set_num_threads(1)
    torch.set_flush_denormal(True)
    actor = make_actor()
    torch.nn.utils.vector_to_parameters(weights, actor.parameters())  # views into `weights`
    collector = for_run(make_env(), actor, seed)
    try:
        while True:
            command, argument = connection.recv()
            if command == "step":
                connection.send(collector.step())
            elif command == "rng":
                connection.send(collector.rng_state())
            elif command == "set_rng":
                collector.set_rng_state(argument)
            elif command == "close":
                return
    except (EOFError, KeyboardInterrupt):  # the learner is gone
        return
    finally:
        collector.env.close()


class ProcessCollector:
    """A `Collector` in a child process, advancing in lockstep with the learner (module doc).

    `make_env` and `make_actor` are picklable callables building the child's environment and a
    freshly initialised actor of the learner's architecture; `actor` is the learner's, whose
    parameters `publish()` copies into the child's shared-memory copy.
    """

    concurrent = True

    def __init__(self, make_env, make_actor, actor: nn.Module, seed: int):
        self.actor = actor
        self._weights = torch.nn.utils.parameters_to_vector(actor.parameters()).detach()
        self._weights.share_memory_()
        context = multiprocessing.get_context("spawn")
        self._connection, child_end = context.Pipe()
        self._process = context.Process(
            target=_child_main, args=(child_end, make_env, make_actor, self._weights, seed),
            daemon=True, name="mlpcpg-collector")
        self._process.start()
        child_end.close()

    def begin_step(self) -> None:
        """Start collecting the next transition with the last published weights."""
        self._connection.send(("step", None))

    def end_step(self) -> Transition:
        """Wait for the transition begun by `begin_step`, then publish the learner's weights."""
        transition = self._receive()
        self.publish()
        return transition

    def publish(self) -> None:
        with torch.no_grad():
            self._weights.copy_(torch.nn.utils.parameters_to_vector(self.actor.parameters()))

    def rng_state(self) -> dict[str, Any]:
        """The child's random streams (`Collector.rng_state`)."""
        self._connection.send(("rng", None))
        return self._receive()

    def set_rng_state(self, state: dict[str, Any]) -> None:
        self._connection.send(("set_rng", state))

    def _receive(self):
        try:
            return self._connection.recv()
        except EOFError as e:
            raise RuntimeError(f"the collector process exited (exit code "
                               f"{self._process.exitcode}); see its error above") from e

    def close(self) -> None:
        stop_child(self._process, self._connection)
