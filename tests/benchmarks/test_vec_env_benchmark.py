"""Environment steps per second of the vectorised env on 2 worker processes, against one env
stepped in this process on one core, measured in the same run.

Target: at least 1.7x (two cores, less the cost of the messages and of the slowest worker).
"One core" is meant literally: the single env runs pinned to core 0 and worker w to core w, so
that on a machine where other jobs keep the cores busy each of our processes shares its core
alike (unpinned, the single env would float and take more than one core's share, and the
workers, stepping in lockstep, would wait for whichever the scheduler slowed). Both rates are
timed in interleaved rounds (single, vectorised, single, ...) and the medians compared, so that
a change in the machine's load during the run hits both alike. The workers' start-up (spawning,
imports) is not counted. On a loaded machine the ratio is lower than on an idle one; the
numbers reported with the project say which.

Measured when this benchmark was written (2026-12-15), with both cores busy with two training
runs (load average 4.2): one env 444 env steps/s, the vectorised env 401 env steps/s, 0.90x
(a first run, before the pinning, gave 501 and 463 env steps/s, 0.92x).
On the same machine at the same time, two independent single-env processes pinned to the two
cores stepped 277 and 262 steps/s against 545 for one alone: the cores gave two processes of
ours together no more than one, so the target could not be checked there. What that run does
bound is the cost of the vectorised env itself: at most about 10 % of one env's stepping rate
(0.90x against the 1.0x those cores allowed two processes).
On the idle machine (2026-12-16, load average 0.4): one env 519 env steps/s, 16 envs on 2
workers 829 env steps/s, 1.60x: short of the 1.7x target.
Again on the nearly idle machine (2026-12-16, 07:02, load average 3 from jobs just ended):
one env 504 env steps/s, 16 envs on 2 workers 831, 1.65x; the ceiling of
`test_two_independent_envs_bound_the_vectorised_env` in the same session: two independent
envs on the two cores 951 env steps/s against 506 alone, 1.88x. The cores allow more than the
target; the vectorised env itself costs about 12 % of that ceiling (1.65 / 1.88).
After the step arrays moved to shared memory (`StepArrays`), on the machine just left idle
(2026-12-16, 11:43, load average 0.7 decaying from 2): one env 480 / 495 env steps/s, 16 envs
on 2 workers 672 (1.40x), 64 envs 751 (1.52x); ceiling in the same run 1.92x: short of the
target. Minutes later, with two training runs on the cores, the pickled-message version
(`cc2af67`) and this one one after the other: 0.96x against 1.27x (16 envs) and 1.37x (64
envs), so shared memory helps and the idle-machine numbers vary from day to day (1.65x for
the pickled version on 2026-12-16 07:02). Round-robin stepping of 8 worlds in one process ran
at 0.84x of one world's rate (32 worlds: 0.95x) on the loaded machine: the cost of many worlds
per process is a candidate for the rest of the gap, not yet measured on an idle machine.
First thing in a session, nothing else running (2026-12-16, 16:46, load average 1.1 decaying):
16 envs 1.42x (514 / 732 env steps/s), 64 envs 1.59x, ceiling 2.06x; round-robin of 8 / 32
worlds in one process 1.02x / 0.98x, so many worlds per process cost nothing on an idle core.
Minutes later, with the two trainings stopped (SIGSTOP): 1.47x / 1.47x, ceiling 1.95x. Where a
step's time goes (16 envs, 2 workers, timed inside the workers and in the caller): the workers'
stepping is 95-97 % of the step (2.0-2.1 ms per env step against 1.86-1.95 ms for one env
alone: the two cores slow each other by 5-10 %), the caller's own work (actions in, rows out,
the TensorDict) 0.7 ms of 17-18 ms, the messages about 0.3 ms. The rest is the lockstep: a
step lasts as long as its slower worker, and on this virtual machine the two cores' speeds
differ from minute to minute (the same script, run twice in a row, gave 1.24x and 1.62x; 16
envs on 4 or 64 on 8 unpinned workers, left to the scheduler to balance, gave 1.09-1.49x). The
ceiling test adds the two processes' rates, each over its own span, so a slow core costs it
only its own share: the lockstep env cannot reach it. The 1.7x target is met in some runs
(1.67x, 1.72x) and missed in most; it is not met reliably on this machine. Tried the same
day, trainings paused, interleaved in one script: the caller stepping one block itself beside
one worker (no worker sharing the caller's core, one message fewer) against two workers:
1.71x / 1.67x, 1.60x / 1.55x, 1.64x / 1.56x (16 envs), 1.79x / 1.77x (64 envs): a gain of
0.02-0.08x, within the run-to-run spread; not adopted.
"""

import os
import statistics
import time
from functools import partial

import numpy as np
import pytest
import torch

from mlpcpg import robot
from mlpcpg.envs.jueying import make_env
from mlpcpg.envs.vec_env import JueyingVecEnv, WorkerBlock

pytestmark = pytest.mark.benchmark

WORKERS = 2
SINGLE_STEPS, VEC_ENV_STEPS, ROUNDS = 160, 320, 5  # env steps per round
TARGET = 1.7
ACTION = np.tanh(np.tile(robot.CPG_OFFSET_PER_LEG, 4))  # the nominal posture


def _single_rate(env, steps: int) -> float:
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(ACTION)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def _serve_timed_steps(envs, command: str, steps: int) -> float:
    """A worker's one request, "run": step its one env `steps` times; reply: its rate."""
    assert command == "run"
    return _single_rate(envs[0], steps)


