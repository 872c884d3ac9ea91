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
from pathlib import Path

import numpy as np

from mlpcpg.checkpoint import load_policy
from mlpcpg.envs.jueying import JueyingEnv
from mlpcpg.envs.simulator import pybullet as p
from mlpcpg.evaluation.evaluation_env import initial_cpg
from mlpcpg.evaluation.rollout import rollout
from mlpcpg.figures.catalog import SCENARIOS
from mlpcpg.figures.scene import (
    Camera,
    FrameRecorder,
    camera_for_path,
    check_scenario,
    measure_path,
    scene_env,
)
from mlpcpg.io import atomic_write
from mlpcpg.settings.train_config import trained_env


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
    check_scenario(scenario)
    if frames < 1:
        raise ValueError(f"frames must be >= 1, got {frames}")
    actor, payload = load_policy(Path(checkpoint))
    trained = trained_env(payload["train_config"])
    seconds = duration_s or SCENARIOS[scenario].duration_s
    command = np.array([speed, 0.0, 0.0])

    path = measure_path(actor, scenario, trained, seconds, seed, command)
    camera = camera_for_path(path[:, 0], path[:, 1], path[:, 2], width / height)
    steps = {int(s) for s in np.linspace(0, len(path) - 1, frames).round()}  # 0: after reset

    env = scene_env(scenario, trained, seconds)
    try:
        recorder = FrameRecorder(env, lambda info: camera, steps, width, height)
        rollout(actor, env, seed, command, steps=len(path) - 1, observe=recorder)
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
