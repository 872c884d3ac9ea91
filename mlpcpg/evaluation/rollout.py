"""Deterministic policy rollouts: the per-step record every evaluation is computed from."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
import torch
from torch import nn

from mlpcpg.contract import LEGS
from mlpcpg.envs.simulator import pybullet as p

if TYPE_CHECKING:
    from mlpcpg.envs.jueying import JueyingEnv

CommandFn = Callable[[float, dict], np.ndarray]  # (time [s], last info) -> command


def rollout(actor: nn.Module, env: JueyingEnv, seed: int, command: CommandFn | np.ndarray,
            steps: int | None = None, stop_on_fall: bool = True,
            observe: Callable[[dict], None] | None = None) -> pd.DataFrame:
    """Run the deterministic policy (action = tanh(mean)) for one episode.

    `command` is a fixed goal (v_x, v_y, yaw rate) or a function of time and the last step's
    info. Returns one row per policy step: time [s], commanded and measured base velocity
    (heading frame) [m/s], yaw rate [rad/s], base position (world) [m], yaw [rad], frequency f
    [Hz], CPG amplitude r_i and phase theta_i (MLP-CPG), the setpoint output (`setpoint_i`:
    chi_i of MLP-CPG, the action mean of the MLPs), joint angles [rad], torques [N m],
    joint velocities [rad/s], foot and lower-leg ground contacts, foot-centre positions
    (world) [m], mechanical
    energy of the step [J], `fell`. The CPG state columns (`state_i`) and `frequency` are those
    the step started from; every other measurement is taken at the end of the step.

    `observe`, if given, is called with the info of the reset and of every step, while the
    simulation is in the state that info describes (e.g. to photograph it).
    """
    generator = torch.Generator().manual_seed(seed)
    command_fn = command if callable(command) else (lambda t, info: np.asarray(command))
    obs, info = env.reset(seed=seed, options={"command": command_fn(0.0, {})})
    state = actor.initial_state(1, generator)
    if observe is not None:
        observe(info)
    limit = steps or env.config.max_episode_steps
    rows = []
    for _ in range(limit):
        with torch.no_grad():
            out = actor(torch.as_tensor(obs).unsqueeze(0), state)
        action = torch.tanh(out.mean)[0].numpy()
        row = {"time": info["time"], "frequency": float(out.frequency[0, 0])}
        for i, value in enumerate(state[0].tolist()):
            row[f"state_{i}"] = value
        for i, value in enumerate(out.setpoint[0].tolist()):
            row[f"setpoint_{i}"] = value
        obs, reward, terminated, truncated, info = env.step(action)
        state = out.next_state
        row.update(_step_record(env, obs, reward, info, terminated))
        rows.append(row)
        if observe is not None:
            observe(info)
        if (terminated and stop_on_fall) or truncated:
            break
        env.set_command(command_fn(info["time"], info))
    return pd.DataFrame(rows)


def _step_record(env: JueyingEnv, obs: np.ndarray, reward: float, info: dict,
                 terminated: bool) -> dict:
    q, qd = obs[9:21], obs[21:33]
    record = {
        "reward": reward, "fell": bool(terminated), "energy": info["energy"],
        "cmd_vx": info["command"][0], "cmd_vy": info["command"][1],
        "cmd_yaw_rate": info["command"][2],
        "vx": obs[0], "vy": obs[1], "vz": obs[2], "yaw_rate": obs[5],
        "x": info["base_position"][0], "y": info["base_position"][1],
        "z": info["base_position"][2], "yaw": info["base_yaw"],
    }
    for i in range(12):
        record[f"q_{i}"] = float(q[i])
        record[f"qd_{i}"] = float(qd[i])
        record[f"tau_{i}"] = float(info["joint_torque"][i])
    feet = p.getLinkStates(env.robot, env.foot_links, physicsClientId=env.client)
    for leg, contact, lower_leg, foot in zip(LEGS, info["foot_contact"],
                                             info["lower_leg_contact"], feet, strict=True):
        record[f"contact_{leg}"] = bool(contact)
        record[f"lower_leg_contact_{leg}"] = bool(lower_leg)
        for axis, value in zip("xyz", foot[0], strict=True):
            record[f"foot_{axis}_{leg}"] = float(value)
    return record


def distance_along_initial_heading(trace: pd.DataFrame) -> float:
    """Distance [m] travelled along the start heading (world frame; circles do not count).

    Every episode starts at the origin facing +x, so this is the final world x.
    """
    return float(trace["x"].iloc[-1]) if len(trace) else 0.0
