"""The fifteen reward terms of Table V, each a named function, and their weighted sum.

Every term is an RBF kernel (eq. 7) or an indicator and lies in [0, 1]; the weights are those of
Table V (they sum to 31, so the total reward lies in [0, 1]).

Choices the paper leaves open (docs/spec.md lists every such choice), made here:

* v_x, v_y and the angular velocities are expressed in the heading frame (the base frame turned
  by the base yaw only); v_z is the world vertical velocity.
* Swing & stance: h_f is the height of the foot sphere's lowest point above the terrain below
  it, v_f the horizontal speed of the foot [m/s], and the desired swing height h_hat_f is
  `SWING_HEIGHT` = 0.10 m (not given by the paper).
* Base height target h_hat_b: the trunk height of the nominal standing posture (robot.py).

Beside Table V, two terms not from the paper, each 0 unless a run sets its weight
(`EnvConfig.action_rate_weight`): `action_rate`, a penalty on the change of the joint targets
from one policy step to the next (issue 33, item 4: a smoothness incentive for a policy whose
targets step so far that the PD saturates); with it the reward lies in [-4 w, 1]. And a
swing-clearance reward, also 0 unless a run sets its numerator over 31
(`EnvConfig.swing_clearance_weight`, issue 33, item 4): `swing_clearance`, the mean over the
feet of their height above the terrain capped at `SWING_HEIGHT`, which pays for lifted feet
only (Table V's swing & stance term also pays for four still feet, so raising its weight
rewards standing); with numerator w the reward's upper bound rises by w / 31.

A run may also reweight a Table V term (`weighted_terms`; `EnvConfig.swing_stance_weight`,
issue 33, item 4: swing-height shaping, not from the paper): the numerator changes, the
denominator stays 31, so the reward then lies in [0, (31 - 2 + w) / 31] for a swing & stance
numerator w.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

SWING_HEIGHT = 0.10  # [m] desired swing-foot height of the swing & stance term


def rbf(x: np.ndarray | float, target: np.ndarray | float, width: float) -> float:
    """Eq. 7: K(x, x_hat, c) = exp(c * ||x_hat - x||^2), with c < 0."""
    diff = np.subtract(target, x, dtype=float)
    return math.exp(width * float(np.vdot(diff, diff)))


def rbf_scalar(x: float, target: float, width: float) -> float:
    """Eq. 7 for one number: the same operations as `rbf` without NumPy's per-call cost."""
    diff = target - x
    return math.exp(width * (diff * diff))


def rbf_each(x: np.ndarray, target: np.ndarray | float, width: float) -> np.ndarray:
    """Eq. 7 for each row of `x` (the last axis is the vector), shape x.shape[:-1]."""
    diff = np.subtract(target, x, dtype=float)
    return np.exp(width * np.einsum("...i,...i->...", diff, diff))


@dataclass(frozen=True)
class RewardInputs:
    """Everything the reward reads from one policy step (SI units)."""

    command: np.ndarray  # (3,) target v_x [m/s], v_y [m/s], yaw rate [rad/s]
    base_velocity: np.ndarray  # (3,) v_x, v_y in the heading frame, v_z world [m/s]
    angular_velocity: np.ndarray  # (3,) roll, pitch, yaw rate in the heading frame [rad/s]
    gravity_base: np.ndarray  # (3,) unit gravity vector in the base frame
    base_height: float  # [m] above the terrain under the base
    base_height_target: float  # [m]
    joint_torque: np.ndarray  # (12,) [N m]
    joint_velocity: np.ndarray  # (12,) [rad/s]
    foot_height: np.ndarray  # (4,) lowest point of each foot above the terrain [m]
    foot_speed: np.ndarray  # (4,) horizontal foot speed, world frame [m/s]
    foot_xy: np.ndarray  # (4, 2) foot positions, world frame [m]
    hip_xy: np.ndarray  # (4, 2) hip-roll axis positions, world frame [m]
    base_xy: np.ndarray  # (2,) base position, world frame [m]
    body_ground_contact: bool  # trunk or an upper leg touches the ground
    self_collision: bool


def forward_velocity(s: RewardInputs) -> float:
    return rbf_scalar(s.base_velocity[0], s.command[0], -4.6)


def lateral_velocity(s: RewardInputs) -> float:
    return rbf_scalar(s.base_velocity[1], s.command[1], -4.6)


def vertical_velocity(s: RewardInputs) -> float:
    return rbf_scalar(s.base_velocity[2], 0.0, -4.6)


def roll_velocity(s: RewardInputs) -> float:
    return rbf_scalar(s.angular_velocity[0], 0.0, -1.87)


def pitch_velocity(s: RewardInputs) -> float:
    return rbf_scalar(s.angular_velocity[1], 0.0, -1.87)


def yaw_velocity(s: RewardInputs) -> float:
    return rbf_scalar(s.angular_velocity[2], s.command[2], -1.87)


def base_orientation(s: RewardInputs) -> float:
    return rbf(s.gravity_base, np.array([0.0, 0.0, -1.0]), -2.35)


def base_height(s: RewardInputs) -> float:
    return rbf_scalar(s.base_height, s.base_height_target, -51.17)


