"""SAC: replay buffer, one update's effects, the frequency loss, and a known task (Pendulum)."""

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch
from helpers import GaussianMLPActor

from mlpcpg.contract import OBS_DIM
from mlpcpg.policies.base import sample_squashed
from mlpcpg.policies.mlp_cpg import MLPCPGActor
from mlpcpg.policies.phase_mlp import PhaseMLPActor
from mlpcpg.rl.frequency import reference_frequency
from mlpcpg.rl.optim import FusedAdamW
from mlpcpg.rl.replay import ReplayBuffer
from mlpcpg.rl.sac import SAC, SACConfig


def test_reference_frequency_of_eq6():
    assert np.isclose(reference_frequency(1.0), 1.066 + 0.876 * np.log(1.289))
    assert reference_frequency(0.0) == 0.0  # 1.066 + 0.876 ln 0.289 < 0, floored
    assert torch.isclose(reference_frequency(torch.tensor(4.0)),
                         torch.tensor(1.066 + 0.876 * np.log(4.289), dtype=torch.float32))


def test_replay_buffer_wraps_and_round_trips():
    buffer = ReplayBuffer(5, obs_dim=2, state_dim=1, action_dim=1)
    for i in range(7):
        buffer.add(obs=[i, i], state=[i], action=[i], reward=i, next_obs=[i, i],
                   next_state=[i], done=0.0)
    assert buffer.size == 5 and buffer.cursor == 2
    assert sorted(buffer.data["reward"].tolist()) == [2, 3, 4, 5, 6]
    copy = ReplayBuffer(5, 2, 1, 1)
    copy.load_state_dict(buffer.state_dict())
    g1, g2 = torch.Generator().manual_seed(0), torch.Generator().manual_seed(0)
    assert torch.equal(buffer.sample(4, g1)["obs"], copy.sample(4, g2)["obs"])
    with pytest.raises(ValueError, match="capacity"):
        ReplayBuffer(0, 1, 1, 1)


def test_replay_samples_keep_every_field_of_a_transition_together():
    buffer = ReplayBuffer(50, obs_dim=3, state_dim=2, action_dim=2)
    for i in range(50):  # every field encodes the transition's index i differently
        buffer.add(obs=[i, i + 0.1, i + 0.2], state=[-i, -i - 0.5], action=[i / 100, 0.5],
                   reward=2 * i, next_obs=[i + 1, i + 1.1, i + 1.2], next_state=[i, i],
                   done=float(i % 2))
    batch = buffer.sample(32, torch.Generator().manual_seed(1))
    i = batch["reward"] / 2
    assert batch["obs"].shape == (32, 3) and batch["reward"].shape == (32,)
    assert torch.allclose(batch["obs"], i[:, None] + torch.tensor([0.0, 0.1, 0.2]))
    assert torch.allclose(batch["state"], -i[:, None] - torch.tensor([0.0, 0.5]))
    assert torch.allclose(batch["action"][:, 0], i / 100)
    assert torch.allclose(batch["next_obs"], batch["obs"] + 1)
    assert torch.equal(batch["next_state"], i[:, None].expand(32, 2))
    assert torch.equal(batch["done"], i.remainder(2))


def _locomotion_batch(actor, n=128, command_speed=2.0):
    g = torch.Generator().manual_seed(0)
    obs = torch.randn(n, OBS_DIM, generator=g)
    obs[:, 33:36] = torch.tensor([command_speed, 0.0, 0.0])
    state = actor.initial_state(n, g)
    return {"obs": obs, "state": state, "action": torch.rand(n, 12, generator=g) * 2 - 1,
            "reward": torch.rand(n, generator=g), "next_obs": obs, "next_state": state,
            "done": torch.zeros(n)}


def _two_group_model(seed: int) -> tuple[torch.nn.Module, list[dict]]:
    torch.manual_seed(seed)
    model = torch.nn.Sequential(torch.nn.Linear(5, 7), torch.nn.Tanh(), torch.nn.Linear(7, 3))
    return model, [{"params": model[0].parameters()},
                   {"params": model[2].parameters(), "lr": 3e-3}]


def _train(model: torch.nn.Module, optimiser: torch.optim.Optimizer, steps: int) -> None:
    g = torch.Generator().manual_seed(1)
    for _ in range(steps):
        loss = model(torch.randn(16, 5, generator=g)).pow(2).mean()
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()


