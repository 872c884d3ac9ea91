"""Gait readings (issue 33, item 1): how smooth, regular and clean a policy walks, from the raw
signals of one rollout.

Readings and the signals they come from (joints in the actuated order of `mlpcpg.robot`: leg by
leg FL, FR, RL, RR, each hip roll, hip pitch, knee; feet in the order of `contract.LEGS`):
* torque saturation: the torque of every 1 kHz PD sample [N m];
* action roughness: q-hat, the normalised target joint angles in [-1, 1] the policy commands
  (the tanh output, clipped, before the env's action filter), one sample per 25 Hz policy step;
* foot clearance, duty factor, trot coordination, step-period regularity and stance-foot slip:
  the foot contacts, foot heights above the ground and horizontal foot speeds (world frame),
  sampled at the end of every policy step, as the env's reward and the rollout read them.

A swing is a maximal run of no-contact samples of one foot with a stance sample on either side
(a run cut by the start or the end of the record is not a complete swing and is left out).
Lifts shorter than `signals.MIN_SWING_S` are bounces, not steps (`signals.without_bounces`):
foot clearance and step periods count them as stance, as the step-frequency estimate does.
Duty factor, trot coordination and slip read the contacts as sampled.

`GaitRecorder` collects the signals from the env's step infos during `rollout`;
`gait_readings` turns them into flat named scalars (`READING_PREFIX` + name).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from scipy import signal as scipy_signal
from torch import nn

from mlpcpg import robot
from mlpcpg.contract import LEGS
from mlpcpg.envs.simulator import pybullet as p
from mlpcpg.evaluation.columns import READING_PREFIX
from mlpcpg.evaluation.rollout import CommandFn, rollout
from mlpcpg.evaluation.signals import duty_factors, touchdowns, without_bounces

if TYPE_CHECKING:
    from mlpcpg.envs.jueying import JueyingEnv

SATURATION_SHARE = 0.95  # a sample is saturated at |tau| >= this share of the joint's limit
ROUGH_ABOVE_HZ = 5.0  # [Hz] q-hat power above this counts as rough (policy rate 25 Hz)
CLEARANCE_PERCENTILES = (10, 50)  # of the swing apexes, per foot: the low end and the median
DIAGONAL_PAIRS = (("FL", "RR"), ("FR", "RL"))


@dataclass(frozen=True)
class GaitSignals:
    """The raw signals of one rollout that the gait readings need (SI units).

    torque: (n_pd_samples, 12) joint torque of every 1 kHz PD sample [N m];
    torque_limit: (12,) peak torque of each joint [N m];
    q_hat: (n_steps, 12) normalised target joint angles in [-1, 1], one row per policy step;
    contact: (n_steps, 4) whether each foot touches the terrain, at the end of each step;
    foot_height: (n_steps, 4) height of the foot sphere's lowest point above the ground under
        the foot centre [m];
    foot_speed: (n_steps, 4) horizontal speed of the foot centre, world frame [m/s];
    policy_dt: time between rows of the per-step signals [s].
    """

    torque: np.ndarray
    torque_limit: np.ndarray
    q_hat: np.ndarray
    contact: np.ndarray
    foot_height: np.ndarray
    foot_speed: np.ndarray
    policy_dt: float


# ---------------------------------------------------------------------- torque saturation
def saturated_samples(torque: np.ndarray, torque_limit: np.ndarray,
                      share: float = SATURATION_SHARE) -> np.ndarray:
    """Which samples saturate: |tau| >= share * tau_max, (n_samples, n_joints) booleans.

    torque: (n_samples, n_joints) [N m], every 1 kHz PD sample; torque_limit: (n_joints,)
    [N m].
    """
    return np.abs(np.asarray(torque, dtype=float)) >= share * np.asarray(torque_limit)


def torque_saturation(torque: np.ndarray, torque_limit: np.ndarray,
                      share: float = SATURATION_SHARE) -> np.ndarray:
    """Per joint, the fraction of samples with |tau| >= share * tau_max (`saturated_samples`).
    Returns (n_joints,) fractions in [0, 1]."""
    return saturated_samples(torque, torque_limit, share).mean(axis=0)


def saturation_per_joint_type(per_joint: np.ndarray) -> dict[str, float]:
    """`torque_saturation` per joint type (hip_roll, hip_pitch, knee): the mean over the four
    legs, which is the fraction of that type's samples (every joint has as many samples)."""
    by_type = np.asarray(per_joint, dtype=float).reshape(len(LEGS), len(robot.JOINT_KINDS))
    return dict(zip(robot.JOINT_KINDS, by_type.mean(axis=0).tolist(), strict=True))


