"""Robustness tests of section IV-E (Fig. 10) on a policy trained on flat ground.

Scenarios (the disturbances live in mlpcpg/envs/terrain.py and scenarios.py):
* uneven_terrain: random flat-topped bumps 0-0.1 m high from 1 m ahead (terrain_seed = the
  trial seed, so every trial walks a different field);
* perturbation: a 5 kg cube thrown at the trunk every 4 s from a random side;
* stairs: twelve 0.05 m steps from 1 m ahead;
* load: a 20 kg payload fixed on the trunk.
Each trial commands `robustness_speed` forward for `robustness_seconds` from rest; trial k of
evaluation seed s uses seed 1000 s + k (initial joint noise, CPG state, cube directions).
Success = no fall for the whole episode. Distance is along the initial heading [m] and the
velocity tracking error is the RMS of (commanded - measured) forward velocity [m/s] over the
whole episode, start-up included.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pandas as pd
from torch import nn

from mlpcpg.evaluation import signals
from mlpcpg.evaluation.rollout import distance_along_initial_heading, rollout
from mlpcpg.evaluation.settings import EvalSettings, make_env
from mlpcpg.seeds import robustness_trial_seed

CUBE_INTERVAL_S = 4.0  # [s]
PAYLOAD_KG = 20.0  # [kg]

#: Scenario name -> EnvConfig overrides for a trial seed.
SCENARIOS: dict[str, Callable[[int], dict]] = {
    "uneven_terrain": lambda seed: {"terrain": "bumps", "terrain_seed": seed},
    "perturbation": lambda seed: {"cube_interval_s": CUBE_INTERVAL_S},
    "stairs": lambda seed: {"terrain": "stairs"},
    "load": lambda seed: {"payload_kg": PAYLOAD_KG},
}


def robustness(actor: nn.Module, settings: EvalSettings,
               trained: dict | None = None) -> pd.DataFrame:
    """robustness.csv: one row per scenario and trial, in the trained environment (`trained`:
    EnvConfig overrides, settings.make_env) with the scenario's disturbance added."""
    rows = []
    command = np.array([settings.robustness_speed, 0.0, 0.0])
    for scenario, overrides_for in SCENARIOS.items():
        env, env_overrides = None, None
        try:
            for trial in range(settings.trials):
                seed = robustness_trial_seed(settings.seed, trial)
                overrides = overrides_for(seed)
                if overrides != env_overrides:  # build a new world only when it differs
                    if env is not None:
                        env.close()
                    env = make_env(settings.robustness_seconds, trained, **overrides)
                    env_overrides = overrides
                trace = rollout(actor, env, seed, command)
                rows.append({
                    "scenario": scenario, "trial": trial, "trial_seed": seed,
                    "success": not bool(trace["fell"].any()),
                    "distance": distance_along_initial_heading(trace),
                    "velocity_tracking_error": signals.rms(trace["cmd_vx"] - trace["vx"]),
                })
        finally:
            if env is not None:
                env.close()
    return pd.DataFrame(rows)
