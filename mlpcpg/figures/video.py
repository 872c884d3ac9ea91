"""Rollout videos: a trained policy in a scene of the catalog, as an animated GIF.

`record_video` runs the deterministic policy for one episode (until it falls or the time limit)
in the scene's environment as the policy trained in it (e.g. without filters), from rest with
mild joint noise and `speed` m/s commanded straight ahead, like the snapshots. A side-view
camera 2 m away follows the base along its smoothed path (measured by a first, identical
rollout: mlpcpg.figures.scene.following_camera), legs and feet in the frame, and photographs
the state after reset and after every k-th policy step (k = 25 Hz / fps), and the last state
reached if a fall ends the episode between two of them. Each frame is shown for the episode
time until the next one (real time), the last for `END_HOLD_S` before the GIF loops.

It writes `<out>/<scenario>.gif` and `<out>/<scenario>.json`: provenance (config, seed,
package version, git commit) and the outcome: whether and when the robot fell, the episode
length and the time of every frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from PIL import Image

from mlpcpg.checkpoint import load_policy
from mlpcpg.evaluation.evaluation_env import initial_cpg
from mlpcpg.evaluation.rollout import rollout
from mlpcpg.figures.scene import (
    FrameRecorder,
    check_scenario,
    following_camera,
    measure_path,
    scene_env,
)
from mlpcpg.io import atomic_write, atomic_write_json
from mlpcpg.provenance import git_commit, now_iso, provenance
from mlpcpg.settings.env_config import EnvConfig
from mlpcpg.settings.train_config import trained_env
from mlpcpg.settings.video_settings import VideoSettings, frame_stride

END_HOLD_S = 1.0  # [s] the last frame stays this long before the GIF starts again


def write_gif(path: Path, frames: Sequence[np.ndarray], times: Sequence[float]) -> None:
    """An animated GIF, looping, of RGB uint8 `frames` taken at episode `times` [s]: each is
    shown until the next one's time, the last for END_HOLD_S. GIF delays count 10 ms; at
    25 Hz / k every delay is a whole number of them. Pillow stores consecutive identical
    frames as one, shown for their summed time (a robot lying still): the playback is the
    same."""
    delays = np.append(np.diff(times), END_HOLD_S) * 1000.0  # [ms]
    images = [Image.fromarray(frame) for frame in frames]
    images[0].save(path, format="GIF", save_all=True, append_images=images[1:],
                   duration=[round(d) for d in delays], loop=0)


@dataclass(frozen=True)
class Film:
    """One filmed episode: the frames (RGB uint8, height x width x 3) and their episode times
    [s], the rollout's trace, the checkpoint's payload and the trained env's overrides."""

    frames: list[np.ndarray]
    times: list[float]
    trace: pd.DataFrame
    payload: dict
    trained: dict
    stride: int  # policy steps per frame
    dt: float  # [s] policy step
    cpg_start: str  # the actor's initial CPG state distribution (initial_cpg)

    @property
    def fell(self) -> bool:
        return bool(self.trace["fell"].iloc[-1])

    @property
    def episode_s(self) -> float:
        return len(self.trace) * self.dt


def film_episode(checkpoint: Path, scenario: str, settings: VideoSettings) -> Film:
    """Run the policy of `checkpoint` for one episode of `scenario` and photograph it with
    the following camera, `settings.width` x `settings.height`, every k-th step."""
    check_scenario(scenario)
    actor, payload = load_policy(Path(checkpoint))
    trained = trained_env(payload["train_config"])

    dt = EnvConfig(**trained).policy_dt
    stride = frame_stride(settings.fps, dt)  # at the trained env's rate, should it differ

    command = np.array([settings.speed, 0.0, 0.0])
    view = following_camera(
        measure_path(actor, scenario, trained, settings.seconds, settings.seed, command), dt)

    env = scene_env(scenario, trained, settings.seconds)
    try:
        recorder = FrameRecorder(env, view, range(0, env.config.max_episode_steps + 1, stride),
                                 settings.width, settings.height)
        trace = rollout(actor, env, settings.seed, command, observe=recorder)
        recorder.finish()
    finally:
        env.close()
    return Film(recorder.frames, recorder.times, trace, payload, trained, stride, dt,
                initial_cpg(actor))


def record_video(checkpoint: Path, scenario: str, out_dir: Path,
                 settings: VideoSettings | None = None) -> Path:
    """Render one episode of the policy of `checkpoint` in `scenario` (catalog SCENARIOS) to
    `out_dir/<scenario>.gif`, with its metadata in `out_dir/<scenario>.json`; returns the
    GIF's path. Both files are written atomically."""
    settings = settings or VideoSettings()
    started, commit = now_iso(), git_commit()
    check_scenario(scenario)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)  # an unwritable folder fails before any work
    film = film_episode(checkpoint, scenario, settings)

    gif = atomic_write(out_dir / f"{scenario}.gif",
                       lambda tmp: write_gif(tmp, film.frames, film.times))
    config = {"checkpoint": str(checkpoint), "scenario": scenario,
              "configuration": film.payload["train_config"]["configuration"],
              "env_overrides": film.trained, "cpg_start": film.cpg_start,
              **asdict(settings)}
    atomic_write_json(out_dir / f"{scenario}.json", {
        **provenance(config, settings.seed, started, commit),
        "fell": film.fell, "fall_time_s": film.episode_s if film.fell else None,
        "episode_s": film.episode_s,
        "frames": len(film.frames), "frame_stride_steps": film.stride,
        "frame_times_s": [round(t, 6) for t in film.times], "end_hold_s": END_HOLD_S,
        "gif": gif.name,
    })
    return gif
