"""The learner variants (sac.learner): batch renormalization against Ioffe 2017, CrossQ's critic
loss and its missing target critics, DroQ's dropout, and exact resume of each."""

import copy
import math
from dataclasses import replace

import pandas as pd
import pytest
import torch
from helpers import TINY_RUN

from mlpcpg.checkpoint import load_checkpoint
from mlpcpg.contract import OBS_DIM
from mlpcpg.policies.base import sample_squashed
from mlpcpg.policies.mlp_cpg import MLPCPGActor
from mlpcpg.rl.batch_renorm import EPS, MOMENTUM, BatchRenorm
from mlpcpg.rl.critic import TwinQ
from mlpcpg.rl.ensemble import StackedSAC
from mlpcpg.rl.sac import SAC, SACConfig
from mlpcpg.training.dispatch import train, trainer
from mlpcpg.training.loop import TrainingLoop

X = torch.tensor([[[1.0], [3.0]]])  # one group, a batch of two, one feature
BATCH_STD = math.sqrt(1.0 + EPS)  # its batch mean is 2, its biased variance 1


def _layer(running_mean: float, running_std: float, warmup: int = 0) -> BatchRenorm:
    layer = BatchRenorm(1, warmup=warmup)
    layer.running_mean.fill_(running_mean)
    layer.running_std.fill_(running_std)
    return layer


def test_warm_up_is_batch_normalization_and_moves_the_running_estimates():
    layer = _layer(0.0, 1.0, warmup=1)
    y = layer(X)
    assert torch.allclose(y.flatten(), torch.tensor([-1.0, 1.0]) / BATCH_STD)
    assert torch.isclose(layer.running_mean.flatten(), torch.tensor(MOMENTUM * 2.0))
    assert torch.isclose(layer.running_std.flatten(),
                         torch.tensor(1.0 + MOMENTUM * (BATCH_STD - 1.0)))
    assert int(layer.batches_seen) == 1


def test_renormalization_within_the_clips_is_normalization_by_the_running_estimates():
    # r = 1.0005 / 0.5 and d = (2 - 0) / 0.5 = 4 are inside [1/3, 3] and [-5, 5]:
    # (x - mu_B) / sigma_B * r + d = (x - mu) / sigma = 2 x
    y = _layer(0.0, 0.5)(X)
    assert torch.allclose(y.flatten(), torch.tensor([2.0, 6.0]), atol=1e-6)


def test_r_and_d_are_clipped_to_r_max_and_d_max():
    # sigma_B / sigma = 10 -> r = 3; (mu_B - mu) / sigma = 20 -> d = 5
    y = _layer(0.0, 0.1)(X)
    expected = torch.tensor([-1.0, 1.0]) / BATCH_STD * 3.0 + 5.0
    assert torch.allclose(y.flatten(), expected, atol=1e-6)


def test_r_and_d_carry_no_gradient():
    """With r and d constants the batch sum of y does not depend on x (the batch mean is
    subtracted); a gradient through d would add 1 / sigma = 2 per element."""
    x = X.clone().requires_grad_(True)
    _layer(0.0, 0.5)(x).sum().backward()
    assert torch.allclose(x.grad, torch.zeros_like(x), atol=1e-6)


def test_evaluation_mode_uses_and_keeps_the_running_estimates():
    layer = _layer(1.0, 2.0).eval()
    layer.weight.data.fill_(3.0)
    layer.bias.data.fill_(-1.0)
    y = layer(X)
    assert torch.allclose(y.flatten(), 3.0 * (torch.tensor([1.0, 3.0]) - 1.0) / 2.0 - 1.0)
    assert (float(layer.running_mean), float(layer.running_std)) == (1.0, 2.0)
    assert int(layer.batches_seen) == 0


def test_groups_have_statistics_of_their_own():
    layer = BatchRenorm(1, groups=2, warmup=5)
    layer(torch.stack([X[0], 10.0 * X[0]]))
    assert torch.allclose(layer.running_mean.flatten(), MOMENTUM * torch.tensor([2.0, 20.0]))


def _agent(learner: str, **settings) -> SAC:
    torch.manual_seed(0)
    config = SACConfig(learner=learner, **settings)
    return SAC(MLPCPGActor(OBS_DIM), OBS_DIM, 12, config, frequency_loss=True)


def _batch(actor, n: int = 32) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(3)
    obs = torch.randn(n, OBS_DIM, generator=g)
    return {"obs": obs, "state": actor.initial_state(n, g),
            "action": torch.rand(n, 12, generator=g) * 2 - 1,
            "reward": torch.rand(n, generator=g), "next_obs": obs + 0.1,
            "next_state": actor.initial_state(n, g),
            "done": (torch.rand(n, generator=g) < 0.2).float()}


