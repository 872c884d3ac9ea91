"""Left-right mirror symmetry of the robot, its observation and its action (not from the paper).

Reflecting the world in the robot's sagittal plane (base frame y -> -y) maps the robot of
`mlpcpg.robot` onto itself with the left and right legs exchanged (FL <-> FR, RL <-> RR): the
hips sit at y = +-0.10 m and every leg is built alike. Under that reflection a vector
(velocity, gravity) keeps x and z and flips y, and an angular velocity, a pseudo-vector, flips
x and z and keeps y. Hence, for the observation of `mlpcpg.contract`:
* base linear velocity (heading frame) (v_x, v_y, v_z) -> (v_x, -v_y, v_z);
* base angular velocity (base frame) (w_x, w_y, w_z) -> (-w_x, w_y, -w_z);
* gravity (base frame) (g_x, g_y, g_z) -> (g_x, -g_y, g_z);
* joints: every leg takes its mirror leg's values; a hip roll (axis +x on both sides, range
  symmetric about 0) flips sign, hip pitch and knee (axes along -y) keep theirs;
* goal (v_x, v_y, yaw rate) -> (v_x, -v_y, -yaw rate);
* the action filter's readout, where observed (filtered targets and their rates), as the
  joints (the filter acts on each joint alike).
The action (normalised joint targets, symmetric about 0 for the hip roll) mirrors as the joints.
Every Table V term is invariant under the reflection, so a mirrored transition is a transition
of the same task with the same reward (tests/test_symmetry.py steps a mirrored world to check).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import torch

from mlpcpg.contract import JOINTS_PER_LEG, LEGS, OBS_DIM, observes_action_filter

MIRROR_LEG_NAME = {"FL": "FR", "FR": "FL", "RL": "RR", "RR": "RL"}
#: Each leg's mirror leg, by index into LEGS.
MIRROR_LEG = tuple(LEGS.index(MIRROR_LEG_NAME[leg]) for leg in LEGS)


@dataclass(frozen=True)
class SignedPermutation:
    """x -> x[index] * sign over the last axis: entry i of the image is sign[i] x[index[i]]."""

    index: tuple[int, ...]
    sign: tuple[float, ...]

    def __post_init__(self) -> None:
        if sorted(self.index) != list(range(len(self.index))) or \
                len(self.sign) != len(self.index):
            raise ValueError("a signed permutation needs a permutation and one sign per entry")

    @cached_property
    def _tensors(self) -> tuple[torch.Tensor, torch.Tensor]:
        return torch.tensor(self.index), torch.tensor(self.sign)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        index, sign = self._tensors
        return x.index_select(-1, index.to(x.device)) * sign.to(x.device, x.dtype)

    def __add__(self, other: SignedPermutation) -> SignedPermutation:
        """The two maps side by side: self on the leading entries, `other` on the rest."""
        shift = len(self.index)
        return SignedPermutation(self.index + tuple(i + shift for i in other.index),
                                 self.sign + other.sign)


def leg_swap(values_per_leg: int, signs: tuple[float, ...] | None = None) -> SignedPermutation:
    """Exchange each leg's `values_per_leg` consecutive entries with its mirror leg's, with
    `signs` per entry within a leg (default all +1)."""
    signs = signs or (1.0,) * values_per_leg
    return SignedPermutation(
        tuple(MIRROR_LEG[leg] * values_per_leg + k for leg in range(len(LEGS))
              for k in range(values_per_leg)),
        signs * len(LEGS))


def joint_mirror() -> SignedPermutation:
    """Joint angles, velocities and normalised targets [rad, rad/s, -]: legs exchanged, hip roll
    negated."""
    return leg_swap(len(JOINTS_PER_LEG),
                    tuple(-1.0 if kind == "hip_roll" else 1.0 for kind in JOINTS_PER_LEG))


def _signs(*signs: float) -> SignedPermutation:
    """Every entry kept in place, times its sign (a vector's or a pseudo-vector's mirror)."""
    return SignedPermutation(tuple(range(len(signs))), signs)


def observation_mirror(obs_dim: int = OBS_DIM) -> SignedPermutation:
    """The observation of `mlpcpg.contract` of `obs_dim` values (module docstring)."""
    mirror = (_signs(1.0, -1.0, 1.0) + _signs(-1.0, 1.0, -1.0) + _signs(1.0, -1.0, 1.0)
              + joint_mirror() + joint_mirror() + _signs(1.0, -1.0, -1.0))
    if observes_action_filter(obs_dim):
        return mirror + joint_mirror() + joint_mirror()
    return mirror


def action_mirror() -> SignedPermutation:
    """The action: the normalised joint targets, mirrored as the joints."""
    return joint_mirror()
