"""Robustness tests of section IV-E (Fig. 10) on a policy trained on flat ground.

Scenes (mlpcpg/settings/robustness_scenes.py; the terrains in mlpcpg/settings/terrain_specs.py,
the disturbances in mlpcpg/envs/scenarios.py):
* the paper's four, the headline rows: uneven_terrain (the project's blocks, heights
  U(0, 0.1) m, from 1 m ahead), perturbation (a 5 kg cube thrown at the trunk every 4 s from a
  random side), stairs (twelve 0.05 m steps from 1 m ahead), load (a 20 kg payload on the
  trunk);
* the graded terrain scenes (not from the paper): flat ground, block fields U(0, 0.02) and
  U(0, 0.05) m, smooth-bump fields U(0, 0.02), U(0, 0.05) and U(0, 0.1) m, beside the
  paper's field and stairs (`EvalSettings.robustness_scenes` picks the set).
Each trial commands `robustness_speed` forward for `robustness_seconds` from rest; trial k of
evaluation seed s uses seed 1000 s + k (initial joint noise, CPG state, cube directions, and
the random terrain of a seeded scene: every trial walks another field; mlpcpg.seeds).
`success`: no fall and at least `progress_fraction` (70 %) of the commanded distance covered
(robustness_scenes.robustness_success); `no_fall`: the rule before issue 33, no fall for the
whole episode. Distance is along the initial heading [m] and the velocity tracking error is
the RMS of (commanded - measured) forward velocity [m/s] over the whole episode, start-up
included.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from torch import nn

from mlpcpg.evaluation import signals
from mlpcpg.evaluation.evaluation_env import evaluation_env
from mlpcpg.evaluation.rollout import distance_along_initial_heading, rollout
from mlpcpg.seeds import robustness_trial_seed
from mlpcpg.settings.evaluation_settings import EvalSettings
from mlpcpg.settings.robustness_scenes import (
    SCENE_SETS,
    SCENES,
    commanded_distance,
    robustness_success,
)


def robustness(actor: nn.Module, settings: EvalSettings,
               trained: dict | None = None) -> pd.DataFrame:
    """robustness.csv: one row per scene (of settings.robustness_scenes) and trial, in the
    trained environment (`trained`: EnvConfig overrides, evaluation_env) with the scene's
    terrain or disturbance added."""
    rows = []
    command = np.array([settings.robustness_speed, 0.0, 0.0])
    commanded = commanded_distance(settings.robustness_speed, settings.robustness_seconds)
    for name in SCENE_SETS[settings.robustness_scenes]:
        env, env_overrides = None, None
        try:
            for trial in range(settings.trials):
                seed = robustness_trial_seed(settings.seed, trial)
                overrides = SCENES[name].env_overrides(seed)
                if overrides != env_overrides:  # build a new world only when it differs
                    if env is not None:
                        env.close()
                    env = evaluation_env(settings.robustness_seconds, trained, **overrides)
                    env_overrides = overrides
                trace = rollout(actor, env, seed, command)
                fell, distance = bool(trace["fell"].any()), distance_along_initial_heading(trace)
                rows.append({
                    "scenario": name, "trial": trial, "trial_seed": seed,
                    "success": robustness_success(fell, distance, commanded,
                                                  settings.progress_fraction),
                    "no_fall": not fell, "distance": distance, "commanded_distance": commanded,
                    "velocity_tracking_error": signals.rms(trace["cmd_vx"] - trace["vx"]),
                })
        finally:
            if env is not None:
                env.close()
    return pd.DataFrame(rows)
