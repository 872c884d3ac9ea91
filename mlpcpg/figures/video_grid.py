"""Side-by-side rollout videos (`mlpcpg video-grid`): several policies in one scene, each
filmed for one episode from the same seed and command as `mlpcpg video` films it
(mlpcpg.figures.video.film_episode), in a grid of labelled panels in one animated GIF.

The panels share one clock: at every time a frame of any panel was taken, each panel shows
its latest frame, so a panel whose robot fell holds its fall to the end. Rows hold `columns`
panels, a shorter last row centred (five panels, three columns: 3 + 2). Each panel has its
label on a strip above it. Beside `<out>.gif`, `<out>.json` records the provenance and, per
panel, the checkpoint, the label and whether and when the robot fell.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from mlpcpg.checkpoint import CheckpointError
from mlpcpg.figures.scene import check_scenario
from mlpcpg.figures.video import END_HOLD_S, Film, film_episode, write_gif
from mlpcpg.io import atomic_write, atomic_write_json
from mlpcpg.provenance import git_commit, now_iso, provenance
from mlpcpg.settings.video_settings import VideoSettings, check_grid

GAP = 4  # [px] between panels and around the grid
BACKGROUND = (255, 255, 255)
LABEL_BACKGROUND = (225, 225, 225)  # grey: the strip stands apart from the panel's white sky
LABEL_COLOUR = (0, 0, 0)


def label_height(panel_height: int) -> int:
    """[px] of the label strip above a panel: about an eighth of its height."""
    return max(12, round(panel_height / 8))


def label_strip(text: str, width: int, height: int) -> np.ndarray:
    """The strip (height x width x 3, uint8) with `text` centred on it, in a font sized to
    the strip."""
    image = Image.new("RGB", (width, height), LABEL_BACKGROUND)
    font = ImageFont.load_default(size=max(8, round(height * 0.7)))
    ImageDraw.Draw(image).text((width / 2, height / 2), text, fill=LABEL_COLOUR, font=font,
                               anchor="mm")
    return np.asarray(image)


def panel_origins(n: int, columns: int, width: int, height: int) -> list[tuple[int, int]]:
    """The (row, column) pixel of the top-left corner of each of `n` cells (label strip and
    panel, `width` x `height` [px] together), `columns` to a row, the last row centred."""
    origins = []
    for i in range(n):
        row, column = divmod(i, columns)
        in_row = min(columns, n - row * columns)
        offset = (columns - in_row) * (width + GAP) // 2
        origins.append((GAP + row * (height + GAP), GAP + offset + column * (width + GAP)))
    return origins


def compose(panels: Sequence[np.ndarray], strips: Sequence[np.ndarray],
            origins: Sequence[tuple[int, int]], shape: tuple[int, int]) -> np.ndarray:
    """One grid frame (shape[0] x shape[1] x 3): each panel under its label strip, at its
    origin."""
    frame = np.empty((*shape, 3), dtype=np.uint8)
    frame[:] = BACKGROUND
    for panel, strip, (top, left) in zip(panels, strips, origins, strict=True):
        frame[top:top + len(strip), left:left + strip.shape[1]] = strip
        top += len(strip)
        frame[top:top + panel.shape[0], left:left + panel.shape[1]] = panel
    return frame


def on_one_clock(films: Sequence[Film]) -> tuple[list[float], list[list[int]]]:
    """The times [s] at which any film took a frame, and for each time the index of each
    film's latest frame taken by then."""
    times = sorted({round(t, 6) for film in films for t in film.times})
    indices = [[max(0, bisect.bisect_right(film.times, t + 1e-9) - 1) for film in films]
               for t in times]
    return times, indices


def record_video_grid(checkpoints: Sequence[Path], out: Path,
                      labels: Sequence[str] | None = None, scenario: str = "flat",
                      settings: VideoSettings | None = None, columns: int = 3) -> Path:
    """Film the policy of each of `checkpoints` for one episode of `scenario` (panels of
    `settings.width` x `settings.height`) and write the labelled grid to `out` (a .gif) and
    its metadata to `out` with suffix .json; `labels` default to the checkpoints'
    configurations. Returns the GIF's path. Bad arguments fail before any simulation."""
    settings = settings or VideoSettings()
    started, commit = now_iso(), git_commit()
    out = Path(out)
    check_scenario(scenario)
    check_grid(len(checkpoints), None if labels is None else len(labels), columns, out)
    for checkpoint in checkpoints:
        if not Path(checkpoint).is_file():
            raise CheckpointError(f"checkpoint not found: {checkpoint}")
    out.parent.mkdir(parents=True, exist_ok=True)  # an unwritable folder fails before any work

    films = [film_episode(checkpoint, scenario, settings) for checkpoint in checkpoints]
    labels = list(labels) if labels is not None else \
        [film.payload["train_config"]["configuration"] for film in films]

    strip_height = label_height(settings.height)
    strips = [label_strip(label, settings.width, strip_height) for label in labels]
    cell = (settings.width, strip_height + settings.height)
    columns = min(columns, len(films))
    rows = -(-len(films) // columns)
    shape = (GAP + rows * (cell[1] + GAP), GAP + columns * (cell[0] + GAP))
    origins = panel_origins(len(films), columns, *cell)
    times, indices = on_one_clock(films)
    frames = [compose([film.frames[i] for film, i in zip(films, chosen, strict=True)],
                      strips, origins, shape) for chosen in indices]

    gif = atomic_write(out, lambda tmp: write_gif(tmp, frames, times))
    config = {"scenario": scenario, "columns": columns, **asdict(settings)}
    atomic_write_json(out.with_suffix(".json"), {
        **provenance(config, settings.seed, started, commit),
        "panels": [{"checkpoint": str(checkpoint), "label": label,
                    "configuration": film.payload["train_config"]["configuration"],
                    "env_overrides": film.trained, "cpg_start": film.cpg_start,
                    "fell": film.fell, "fall_time_s": film.episode_s if film.fell else None,
                    "episode_s": film.episode_s}
                   for checkpoint, label, film in zip(checkpoints, labels, films, strict=True)],
        "size_px": [shape[1], shape[0]], "frames": len(frames),
        "frame_times_s": [round(t, 6) for t in times], "end_hold_s": END_HOLD_S,
        "gif": gif.name,
    })
    return gif
