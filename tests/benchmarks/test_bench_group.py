"""Many runs in one learner (mlpcpg/training/group_sac_algorithm.py): the stacked update and
the machine's throughput, against single runs. Run on an otherwise idle machine: the ratios
are those of the cores the runs share.

* `test_stacked_update_time_per_run`: one `StackedSAC.update` of K runs at the paper's sizes,
  per run, against one `SAC.update` measured in the same test, and the fraction of the matmul
  floor reached (`update_flops` per run, at this machine's matmul rate, see test_bench_sac.py).
* `test_group_throughput_against_two_single_runs`: environment steps per second summed over
  the runs, of a group of 6 (`collector: process`, its envs in one worker process) against two
  single runs side by side (one core each, the default workstation pipeline), each rate read
  off timing.csv during learning (start-up, initial collection and final evaluation not
  counted).
"""

import subprocess
import sys
import time
from dataclasses import replace

import pandas as pd
import pytest
import torch

from mlpcpg.contract import OBS_DIM
from mlpcpg.policies.mlp_cpg import MLPCPGActor
from mlpcpg.rl.ensemble import StackedSAC
from mlpcpg.rl.sac import SAC, SACConfig
from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.training.dispatch import run_folders, train_group

from .test_bench_sac import ACTION_DIM, BATCH, _batch, matmul_flops_per_second, update_flops

pytestmark = pytest.mark.benchmark

LEARNING_STARTS, FIRST_ROW, STEPS = 200, 300, 800
BASE = TrainConfig(steps=STEPS, learning_starts=LEARNING_STARTS, log_interval=100,
                   eval_interval=STEPS, eval_episodes=1, checkpoint_interval=STEPS,
                   replay_capacity=STEPS)
GROUP_SIZE = 6


def _agent(seed: int) -> SAC:
    torch.manual_seed(seed)
    return SAC(MLPCPGActor(OBS_DIM), OBS_DIM, ACTION_DIM, SACConfig(), frequency_loss=True)


def _seconds_per_call(function, calls: int) -> float:
    """Median seconds of `calls` calls after 5 warm-up calls."""
    for _ in range(5):
        function()
    times = []
    for _ in range(calls):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return sorted(times)[len(times) // 2]


@pytest.mark.parametrize("device, runs", [("cpu", 1), ("cpu", 3), ("cpu", 6), ("cpu", 15),
                                          ("cuda", 15)])
def test_stacked_update_time_per_run(benchmark, device, runs):
    if device == "cuda" and not torch.cuda.is_available():
        pytest.skip("needs a GPU")
    torch.set_num_threads(1)
    torch.set_flush_denormal(True)
    single = _agent(0)
    batch = _batch(single.actor)
    single_s = _seconds_per_call(lambda: single.update(batch), 100)  # on one CPU core
    learner = StackedSAC([_agent(seed).to(device) for seed in range(runs)])
    stacked = {key: value.expand(runs, *value.shape).contiguous().to(device)
               for key, value in batch.items()}
    noise = learner.draw_noise(BATCH, [torch.Generator().manual_seed(s) for s in range(runs)])

    def update() -> None:
        learner.update(stacked, noise)
        if device == "cuda":
            torch.cuda.synchronize()

    benchmark.pedantic(update, rounds=max(20, 200 // runs), warmup_rounds=5)
    per_run = benchmark.stats.stats.median / runs
    actor_in = OBS_DIM + single.actor.state_dim
    floor = update_flops(actor_in, 1 + 4 * ACTION_DIM, actor_in + ACTION_DIM) / \
        matmul_flops_per_second()
    benchmark.extra_info.update({
        "device": device, "runs": runs, "s_per_update_per_run": per_run,
        "single_s_per_update": single_s,
        "speedup_per_run": single_s / per_run, "floor_s_per_run": floor,
        "fraction_of_floor": floor / per_run, "single_fraction_of_floor": floor / single_s,
    })
    print(f"\n{device} K={runs}: {per_run * 1e3:.2f} ms per run and update, single (CPU) "
          f"{single_s * 1e3:.2f} ms ({single_s / per_run:.2f}x); {floor / per_run:.0%} of the "
          f"CPU matmul floor (single {floor / single_s:.0%}; target >= 70 % at K = 6)")


def learning_steps_per_second(run_dir) -> float:
    timing = pd.read_csv(run_dir / "timing.csv").set_index("step")["wall_time_s"]
    # the last row's time is taken before the final evaluation runs
    return (STEPS - FIRST_ROW) / (timing[STEPS] - timing[FIRST_ROW])


def _single_runs_side_by_side(tmp_path, seeds) -> float:
    """Summed learning steps/s of single runs (inline collector, one thread), one process
    each, started together."""
    processes = [subprocess.Popen(
        [sys.executable, "-m", "mlpcpg.cli", "train", "--config", BASE.configuration,
         "--seed", str(seed), "--out", str(tmp_path / f"single{seed}"), "--steps", str(STEPS),
         "--learning-starts", str(LEARNING_STARTS), "--log-interval", "100",
         "--eval-interval", str(STEPS), "--eval-episodes", "1", "--checkpoint-interval",
         str(STEPS), "--replay-capacity", str(STEPS), "--threads", "1", "--no-progress"],
        stdout=subprocess.DEVNULL) for seed in seeds]
    for process in processes:
        assert process.wait(timeout=1800) == 0
    return sum(learning_steps_per_second(tmp_path / f"single{seed}") for seed in seeds)


@pytest.mark.parametrize("learner_threads", [1, 2])
def test_group_throughput_against_two_single_runs(benchmark, tmp_path, learner_threads):
    seeds = tuple(range(GROUP_SIZE))
    config = replace(BASE, collector="process", env_workers=1, threads=learner_threads)
    folders = run_folders(tmp_path / "group" / "seed{seed}", seeds)
    benchmark.pedantic(train_group, args=(config, seeds, folders), kwargs={"progress": False},
                       rounds=1, iterations=1)
    group = sum(learning_steps_per_second(folder) for folder in folders)
    pair = _single_runs_side_by_side(tmp_path, (0, 1))
    benchmark.extra_info.update({"group_env_steps_per_s": group, "pair_env_steps_per_s": pair,
                                 "ratio": group / pair, "runs": GROUP_SIZE,
                                 "learner_threads": learner_threads})
    print(f"\ngroup of {GROUP_SIZE} ({learner_threads} learner thread(s), 1 env worker): "
          f"{group:.1f} env steps/s; two single runs side by side: {pair:.1f}; "
          f"{group / pair:.2f}x (target >= 2x, aim 2.5x)")