# ---------------------------------------------------------------------- action roughness
def normalised_target(limits: robot.JointLimits, joint_angles: np.ndarray) -> np.ndarray:
    """q-hat in [-1, 1] from target joint angles [rad]: the inverse of
    `JointLimits.to_joint_angles`."""
    return 2.0 * (np.asarray(joint_angles) - limits.lower) / (limits.upper - limits.lower) - 1.0


def action_change_per_step(q_hat: np.ndarray) -> float:
    """Mean |q-hat(k+1) - q-hat(k)| over policy steps and joints (normalised units per step).

    q_hat: (n_steps, n_joints) in [-1, 1]. NaN with fewer than two steps."""
    q = np.asarray(q_hat, dtype=float)
    return float(np.abs(np.diff(q, axis=0)).mean()) if len(q) > 1 else float("nan")


def high_frequency_power_share(q_hat: np.ndarray, dt: float,
                               above_hz: float = ROUGH_ABOVE_HZ) -> float:
    """Share of q-hat's power above `above_hz` [Hz], per joint, averaged over the joints.

    q_hat: (n_steps, n_joints) sampled every `dt` [s]. Each joint's periodogram (rectangular
    window, one-sided power spectrum) is taken of its mean-removed signal; the share is the
    power at frequencies > above_hz over the total. Joints that do not move are left out of the
    mean; NaN if none moves or with fewer than two steps.
    """
    q = np.asarray(q_hat, dtype=float)
    if len(q) < 2:
        return float("nan")
    freqs, power = scipy_signal.periodogram(q, fs=1.0 / dt, detrend="constant",
                                            scaling="spectrum", axis=0)
    total = power.sum(axis=0)
    moving = total > 0
    if not moving.any():
        return float("nan")
    return float((power[freqs > above_hz][:, moving].sum(axis=0) / total[moving]).mean())


# ---------------------------------------------------------------------- contacts and feet
def complete_swings(contact: np.ndarray) -> list[slice]:
    """One foot's swings as sample ranges: maximal runs of no-contact samples with a stance
    sample before and after. contact: (n_samples,) booleans."""
    c = np.asarray(contact, dtype=bool)
    edges = np.diff(c.astype(int))
    lifts = np.flatnonzero(edges == -1) + 1  # first swing sample
    lands = np.flatnonzero(edges == 1) + 1  # first stance sample after a swing
    if not lifts.size:
        return []
    lands = lands[lands > lifts[0]]  # a landing before the first lift ends a cut run
    return [slice(lift, land) for lift, land in zip(lifts[:lands.size], lands, strict=True)]


def foot_clearance(contact: np.ndarray, foot_height: np.ndarray, dt: float,
                   percentiles: tuple[float, ...] = CLEARANCE_PERCENTILES) -> np.ndarray:
    """Per foot, percentiles [m] of the swing apexes: the maximum, over one complete swing, of
    the foot's height above the ground under it.

    contact, foot_height: (n_samples, n_feet), sampled every `dt` [s] (foot heights [m], the
    sphere's lowest point above the local ground). Bounces count as stance (module docstring).
    Returns (n_feet, len(percentiles)) [m], linear interpolation between apexes; NaN rows for
    feet without a complete swing.
    """
    steps = without_bounces(contact, 1.0 / dt)
    height = np.asarray(foot_height, dtype=float)
    rows = []
    for foot in range(steps.shape[1]):
        apexes = [height[swing, foot].max() for swing in complete_swings(steps[:, foot])]
        rows.append(np.percentile(apexes, percentiles) if apexes
                    else np.full(len(percentiles), np.nan))
    return np.array(rows)


