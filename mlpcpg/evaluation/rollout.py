"""Deterministic policy rollouts: the per-step record every evaluation is computed from."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pandas as pd
import torch
from torch import nn

from mlpcpg.contract import LEGS
from mlpcpg.envs.jueying import JueyingEnv
from mlpcpg.envs.simulator import pybullet as p
from mlpcpg.evaluation.interpret import joint_readings
from mlpcpg.evaluation.schema import MOTION_SOURCES, WALK_FREQUENCIES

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


WALK_DISTANCE_PER_SPEED = 7.0  # [m per m/s] the check: >= 7 m in 10 s at 1 m/s
YAW_RATE_TOLERANCE = 0.2  # [rad/s] the turning check: mean yaw rate within this of the command
#: Heading hold: yaw rate command = clip(gain * heading error, -max, max), the bounded P law of
#: an outer loop (as the trajectory following of section IV-D steers a policy).
HEADING_GAIN = 1.0  # [1/s]
HEADING_MAX_YAW_RATE = 1.0  # [rad/s]


def heading_hold(speed: float, heading: float = 0.0) -> CommandFn:
    """Command `speed` m/s forward, with the yaw rate steering the base yaw back to
    `heading` [rad] (world frame) by the bounded P law above."""
    def command(time: float, info: dict) -> np.ndarray:
        yaw = info.get("base_yaw", heading)
        error = math.remainder(heading - yaw, 2 * math.pi)  # wrapped to [-pi, pi]
        rate = float(np.clip(HEADING_GAIN * error, -HEADING_MAX_YAW_RATE, HEADING_MAX_YAW_RATE))
        return np.array([speed, 0.0, rate])
    return command
def walking_episodes(actor: nn.Module, env: JueyingEnv, episodes: int, seed: int,
                     speed: float = 1.0, yaw_rate: float = 0.0,
                     heading_hold_on: bool = False, gait: bool = False) -> pd.DataFrame:
    """The walking check, one row per episode: `speed` m/s forward and `yaw_rate` rad/s
    commanded for one episode from random joint and CPG states (episode i uses seed + i), or,
    with `heading_hold_on`, the yaw rate from the heading-hold P law (`heading_hold`) keeping
    the initial heading. Columns: episode seed, return, length_s, distance_m (along the
    initial heading, world frame), final heading drift [rad], forward_velocity (mean, heading
    frame) [m/s], yaw_rate (mean measured) [rad/s], fell, walked (no fall and distance >= 7 m
    per 1 m/s commanded), tracked_yaw_rate (no fall and the mean yaw rate within 0.2 rad/s of
    a constant command; NaN for heading hold), kneeling (the fraction of steps with a lower
    leg on the ground), base_height (mean trunk height [m], flat ground) and, averaged over the
    joints, `interpret.joint_readings`' motion sources (oscillation_std, setpoint_std,
    setpoint_step) and frequencies (`schema.WALK_FREQUENCIES` [Hz]: the oscillators' and its
    f, coupling and xi parts); NaN without a CPG; and, with `gait`, the gait readings of
    mlpcpg.evaluation.gait_readings ("gait/..." columns: torque saturation, action roughness,
    foot clearance, duty factor, trot coordination, step-period regularity, slip)."""
    from mlpcpg.evaluation.gait_readings import gait_readings, record_gait  # it imports rollout

    if heading_hold_on and yaw_rate != 0.0:
        raise ValueError("heading hold sets the yaw rate itself; give no yaw rate with it")
    command = heading_hold(speed) if heading_hold_on else np.array([speed, 0.0, yaw_rate])
    rows = []
    for i in range(episodes):
        trace, signals = (record_gait(actor, env, seed + i, command) if gait
                          else (rollout(actor, env, seed + i, command), None))
        fell = bool(trace["fell"].any())
        distance = distance_along_initial_heading(trace)
        mean_yaw_rate = float(trace["yaw_rate"].mean())
        rows.append({
            "seed": seed + i, "return": float(trace["reward"].sum()),
            "length_s": len(trace) * env.config.policy_dt, "distance_m": distance,
            "heading_drift_rad": float(trace["yaw"].iloc[-1]),
            "forward_velocity": float(trace["vx"].mean()), "yaw_rate": mean_yaw_rate,
            "fell": fell,
            "walked": (not fell) and distance >= WALK_DISTANCE_PER_SPEED * speed,
            "tracked_yaw_rate": (math.nan if heading_hold_on else float(
                (not fell) and abs(mean_yaw_rate - yaw_rate) <= YAW_RATE_TOLERANCE)),
            "kneeling": float(trace[[f"lower_leg_contact_{leg}" for leg in LEGS]]
                              .any(axis=1).mean()),
            "base_height": float(trace["z"].mean()),
            **_cpg_means(trace, actor, env.config.policy_dt),
            **(gait_readings(signals) if signals is not None else {}),
        })
    return pd.DataFrame(rows)


def _cpg_means(trace: pd.DataFrame, actor: nn.Module, dt: float) -> dict[str, float]:
    """The walk check's CPG readings of one episode: MOTION_SOURCES and WALK_FREQUENCIES,
    each averaged over the joints."""
    readings = joint_readings(trace, actor, dt).rename(
        columns={"frequency": WALK_FREQUENCIES[0]})
    return readings[[*MOTION_SOURCES, *WALK_FREQUENCIES]].mean().to_dict()


def evaluate_turning(actor: nn.Module, env: JueyingEnv, episodes: int, seed: int,
                     yaw_rate: float, speed: float = 1.0) -> dict[str, float]:
    """The turning evaluation: `episodes` episodes at +`yaw_rate` and as many at -`yaw_rate`
    rad/s (at `speed` m/s, the same episode seeds), as `walking_episodes` runs them.
    yaw_tracked_rate: the fraction of all of them that tracked the command; yaw_rate_pos and
    yaw_rate_neg [rad/s]: the mean measured yaw rate at each sign."""
    pos, neg = (walking_episodes(actor, env, episodes, seed, speed, sign * yaw_rate)
                for sign in (1.0, -1.0))
    return {"yaw_tracked_rate": float(pd.concat([pos, neg])["tracked_yaw_rate"].mean()),
            "yaw_rate_pos": float(pos["yaw_rate"].mean()),
            "yaw_rate_neg": float(neg["yaw_rate"].mean())}


def evaluate_walking(actor: nn.Module, env: JueyingEnv, episodes: int, seed: int,
                     speed: float = 1.0) -> dict[str, float]:
    """Means over `walking_episodes`: return, length_s, distance_m, fall_rate,
    walk_success_rate, forward_velocity."""
    table = walking_episodes(actor, env, episodes, seed, speed)
    return {
        "return": float(table["return"].mean()), "length_s": float(table["length_s"].mean()),
        "distance_m": float(table["distance_m"].mean()),
        "fall_rate": float(table["fell"].mean()),
        "walk_success_rate": float(table["walked"].mean()),
        "forward_velocity": float(table["forward_velocity"].mean()),
    }
