"""The walking check: episodes of a commanded walk from random joint and CPG states, each read
as walked or fell, tracked or not (`walking_episodes`), and the means the in-training
evaluation and best-policy selection read (`evaluate_walking`, `evaluate_turning`)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from torch import nn

from mlpcpg.contract import LEGS
from mlpcpg.evaluation.columns import MOTION_SOURCES, WALK_FREQUENCIES
from mlpcpg.evaluation.gait_readings import gait_readings, record_gait
from mlpcpg.evaluation.interpret import joint_readings
from mlpcpg.evaluation.rollout import CommandFn, distance_along_initial_heading, rollout

if TYPE_CHECKING:
    from mlpcpg.envs.jueying import JueyingEnv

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