def trot_coordination(contact: np.ndarray, legs: tuple[str, ...] = LEGS) -> float:
    """Fraction of samples in which the two diagonal pairs (FL+RR, FR+RL) are in opposite
    contact states.

    A pair is in stance when both its feet touch the ground and in swing when neither does
    (one foot down is neither). A sample counts when one pair is in stance and the other in
    swing; the fraction is over all samples. A perfect trot with duty factor 0.5 gives 1; a
    trot with duty factor d gives 2 (1 - d) for d > 0.5 (all four feet down for the rest) and
    2 d for d < 0.5 (all four in the air).
    contact: (n_samples, 4) booleans in the order `legs`. NaN for no samples.
    """
    c = np.asarray(contact, dtype=bool)
    if len(c) == 0:
        return float("nan")
    stance, swing = [], []
    for pair in DIAGONAL_PAIRS:
        feet = c[:, [legs.index(leg) for leg in pair]]
        stance.append(feet.all(axis=1))
        swing.append(~feet.any(axis=1))
    opposite = (stance[0] & swing[1]) | (swing[0] & stance[1])
    return float(opposite.mean())


def step_periods(contact: np.ndarray, dt: float) -> list[np.ndarray]:
    """Per foot, the times [s] between successive touchdowns (bounces counted as stance).

    contact: (n_samples, n_feet) booleans sampled every `dt` [s]."""
    steps = without_bounces(contact, 1.0 / dt)
    return [np.diff(touchdowns(steps[:, foot])) * dt for foot in range(steps.shape[1])]


def coefficient_of_variation(values: np.ndarray) -> float:
    """std / mean (population std); NaN for fewer than two values."""
    v = np.asarray(values, dtype=float)
    return float(v.std() / v.mean()) if v.size > 1 else float("nan")


def stance_slip_speed(contact: np.ndarray, foot_speed: np.ndarray) -> float:
    """Mean horizontal speed [m/s] of the feet in contact, over all (sample, foot) pairs with
    contact. contact, foot_speed: (n_samples, n_feet), speeds in the world frame [m/s]. NaN
    when no foot touches."""
    c = np.asarray(contact, dtype=bool)
    return float(np.asarray(foot_speed)[c].mean()) if c.any() else float("nan")


# ---------------------------------------------------------------------- readings
def _finite(reduce: Callable[[np.ndarray], float], values: np.ndarray) -> float:
    """`reduce` (a NaN-ignoring numpy reduction) of the finite values; NaN if there are none."""
    v = np.asarray(values, dtype=float)
    return float(reduce(v)) if np.isfinite(v).any() else float("nan")


