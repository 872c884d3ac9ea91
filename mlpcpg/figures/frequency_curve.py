"""Fig. 5: step frequency against speed, animal data (Maes et al.) and the fitted eq. 6."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mlpcpg.figures import style
from mlpcpg.rl.frequency import animal_frequency, reference_frequency


def figure_5(out_dir: Path, max_speed: float = 5.0, points: int = 400) -> list[Path]:
    """Red dashed: f = 1.314 + 0.762 ln v (drawn where it is >= 0 Hz); green solid: f_ref of
    eq. 6, through (almost) the origin. Speeds 0 to `max_speed` [m/s]."""
    speed = np.linspace(0.0, max_speed, points)
    animal = animal_frequency(np.maximum(speed, 1e-9))
    animal = np.where(animal >= 0.0, animal, np.nan)
    with style.paper_style():
        fig = style.new_figure(style.SINGLE_COLUMN, 2.0)
        ax = fig.subplots()
        ax.plot(speed, animal, color="red", linestyle="--",
                label=r"animal data: $f = 1.314 + 0.762\,\ln v$")
        ax.plot(speed, reference_frequency(speed), color="green",
                label=r"eq. 6: $f_{ref}$ (through the origin)")
        ax.set_xlim(0.0, max_speed)
        ax.set_ylim(bottom=0.0)
        ax.set_xlabel("velocity $v$ [m/s]")
        ax.set_ylabel("step frequency $f$ [Hz]")
        ax.legend(loc="lower right")
        return style.save_figure(fig, out_dir, "fig5_curve")