@pytest.mark.numerics
def test_fused_adamw_is_bit_identical_to_torch_adamw_and_shares_its_state():
    ours_model, ours_groups = _two_group_model(0)
    ref_model, ref_groups = _two_group_model(0)
    ours = FusedAdamW(ours_groups, lr=3e-4, weight_decay=1e-6)
    ref = torch.optim.AdamW(ref_groups, lr=3e-4, weight_decay=1e-6, fused=True)
    _train(ours_model, ours, 5)
    _train(ref_model, ref, 5)
    for a, b in zip(ours_model.parameters(), ref_model.parameters(), strict=True):
        assert torch.equal(a, b)
    for a, b in zip(ours_model.parameters(), ref_model.parameters(), strict=True):
        for key in ("step", "exp_avg", "exp_avg_sq"):
            assert torch.equal(ours.state[a][key], ref.state[b][key]), key
    # A torch.optim.AdamW checkpoint resumes in FusedAdamW, and the two stay identical.
    resumed_model, resumed_groups = _two_group_model(0)
    resumed_model.load_state_dict(ref_model.state_dict())
    resumed = FusedAdamW(resumed_groups, lr=3e-4, weight_decay=1e-6)
    resumed.load_state_dict(copy.deepcopy(ref.state_dict()))  # as a checkpoint would
    _train(resumed_model, resumed, 3)
    _train(ref_model, ref, 3)
    for a, b in zip(resumed_model.parameters(), ref_model.parameters(), strict=True):
        assert torch.equal(a, b)


def test_weight_decay_is_decoupled_so_a_constant_zero_input_keeps_its_weights():
    # Regression: L2 decay inside Adam drove the weights of an always-zero input to 0 in about
    # 12k updates (the goal inputs of the forward task). Decoupled decay only scales them by
    # (1 - lr * wd) per step, whatever the loss does.
    torch.manual_seed(0)
    layer = torch.nn.Linear(3, 4)
    lr, wd, steps = 3e-4, 1e-6, 200
    optimiser = FusedAdamW(layer.parameters(), lr=lr, weight_decay=wd)
    start = layer.weight.detach().clone()
    g = torch.Generator().manual_seed(1)
    for _ in range(steps):
        x = torch.randn(32, 3, generator=g)
        x[:, 2] = 0.0  # this input never varies in training
        loss = (layer(x) - 1.0).pow(2).mean()
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()
    expected = start[:, 2] * (1.0 - lr * wd) ** steps
    assert torch.allclose(layer.weight[:, 2], expected, rtol=1e-6, atol=0.0)
    assert (layer.weight[:, :2] - start[:, :2]).abs().min() > 1e-3  # the used inputs learned


def test_update_moves_target_critics_by_polyak_average():
    torch.manual_seed(0)
    actor = MLPCPGActor(OBS_DIM)
    sac = SAC(actor, OBS_DIM, 12, SACConfig())
    target_before = [p.clone() for p in sac.target_critic.parameters()]
    sac.update(_locomotion_batch(actor))
    for old, online, new in zip(target_before, sac.critic.parameters(),
                                sac.target_critic.parameters(), strict=True):
        assert torch.allclose(new, 0.999 * old + 0.001 * online, atol=1e-6)


def test_frequency_loss_pulls_f_toward_reference():
    torch.manual_seed(0)
    actor = MLPCPGActor(OBS_DIM)
    config = SACConfig(frequency_weight=10.0, learning_rate=1e-3)
    sac = SAC(actor, OBS_DIM, 12, config, frequency_loss=True)
    batch = _locomotion_batch(actor, command_speed=3.0)
    f_ref = float(reference_frequency(3.0))
    start = sac.update(batch)["loss/frequency"].item()
    for _ in range(150):
        metrics = sac.update(batch)
    assert metrics["loss/frequency"].item() < 0.2 * start
    assert abs(metrics["frequency_mean"].item() - f_ref) < 0.3


def test_the_pre_squash_penalty_pulls_a_saturated_output_off_its_bound():
    """softlearning's pre-tanh regularisation: W times the sum of the squared raw outputs,
    averaged over the batch, a fixed f left out. At a large weight it dominates the actor's
    gradient on a saturated f, so Adam's first step moves that output's bias by the learning
    rate toward 0."""
    torch.manual_seed(0)
    actor = MLPCPGActor(OBS_DIM)
    with torch.no_grad():
        actor.feedback[-1].bias[0] = 4.0  # f = 1.5 (1 + tanh 4) = 2.9990 Hz: at its bound
    sac = SAC(actor, OBS_DIM, 12, SACConfig(pre_squash_weight=100.0, learning_rate=1e-3))
    batch = _locomotion_batch(actor)
    out = actor(batch["obs"], batch["state"])
    assert torch.isclose(sac._pre_squash_loss(out), out.pre_squash.pow(2).sum(-1).mean())
    metrics = sac.update(batch)
    assert metrics["saturation/frequency"] == 1.0 and "loss/pre_squash" in metrics
    assert actor.feedback[-1].bias[0].item() == pytest.approx(4.0 - 1e-3, abs=1e-6)
    fixed = SAC(MLPCPGActor(OBS_DIM, fixed_frequency=3.0), OBS_DIM, 12,
                SACConfig(pre_squash_weight=1.0))
    out = fixed.actor(batch["obs"], batch["state"])
    assert torch.isclose(fixed._pre_squash_loss(out),
                         out.pre_squash[:, 1:].pow(2).sum(-1).mean())
    assert "loss/pre_squash" not in SAC(MLPCPGActor(OBS_DIM), OBS_DIM, 12,
                                        SACConfig()).update(batch)
    with pytest.raises(ValueError, match=r"sac\.pre_squash_weight > 0 needs an actor"):
        SAC(PhaseMLPActor(OBS_DIM), OBS_DIM, 12, SACConfig(pre_squash_weight=1e-3))


