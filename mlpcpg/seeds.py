"""The seed plan: every random stream of a run and of its checks, named and derived here.

Training streams (seed plan 2) are spawned from the run seed by NumPy's `SeedSequence`, one
child per named stream (`STREAMS`), so that no two streams of one run, or of two runs, overlap
by construction:

* `networks`: torch's global generator, seeded once before the networks are built (their
  initialisation; rsl-rl's PPO also samples its actions from it);
* `learner`: SAC's minibatch indices and the noise of its updates, in update order;
* `action_noise`: the exploration noise of the acting policy;
* `cpg_start`: the initial CPG states of training episodes;
* `env`: the training env's `np_random` (seeded at its first reset, it then continues across
  episodes); env i of a PPO run is seeded with the stream's seed + i.

The collector's streams are the same whether it runs in the learner's process (`inline`), in a
child process (`process`) or in the env workers of a group of runs
(mlpcpg.training.group_sac_algorithm): the collectors differ only in the weights they act
with (mlpcpg.rl.collector). A run of a group draws exactly the streams of the same run
trained alone.

Episode seeds of the checks are fixed offsets, the same for every code version, so that a
committed policy's checks reproduce:

* SELECTION_SEED + run seed + i: episode i of the in-training walking evaluations (they pick
  `best_policy.pt`);
* ACCEPTANCE_SEED + i: episode i of `mlpcpg walk-check`, disjoint from the selection seeds;
* 1000 s + k: robustness trial k of an evaluation with seed s (k < 1000). The pipeline and
  the committed evaluations use s = 0 (seeds 0-19); s = 1..9 give seeds no check has used
  (the graded robustness measurement of results/reference/robustness/ uses s = 1, seeds
  1000-1009); from s = 10 they run into the selection seeds.

The RNG states of the training streams are saved in every checkpoint, so `--resume` continues
each stream where it stopped. Seed plan 1 (before commit 889f44b: offsets from the run seed,
one generator shared by minibatch sampling and initial CPG states) wrote the committed runs of
`results/reference/` up to commit 5abc02c; they reproduce at their recorded commits.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import torch

SEED_PLAN = 2
STREAMS = ("networks", "learner", "action_noise", "cpg_start", "env")
SELECTION_SEED = 10_000
ACCEPTANCE_SEED = 100_000


def stream_seed(run_seed: int, stream: str) -> int:
    """The 32-bit seed of `stream` (one of STREAMS) of the run `run_seed`: the stream's child
    of the run seed's SeedSequence."""
    if stream not in STREAMS:
        raise ValueError(f"unknown random stream {stream!r}; allowed: {', '.join(STREAMS)}")
    sequence = np.random.SeedSequence(run_seed, spawn_key=(STREAMS.index(stream),))
    return int(sequence.generate_state(1)[0])


def stream_generator(run_seed: int, stream: str) -> torch.Generator:
    """A torch generator of `stream` of the run `run_seed`."""
    import torch

    return torch.Generator().manual_seed(stream_seed(run_seed, stream))


def seed_networks(run_seed: int) -> None:
    """Seed torch's global generator with the run's `networks` stream."""
    import torch

    torch.manual_seed(stream_seed(run_seed, "networks"))


def check_seed_plan(rng: dict, where: str) -> None:
    """Refuse to resume a checkpoint whose random streams follow another seed plan."""
    plan = rng.get("seed_plan", 1)
    if plan != SEED_PLAN:
        raise ValueError(f"{where} was written with seed plan {plan}; this code draws seed plan "
                         f"{SEED_PLAN} (mlpcpg.seeds): resume it with the code of the commit "
                         f"in its run.json, or pass --overwrite to start afresh")


def selection_seed(run_seed: int) -> int:
    """First episode seed of a run's in-training walking evaluations."""
    return SELECTION_SEED + run_seed


def robustness_trial_seed(eval_seed: int, trial: int) -> int:
    """Seed of robustness trial `trial` (terrain, cube throws, initial state); ValueError for
    a trial number >= 1000, whose seed would be another evaluation seed's."""
    if not 0 <= trial < 1000:
        raise ValueError(f"robustness trial must be in [0, 1000), got {trial}")
    return 1000 * eval_seed + trial