def _vec_rate(vec: JueyingVecEnv, steps: int) -> float:
    actions = torch.as_tensor(ACTION, dtype=torch.float32).expand(vec.num_envs, 12)
    start = time.perf_counter()
    for _ in range(steps):
        vec.step(actions)
    return steps * vec.num_envs / (time.perf_counter() - start)


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < WORKERS, reason="needs 2 cores")
@pytest.mark.parametrize("num_envs", [16, 64])
def test_vectorised_env_speed_on_two_workers(benchmark, num_envs):
    torch.set_num_threads(1)
    factory = partial(make_env, "forward")
    cores = sorted(os.sched_getaffinity(0))
    affinity = set(cores)
    os.sched_setaffinity(0, {cores[0]})  # the single env (and the idle parent) on one core
    single = factory()
    single.reset(seed=0)
    with JueyingVecEnv(factory, num_envs, workers=WORKERS) as vec:
        for w, pid in enumerate(vec.worker_pids):
            os.sched_setaffinity(pid, {cores[w % len(cores)]})
        _single_rate(single, 20), _vec_rate(vec, 3)  # warm-up
        single_rates, vec_rates = [], []

        def interleaved_rounds() -> None:
            for _ in range(ROUNDS):
                single_rates.append(_single_rate(single, SINGLE_STEPS))
                vec_rates.append(_vec_rate(vec, max(VEC_ENV_STEPS // num_envs, 2)))

        benchmark.pedantic(interleaved_rounds, rounds=1, iterations=1)
    single.close()
    os.sched_setaffinity(0, affinity)
    one, two = statistics.median(single_rates), statistics.median(vec_rates)
    benchmark.extra_info.update({
        "single_env_steps_per_s": one, "vec_env_steps_per_s": two, "speedup": two / one,
        "target_speedup": TARGET, "num_envs": num_envs, "workers": WORKERS,
        "load_average_1min": os.getloadavg()[0],
        "single_rounds": single_rates, "vec_rounds": vec_rates})
    print(f"\none env, one core: {one:.0f} env steps/s; {num_envs} envs on {WORKERS} workers: "
          f"{two:.0f} env steps/s; {two / one:.2f}x (target {TARGET}x)")


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < WORKERS, reason="needs 2 cores")
def test_two_independent_envs_bound_the_vectorised_env(benchmark):
    """The ceiling the vectorised env is measured against: two single envs in two processes
    pinned to the two cores, stepping at the same time with no messages between steps, against
    one of them alone (interleaved rounds, medians). Where two independent processes of ours
    make less than 2x, the vectorised env's own cost is its ratio against this one."""
    cores = sorted(os.sched_getaffinity(0))
    blocks = [WorkerBlock(partial(make_env, "forward"), [0], w, _serve_timed_steps)
              for w in range(WORKERS)]
    try:
        for w, block in enumerate(blocks):
            os.sched_setaffinity(block.pid, {cores[w % len(cores)]})
            block.recv()  # built and reset
        alone, together = [], []

        def interleaved_rounds() -> None:
            for _ in range(ROUNDS):
                blocks[0].send(("run", SINGLE_STEPS))
                alone.append(blocks[0].recv())
                for block in blocks:
                    block.send(("run", SINGLE_STEPS))
                together.append(sum(block.recv() for block in blocks))

        blocks[0].send(("run", 20))
        blocks[0].recv()  # warm-up
        benchmark.pedantic(interleaved_rounds, rounds=1, iterations=1)
    finally:
        for block in blocks:
            block.close()
    one, two = statistics.median(alone), statistics.median(together)
    benchmark.extra_info.update({
        "single_env_steps_per_s": one, "two_processes_steps_per_s": two, "ceiling": two / one,
        "load_average_1min": os.getloadavg()[0], "alone_rounds": alone,
        "together_rounds": together})
    print(f"\none env alone: {one:.0f} env steps/s; two independent envs on two cores: "
          f"{two:.0f} env steps/s together; ceiling {two / one:.2f}x")


@pytest.mark.parametrize("worlds", [8, 32])
def test_many_worlds_in_one_process_against_one(benchmark, worlds):
    """What a worker pays for stepping several worlds in turn: `worlds` envs stepped round-robin
    in this process, pinned to one core, against one of them stepped alone (interleaved rounds,
    medians). A ratio below 1 (caches shared by many PyBullet worlds) lowers the vectorised
    env's ceiling below that of two single-world processes."""
    torch.set_num_threads(1)
    cores = sorted(os.sched_getaffinity(0))
    affinity = set(cores)
    os.sched_setaffinity(0, {cores[0]})
    envs = [make_env("forward") for _ in range(worlds)]
    try:
        for i, env in enumerate(envs):
            env.reset(seed=i)
        alone, together = [], []

        def round_robin(steps: int) -> float:
            start = time.perf_counter()
            for _ in range(steps):
                for env in envs:
                    _, _, terminated, truncated, _ = env.step(ACTION)
                    if terminated or truncated:
                        env.reset()
            return steps * worlds / (time.perf_counter() - start)

        def interleaved_rounds() -> None:
            for _ in range(ROUNDS):
                alone.append(_single_rate(envs[0], SINGLE_STEPS))
                together.append(round_robin(max(SINGLE_STEPS // worlds, 2)))

        benchmark.pedantic(interleaved_rounds, rounds=1, iterations=1)
    finally:
        for env in envs:
            env.close()
        os.sched_setaffinity(0, affinity)
    one, many = statistics.median(alone), statistics.median(together)
    benchmark.extra_info.update({"one_world_steps_per_s": one, "round_robin_steps_per_s": many,
                                 "ratio": many / one, "worlds": worlds,
                                 "load_average_1min": os.getloadavg()[0]})
    print(f"\none world: {one:.0f} env steps/s; {worlds} worlds in turn: {many:.0f} env "
          f"steps/s; {many / one:.2f}x")
