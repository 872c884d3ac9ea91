"""Steps to walk and the stability after it (mlpcpg/evaluation/learning.py), on made-up runs."""

from pathlib import Path

import pandas as pd
import pytest

from mlpcpg.cli import main
from mlpcpg.evaluation.learning import FALL, WALK, steps_to_walk, summarise


def _metrics(evals: list[tuple[float, float]], every: int = 10_000) -> pd.DataFrame:
    """Log rows every 5k steps, an evaluation (walk, fall) every `every` steps."""
    rows = []
    for i in range(1, len(evals) * every // 5000 + 1):
        step = 5000 * i
        walk, fall = evals[step // every - 1] if step % every == 0 else (None, None)
        rows.append({"step": step, WALK: walk, FALL: fall, "loss/critic": 0.1})
    return pd.DataFrame(rows)


@pytest.mark.parametrize(("evals", "expected"), [
    # walks at the 3rd evaluation and keeps it
    ([(0, 0), (0.4, 0.6), (0.8, 0.0), (0.6, 0.2), (1.0, 0.0), (0.6, 0.0)], 30_000),
    # the first 0.8 has a fall; one fall at 0.2 after it is allowed, a 0.4 is not
    ([(0.8, 0.2), (0.8, 0.0), (0.6, 0.2), (0.6, 0.4), (1.0, 0.0), (1.0, 0), (1, 0), (1, 0)],
     50_000),
    # a relapse of the walk rate to 0.4 restarts the search
    ([(1.0, 0.0), (0.4, 0.0), (1.0, 0.0), (1.0, 0.0), (0.8, 0.0), (0.6, 0.0)], 30_000),
    # qualifying, but fewer than three evaluations after it: not shown
    ([(0, 0), (0, 0), (1.0, 0.0), (1.0, 0.0), (1.0, 0.0)], None),
    ([(0.6, 0.0)] * 8, None),
])
def test_steps_to_walk(evals, expected):
    assert steps_to_walk(_metrics(evals)) == expected


def test_the_reference_sac_runs_by_the_definition():
    """The committed SAC reference runs (adaptive-curve, 250k steps, evaluations every 10k):
    seed 0 never keeps walking for three evaluations; seed 1 does from 200k."""
    root = Path(__file__).resolve().parents[1] / "results/reference/set/runs/adaptive-curve"
    assert steps_to_walk(pd.read_csv(f"{root}/seed0/metrics.csv")) is None
    assert steps_to_walk(pd.read_csv(f"{root}/seed1/metrics.csv")) == 200_000


def test_summary_and_table_of_a_run_folder(tmp_path, capsys):
    metrics = _metrics([(0, 1.0), (0.8, 0.0), (0.6, 0.2), (0.8, 0.0), (1.0, 0.0), (0.6, 0.0)])
    metrics.to_csv(tmp_path / "metrics.csv", index=False)
    pd.DataFrame({"step": metrics["step"], "wall_time_s": metrics["step"] / 50.0}).to_csv(
        tmp_path / "timing.csv", index=False)
    summary = summarise(tmp_path, "run")
    assert (summary.steps_to_walk, summary.wall_time_to_walk_s) == (20_000, 400.0)
    assert summary.worst_fall_rate_after_walking == 0.2
    assert (summary.steps_per_s, summary.evaluations) == (50.0, 6)
    assert main(["learning-table", str(tmp_path)]) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[0].startswith("| run | steps | steps to walk |") and "| 20k | 7 |" in table[2]


def test_a_run_without_an_evaluation_is_refused(tmp_path, capsys):
    pd.DataFrame({"step": [1000], WALK: [None], FALL: [None]}).to_csv(
        tmp_path / "metrics.csv", index=False)
    pd.DataFrame({"step": [1000], "wall_time_s": [10.0]}).to_csv(tmp_path / "timing.csv",
                                                                  index=False)
    assert main(["learning-table", str(tmp_path)]) == 2
    assert "has no evaluation yet" in capsys.readouterr().err
