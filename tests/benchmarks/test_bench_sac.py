"""SAC updates per second at the paper's sizes, against the compute floor and SB3, one core.

Floor: the matmul FLOPs of one update (counted below from the layer sizes) divided by this
machine's fp32 matmul rate at the same sizes, measured in the same run.
"""

import itertools
import time

import gymnasium as gym
import numpy as np
import pytest
import torch

from mlpcpg.contract import OBS_DIM
from mlpcpg.policies.mlp_cpg import MLPCPGActor
from mlpcpg.rl.sac import SAC, SACConfig

pytestmark = pytest.mark.benchmark

BATCH, HIDDEN, ACTION_DIM = 128, 256, 12
UPDATES = 200


def _linear_flops(rows: int, dims: list[int]) -> int:
    return sum(2 * rows * a * b for a, b in itertools.pairwise(dims))


def update_flops(actor_in: int, actor_out: int, critic_in: int, learner: str = "sac") -> int:
    """Matmul FLOPs of one `SAC.update` with the actor stepped (forward = F; weight + input
    gradients = 2F). CrossQ has no target critics; its online critics run forward and backward
    on the joint (s, a) and (s', a') batch of twice the rows."""
    actor = [actor_in, HIDDEN, HIDDEN, actor_out]
    critic = [critic_in, HIDDEN, HIDDEN, 1]
    f_actor = _linear_flops(BATCH, actor)
    f_critics = 2 * _linear_flops(BATCH, critic)  # both critics
    critic_regression = (6 * f_critics if learner == "crossq"  # joint: forward + backward
                         else f_critics + 3 * f_critics)  # target at s'; online: fwd + bwd
    return (
        3 * f_actor  # policy at s: forward + backward
        + 2 * f_actor  # no-grad passes at s' and at the perturbed s
        + critic_regression
        + 2 * f_critics  # critics at the policy action: forward + input gradients
    )


def sb3_update_flops(obs_dim: int) -> int:
    """The same count for SB3's SAC update at these sizes: its actor (ReLU MLP, mean and
    log std heads) at s with backward and at s' without; its critics at s' (target), at
    (s, a) with backward, and at (s, pi(s)) with a full backward (SB3 computes the critics'
    weight gradients of the actor loss too, then discards them)."""
    actor = [obs_dim, HIDDEN, HIDDEN, 2 * ACTION_DIM]
    critic = [obs_dim + ACTION_DIM, HIDDEN, HIDDEN, 1]
    f_actor = _linear_flops(BATCH, actor)
    f_critics = 2 * _linear_flops(BATCH, critic)
    return 3 * f_actor + f_actor + f_critics + 3 * f_critics + 3 * f_critics


def matmul_flops_per_second() -> float:
    a, b = torch.randn(BATCH, HIDDEN), torch.randn(HIDDEN, HIDDEN)
    for _ in range(50):
        a @ b
    n = 2000
    start = time.perf_counter()
    for _ in range(n):
        a @ b
    return 2 * BATCH * HIDDEN * HIDDEN * n / (time.perf_counter() - start)


def _batch(actor):
    g = torch.Generator().manual_seed(0)
    obs = torch.randn(BATCH, OBS_DIM, generator=g)
    state = actor.initial_state(BATCH, g)
    return {"obs": obs, "state": state, "action": torch.rand(BATCH, ACTION_DIM) * 2 - 1,
            "reward": torch.rand(BATCH), "next_obs": obs, "next_state": state,
            "done": torch.zeros(BATCH)}


