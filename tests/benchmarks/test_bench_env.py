"""Env step cost against the raw physics of the same world, measured in the same run."""

import time

import numpy as np
import pybullet
import pytest
import torch

from mlpcpg import robot
from mlpcpg.envs import EnvConfig, InitDistribution, JueyingEnv

pytestmark = pytest.mark.benchmark

ACTION = np.tanh(np.tile(robot.CPG_OFFSET_PER_LEG, 4))


def _raw_physics_seconds(env: JueyingEnv, repeats: int) -> float:
    """Seconds per 40 plain stepSimulation calls (one policy step of simulated time)."""
    env.reset(seed=0)
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(env.config.action_repeat):
            pybullet.stepSimulation(physicsClientId=env.client)
        best = min(best, time.perf_counter() - start)
    return best


def test_env_step_vs_raw_physics(benchmark):
    torch.set_num_threads(1)
    env = JueyingEnv(EnvConfig(init=InitDistribution.preset("forward")))
    env.reset(seed=0)

    def step():
        _, _, terminated, truncated, _ = env.step(ACTION)
        if terminated or truncated:
            env.reset(seed=0)

    benchmark.pedantic(step, rounds=300, warmup_rounds=20)
    env_seconds = benchmark.stats.stats.min
    raw_seconds = _raw_physics_seconds(env, 300)
    env.close()
    ratio = env_seconds / raw_seconds
    benchmark.extra_info.update({
        "env_steps_per_s": 1.0 / benchmark.stats.stats.mean,
        "raw_physics_s_per_policy_step": raw_seconds,
        "env_over_raw_physics": ratio,
        "target_ratio": 1.3,
    })
    print(f"\nenv step {env_seconds * 1e3:.3f} ms, raw physics {raw_seconds * 1e3:.3f} ms, "
          f"ratio {ratio:.2f} (target <= 1.3)")
