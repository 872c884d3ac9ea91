"""rsl-rl's `VecEnv` contract over N PyBullet `JueyingEnv`s stepped in worker processes.

The N environments are split into `workers` contiguous blocks, one block per process, so that
each core steps several worlds per message (one env step is about 1.8 ms of physics; a message
costs tens of microseconds). `step` writes every worker's block of actions into memory it shares
with that worker (`StepArrays`) and signals all workers before it gathers their results, so the
workers step their worlds at the same time and no step's arrays are pickled (that took about a
fifth of the caller's 1.4 ms per step of 16 envs). `workers=0` steps all environments in the
calling process (same results, for tests and debugging).

Contract (rsl_rl.env.VecEnv, rsl-rl-lib 5.5):
* observations: a TensorDict with one group, "policy", (N, 36) float32, or (N, 60) where the
  env observes its action filter (see envs/jueying.py);
* `step(actions)`: actions (N, 12) in [-1, 1] (the env's normalised joint targets); returns the
  observations after the step, rewards (N,) float32, dones (N,) long, and extras;
* auto-reset: an environment whose episode ended (termination or time limit) is reset inside
  the same `step`, and the observation returned for it is the first of its next episode;
* extras["time_outs"] (N,) bool: the episode ended by the time limit and not by a termination
  (rsl-rl bootstraps these with the value of the state);
* extras["log"]: each reward term of Table V (`reward/<name>`, weighted as summed into the
  reward) and the action-rate term (0 unless the env weights it) per env, (N,), and for the
  episodes that ended this step their return and length [steps] (`train/episode_return`,
  `train/episode_length`); rsl-rl's logger averages each key.

The time limit is taken from `episode_length_buf` (steps of the running episode), so the
runner's `init_at_random_ep_len` shortens the first episodes as rsl-rl intends; with the buffer
untouched it coincides with the env's own truncation at `EnvConfig.max_episode_steps`.

Random streams: environment i is seeded with `seed + i` at its first reset and continues on its
own generator, so the results do not depend on how the environments are split over workers.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from mlpcpg.child_process import stop_child
from mlpcpg.contract import OBS_DIM_WITH_ACTION_FILTER
from mlpcpg.envs.jueying import N_JOINTS, JueyingEnv
from mlpcpg.envs.rewards import EXTRA_TERM_KEYS, REWARD_TERMS

#: The extras["log"] keys of the reward terms, in the order the workers send them.
REWARD_KEYS = (*(f"reward/{name}" for name in REWARD_TERMS), *EXTRA_TERM_KEYS)
#: The observation groups of a step: the env's observations, and the CPG state that PPO's
#: env wrapper adds (mlpcpg.rl.ppo.cpg_env), named here so the PPO models need not import it.
OBS_GROUP = "policy"
STATE_GROUP = "cpg_state"
#: Columns of a block's step reply (`_step_envs`): the observation last, in room for the
#: largest one (mlpcpg.contract), its first `obs_dim` columns used.
REWARD_COLUMN, TERMINATED_COLUMN, TRUNCATED_COLUMN = 0, 1, 2
TERM_COLUMNS = slice(3, 3 + len(REWARD_KEYS))
OBS_START = TERM_COLUMNS.stop
STEP_COLUMNS = OBS_START + OBS_DIM_WITH_ACTION_FILTER
STEP = "step-shared"  # a request name of its own: servers may have a "step" too
STEP_MESSAGE = (STEP, None)

EnvFactory = Callable[[], JueyingEnv]
#: Carries out one request (command, argument) on a block of environments; returns the reply.
Server = Callable[[Sequence[JueyingEnv], str, Any], Any]


def _reset_envs(envs: Sequence[JueyingEnv], seeds: Sequence[int | None]) -> np.ndarray:
    return np.stack([env.reset(seed=seed)[0] for env, seed in zip(envs, seeds, strict=True)])


def _step_envs(envs: Sequence[JueyingEnv], actions: np.ndarray, time_limit: np.ndarray,
               rows: np.ndarray) -> None:
    """Step a block of environments once, resetting those whose episode ended.

    Writes one row per env into `rows` (k, STEP_COLUMNS): the reward, terminated and truncated
    (by the time limit, not terminated) as 0 / 1, the weighted reward terms, and the
    observation (the next episode's first where an episode ended) from OBS_START on."""
    for i, env in enumerate(envs):
        obs, reward, term, trunc, info = env.step(actions[i])
        ended = term or trunc or time_limit[i]
        if ended:
            obs = env.reset()[0]
        rows[i, OBS_START:OBS_START + obs.shape[0]] = obs
        rows[i, REWARD_COLUMN] = reward
        rows[i, TERMINATED_COLUMN] = term
        rows[i, TRUNCATED_COLUMN] = ended and not term
        rows[i, TERM_COLUMNS] = [info[key] for key in REWARD_KEYS]


def _serve(envs: Sequence[JueyingEnv], command: str, argument: Any) -> Any:
    """Carry out one request other than a step on a block of environments; returns the reply."""
    if command == "reset":  # argument: np_random states to restore, or None
        if argument is not None:
            for env, state in zip(envs, argument, strict=True):
                env.np_random.bit_generator.state = state
        return _reset_envs(envs, [None] * len(envs))
    if command == "rng":
        return [env.np_random.bit_generator.state for env in envs]
    raise ValueError(f"unknown vec-env request {command!r}")


class StepArrays:
    """A block's step input, (k, N_JOINTS + 1): the actions and the time-limit flag, and its
    output, (k, STEP_COLUMNS) (`_step_envs`), in memory that a worker process can share, so
    that a step's arrays are never pickled: the messages only say "step" and "done"."""

    def __init__(self, envs: int, context=None):
        shared = (context or multiprocessing.get_context("spawn")).RawArray
        self.buffers = (shared("d", envs * (N_JOINTS + 1)), shared("d", envs * STEP_COLUMNS))
        self.attach()

    def attach(self) -> None:
        """The numpy views of the buffers (again in the worker, after unpickling)."""
        inputs, self.rows = (np.frombuffer(buffer).reshape(-1, width) for buffer, width in
                             zip(self.buffers, (N_JOINTS + 1, STEP_COLUMNS), strict=True))
        self.actions, self.time_limit = inputs[:, :N_JOINTS], inputs[:, N_JOINTS]

    def __getstate__(self) -> dict:
        return {"buffers": self.buffers}

    def __setstate__(self, state: dict) -> None:
        self.buffers = state["buffers"]
        self.attach()

    def step(self, envs: Sequence[JueyingEnv]) -> None:
        _step_envs(envs, self.actions, self.time_limit, self.rows)


def _worker_main(connection, make_env: EnvFactory, seeds: list[int], serve: Server,
                 arrays: StepArrays) -> None:
    """A worker process: owns one block of environments and serves requests on it."""
    envs = [make_env() for _ in seeds]
    try:
        connection.send((envs[0].config, _reset_envs(envs, seeds)))
        while True:
            command, argument = connection.recv()
            if command == "close":
                return
            if command == STEP:  # the arrays are in shared memory
                arrays.step(envs)
                connection.send(None)
            else:
                connection.send(serve(envs, command, argument))
    except (EOFError, KeyboardInterrupt):  # the parent is gone
        return
    finally:
        for env in envs:
            env.close()


class LocalBlock:
    """A block of environments in the calling process, with the worker's interface.

    Every block answers first with (EnvConfig, first observations after a reset with `seeds`),
    then one reply per request `send`s it, from `serve` (default: the VecEnv's requests).
    `send_step` and `recv_step` step the block through its `StepArrays`."""

    def __init__(self, make_env: EnvFactory, seeds: list[int], serve: Server = _serve):
        self.envs, self._serve = [make_env() for _ in seeds], serve
        self.arrays = StepArrays(len(seeds))
        self._reply: Any = (self.envs[0].config, _reset_envs(self.envs, seeds))

    def send(self, message: tuple[str, Any]) -> None:
        self._reply = self._serve(self.envs, *message)

    def recv(self) -> Any:
        return self._reply

    def send_step(self, actions: np.ndarray, time_limit: np.ndarray) -> None:
        self.arrays.actions[:], self.arrays.time_limit[:] = actions, time_limit
        self.arrays.step(self.envs)

    def recv_step(self) -> np.ndarray:
        """The step's rows (`_step_envs`), valid until the next step."""
        return self.arrays.rows

    def close(self) -> None:
        for env in self.envs:
            env.close()


class WorkerBlock:
    """A block of environments in a child process (spawned: no inherited PyBullet state), with
    `LocalBlock`'s interface; `serve` must be a module-level function (it is pickled)."""

    def __init__(self, make_env: EnvFactory, seeds: list[int], index: int,
                 serve: Server = _serve):
        context = multiprocessing.get_context("spawn")
        self.arrays = StepArrays(len(seeds), context)
        self._connection, child_end = context.Pipe()
        self._process = context.Process(target=_worker_main,
                                        args=(child_end, make_env, seeds, serve, self.arrays),
                                        daemon=True, name=f"mlpcpg-vec-env-{index}")
        self._process.start()
        child_end.close()

    @property
    def pid(self) -> int:
        return self._process.pid

    def send(self, message: tuple[str, Any]) -> None:
        self._connection.send(message)

    def recv(self) -> Any:
        try:
            return self._connection.recv()
        except EOFError as e:
            self._process.join(timeout=5)
            raise RuntimeError(f"vec-env worker {self._process.name} exited (exit code "
                               f"{self._process.exitcode}); see its error above") from e

    def send_step(self, actions: np.ndarray, time_limit: np.ndarray) -> None:
        self.arrays.actions[:], self.arrays.time_limit[:] = actions, time_limit
        self.send(STEP_MESSAGE)

    def recv_step(self) -> np.ndarray:
        """The step's rows (`_step_envs`), valid until the next step."""
        self.recv()
        return self.arrays.rows

    def close(self) -> None:
        stop_child(self._process, self._connection)


class JueyingVecEnv(VecEnv):
    """N quadruped environments behind rsl-rl's VecEnv (module docstring: the contract).

    Args:
        make_env: picklable callable building one environment (e.g. a functools.partial of
            mlpcpg.envs.jueying.make_env); called once per environment, in its worker.
        num_envs: N.
        workers: processes stepping the environments (0: the calling process).
        seed: environment i is seeded with seed + i at its first reset.
    """

    num_actions = N_JOINTS
    device = "cpu"

    def __init__(self, make_env: EnvFactory, num_envs: int, workers: int = 2, seed: int = 0):
        if not (isinstance(num_envs, int) and num_envs >= 1):
            raise ValueError(f"num_envs must be an int >= 1, got {num_envs!r}")
        if not (isinstance(workers, int) and 0 <= workers <= num_envs):
            raise ValueError(f"workers must be an int in [0, num_envs={num_envs}], got "
                             f"{workers!r}")
        self.num_envs = num_envs
        ids = np.array_split(np.arange(num_envs), max(workers, 1))
        self._sizes = [len(block) for block in ids]
        seeds = [[seed + int(i) for i in block] for block in ids]
        self._blocks: list[LocalBlock | WorkerBlock] = (
            [LocalBlock(make_env, seeds[0])] if workers == 0
            else [WorkerBlock(make_env, s, w) for w, s in enumerate(seeds)])
        try:
            replies = [block.recv() for block in self._blocks]
        except BaseException:
            self.close()
            raise
        self.cfg = replies[0][0]  # the EnvConfig of every environment
        self.max_episode_length = self.cfg.max_episode_steps
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long)
        self._obs = torch.from_numpy(np.concatenate([obs for _, obs in replies]))
        self._obs_columns = slice(OBS_START, OBS_START + self._obs.shape[1])
        self._return = torch.zeros(num_envs, dtype=torch.float64)  # of the running episodes

    def get_observations(self) -> TensorDict:
        return TensorDict({OBS_GROUP: self._obs}, batch_size=[self.num_envs])

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        actions = actions.detach().to("cpu", torch.float64).numpy()
        if actions.shape != (self.num_envs, self.num_actions):
            raise ValueError(f"actions must have shape ({self.num_envs}, {self.num_actions}), "
                             f"got {actions.shape}")
        time_limit = (self.episode_length_buf + 1 >= self.max_episode_length).numpy()
        start = 0
        for block, size in zip(self._blocks, self._sizes, strict=True):
            block.send_step(actions[start:start + size], time_limit[start:start + size])
            start += size
        rows = torch.from_numpy(np.concatenate([block.recv_step() for block in self._blocks]))
        self._obs = rows[:, self._obs_columns].float()
        rewards = rows[:, REWARD_COLUMN]
        truncated = rows[:, TRUNCATED_COLUMN].bool()
        dones = rows[:, TERMINATED_COLUMN].bool() | truncated
        self.episode_length_buf += 1
        self._return += rewards
        log = dict(zip(REWARD_KEYS, rows[:, TERM_COLUMNS].float().unbind(1), strict=True))
        if dones.any():
            log["train/episode_return"] = self._return[dones].float()
            log["train/episode_length"] = self.episode_length_buf[dones].float()
            self._return[dones] = 0.0
            self.episode_length_buf[dones] = 0
        extras = {"time_outs": truncated, "log": log}
        return self.get_observations(), rewards.float(), dones.long(), extras

    def reset(self, rng_states: list[dict] | None = None) -> TensorDict:
        """Start a new episode in every environment (on the generators `rng_states`, as
        returned by `rng_states()`, when given); returns the first observations."""
        start = 0
        for block, size in zip(self._blocks, self._sizes, strict=True):
            block.send(("reset", None if rng_states is None else rng_states[start:start + size]))
            start += size
        self._obs = torch.from_numpy(np.concatenate([block.recv() for block in self._blocks]))
        self.episode_length_buf.zero_()
        self._return.zero_()
        return self.get_observations()

    @property
    def worker_pids(self) -> list[int]:
        """Process ids of the workers (none with workers=0), e.g. to pin them to cores."""
        return [block.pid for block in self._blocks if isinstance(block, WorkerBlock)]

    def rng_states(self) -> list[dict]:
        """Each environment's np_random state, in environment order (for checkpoints)."""
        for block in self._blocks:
            block.send(("rng", None))
        return [state for block in self._blocks for state in block.recv()]

    def close(self) -> None:
        for block in self._blocks:
            block.close()
        self._blocks = []

    def __enter__(self) -> JueyingVecEnv:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
