"""Environment steps per second of the full training loop (`mlpcpg train`) on 1 and 2 cores.

Each case trains adaptive-curve at the paper's SAC sizes (4 updates of batch 128 per step) and
reads the rate off `timing.csv` between two rows of the learning phase, so start-up, the
initial collection and the final evaluation are not counted. Run on an otherwise idle machine:
the two-core cases need both cores. The learners' case trains each learner with the walking
recipe's losses, one core, against the env stepping alone measured in the same run (the floor
of a loop that learns nothing).
"""

import time
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from mlpcpg.envs.jueying import make_env
from mlpcpg.settings.sac_config import SACConfig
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


#: Each learner as the campaign trains it (results/reference/learners/): the walking recipe's
#: losses, one update per environment step for sac and crossq (crossq's actor every third),
#: DroQ at an update-to-data ratio of 5 with one actor step per environment step.
RECIPE_SAC = SACConfig(updates_per_step=1, next_cpg_state="recomputed", mirror_probability=0.5,
                       mirror_loss_weight=1.0, temporal_weight=0.1)
LEARNERS = {
    "sac": RECIPE_SAC,
    "crossq": replace(RECIPE_SAC, learner="crossq", adam_beta1=0.5, policy_delay=3),
    "droq-utd5": replace(RECIPE_SAC, learner="droq", updates_per_step=5, policy_delay=5),
}


def env_alone_steps_per_second(steps: int = 200) -> float:
    """Steps/s of the steer task's env stepping with one fixed action, no policy, no learner."""
    with make_env("steer") as env:
        env.reset(seed=0)
        action = np.zeros(env.action_space.shape, dtype=np.float32)
        start = time.perf_counter()
        for _ in range(steps):
            if any(env.step(action)[2:4]):
                env.reset()
        return steps / (time.perf_counter() - start)


@pytest.mark.parametrize("learner", list(LEARNERS))
def test_training_loop_speed_of_each_learner(benchmark, learner, tmp_path):
    config = replace(BASE, task="steer", threads=1, cpg_init="mirror-trot", cpg_start="locked",
                     learn_coupling=False, filters=False, sac=LEARNERS[learner])
    benchmark.pedantic(train, args=(config, tmp_path / "run"), kwargs={"progress": False},
                       rounds=1, iterations=1)
    rate = learning_steps_per_second(tmp_path / "run")
    floor = env_alone_steps_per_second()
    benchmark.extra_info.update({"learner": learner, "env_steps_per_s": rate,
                                 "env_alone_steps_per_s": floor, "fraction_of_env_alone":
                                 rate / floor})
    print(f"\n{learner}: {rate:.1f} environment steps/s while learning, the env alone "
          f"{floor:.0f}/s ({rate / floor:.0%})")
