"""One metrics.csv row: the means of what a run logged since the last row and, where due, the
deterministic walking (and turning) evaluation of its policy."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from torch import nn

from mlpcpg.evaluation.walking import evaluate_turning, evaluate_walking
from mlpcpg.seeds import selection_seed
from mlpcpg.settings.train_config import TrainConfig

if TYPE_CHECKING:
    from mlpcpg.envs.jueying import JueyingEnv


def log_row(step: int, episodes: int, interval: dict[str, list[float]]) -> dict:
    """One metrics.csv row: the mean of every value logged since the last row, and the spread
    of the CPG frequency."""
    row: dict[str, float | int | str] = {"step": step, "episodes": episodes}
    for key, values in interval.items():
        row[key] = float(np.mean(values))
    if "train/frequency" in interval:
        row["train/frequency_std"] = float(np.std(interval["train/frequency"]))
    return row


def evaluation(actor: nn.Module, env: JueyingEnv, config: TrainConfig) -> dict[str, float]:
    """The in-training evaluation of `actor` (evaluate_walking, and evaluate_turning with
    `config.eval_yaw_rate`), on the episode seeds of best-policy selection."""
    report = evaluate_walking(actor, env, config.eval_episodes, seed=selection_seed(config.seed))
    if config.eval_yaw_rate > 0:
        report.update(evaluate_turning(actor, env, config.eval_episodes,
                                       selection_seed(config.seed), config.eval_yaw_rate))
    return report
