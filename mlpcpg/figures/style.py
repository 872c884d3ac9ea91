"""One look for every figure: fonts, sizes, colours per configuration, panel letters, saving.

Sizes follow the IEEE two-column layout of the paper: a single-column figure is 3.5 in wide,
a double-column (figure*) one 7.16 in. Every figure is written as PNG (300 dpi) and PDF.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import matplotlib as mpl
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from mlpcpg.io import atomic_write

SINGLE_COLUMN = 3.5  # [in]
DOUBLE_COLUMN = 7.16  # [in]
DPI = 300
FORMATS = ("png", "pdf")

RC_PARAMS = {
    "font.family": "DejaVu Sans",
    "font.size": 7,
    "axes.labelsize": 7,
    "axes.titlesize": 7,
    "legend.fontsize": 6,
    "xtick.labelsize": 6,
    "ytick.labelsize": 6,
    "axes.linewidth": 0.6,
    "lines.linewidth": 1.0,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "savefig.dpi": DPI,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.02,
    "pdf.fonttype": 42,  # embed TrueType, so the text stays editable
}

#: Paper names (section IV-A) and colours of the configurations, in the paper's order (that of
#: mlpcpg.settings.configurations.CONFIGURATIONS; tests/test_figures.py keeps the three equal).
LABELS = {
    "fixed-1.5hz": "Fixed 1.5Hz",
    "fixed-3hz": "Fixed 3.0Hz",
    "adaptive-curve": "Adaptive Curve",
    "adaptive-free": "Adaptive Free",
    "baseline-phase-mlp": "Phase MLP (baseline)",
}
COLORS = {
    "fixed-1.5hz": "#1f77b4",
    "fixed-3hz": "#ff7f0e",
    "adaptive-curve": "#2ca02c",
    "adaptive-free": "#d62728",
    "baseline-phase-mlp": "#7f7f7f",
}
#: The four configurations the paper compares (section IV-A); every comparison panel names them.
PAPER_CONFIGURATIONS = ("fixed-1.5hz", "fixed-3hz", "adaptive-curve", "adaptive-free")

LEGS = ("FL", "FR", "RL", "RR")
LEG_COLORS = dict(zip(LEGS, ("#1b9e77", "#d95f02", "#7570b3", "#e7298a"), strict=True))
# Diagonal legs move together in a trot: solid front, dashed rear lines keep both visible.
LEG_LINESTYLES = dict(zip(LEGS, ("-", "-", "--", "--"), strict=True))
JOINTS = ("hip_roll", "hip_pitch", "knee")
JOINT_LABELS = {"hip_roll": "hip roll", "hip_pitch": "hip pitch", "knee": "knee"}
JOINT_COLORS = dict(zip(JOINTS, ("#66a61e", "#e6ab02", "#a6761d"), strict=True))
TARGET_STYLE = {"color": "black", "linestyle": "--", "linewidth": 0.8, "zorder": 3}
TRANSLUCENT_THICK = {"linewidth": 3.0, "alpha": 0.35}


def ordered(configurations: Iterable[str]) -> list[str]:
    """The given configuration names in the paper's order (unknown names last, sorted)."""
    names = set(configurations)
    return [c for c in LABELS if c in names] + sorted(names - set(LABELS))


def label(configuration: str) -> str:
    return LABELS.get(configuration, configuration)


def color(configuration: str) -> str:
    return COLORS.get(configuration, "black")


@contextmanager
def paper_style() -> Iterator[None]:
    """Matplotlib settings of all figures, restored on exit (non-interactive backend)."""
    with mpl.rc_context(RC_PARAMS):
        yield


def new_figure(width: float, height: float, layout: str = "constrained") -> Figure:
    """A figure of `width` x `height` inches; `layout="compressed"` packs image panels.

    A bare `Figure` (no pyplot): no GUI backend, no global figure list to leak into.
    """
    return Figure(figsize=(width, height), layout=layout)


def panel_letter(ax: Axes, letter: str, text: str = "") -> None:
    """Bold panel letter (A, B, D1, ...) above the top left of the axes, as in the paper,
    followed by an optional plain-text caption of the panel."""
    ax.set_title(rf"$\bf{{{letter}}}$" + (f"  {text}" if text else ""), loc="left")


def save_figure(fig: Figure, out_dir: Path, name: str) -> list[Path]:
    """Write `out_dir/name.png` and `.pdf` atomically and return the paths."""
    paths = []
    for fmt in FORMATS:
        path = Path(out_dir) / f"{name}.{fmt}"
        atomic_write(path, lambda tmp, fmt=fmt: fig.savefig(tmp, format=fmt))
        paths.append(path)
    return paths