def test_crossq_critic_loss_on_a_hand_made_batch():
    """r + gamma (1 - done) (min_k Q_k(s', a') - alpha log pi(a'|s')), with Q at (s, a) and at
    (s', a') from one batch-normalised pass of both halves, the second half held constant."""
    agent = _agent("crossq")
    batch = _batch(agent.actor)
    noise = agent.draw_noise(32, torch.Generator().manual_seed(1))
    critic, actor = copy.deepcopy(agent.critic), copy.deepcopy(agent.actor)
    with torch.no_grad():
        next_out = actor(batch["next_obs"], batch["next_state"])
        action_next, log_prob_next = sample_squashed(next_out.mean, next_out.log_std,
                                                     noise["next_action"])
        now = torch.cat([agent.critic_features(batch["obs"], batch["state"]),
                         batch["action"]], -1)
        then = torch.cat([agent.critic_features(batch["next_obs"], batch["next_state"]),
                          action_next], -1)
        both = critic(torch.cat([now, then]))  # (2 critics, 64): one batch for the statistics
        q, q_next = both[:, :32], both[:, 32:]
        alpha = agent.log_alpha.exp()
        target = batch["reward"] + agent.config.discount * (1 - batch["done"]) * (
            q_next.min(0).values - alpha * log_prob_next)
        expected = ((q - target) ** 2).mean(-1).sum()
    metrics = agent.update(batch, noise)
    assert torch.isclose(metrics["loss/critic"], expected, rtol=1e-5)


def test_crossq_keeps_no_target_critics_and_droq_and_sac_do():
    crossq = _agent("crossq")
    assert crossq.target_critic is None
    assert not any(name.startswith("target_critic") for name in crossq.state_dict())
    before = {name: value.clone() for name, value in crossq.state_dict().items()}
    crossq.update(_batch(crossq.actor))
    changed = {name for name, value in crossq.state_dict().items()
               if not torch.equal(value, before[name])}
    assert {"critic.input_norm.running_mean", "critic.norms.0.running_std",
            "critic.weights.0"} <= changed
    for learner in ("sac", "droq"):
        assert _agent(learner).target_critic is not None


def test_droq_dropout_is_on_in_training_and_off_in_evaluation():
    critic = TwinQ(8, 16, norm="layer", dropout=0.5)
    x = torch.randn(4, 8)
    torch.manual_seed(0)
    assert not torch.equal(critic(x), critic(x))
    critic.eval()
    assert torch.equal(critic(x), critic(x))
    assert _agent("droq").critic.dropout == SACConfig().critic_dropout


def test_crossq_scores_the_policy_with_the_running_statistics():
    """The actor's step evaluates the critics in evaluation mode: it moves none of the running
    estimates, which only the critic regression (one joint batch per update) moves."""
    agent = _agent("crossq")
    agent.update(_batch(agent.actor))
    assert int(agent.critic.input_norm.batches_seen) == 1
    assert agent.critic.training


def test_policy_delay_steps_the_critics_alone():
    """A critics-only update moves the critics, not the actor or the temperature, and reports
    no actor, mirror or temperature loss (it computes none); the actor's step reports them."""
    agent = _agent("crossq", policy_delay=3)
    actor_before = copy.deepcopy(agent.actor.state_dict())
    critic_before = agent.critic.weights[0].detach().clone()
    alpha_before = agent.log_alpha.detach().clone()
    metrics = agent.update(_batch(agent.actor), update_actor=False)
    assert all(torch.equal(value, actor_before[name])
               for name, value in agent.actor.state_dict().items())
    assert torch.equal(agent.log_alpha.detach(), alpha_before)
    assert not torch.equal(agent.critic.weights[0], critic_before)
    actor_losses = {"loss/actor", "loss/temperature"}
    assert not actor_losses & set(metrics) and {"loss/critic", "loss/temporal"} <= set(metrics)
    assert actor_losses <= set(agent.update(_batch(agent.actor), update_actor=True))


