"""Target following of section IV-D (Fig. 9): a moving target on a parametric curve.

Curves are `mlpcpg.evaluation.curves.Curve`s (the named ones are its CURVES); any such
callable works as well. The target moves along the curve at a constant speed
(arc length `target_speed * t`, computed on a dense sampling) and stops at its end.

Command law (section IV-D). The paper writes v_x = -x_target^base, v_y = -y_target^base,
omega = -arctan(y_target^base / x_target^base). Read with x_target^base as the target's
coordinates in the base frame, the first two would drive the robot away from the target, so
x_target^base must be the base's position relative to the target; under that reading the yaw
term, whose ratio is unchanged by the sign flip, would turn the robot away. The reading used here
moves the robot toward the target: with e = R(yaw)^T (p_target - p_base) the target in the
base heading frame (planar, [m]),
    v_x = clip(e_x, -1, 4) m/s,  v_y = clip(e_y, -0.75, 0.75) m/s,
    omega = clip(atan2(e_y, e_x), -1, 1) rad/s,
a proportional law with unit gain (1/s); atan2 equals the paper's arctan for a target ahead and
keeps turning toward a target behind.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from torch import nn

from mlpcpg.contract import POLICY_DT
from mlpcpg.evaluation import signals
from mlpcpg.evaluation.curves import CURVES, Curve
from mlpcpg.evaluation.evaluation_env import evaluation_env
from mlpcpg.evaluation.rollout import rollout
from mlpcpg.settings.evaluation_settings import EvalSettings

VX_BOUNDS = (-1.0, 4.0)  # [m/s]
VY_BOUNDS = (-0.75, 0.75)  # [m/s]
YAW_RATE_BOUNDS = (-1.0, 1.0)  # [rad/s]
CURVE_SAMPLES = 4001  # dense sampling for arc length and distance to the path
PATH_TOLERANCE = 0.3  # [m] a path point counts as reached when the base passes this close
COMMAND_LAW = ("e = target in the base heading frame [m]; v_x = clip(e_x, -1, 4), "
               "v_y = clip(e_y, -0.75, 0.75), yaw rate = clip(atan2(e_y, e_x), -1, 1)")




def resolve_curve(curve: str | Curve) -> tuple[str, Curve]:
    """(name, curve) of a named curve or of a callable; ValueError listing the allowed names
    for an unknown name."""
    if callable(curve):
        return getattr(curve, "__name__", "custom"), curve
    if curve not in CURVES:
        raise ValueError(f"unknown trajectory {curve!r}; allowed: {', '.join(CURVES)}")
    return curve, CURVES[curve]


class MovingTarget:
    """A target moving at `speed` [m/s] along `curve`, from its start to its end."""

    def __init__(self, curve: Curve, speed: float):
        self.path = np.asarray(curve(np.linspace(0.0, 1.0, CURVE_SAMPLES)), dtype=float)
        if self.path.shape != (CURVE_SAMPLES, 2) or not np.all(np.isfinite(self.path)):
            raise ValueError("a curve must map u (n,) to finite planar points (n, 2)")
        self.arc = np.concatenate(
            [[0.0], np.cumsum(np.linalg.norm(np.diff(self.path, axis=0), axis=1))]
        )
        self.speed = speed

    def position(self, t: np.ndarray | float) -> np.ndarray:
        """Target position(s) [m] at time(s) t [s], shape (..., 2)."""
        s = np.minimum(self.speed * np.asarray(t, dtype=float), self.arc[-1])
        return np.stack([np.interp(s, self.arc, self.path[:, 0]),
                         np.interp(s, self.arc, self.path[:, 1])], axis=-1)


def command_toward(target_xy: np.ndarray, base_xy: np.ndarray, yaw: float) -> np.ndarray:
    """The bounded command (v_x [m/s], v_y [m/s], yaw rate [rad/s]) toward a world target."""
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = np.asarray(target_xy, dtype=float) - np.asarray(base_xy, dtype=float)[:2]
    ex, ey = c * dx + s * dy, -s * dx + c * dy
    return np.array([
        np.clip(ex, *VX_BOUNDS), np.clip(ey, *VY_BOUNDS),
        np.clip(math.atan2(ey, ex), *YAW_RATE_BOUNDS),
    ])


def follow(actor: nn.Module, curve: str | Curve, settings: EvalSettings,
           trained: dict | None = None) -> pd.DataFrame:
    """trajectory.csv rows of one curve: per step the target the command was computed from,
    the base position (world) [m], the bounded command and the measured velocities (heading
    frame) [m/s, rad/s]. Before the first step the base is at the origin facing +x."""
    name, curve = resolve_curve(curve)
    target = MovingTarget(curve, settings.target_speed)

    def command(t: float, info: dict) -> np.ndarray:
        base = info.get("base_position", np.zeros(3))
        return command_toward(target.position(t), base, info.get("base_yaw", 0.0))

    env = evaluation_env(settings.trajectory_seconds, trained)
    try:
        trace = rollout(actor, env, settings.seed, command)
    finally:
        env.close()
    goal = target.position(trace["time"].to_numpy())
    return pd.DataFrame({
        "trajectory": name, "time": trace["time"], "target_x": goal[:, 0],
        "target_y": goal[:, 1], "x": trace["x"], "y": trace["y"],
        "command_vx": trace["cmd_vx"], "command_vy": trace["cmd_vy"],
        "command_yaw_rate": trace["cmd_yaw_rate"],
        "vx": trace["vx"], "vy": trace["vy"], "yaw_rate": trace["yaw_rate"],
        "fell": trace["fell"],
    })


def path_completed(rows: pd.DataFrame, target: MovingTarget) -> float:
    """Fraction of the path the robot followed: the furthest arc length, among the points the
    target has already passed, that the base came within PATH_TOLERANCE of, over the path
    length (a robot cannot be credited with path ahead of the target)."""
    base = rows[["x", "y"]].to_numpy(dtype=float)
    passed = np.minimum(target.speed * rows["time"].to_numpy(dtype=float) + target.speed
                        * POLICY_DT, target.arc[-1])  # target's arc length at the step's end
    best = 0.0
    for start in range(0, len(base), 64):
        points, reach = base[start:start + 64], passed[start:start + 64]
        near = np.linalg.norm(points[:, None, :] - target.path[None], axis=2) <= PATH_TOLERANCE
        near &= target.arc[None, :] <= reach[:, None]
        if near.any():
            best = max(best, float(target.arc[np.flatnonzero(near.any(axis=0))[-1]]))
    return best / float(target.arc[-1])


def summarise(rows: pd.DataFrame, curve: str | Curve,
              target_speed: float) -> dict[str, float | bool | str]:
    """trajectory_summary.csv row of one followed curve (`follow` rows, the target moving at
    `target_speed` [m/s]):
    * tracking_error [m]: RMS planar distance between base and target over the steps while
      the target moved (until it reached the end of the curve or the robot fell);
    * path_completed: fraction of the path followed (`path_completed`);
    * fall_time [s]: when the robot fell (NaN if it did not); fell;
    * velocity_tracking_error [m/s]: RMS planar |command - measured| velocity."""
    name, curve = resolve_curve(curve)
    target = MovingTarget(curve, target_speed)
    moving = rows["time"].to_numpy(dtype=float) * target_speed < target.arc[-1]
    offset = (rows[["x", "y"]].to_numpy(dtype=float)
              - rows[["target_x", "target_y"]].to_numpy(dtype=float))[moving]
    error = (rows[["command_vx", "command_vy"]].to_numpy(dtype=float)
             - rows[["vx", "vy"]].to_numpy(dtype=float))
    fell = rows["fell"].to_numpy(dtype=bool)
    return {
        "trajectory": name,
        "tracking_error": signals.rms(offset),
        "path_completed": path_completed(rows, target) if len(rows) else 0.0,
        "fall_time": float(rows["time"].to_numpy()[fell][0]) + POLICY_DT if fell.any()
        else float("nan"),
        "velocity_tracking_error": signals.rms(error),
        "fell": bool(fell.any()),
    }
