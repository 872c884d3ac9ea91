"""A trained policy in a scene of the catalog, photographed headless with PyBullet's
TinyRenderer: what `mlpcpg snapshots` (a fixed camera, a few frames for the overlay figures)
and `mlpcpg video` (a camera following the robot, every k-th policy step) share.

Both cameras look from the side (+x to the right, slightly down), aimed with the base path of
a first rollout (`measure_path`): the fixed one at its middle, from as far as the whole path
needs; the following one (`following_camera`) along it, smoothed, from about 2 m, aimed below
the trunk so that the legs and the feet on the ground fill the frame. A `FrameRecorder`, the
`observe` hook of a second, identical rollout (`mlpcpg.evaluation.rollout.rollout`),
photographs the state each policy step reached, the state after reset included.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Container
from dataclasses import dataclass

import numpy as np
from torch import nn

from mlpcpg.envs.jueying import JueyingEnv, camera_matrices, render_rgb
from mlpcpg.evaluation.evaluation_env import evaluation_env
from mlpcpg.evaluation.rollout import rollout
from mlpcpg.figures.catalog import SCENARIOS

RENDER_FOV_DEG = 60.0  # vertical field of view of `render_rgb`
CAMERA_YAW_DEG, CAMERA_PITCH_DEG = 0.0, -15.0  # side view, looking slightly down
MIN_CAMERA_DISTANCE = 2.5  # [m]
FRAME_MARGIN = 0.7  # [m] kept in view beyond the base path on each side (half body + legs)
FOLLOW_SMOOTHING_S = 0.3  # [s] of the following camera's path: a 2 Hz sway kept 0.1 %, 1 Hz 17 %
# The following camera: 2 m from a point 0.2 m below the base (between trunk and feet), with a
# 45 deg vertical field of view: at 640 x 360 the standing robot (0.63 m from feet to trunk
# top) is about 140 px tall, its 0.85 m trunk about 200 px long, the ground under the feet in
# the frame.
FOLLOW_DISTANCE = 2.0  # [m]
FOLLOW_TARGET_DROP = 0.2  # [m]
FOLLOW_FOV_DEG = 45.0


def check_scenario(scenario: str) -> None:
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; allowed: {', '.join(SCENARIOS)}")


def scene_env(scenario: str, trained: dict, seconds: float) -> JueyingEnv:
    """The environment of catalog scene `scenario`, episodes of `seconds` started at rest with
    mild joint noise (the `forward` preset), in the environment the policy trained in
    (`trained`: EnvConfig overrides, `mlpcpg.settings.evaluation_settings.trained_env`)."""
    check_scenario(scenario)
    return evaluation_env(seconds, trained, **SCENARIOS[scenario].env)


@dataclass(frozen=True)
class Camera:
    """Where the camera looks: `target` (world, m) from `distance` [m], with a vertical field
    of view `fov` [deg]."""

    target: tuple[float, float, float]
    distance: float
    fov: float = RENDER_FOV_DEG

    def render(self, client: int, width: int, height: int) -> np.ndarray:
        return render_rgb(client, self.target, width, height, self.distance, CAMERA_YAW_DEG,
                          CAMERA_PITCH_DEG, self.fov)

    def matrices(self, client: int, width: int, height: int) -> tuple[tuple, tuple]:
        """The view and projection matrices `render` uses (`camera_matrices`)."""
        return camera_matrices(client, self.target, width, height, self.distance,
                               CAMERA_YAW_DEG, CAMERA_PITCH_DEG, self.fov)


def camera_for_path(x: np.ndarray, y: np.ndarray, z: np.ndarray, aspect: float) -> Camera:
    """A fixed camera centred on the base path that keeps its whole x extent in view."""
    half_width = (float(x.max()) - float(x.min())) / 2 + FRAME_MARGIN
    tan_half_horizontal = math.tan(math.radians(RENDER_FOV_DEG) / 2) * aspect
    distance = max(MIN_CAMERA_DISTANCE, half_width / tan_half_horizontal)
    target = ((float(x.max()) + float(x.min())) / 2, float(y.mean()), float(z.mean()))
    return Camera(target, distance)


def follow_targets(path: np.ndarray, dt: float,
                   smoothing: float = FOLLOW_SMOOTHING_S) -> np.ndarray:
    """The targets (n, 3) of a camera following the base along `path` (n, 3): base positions
    (world, m) `dt` [s] apart. Each is a local linear fit of the path with Gaussian weights
    (std `smoothing` [s]) evaluated at its time: it goes through a base moving at constant
    velocity, at any speed and up to both ends, while the sway of the gait, the shove of a cube
    and the drop of a fall are smoothed out."""
    path = np.asarray(path, dtype=float)
    if len(path) < 2:
        return path.copy()
    t = np.arange(len(path)) * dt
    lag = t[None, :] - t[:, None]  # [s] (target, sample)
    w = np.exp(-0.5 * (lag / smoothing) ** 2)
    s0, s1, s2 = w.sum(1), (w * lag).sum(1), (w * lag**2).sum(1)
    m0, m1 = w @ path, (w * lag) @ path
    # weighted least squares of path ~ c0 + c1 * lag; the target is c0
    return (s2[:, None] * m0 - s1[:, None] * m1) / (s0 * s2 - s1**2)[:, None]


def following_camera(path: np.ndarray, dt: float) -> Callable[[dict], Camera]:
    """The camera of a video as a function of a step's info (its `time`): from the side,
    FOLLOW_DISTANCE from the smoothed base path (`follow_targets` of `path`, the base positions
    (n, 3) of a first rollout, `dt` [s] apart) lowered by FOLLOW_TARGET_DROP."""
    targets = follow_targets(path, dt) - np.array([0.0, 0.0, FOLLOW_TARGET_DROP])

    def view(info: dict) -> Camera:
        x, y, z = targets[min(round(info["time"] / dt), len(targets) - 1)]
        return Camera((float(x), float(y), float(z)), FOLLOW_DISTANCE, FOLLOW_FOV_DEG)

    return view


def measure_path(actor: nn.Module, scenario: str, trained: dict, seconds: float, seed: int,
                 command: np.ndarray) -> np.ndarray:
    """The base positions (n + 1, 3) (world, m) of the state after reset and after every step
    of a first rollout, to aim the camera with: the rollout is deterministic, so the filmed
    one repeats it."""
    positions: list[np.ndarray] = []
    env = scene_env(scenario, trained, seconds)
    try:
        rollout(actor, env, seed, command, observe=lambda info: positions.append(
            np.asarray(info["base_position"], dtype=float)))
    finally:
        env.close()
    return np.stack(positions)


class FrameRecorder:
    """The `observe` hook of `rollout` that photographs the policy steps in `steps` (0 is the
    state after reset) through `view`: a function of the step's info giving the camera, called
    at every step (`lambda info: camera` for a fixed one)."""

    def __init__(self, env: JueyingEnv, view: Callable[[dict], Camera], steps: Container[int],
                 width: int, height: int):
        self.env, self.view, self.steps = env, view, steps
        self.width, self.height = width, height
        self.frames: list[np.ndarray] = []
        self.times: list[float] = []  # [s] of each frame
        self._last: tuple[float, Camera] | None = None

    def __call__(self, info: dict) -> None:
        camera = self.view(info)
        self._last = (info["time"], camera)
        if round(info["time"] / self.env.config.policy_dt) in self.steps:
            self._photograph(info["time"], camera)

    def finish(self) -> None:
        """Photograph the last state reached too, if it was not: the end of an episode cut
        short by a fall between two chosen steps."""
        if self._last is not None and (not self.times or self.times[-1] != self._last[0]):
            self._photograph(*self._last)

    def _photograph(self, time: float, camera: Camera) -> None:
        self.frames.append(camera.render(self.env.client, self.width, self.height))
        self.times.append(time)