def test_the_critics_learn_at_their_own_rate():
    """`critic_learning_rate` sets the critics' step alone: Adam's first step moves every
    parameter with a gradient by the learning rate (|m / sqrt(v)| = 1), so the largest move of
    a critic weight is the critics' rate and of an actor weight the actor's."""
    agent = _agent("crossq", learning_rate=1e-4, cpg_learning_rate=1e-4,
                   critic_learning_rate=1e-3)
    actor_before = [p.detach().clone() for p in agent.actor.parameters()]
    critic_before = [p.detach().clone() for p in agent.critic.parameters()]
    agent.update(_batch(agent.actor))

    def largest_move(params, before):
        return max(float((p.detach() - b).abs().max()) for p, b in zip(params, before, strict=True))

    assert largest_move(agent.critic.parameters(), critic_before) == pytest.approx(1e-3,
                                                                                   rel=1e-2)
    assert largest_move(agent.actor.parameters(), actor_before) == pytest.approx(1e-4, rel=1e-2)
    assert _agent("sac").critic_opt.param_groups[0]["lr"] == SACConfig().learning_rate


def test_the_learning_rates_decay_linearly_to_zero_over_the_end_of_the_budget():
    """From `learning_rate_decay_start` of the steps the factor falls linearly to 0 at the last
    step; without it the rates stay constant."""
    decaying = SACConfig(learning_rate_decay_start=0.5)
    assert [decaying.learning_rate_scale(step, 100) for step in (0, 50, 60, 75, 100)] == \
        pytest.approx([1.0, 1.0, 0.8, 0.5, 0.0])
    assert SACConfig().learning_rate_scale(100, 100) == 1.0
    for impossible in (0.0, 1.0):
        with pytest.raises(ValueError,
                           match=r"sac\.learning_rate_decay_start must be .* in \(0, 1\)"):
            SACConfig(learning_rate_decay_start=impossible)


def test_scaling_the_learning_rates_scales_each_optimiser_group_from_its_configured_rate():
    agent = _agent("crossq", learning_rate=4e-4, cpg_learning_rate=2e-4,
                   critic_learning_rate=1e-3)
    agent.scale_learning_rates(0.5)
    agent.scale_learning_rates(0.25)  # from the configured rates, not the current ones
    assert [group["lr"] for group in agent.actor_opt.param_groups] == \
        pytest.approx([1e-4, 5e-5])
    assert agent.critic_opt.param_groups[0]["lr"] == pytest.approx(2.5e-4)
    assert agent.alpha_opt.param_groups[0]["lr"] == pytest.approx(1e-4)


def test_learner_settings_are_checked():
    with pytest.raises(ValueError, match=r"sac\.learner must be one of"):
        SACConfig(learner="redq")
    with pytest.raises(ValueError, match=r"stacks sac\.learner sac only"):
        StackedSAC([_agent("crossq"), _agent("crossq")])


TINY = replace(TINY_RUN, learning_starts=60)  # a critic loss in every log row after the first


class _Killed(Exception):
    """Stands for a SIGKILL right after a checkpoint was written."""


@pytest.mark.numerics
@pytest.mark.parametrize("learner", ["crossq", "droq"])
def test_a_resumed_run_of_each_learner_is_the_uninterrupted_run(learner, tmp_path,
                                                                 monkeypatch):
    """Bit for bit (one process, one capability): killed after its first checkpoint (at an
    episode boundary past step 60) and resumed, against the run uninterrupted; the
    batch-renormalization statistics travel with the checkpoint, and the policy delay and the
    learning-rate decay (from step 120, after the resume) are counted from the step."""
    sac = replace(TINY.sac, learner=learner, policy_delay=2, renorm_warmup=30,
                  updates_per_step=2, learning_rate_decay_start=0.5)
    config = replace(TINY, sac=sac)
    train(config, tmp_path / "whole", progress=False)
    checkpoint = TrainingLoop._checkpoint

    def checkpoint_then_die(loop: TrainingLoop, t0: float) -> list[dict]:
        payloads = checkpoint(loop, t0)
        if loop.step < loop.config.steps:
            raise _Killed
        return payloads

    monkeypatch.setattr(TrainingLoop, "_checkpoint", checkpoint_then_die)
    with pytest.raises(_Killed):
        train(config, tmp_path / "killed", progress=False)
    monkeypatch.undo()
    resumed = trainer(config, [tmp_path / "killed"], resume=True, progress=False)
    assert 60 <= resumed.step < 240
    resumed.run()
    assert (tmp_path / "killed" / "metrics.csv").read_text() == \
        (tmp_path / "whole" / "metrics.csv").read_text()
    metrics = pd.read_csv(tmp_path / "whole" / "metrics.csv")
    assert metrics["step"].tolist() == [40, 80, 120, 160, 200, 240]
    assert metrics["loss/critic"].iloc[1:].notna().all()
    final = load_checkpoint(tmp_path / "whole" / "checkpoint.pt")
    assert final["optimizers"]["critic_opt"]["param_groups"][0]["lr"] == 0.0  # decayed
