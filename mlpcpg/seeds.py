"""The seed plan: every random stream of a run and of its checks, named and derived here.

Each stream is a fixed function of one seed, kept from the first releases so that committed
runs reproduce at their commit:

* run seed: torch's global generator (network initialisation, SAC's minibatch sampling and
  noise, the inline collector's action noise); the `torch.Generator` of the initial CPG
  states of training episodes; the training env's `np_random` (seeded at its first reset, it
  then continues across episodes);
* run seed + COLLECTOR_OFFSET: the collector process's action noise and initial CPG states;
* a run of a group trained in one learner (mlpcpg.group_train) draws the streams above of its
  own seed and collector, each from a generator of its own, in the same order;
* run seed * n + i: PPO env i of n;
* SELECTION_SEED + run seed + i: episode i of the in-training walking evaluations (they pick
  `best_policy.pt`);
* ACCEPTANCE_SEED + i: episode i of `mlpcpg walk-check`, disjoint from the selection seeds;
* 1000 s + k: robustness trial k of an evaluation with seed s.

The RNG states of the training streams are saved in every checkpoint, so `--resume` continues
each stream where it stopped.
"""

from __future__ import annotations

SELECTION_SEED = 10_000
ACCEPTANCE_SEED = 100_000
COLLECTOR_OFFSET = 7_919


def selection_seed(run_seed: int) -> int:
    """First episode seed of a run's in-training walking evaluations."""
    return SELECTION_SEED + run_seed


def collector_seed(run_seed: int) -> int:
    """Seed of the collector process's own torch streams (action noise, initial CPG states)."""
    return run_seed + COLLECTOR_OFFSET


def ppo_env_seed(run_seed: int, num_envs: int) -> int:
    """Seed of the first of a PPO run's `num_envs` environments (env i: this + i)."""
    return run_seed * num_envs


def robustness_trial_seed(eval_seed: int, trial: int) -> int:
    """Seed of robustness trial `trial` (terrain, cube throws, initial state)."""
    return 1000 * eval_seed + trial