def gait_readings(signals: GaitSignals) -> dict[str, float]:
    """Every gait reading of one rollout as flat named scalars, keys `READING_PREFIX` + name.

    torque_saturation_<joint type> (hip_roll, hip_pitch, knee), _max_joint_type, _max_joint:
    fractions of 1 kHz samples at >= 95 % of the peak torque; action_change_per_step (q-hat
    units per policy step); action_power_above_5hz (share of q-hat power); clearance_p10_<foot>,
    clearance_p50_<foot> [m], clearance_p10_lowest (the lowest foot's p10), clearance_p50_mean
    [m]; duty_factor_<foot>, duty_factor_mean; trot_coordination; step_period_cv_<foot>,
    step_period_cv_pooled (all feet's periods together); stance_slip_speed [m/s].
    """
    dt = signals.policy_dt
    per_joint = torque_saturation(signals.torque, signals.torque_limit)
    per_type = saturation_per_joint_type(per_joint)
    readings = {f"torque_saturation_{kind}": value for kind, value in per_type.items()}
    readings["torque_saturation_max_joint_type"] = max(per_type.values())
    readings["torque_saturation_max_joint"] = float(per_joint.max())
    readings["action_change_per_step"] = action_change_per_step(signals.q_hat)
    readings[f"action_power_above_{ROUGH_ABOVE_HZ:g}hz"] = high_frequency_power_share(
        signals.q_hat, dt)
    clearance = foot_clearance(signals.contact, signals.foot_height, dt)
    low, median = (f"clearance_p{percentile:g}" for percentile in CLEARANCE_PERCENTILES)
    for leg, (low_value, median_value) in zip(LEGS, clearance, strict=True):
        readings[f"{low}_{leg}"], readings[f"{median}_{leg}"] = low_value, median_value
    readings[f"{low}_lowest"] = _finite(np.nanmin, clearance[:, 0])
    readings[f"{median}_mean"] = _finite(np.nanmean, clearance[:, 1])
    duty = duty_factors(signals.contact)
    readings.update({f"duty_factor_{leg}": value for leg, value in zip(LEGS, duty, strict=True)})
    readings["duty_factor_mean"] = float(np.mean(duty))
    readings["trot_coordination"] = trot_coordination(signals.contact)
    periods = step_periods(signals.contact, dt)
    for leg, foot_periods in zip(LEGS, periods, strict=True):
        readings[f"step_period_cv_{leg}"] = coefficient_of_variation(foot_periods)
    readings["step_period_cv_pooled"] = coefficient_of_variation(np.concatenate(periods))
    readings["stance_slip_speed"] = stance_slip_speed(signals.contact, signals.foot_speed)
    return {READING_PREFIX + name: float(value) for name, value in readings.items()}


# ---------------------------------------------------------------------- recording
class GaitRecorder:
    """Collects `GaitSignals` during a rollout: pass it as `rollout(..., observe=recorder)`.

    From each step's info it keeps the 1 kHz torques (`joint_torque_samples`), q-hat (from
    `target_joint_angles`) and the foot contacts; it reads the feet's world positions and
    velocities from the simulator (the step's end state, which `observe` is called in) and the
    ground height under each foot from the env's terrain. The reset's info (no step yet) is
    skipped.
    """

    def __init__(self, env: JueyingEnv):
        self.env = env
        self._torque: list[np.ndarray] = []
        self._q_hat: list[np.ndarray] = []
        self._contact: list[np.ndarray] = []
        self._foot_height: list[np.ndarray] = []
        self._foot_speed: list[np.ndarray] = []

    def __call__(self, info: dict) -> None:
        if "joint_torque_samples" not in info:
            return
        env = self.env
        feet = p.getLinkStates(env.robot, env.foot_links, computeLinkVelocity=1,
                               physicsClientId=env.client)
        position = np.array([foot[0] for foot in feet])  # foot-sphere centres, world [m]
        velocity = np.array([foot[6] for foot in feet])  # world [m/s]
        ground = np.array([env.terrain.height_at(x, y) for x, y, _ in position])
        self._torque.append(np.asarray(info["joint_torque_samples"]))
        self._q_hat.append(normalised_target(env.limits, info["target_joint_angles"]))
        self._contact.append(np.asarray(info["foot_contact"], dtype=bool))
        self._foot_height.append(position[:, 2] - robot.FOOT[0] - ground)
        self._foot_speed.append(np.linalg.norm(velocity[:, :2], axis=1))

    def signals(self) -> GaitSignals:
        """The signals recorded so far (at least one step)."""
        return GaitSignals(
            torque=np.concatenate(self._torque), torque_limit=self.env.limits.torque,
            q_hat=np.array(self._q_hat), contact=np.array(self._contact),
            foot_height=np.array(self._foot_height), foot_speed=np.array(self._foot_speed),
            policy_dt=self.env.config.policy_dt,
        )


def record_gait(actor: nn.Module, env: JueyingEnv, seed: int, command: CommandFn | np.ndarray,
                steps: int | None = None) -> tuple[pd.DataFrame, GaitSignals]:
    """`rollout` of one episode (the same arguments) and the `GaitSignals` recorded in it."""
    recorder = GaitRecorder(env)
    trace = rollout(actor, env, seed, command, steps, observe=recorder)
    return trace, recorder.signals()
