"""Env step cost against the raw physics of the same world, measured in the same run.

The floor is the time spent inside `stepSimulation` during the very env steps being timed (a
timing wrapper around it), so both numbers cover the same world, the same contacts and the same
simulated time; the ratio is the cost of everything the env adds (PD law, sensing, reward,
filters). Stepping the world with no torques from the reset pose, as a cheaper stand-in, is
reported too: the robot then sinks into different contacts, so that number is not the floor.
"""

import time

import numpy as np
import pybullet
import pytest
import torch

from mlpcpg import robot
from mlpcpg.envs.jueying import JueyingEnv
from mlpcpg.settings.env_config import EnvConfig, InitDistribution

pytestmark = pytest.mark.benchmark

ACTION = np.tanh(np.tile(robot.CPG_OFFSET_PER_LEG, 4))
ROUNDS, WARMUP = 220, 20  # 240 steps: within one 10 s episode


def _reset_pose_physics_seconds(env: JueyingEnv, repeats: int) -> float:
    """Seconds per 40 plain stepSimulation calls from the reset pose, no torques."""
    best = float("inf")
    for _ in range(repeats):
        env.reset(seed=0)
        start = time.perf_counter()
        for _ in range(env.config.action_repeat):
            pybullet.stepSimulation(physicsClientId=env.client)
        best = min(best, time.perf_counter() - start)
    return best


def _pd_api_seconds(env: JueyingEnv) -> float:
    """Seconds per policy step of the two PyBullet calls an exact 1 kHz PD law in Python
    cannot avoid (read the joint states, command the torques), 40 of each, no physics."""
    cid, body, joints = env.client, env.robot, env.joint_ids
    forces = [0.0] * len(joints)
    best = float("inf")
    for _ in range(100):
        start = time.perf_counter()
        for _ in range(env.config.action_repeat):
            pybullet.getJointStates(body, joints, physicsClientId=cid)
            pybullet.setJointMotorControlArray(body, joints, pybullet.TORQUE_CONTROL,
                                               forces=forces, physicsClientId=cid)
        best = min(best, time.perf_counter() - start)
    return best


def _timed(monkeypatch, name: str, seconds: list[float]) -> None:
    """Replace pybullet.<name> by a wrapper appending each call's duration to `seconds`."""
    function = getattr(pybullet, name)

    def timed(*args, **kwargs):
        start = time.perf_counter()
        result = function(*args, **kwargs)
        seconds.append(time.perf_counter() - start)
        return result

    monkeypatch.setattr(pybullet, name, timed)


def _in_situ_pd_api_over_physics(env: JueyingEnv, monkeypatch, steps: int = 200) -> float:
    """Time inside the PD law's joint-state reads and torque commands over time inside
    stepSimulation, both measured in real env steps (caches as the physics leaves them).
    A separate pass: the extra wrappers would otherwise slow the timed env steps."""
    api: list[float] = []
    physics: list[float] = []
    _timed(monkeypatch, "getJointStates", api)
    _timed(monkeypatch, "setJointMotorControlArray", api)
    _timed(monkeypatch, "stepSimulation", physics)
    env.reset(seed=0)
    for _ in range(steps):
        env.step(ACTION)
    monkeypatch.undo()
    return sum(api) / sum(physics)


def test_env_step_vs_raw_physics(benchmark, monkeypatch):
    torch.set_num_threads(1)
    env = JueyingEnv(EnvConfig(init=InitDistribution.preset("forward")))
    env.reset(seed=0)
    physics_seconds: list[float] = []
    _timed(monkeypatch, "stepSimulation", physics_seconds)

    def step():
        _, _, terminated, truncated, _ = env.step(ACTION)
        assert not (terminated or truncated), "the standing robot must not fall or time out"

    benchmark.pedantic(step, rounds=ROUNDS, warmup_rounds=WARMUP)
    monkeypatch.undo()
    env_seconds = benchmark.stats.stats.mean
    substeps = ROUNDS * env.config.action_repeat
    assert len(physics_seconds) == (ROUNDS + WARMUP) * env.config.action_repeat
    raw_seconds = sum(physics_seconds[-substeps:]) / ROUNDS
    api_seconds = _pd_api_seconds(env)
    reset_pose_seconds = _reset_pose_physics_seconds(env, 100)
    in_situ_floor = 1.0 + _in_situ_pd_api_over_physics(env, monkeypatch)
    env.close()
    ratio = env_seconds / raw_seconds
    api_floor = (raw_seconds + api_seconds) / raw_seconds
    benchmark.extra_info.update({
        "env_steps_per_s": 1.0 / env_seconds,
        "raw_physics_s_per_policy_step": raw_seconds,
        "env_over_raw_physics": ratio,
        "reset_pose_physics_s_per_policy_step": reset_pose_seconds,
        "pd_api_calls_s_per_policy_step": api_seconds,
        "ratio_floor_of_a_python_pd_loop": api_floor,
        "ratio_floor_of_a_python_pd_loop_in_situ": in_situ_floor,
        "target_ratio": 1.3,
    })
    print(f"\nenv step {env_seconds * 1e3:.3f} ms, of which stepSimulation "
          f"{raw_seconds * 1e3:.3f} ms: ratio {ratio:.2f} (target <= 1.3); the PD law's "
          f"state reads and torque commands alone {api_seconds * 1e3:.3f} ms (ratio floor "
          f"{api_floor:.2f}; {in_situ_floor:.2f} timed inside real env steps); "
          f"40 steps from the reset pose without torques {reset_pose_seconds * 1e3:.3f} ms")
