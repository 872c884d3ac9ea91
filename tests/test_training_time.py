"""The pipeline's start line: how many training jobs and how long they take, from the rate of
finished runs of the same learner work."""

import json
from pathlib import Path

import pytest

from mlpcpg.training_time import (
    REFERENCE_RUNS,
    makespan,
    measured_rate,
    start_line,
    steps_done,
    work,
)


def finished_run(folder: Path, steps: int, wall_time_s: float, **sac) -> None:
    folder.mkdir(parents=True)
    config = {"algo": "sac", "sac": {"learner": "sac", "updates_per_step": 1, **sac}}
    (folder / "run.json").write_text(json.dumps({"config": config, "steps": steps,
                                                 "wall_time_s": wall_time_s}))


def test_the_rate_is_the_median_of_runs_of_the_same_work_here_before_the_reference(tmp_path):
    local, reference = tmp_path / "runs", tmp_path / "reference"
    for i, wall in enumerate((100.0, 200.0, 400.0)):
        finished_run(reference / f"r{i}", 10_000, wall)
    finished_run(reference / "four", 10_000, 1000.0, updates_per_step=4)
    key = work({"algo": "sac", "sac": {"learner": "sac", "updates_per_step": 1}})
    rate = measured_rate(key, local, reference)
    assert (rate.steps_per_s, rate.runs, rate.local) == (50.0, 3, False)
    finished_run(local / "mine", 10_000, 500.0)
    rate = measured_rate(key, local, reference)
    assert (rate.steps_per_s, rate.runs, rate.local) == (20.0, 1, True)
    assert measured_rate(("sac", "crossq", 1), local, reference) is None


def test_a_pipeline_train_block_and_a_run_config_name_the_same_work():
    block = {"algo": "sac", "steps": 100, "sac": {"learner": "sac", "updates_per_step": 4,
                                                  "learning_rate": 3e-4}}
    recorded = {"algo": "sac", "seed": 1, "sac": {"learner": "sac", "updates_per_step": 4}}
    older = {"seed": 0, "sac": {"updates_per_step": 4}}  # before algo and learner existed
    assert work(block) == work(recorded) == work(older) == ("sac", "sac", 4)
    assert work({"algo": "ppo", "sac": {}}) == ("ppo",)


def test_the_committed_reference_runs_give_the_rates_of_both_recipes():
    """Table III's 4 updates per step at about 24 steps/s, the walking recipe's 1 at 40-90."""
    four, one = measured_rate(("sac", "sac", 4)), measured_rate(("sac", "sac", 1))
    assert REFERENCE_RUNS.is_dir()
    assert 20 < four.steps_per_s < 30 and 40 < one.steps_per_s < 90


def test_jobs_are_packed_longest_first_onto_the_lanes():
    assert makespan([3, 3, 2, 2, 2], 2) == 7
    assert makespan([5], 4) == 5 and makespan([1, 1, 1], 1) == 3


def test_the_line_gives_jobs_steps_and_wall_time(tmp_path):
    rate = measured_rate(("sac", "sac", 1))
    line = start_line([250_000] * 10, 2, ("sac", "sac", 1), rate)
    assert line.startswith("training: 10 jobs, 2,500,000 environment steps in all (SAC with 1 "
                           "update per step): expect about ")
    hours = 5 * 250_000 / rate.steps_per_s / 3600
    assert f"{hours:.1f} h of wall time (up to 2 at a time here" in line
    assert "committed reference runs (results/reference)" in line
    assert "all at once on the cluster" in start_line([100] * 3, 2, ("sac", "sac", 1), rate,
                                                      cluster=True)
    assert "no finished run" in start_line([100], 2, ("sac", "crossq", 1), None)
    assert start_line([], 2, ("sac", "sac", 1), rate) == "training: no training job to run"


@pytest.mark.parametrize(("text", "step"), [('{"step": 1200}', 1200), ("{", 0), (None, 0)])
def test_a_resumed_run_counts_only_its_steps_left(tmp_path, text, step):
    if text is not None:
        (tmp_path / "progress.json").write_text(text)
    assert steps_done(tmp_path) == step
