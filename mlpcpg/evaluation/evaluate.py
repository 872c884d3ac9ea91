"""`mlpcpg evaluate`: run the chosen section IV suites on one checkpoint, write the tables.

Suites and the tables they write (schema.TABLES):
  sweep -> velocity_sweep.csv, ramp -> velocity_ramp.csv, gait -> gait.csv,
  trajectory -> trajectory.csv + trajectory_summary.csv, robustness -> robustness.csv,
  interpret -> cpg_matrices.csv + cpg_joints.csv.
The constant-speed episodes are shared by sweep, gait and interpret. The `configuration` and
`seed` columns are the checkpoint's training configuration and seed. `provenance.json` records
the checkpoint, settings, suites, definitions (power model, command law), the source tree, and
the environment the policy ran in: every suite runs it in the env it trained in (the EnvConfig
overrides of its training config, e.g. no filters) from its own initial CPG distribution
(`cpg_start`); a policy trained from another distribution than the paper's also gets the sweep
from the paper's (`velocity_sweep.csv` rows with as_trained false).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import pandas as pd
import torch

from mlpcpg.checkpoint import load_policy
from mlpcpg.evaluation import interpret, locomotion, robustness, target_following
from mlpcpg.evaluation.columns import PROVENANCE
from mlpcpg.evaluation.curves import CURVES, Curve
from mlpcpg.evaluation.evaluation_env import initial_cpg
from mlpcpg.evaluation.table_files import write_table
from mlpcpg.io import atomic_write_json
from mlpcpg.provenance import now_iso, provenance
from mlpcpg.settings.evaluation_settings import SUITES, EvalSettings
from mlpcpg.settings.train_config import trained_env


def resolve_suites(names: Sequence[str]) -> tuple[str, ...]:
    """Suite names in run order; `all` means every suite. ValueError for an unknown name."""
    unknown = [n for n in names if n not in (*SUITES, "all")]
    if unknown:
        raise ValueError(f"unknown suite {unknown[0]!r}; allowed: all, {', '.join(SUITES)}")
    if not names or "all" in names:
        return SUITES
    return tuple(s for s in SUITES if s in names)


def evaluate(checkpoint: Path, out: Path, suites: Sequence[str] = ("all",),
             settings: EvalSettings | None = None,
             trajectories: Sequence[str] = tuple(CURVES),
             expected_configuration: str | None = None) -> list[Path]:
    """Evaluate one checkpoint; returns the written files. Bad input (missing, corrupt or
    foreign checkpoint, a checkpoint of another configuration than `expected_configuration`,
    an unknown suite or trajectory, an `out` that cannot be created) raises before any
    simulation."""
    settings = settings or EvalSettings()
    chosen = resolve_suites(suites)
    curves = [target_following.resolve_curve(name) for name in trajectories]
    actor, payload = load_policy(checkpoint, expected_configuration)
    Path(out).mkdir(parents=True, exist_ok=True)
    started = now_iso()
    configuration = payload["train_config"]["configuration"]
    seed = int(payload["train_config"]["seed"])
    trained = trained_env(payload["train_config"])
    tables = _run_suites(actor, set(chosen), settings, curves, trained)
    written = [write_table(out, name, frame, configuration, seed)
               for name, frame in tables.items()]
    record = provenance(
        {"checkpoint": str(Path(checkpoint).resolve()), "suites": list(chosen),
         "trajectories": [name for name, _ in curves], "settings": asdict(settings),
         "configuration": configuration, "train_seed": seed,
         "environment": {"env_overrides": trained, "cpg_start": initial_cpg(actor),
                         "paper_cpg_start_sweep": "sweep" in chosen
                         and initial_cpg(actor) not in ("paper", "none")},
         "definitions": {"cost_of_transport": locomotion.POWER_MODEL,
                         "command_law": target_following.COMMAND_LAW},
         "checkpoint_provenance": payload.get("provenance")},
        settings.seed, started)
    written.append(atomic_write_json(Path(out) / PROVENANCE, record))
    return written


def _run_suites(actor: torch.nn.Module, suites: set[str], settings: EvalSettings,
                curves: list[tuple[str, Curve]],
                trained: dict) -> dict[str, pd.DataFrame]:
    tables: dict[str, pd.DataFrame] = {}
    speeds = locomotion.required_speeds(settings, suites)
    traces, mass_kg = locomotion.constant_speed_traces(actor, speeds, settings, trained)
    if "sweep" in suites:
        tables["velocity_sweep.csv"] = locomotion.velocity_sweep(
            traces, actor, mass_kg, settings,
            locomotion.paper_start_traces(actor, settings, trained))
    if "ramp" in suites:
        tables["velocity_ramp.csv"] = locomotion.velocity_ramp(actor, settings, trained)
    if "gait" in suites:
        tables["gait.csv"] = locomotion.gait(traces, actor, settings)
    if "trajectory" in suites:
        rows = {name: target_following.follow(actor, curve, settings, trained)
                for name, curve in curves}
        tables["trajectory.csv"] = pd.concat(rows.values(), ignore_index=True)
        tables["trajectory_summary.csv"] = pd.DataFrame(
            [target_following.summarise(rows[name], curve, settings.target_speed)
             for name, curve in curves])
    if "robustness" in suites:
        tables["robustness.csv"] = robustness.robustness(actor, settings, trained)
    if "interpret" in suites:
        tables["cpg_matrices.csv"] = interpret.cpg_matrices(actor)
        tables["cpg_joints.csv"] = locomotion.cpg_joints(traces, actor, settings)
    return tables

