"""Fig. 1 and Fig. 10: overlaid snapshots of the robot's motion, from `mlpcpg snapshots` files.

Each frame's robot is cut out of its frame by comparing it with the empty scene (pixels that
differ by more than `CHANGE_THRESHOLD`) and pasted onto the empty scene, earlier frames more
transparent than later ones, so the picture reads as motion from faint to solid.
"""

from __future__ import annotations

import string
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mlpcpg.figures import style
from mlpcpg.figures.catalog import SCENARIOS

CHANGE_THRESHOLD = 12  # [0-255 intensity] a pixel this much off the empty scene shows the robot
FIRST_ALPHA = 0.35  # opacity of the earliest frame; the last is opaque
FIG11_SCENARIOS = ("uneven_terrain", "perturbation", "stairs", "load")  # panels A-D


@dataclass(frozen=True)
class Snapshots:
    """The content of one `<scenario>.npz`: frames (n, h, w, 3) and background (h, w, 3) as
    uint8 RGB, frame times [s], and the scenario and configuration names."""

    frames: np.ndarray
    background: np.ndarray
    times: np.ndarray
    scenario: str
    configuration: str


def read_snapshots(snapshot_dir: Path, scenario: str) -> Snapshots:
    """Load `snapshot_dir/<scenario>.npz`; raise naming the file if it is missing or foreign."""
    path = Path(snapshot_dir) / f"{scenario}.npz"
    if not path.is_file():
        raise FileNotFoundError(f"snapshot file not found: {path} (make it with `mlpcpg "
                                f"snapshots --scenario {scenario}`)")
    with np.load(path, allow_pickle=False) as data:
        missing = {"frames", "background", "times", "scenario", "configuration"} - set(data)
        if missing:
            raise ValueError(f"{path} is not a snapshot file: it lacks "
                             f"{', '.join(sorted(missing))}")
        if str(data["scenario"]) != scenario:
            raise ValueError(f"{path} holds snapshots of scenario {str(data['scenario'])!r}")
        return Snapshots(data["frames"], data["background"], data["times"],
                         str(data["scenario"]), str(data["configuration"]))


def overlay(frames: np.ndarray, background: np.ndarray) -> np.ndarray:
    """Alpha-blend the changed pixels of each frame onto `background`, in order; uint8 RGB."""
    picture = background.astype(float)
    base = background.astype(int)
    alphas = np.linspace(FIRST_ALPHA, 1.0, len(frames)) if len(frames) > 1 else [1.0]
    for frame, alpha in zip(frames, alphas, strict=True):
        changed = np.abs(frame.astype(int) - base).max(axis=-1) > CHANGE_THRESHOLD
        picture[changed] = (1 - alpha) * picture[changed] + alpha * frame[changed]
    return picture.round().astype(np.uint8)


def _image_panel(ax, snapshots: Snapshots, letter: str = "") -> None:
    """The overlay, captioned with the scene, the policy and the time span of the frames."""
    ax.imshow(overlay(snapshots.frames, snapshots.background))
    ax.set_axis_off()
    caption = (f"{SCENARIOS[snapshots.scenario].title}\n{style.label(snapshots.configuration)}, "
               f"{snapshots.times[0]:.2f}-{snapshots.times[-1]:.2f} s")
    if letter:
        style.panel_letter(ax, letter, caption)
    else:
        ax.set_title(caption, loc="left")


def figure_1(out_dir: Path, snapshot_dir: Path) -> list[Path]:
    """Fig. 1 (single column): the `flat` snapshots overlaid."""
    snapshots = read_snapshots(snapshot_dir, "flat")
    h, w = snapshots.background.shape[:2]
    with style.paper_style():
        height = style.SINGLE_COLUMN * h / w + 0.2
        fig = style.new_figure(style.SINGLE_COLUMN, height, "compressed")
        _image_panel(fig.subplots(), snapshots)
        return style.save_figure(fig, out_dir, "fig1_side_overlay")


def figure_10(out_dir: Path, snapshot_dir: Path) -> list[Path]:
    """Fig. 10 (single column, 2 x 2): (A) uneven terrain, (B) external disturbance,
    (C) stairs, (D) external load."""
    panels = [read_snapshots(snapshot_dir, s) for s in FIG11_SCENARIOS]
    h, w = panels[0].background.shape[:2]
    with style.paper_style():
        height = style.SINGLE_COLUMN * h / w + 0.4
        fig = style.new_figure(style.SINGLE_COLUMN, height, "compressed")
        for ax, snapshots, letter in zip(fig.subplots(2, 2).flat, panels,
                                         string.ascii_uppercase, strict=False):
            _image_panel(ax, snapshots, letter)
        return style.save_figure(fig, out_dir, "fig10_robustness")