class _BoxEnv(gym.Env):
    """A gymnasium env with the locomotion policy's input/output sizes, for SB3's setup."""

    def __init__(self, obs_dim: int):
        self.observation_space = gym.spaces.Box(-1, 1, (obs_dim,), np.float32)
        self.action_space = gym.spaces.Box(-1, 1, (ACTION_DIM,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, False, False, {}


def sb3_seconds_per_update(obs_dim: int) -> float:
    sb3 = pytest.importorskip("stable_baselines3")
    model = sb3.SAC("MlpPolicy", _BoxEnv(obs_dim), batch_size=BATCH, learning_starts=0,
                    policy_kwargs={"net_arch": [HIDDEN, HIDDEN]}, device="cpu", seed=0)
    model.learn(total_timesteps=BATCH + 10)
    model.train(gradient_steps=20, batch_size=BATCH)
    start = time.perf_counter()
    model.train(gradient_steps=UPDATES, batch_size=BATCH)
    return (time.perf_counter() - start) / UPDATES


def test_sac_update_speed(benchmark):
    torch.set_num_threads(1)
    torch.set_flush_denormal(True)
    torch.manual_seed(0)
    actor = MLPCPGActor(OBS_DIM)
    sac = SAC(actor, OBS_DIM, ACTION_DIM, SACConfig(), frequency_loss=True)
    batch = _batch(actor)
    benchmark.pedantic(sac.update, args=(batch,), rounds=UPDATES, warmup_rounds=20)
    ours = benchmark.stats.stats.median
    actor_in = OBS_DIM + actor.state_dim
    flops = update_flops(actor_in, 1 + 4 * 12, actor_in + ACTION_DIM)
    rate = matmul_flops_per_second()
    floor = flops / rate
    sb3 = sb3_seconds_per_update(actor_in)
    sb3_floor = sb3_update_flops(actor_in) / rate
    benchmark.extra_info.update({
        "updates_per_s": 1 / ours, "flops_per_update": flops, "floor_s": floor,
        "fraction_of_floor": floor / ours, "matmul_flops_per_s": rate,
        "sb3_updates_per_s": 1 / sb3, "speedup_over_sb3": sb3 / ours,
        "sb3_fraction_of_its_floor": sb3_floor / sb3,
        # what 2x SB3 would ask of this update: that fraction of its own floor
        "fraction_of_floor_needed_for_2x_sb3": floor / (sb3 / 2),
    })
    print(f"\nours {1 / ours:.0f} updates/s ({ours * 1e3:.2f} ms), floor {floor * 1e3:.2f} ms "
          f"({floor / ours:.0%} of floor; matmul {rate / 1e9:.0f} GFLOP/s), "
          f"SB3 {1 / sb3:.0f} updates/s ({sb3_floor / sb3:.0%} of its floor), "
          f"speed-up {sb3 / ours:.2f}x (targets: >= 70 % of floor, >= 2x SB3; 2x SB3 would "
          f"need {floor / (sb3 / 2):.0%} of floor)")


@pytest.mark.parametrize("compiled", ["actor", "critics"])
def test_torch_compile_speed(benchmark, compiled):
    """The issue's idea "torch.compile if it pays", measured: the update with the actor's or
    the critics' forward compiled by TorchInductor, against the eager update in the same run
    (docs/performance.md gives the numbers)."""
    torch.set_num_threads(1)
    torch.manual_seed(0)
    actor = MLPCPGActor(OBS_DIM)
    sac = SAC(actor, OBS_DIM, ACTION_DIM, SACConfig(), frequency_loss=True)
    batch = _batch(actor)
    for _ in range(20):
        sac.update(batch)
    start = time.perf_counter()
    for _ in range(UPDATES):
        sac.update(batch)
    eager = (time.perf_counter() - start) / UPDATES
    modules = [sac.actor] if compiled == "actor" else [sac.critic, sac.target_critic]
    for module in modules:
        module.forward = torch.compile(module.forward, dynamic=False)
    benchmark.pedantic(sac.update, args=(batch,), rounds=UPDATES, warmup_rounds=5)
    ours = benchmark.stats.stats.mean
    benchmark.extra_info.update({"eager_s_per_update": eager, "speedup_over_eager": eager / ours})
    print(f"\ntorch.compile of the {compiled}: {ours * 1e3:.2f} ms per update vs eager "
          f"{eager * 1e3:.2f} ms ({eager / ours:.2f}x)")


@pytest.mark.parametrize("learner", ["sac", "crossq", "droq"])
def test_learner_update_speed(benchmark, learner):
    """One update of each learner (sac.learner; the actor stepped at every update), with the
    walking recipe's MLP-CPG losses (mirror augmentation and loss, recomputed c'), against the
    matmul floor of that learner's update measured in the same run."""
    torch.set_num_threads(1)
    torch.set_flush_denormal(True)
    torch.manual_seed(0)
    actor = MLPCPGActor(OBS_DIM)
    config = SACConfig(learner=learner, next_cpg_state="recomputed", mirror_probability=0.5,
                       mirror_loss_weight=1.0)
    sac = SAC(actor, OBS_DIM, ACTION_DIM, config, frequency_loss=True)
    batch = _batch(actor)
    benchmark.pedantic(sac.update, args=(batch,), rounds=UPDATES, warmup_rounds=20)
    ours = benchmark.stats.stats.median
    actor_in = OBS_DIM + actor.state_dim
    # the mirror loss adds one forward and backward of the actor
    flops = update_flops(actor_in, 1 + 4 * 12, actor_in + ACTION_DIM, learner) + \
        3 * _linear_flops(BATCH, [actor_in, HIDDEN, HIDDEN, 1 + 4 * 12])
    rate = matmul_flops_per_second()
    floor = flops / rate
    benchmark.extra_info.update({"learner": learner, "updates_per_s": 1 / ours,
                                 "flops_per_update": flops, "floor_s": floor,
                                 "fraction_of_floor": floor / ours, "matmul_flops_per_s": rate})
    print(f"\n{learner}: {ours * 1e3:.2f} ms per update ({1 / ours:.0f}/s), floor "
          f"{floor * 1e3:.2f} ms ({floor / ours:.0%} of floor; matmul {rate / 1e9:.0f} GFLOP/s)")
