"""Snapshots for Fig. 1 and Fig. 10: run a trained policy in a scenario and photograph it.

This is the only simulation behind the figures, kept apart from the figure functions: it
writes `<out>/<scenario>.npz` (frames, the empty scene behind them, their times), and
`mlpcpg.figures.overlays` turns those files into the figures.

The camera is fixed for the whole episode (a side view, +x to the right), so the frames
overlay into one picture of the motion. It is aimed at the middle of the path, which a first
deterministic rollout measures; a second identical rollout takes the frames. The robot starts
at rest with mild joint noise (the `forward` initial state) and is commanded straight ahead, in
the environment the policy trained in (e.g. without filters) and from its own initial CPG
distribution; the file records both.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mlpcpg.checkpoint import load_policy
from mlpcpg.envs.config import EnvConfig, InitDistribution
from mlpcpg.envs.jueying import JueyingEnv, render_rgb
from mlpcpg.envs.simulator import pybullet as p
from mlpcpg.evaluation.rollout import rollout
from mlpcpg.evaluation.settings import initial_cpg, trained_env
from mlpcpg.figures.catalog import SCENARIOS
from mlpcpg.io import atomic_write

RENDER_FOV_DEG = 60.0  # vertical field of view of `render_rgb`
CAMERA_YAW_DEG, CAMERA_PITCH_DEG = 0.0, -15.0  # side view, looking slightly down
MIN_CAMERA_DISTANCE = 2.5  # [m]
FRAME_MARGIN = 0.7  # [m] kept in view beyond the base path on each side (half body + legs)


@dataclass(frozen=True)
class Camera:
    """Where the fixed camera looks: `target` (world, m) from `distance` [m]."""

    target: tuple[float, float, float]
    distance: float

    def render(self, client: int, width: int, height: int) -> np.ndarray:
        return render_rgb(client, self.target, width, height, self.distance, CAMERA_YAW_DEG,
                          CAMERA_PITCH_DEG)


def camera_for_path(x: np.ndarray, y: np.ndarray, z: np.ndarray, aspect: float) -> Camera:
    """A camera centred on the base path that keeps its whole x extent in view."""
    half_width = (float(x.max()) - float(x.min())) / 2 + FRAME_MARGIN
    tan_half_horizontal = math.tan(math.radians(RENDER_FOV_DEG) / 2) * aspect
    distance = max(MIN_CAMERA_DISTANCE, half_width / tan_half_horizontal)
    target = ((float(x.max()) + float(x.min())) / 2, float(y.mean()), float(z.mean()))
    return Camera(target, distance)


class FrameRecorder:
    """A fixed command for `rollout` that also photographs the scene at chosen policy steps.

    `rollout` calls its command function at reset (time 0) and after every step, with the
    simulation in the state just reached: that is when the frame of that step is taken.
    """

    def __init__(self, env: JueyingEnv, command: np.ndarray, steps: set[int], camera: Camera,
                 width: int, height: int):
        self.env, self.command, self.steps, self.camera = env, command, steps, camera
        self.width, self.height = width, height
        self.frames: list[np.ndarray] = []
        self.times: list[float] = []

    def __call__(self, time: float, info: dict) -> np.ndarray:
        if round(time / self.env.config.policy_dt) in self.steps:
            self.frames.append(self.camera.render(self.env.client, self.width, self.height))
            self.times.append(time)
        return self.command


def empty_scene(env: JueyingEnv, camera: Camera, width: int, height: int) -> np.ndarray:
    """The scene without the robot, payload and cubes (the overlay background); the
    environment is unusable afterwards."""
    cid = env.client
    keep = set(env.terrain.body_ids)
    bodies = [p.getBodyUniqueId(i, physicsClientId=cid) for i in range(p.getNumBodies(
        physicsClientId=cid))]
    for body in bodies:
        if body not in keep:
            p.removeBody(body, physicsClientId=cid)
    return camera.render(cid, width, height)


def record_snapshots(checkpoint: Path, scenario: str, out_dir: Path, frames: int = 6,
                     width: int = 320, height: int = 240, speed: float = 1.0, seed: int = 0,
                     duration_s: float | None = None) -> Path:
    """Run the deterministic policy of `checkpoint` in `scenario` at `speed` m/s forward and
    write `out_dir/<scenario>.npz` with `frames` evenly spaced frames; returns its path.

    The file holds frames (n, height, width, 3) uint8, background (height, width, 3) uint8,
    times (n,) [s], and scenario, configuration, checkpoint, seed, speed, env_overrides (JSON
    of the trained environment's EnvConfig overrides) and cpg_start. An episode ends
    early if the robot falls: the frames then span what it did.
    """
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; allowed: {', '.join(SCENARIOS)}")
    if frames < 1:
        raise ValueError(f"frames must be >= 1, got {frames}")
    actor, payload = load_policy(Path(checkpoint))
    spec = SCENARIOS[scenario]
    trained = trained_env(payload["train_config"])
    config = EnvConfig(episode_seconds=duration_s or spec.duration_s,
                       init=InitDistribution.preset("forward"), **{**trained, **spec.env})
    command = np.array([speed, 0.0, 0.0])

    env = JueyingEnv(config)
    try:
        path = rollout(actor, env, seed, command)
    finally:
        env.close()
    camera = camera_for_path(path["x"].to_numpy(), path["y"].to_numpy(), path["z"].to_numpy(),
                             width / height)
    steps = {int(s) for s in np.linspace(0, len(path) - 1, frames).round()}

    env = JueyingEnv(config)
    try:
        recorder = FrameRecorder(env, command, steps, camera, width, height)
        rollout(actor, env, seed, recorder, steps=len(path))
        background = empty_scene(env, camera, width, height)
    finally:
        env.close()

    out = Path(out_dir) / f"{scenario}.npz"

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:
            np.savez_compressed(
                f, frames=np.stack(recorder.frames), background=background,
                times=np.asarray(recorder.times), scenario=scenario,
                configuration=payload["train_config"]["configuration"],
                checkpoint=str(checkpoint), seed=seed, speed=speed,
                env_overrides=json.dumps(trained), cpg_start=initial_cpg(actor),
            )

    return atomic_write(out, write)