def test_temperature_falls_when_entropy_exceeds_target():
    torch.manual_seed(0)
    actor = MLPCPGActor(OBS_DIM)
    sac = SAC(actor, OBS_DIM, 12, SACConfig(target_entropy=-1000.0))
    alpha = sac.log_alpha.exp().item()
    sac.update(_locomotion_batch(actor))
    assert sac.log_alpha.exp().item() < alpha


def test_invalid_sac_config():
    with pytest.raises(ValueError, match=r"sac\.discount"):
        SACConfig(discount=1.5)
    with pytest.raises(ValueError, match=r"sac\.batch_size"):
        SACConfig(batch_size=0)


@pytest.mark.slow
def test_sac_solves_pendulum():
    """Pendulum-v1 with the same SAC update: mean return >= -250 within 15k steps."""
    torch.manual_seed(0)
    torch.set_num_threads(1)
    env = gym.make("Pendulum-v1")
    actor = GaussianMLPActor(3, 1)
    sac = SAC(actor, 3, 1, SACConfig(discount=0.99, initial_temperature=1.0,
                                     updates_per_step=1, temporal_weight=0, spatial_weight=0),
              perturbed_dims=0, command_slice=slice(0, 0))
    buffer = ReplayBuffer(20_000, 3, 0, 1)
    generator = torch.Generator().manual_seed(0)
    obs, _ = env.reset(seed=0)
    empty = torch.zeros(1, 0)
    returns, episode_return = [], 0.0
    for step in range(15_000):
        with torch.no_grad():
            out = actor(torch.as_tensor(obs, dtype=torch.float32)[None], empty)
            action = sample_squashed(out.mean, out.log_std)[0][0].numpy()
        next_obs, reward, terminated, truncated, _ = env.step(2.0 * action)
        buffer.add(obs=obs, state=empty[0], action=action, reward=reward, next_obs=next_obs,
                   next_state=empty[0], done=float(terminated))
        obs, episode_return = next_obs, episode_return + reward
        if terminated or truncated:
            returns.append(episode_return)
            obs, episode_return = env.reset()[0], 0.0
        if step >= 1000:
            sac.update(buffer.sample(128, generator))
    # deterministic evaluation
    scores = []
    for seed in range(10):
        obs, _ = env.reset(seed=100 + seed)
        total, done = 0.0, False
        while not done:
            with torch.no_grad():
                out = actor(torch.as_tensor(obs, dtype=torch.float32)[None], empty)
            obs, reward, terminated, truncated, _ = env.step(2.0 * torch.tanh(out.mean)[0].numpy())
            total, done = total + reward, terminated or truncated
        scores.append(total)
    assert np.mean(scores) >= -250, (np.mean(scores), returns[-5:])


def _critic_after_one_update(mode: str, next_state_of) -> list[torch.Tensor]:
    """Critic parameters after one update from a fixed start, with the batch's stored next
    CPG state given by `next_state_of(actor, batch)`."""
    torch.manual_seed(3)
    actor = MLPCPGActor(OBS_DIM)
    sac = SAC(actor, OBS_DIM, 12, SACConfig(next_cpg_state=mode))
    batch = _locomotion_batch(actor)
    batch["next_state"] = next_state_of(actor, batch)
    torch.manual_seed(4)
    sac.update(batch)
    return [p.detach().clone() for p in sac.critic.parameters()]


def _current_next_state(actor, batch):
    with torch.no_grad():
        return actor(batch["obs"], batch["state"]).next_state


def _stale_next_state(actor, batch):
    return actor.initial_state(batch["obs"].shape[0], torch.Generator().manual_seed(9))


def test_recomputed_next_cpg_state_ignores_the_stored_one():
    # "recomputed" targets with the c' the current actor makes from (s, c): the same update as
    # "stored" given that very c', whatever stale c' the buffer holds.
    recomputed = _critic_after_one_update("recomputed", _stale_next_state)
    stored_current = _critic_after_one_update("stored", _current_next_state)
    stored_stale = _critic_after_one_update("stored", _stale_next_state)
    for a, b in zip(recomputed, stored_current, strict=True):
        assert torch.allclose(a, b, atol=1e-7)
    assert not all(torch.allclose(a, b) for a, b in zip(recomputed, stored_stale, strict=True))