def joint_torque(s: RewardInputs) -> float:
    return rbf(s.joint_torque, 0.0, -0.001)


def joint_velocity(s: RewardInputs) -> float:
    return rbf(s.joint_velocity, 0.0, -0.026)


def ground_contact(s: RewardInputs) -> float:
    return 0.0 if s.body_ground_contact else 1.0


def self_collision(s: RewardInputs) -> float:
    return 0.0 if s.self_collision else 1.0


def swing_stance(s: RewardInputs) -> float:
    lifted = (s.foot_height - SWING_HEIGHT) * s.foot_speed
    return float(np.mean(rbf_each(lifted[:, None], 0.0, -460.0)))


def body_placement(s: RewardInputs) -> float:
    return rbf(s.foot_xy.mean(axis=0), s.base_xy, -51.17)


def foot_placement(s: RewardInputs) -> float:
    return float(np.mean(rbf_each(s.foot_xy, s.hip_xy, -51.17)))


RewardTerm = Callable[[RewardInputs], float]

#: Table V: term name -> (function, weight numerator over 31).
REWARD_TERMS: dict[str, tuple[RewardTerm, float]] = {
    "forward_velocity": (forward_velocity, 8),
    "lateral_velocity": (lateral_velocity, 4),
    "vertical_velocity": (vertical_velocity, 1),
    "roll_velocity": (roll_velocity, 1),
    "pitch_velocity": (pitch_velocity, 1),
    "yaw_velocity": (yaw_velocity, 4),
    "base_orientation": (base_orientation, 2),
    "base_height": (base_height, 2),
    "joint_torque": (joint_torque, 1),
    "joint_velocity": (joint_velocity, 1),
    "ground_contact": (ground_contact, 1),
    "self_collision": (self_collision, 1),
    "swing_stance": (swing_stance, 2),
    "body_placement": (body_placement, 1),
    "foot_placement": (foot_placement, 1),
}
WEIGHT_DENOMINATOR = 31.0
#: (logged key, function, weight) of one reward term.
WeightedTerm = tuple[str, RewardTerm, float]


def weighted_terms(numerators: Mapping[str, float] | None = None) -> tuple[WeightedTerm, ...]:
    """Every Table V term with its weight, its numerator over 31; `numerators` replaces the
    numerators of the terms it names (a run's reshaping of the reward, not from the paper)."""
    numerators = dict(numerators or {})
    unknown = sorted(set(numerators) - set(REWARD_TERMS))
    if unknown:
        raise ValueError(f"unknown reward terms {unknown}; the terms are {list(REWARD_TERMS)}")
    return tuple((f"reward/{name}", fn, numerators.get(name, weight) / WEIGHT_DENOMINATOR)
                 for name, (fn, weight) in REWARD_TERMS.items())


#: Table V as the paper weights it.
TABLE_V_TERMS = weighted_terms()


#: The key of the action-rate term (not from the paper) among the reward terms an env reports.
ACTION_RATE_KEY = "reward/action_rate"


def action_rate(action: np.ndarray, previous_action: np.ndarray | None, weight: float) -> float:
    """-weight * mean over the joints of (a_j - a'_j)^2, `action` and `previous_action` the
    normalised joint targets in [-1, 1] of this and the last policy step (legged_gym's
    action_rate term sums over the joints; the mean keeps the weight's meaning apart from the
    joint count). 0 at an episode's first step (no previous action) and for weight 0."""
    if previous_action is None or weight == 0.0:
        return 0.0
    change = np.subtract(action, previous_action, dtype=float)
    return -weight * float(np.vdot(change, change)) / change.size


#: The key of the swing-clearance term (not from the paper) among the reward terms an env reports.
SWING_CLEARANCE_KEY = "reward/swing_clearance"
#: The keys of the terms beside Table V's, each 0 unless a run weights it.
EXTRA_TERM_KEYS = (ACTION_RATE_KEY, SWING_CLEARANCE_KEY)


def swing_clearance(foot_height: np.ndarray, numerator: float) -> float:
    """numerator / 31 * mean over the feet of min(max(h_f, 0), SWING_HEIGHT) / SWING_HEIGHT,
    `foot_height` the lowest point of each foot above the terrain under it [m]: in [0,
    numerator / 31], 0 for four feet on the ground, the full weight for four feet at or above
    0.10 m. Swing-height shaping without the still-foot reward of Table V's swing & stance term
    (not from the paper)."""
    if numerator == 0.0:
        return 0.0
    lifted = np.clip(np.asarray(foot_height, dtype=float), 0.0, SWING_HEIGHT) / SWING_HEIGHT
    return numerator / WEIGHT_DENOMINATOR * float(np.mean(lifted))


def compute_reward(s: RewardInputs, weighted: tuple[WeightedTerm, ...] = TABLE_V_TERMS
                   ) -> tuple[float, dict[str, float]]:
    """Weighted sum of the terms (Table V unless `weighted` reweights it) and the weighted
    value of every term (`reward/<name>`)."""
    terms = {key: weight * fn(s) for key, fn, weight in weighted}
    return float(sum(terms.values())), terms
