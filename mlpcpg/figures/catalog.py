"""The paper's figures and the snapshot scenes, by name, as data: what each figure is called
and reads, and what each scene sets up. No plotting or physics loads here, so the command line
and the Snakemake DAG can list them at once (mlpcpg.figures.make draws the figures,
mlpcpg.figures.snapshots renders the scenes)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class FigureEntry:
    """One figure: its file stem (written as PNG and PDF) and the inputs it reads (fields of
    mlpcpg.figures.make.FigureInputs: evals, runs, snapshots)."""

    stem: str
    needs: tuple[str, ...] = ()


#: `mlpcpg figures --only` numbers, in the paper's order.
FIGURE_CATALOG: dict[str, FigureEntry] = {
    "1": FigureEntry("fig1_side_overlay", ("snapshots",)),
    "2": FigureEntry("fig2_cpg"),
    "5": FigureEntry("fig5_curve"),
    "6": FigureEntry("fig6_compare", ("evals", "runs")),
    "7": FigureEntry("fig7_step_length", ("evals",)),
    "8": FigureEntry("fig8_phase", ("evals",)),
    "9": FigureEntry("fig9_trajectory_following", ("evals",)),
    "10": FigureEntry("fig10_robustness", ("snapshots",)),
}


@dataclass(frozen=True)
class Scenario:
    """A snapshot scene: its figure title, environment settings and episode length [s]."""

    title: str
    env: dict = field(default_factory=dict)
    duration_s: float = 3.0


#: Fig. 1 uses `flat`; Fig. 10 panels A-D use the other four, in this order (section IV-E).
SCENARIOS: dict[str, Scenario] = {
    "flat": Scenario("Flat ground"),
    "uneven_terrain": Scenario("Uneven terrain", {"terrain": "bumps"}, 4.0),
    # The first cube flies at 4 s: run past it.
    "perturbation": Scenario("External disturbance", {"cube_interval_s": 4.0}, 5.0),
    "stairs": Scenario("Stairs", {"terrain": "stairs"}, 4.0),
    "load": Scenario("External load", {"payload_kg": 20.0}),
}
