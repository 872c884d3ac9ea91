"""Settings of `mlpcpg video` (mlpcpg.figures.video), validated; each field is a
`--<field-name>` option and a key of the pipeline config's `videos` block. Loads neither torch
nor the physics, so the command line parses at once."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mlpcpg.contract import POLICY_DT
from mlpcpg.settings.options import option, validate

POLICY_RATE_HZ = 1.0 / POLICY_DT  # [Hz] 25: a video frame is taken every k-th policy step


def frame_stride(fps: float, policy_dt: float = POLICY_DT) -> int:
    """Policy steps per video frame at `fps`; ValueError unless `fps` is the policy rate
    divided by a whole number (25, 12.5, 8.33, ... Hz at the default 25 Hz)."""
    rate = 1.0 / policy_dt
    stride = max(1, round(rate / fps))
    if fps > rate * (1 + 1e-9) or abs(stride * fps - rate) > 1e-6 * rate:
        allowed = ", ".join(f"{rate / k:.4g}" for k in range(1, 6))
        raise ValueError(f"video.fps must be the policy rate of {rate:g} Hz divided by a whole "
                         f"number ({allowed}, ...), got {fps:g}")
    return stride


@dataclass(frozen=True)
class VideoSettings:
    """How a rollout video is made: the episode, the command and the picture."""

    seconds: float = option(10.0, "episode length; the video ends earlier if the robot falls",
                            gt=0, unit="s")
    fps: float = option(12.5, "frames per second of episode time: the policy rate (25 Hz) "
                        "divided by a whole number", gt=0, le=POLICY_RATE_HZ, unit="Hz")
    width: int = option(640, "frame width", ge=16, unit="px")
    height: int = option(360, "frame height", ge=16, unit="px")
    speed: float = option(1.0, "forward command", ge=0, unit="m/s")
    seed: int = option(0, "initial-state seed (joint noise, CPG state, cube throws)", ge=0)

    def __post_init__(self) -> None:
        validate(self, "video")
        frame_stride(self.fps)


def check_grid(checkpoints: int, labels: int | None, columns: int, out: Path) -> None:
    """ValueError unless a video grid of `checkpoints` panels, with `labels` labels (None:
    the configurations), `columns` to a row, can be written to `out` (a .gif)."""
    if checkpoints < 1:
        raise ValueError("video grid: no checkpoints given")
    if labels is not None and labels != checkpoints:
        raise ValueError(f"video grid: {labels} labels for {checkpoints} checkpoints")
    if columns < 1:
        raise ValueError(f"video grid: columns must be >= 1, got {columns}")
    if Path(out).suffix != ".gif":
        raise ValueError(f"video grid: the output must be a .gif, got {out}")
