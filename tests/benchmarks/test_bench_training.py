"""Environment steps per second of the full training loop (`mlpcpg train`) on 1 and 2 cores.

Each case trains adaptive-curve at the paper's SAC sizes (4 updates of batch 128 per step) and
reads the rate off `timing.csv` between two rows of the learning phase, so start-up, the
initial collection and the final evaluation are not counted. Run on an otherwise idle machine:
the two-core cases need both cores.
"""

from dataclasses import replace

import pandas as pd
import pytest

from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.training.dispatch import train

pytestmark = pytest.mark.benchmark

LEARNING_STARTS, FIRST_ROW, STEPS = 200, 300, 800
BASE = TrainConfig(steps=STEPS, learning_starts=LEARNING_STARTS, log_interval=100,
                   eval_interval=STEPS, eval_episodes=1, checkpoint_interval=STEPS,
                   replay_capacity=STEPS)
CASES = {  # name: (collector, learner torch threads, cores used)
    "inline-1-thread": ("inline", 1, 1),
    "inline-2-threads": ("inline", 2, 2),
    "process-collector-1-thread": ("process", 1, 2),
    "process-collector-2-threads": ("process", 2, 2),  # the learner shares the child's core
}


def learning_steps_per_second(run_dir) -> float:
    timing = pd.read_csv(run_dir / "timing.csv").set_index("step")["wall_time_s"]
    # the last row's time is taken before the final evaluation runs
    return (STEPS - FIRST_ROW) / (timing[STEPS] - timing[FIRST_ROW])


@pytest.mark.parametrize("case", list(CASES))
def test_training_loop_speed(benchmark, case, tmp_path):
    collector, threads, cores = CASES[case]
    config = replace(BASE, collector=collector, threads=threads)
    benchmark.pedantic(train, args=(config, tmp_path / "run"), kwargs={"progress": False},
                       rounds=1, iterations=1)
    rate = learning_steps_per_second(tmp_path / "run")
    benchmark.extra_info.update({"env_steps_per_s": rate, "cores": cores,
                                 "collector": collector, "learner_threads": threads})
    print(f"\n{case}: {rate:.1f} environment steps/s while learning ({cores} core(s))")
