"""Left-right mirror symmetry: the maps against the simulator, the CPG and one SAC update."""

import copy
import math
import re

import numpy as np
import pytest
import torch
from helpers import GaussianMLPActor

from mlpcpg.contract import GOAL, OBS_DIM
from mlpcpg.cpg import hopf_step, wrap_phase
from mlpcpg.envs.jueying import JueyingEnv
from mlpcpg.policies.mlp_cpg import MLPCPGActor, trot_phases
from mlpcpg.policies.phase_mlp import PhaseMLPActor
from mlpcpg.rl.ensemble import StackedSAC
from mlpcpg.rl.sac import SAC, SACConfig
from mlpcpg.robot import CPG_OFFSET_PER_LEG
from mlpcpg.settings.env_config import InitDistribution
from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.symmetry import action_mirror, joint_mirror, leg_swap, observation_mirror


def test_joint_mirror_exchanges_left_and_right_and_negates_the_hip_roll():
    q = torch.arange(12.0) + 1  # FL roll, pitch, knee, FR ..., RL ..., RR ...
    assert joint_mirror()(q).tolist() == [-4, 5, 6, -1, 2, 3, -10, 11, 12, -7, 8, 9]


@pytest.mark.parametrize("mirror", [observation_mirror(), observation_mirror(OBS_DIM + 24),
                                    action_mirror()])
def test_every_mirror_is_an_involution(mirror):
    x = torch.randn(5, len(mirror.index))
    assert torch.equal(mirror(mirror(x)), x)


def test_an_observation_of_another_size_has_no_mirror():
    with pytest.raises(ValueError, match="an observation has 36 or 60 values, got 40"):
        observation_mirror(40)


def test_the_cpg_state_mirror_is_an_involution_that_shifts_the_hip_roll_phases():
    actor = MLPCPGActor(OBS_DIM)
    state = actor.initial_state(5, torch.Generator().manual_seed(0))
    mirrored = actor.mirror_state(state)
    torch.testing.assert_close(actor.mirror_state(mirrored), state)
    fl_roll, fr_roll, fr_knee = 0, 3, 5  # oscillator indices; theta follows r (12)
    assert torch.equal(mirrored[:, fl_roll], state[:, fr_roll])
    torch.testing.assert_close(mirrored[:, 12 + fl_roll],
                               wrap_phase(state[:, 12 + fr_roll] + math.pi))
    assert torch.equal(mirrored[:, 12 + 2], state[:, 12 + fr_knee])


@pytest.mark.parametrize("observe_action_filter", [False, True])
def test_a_mirrored_world_steps_as_the_mirror_image_of_the_world(observe_action_filter):
    """Two robots, one started and driven as the mirror image of the other (joint angles,
    command and every action mirrored), see mirrored observations and earn equal rewards;
    also where they observe their action filters."""
    rng = np.random.default_rng(3)
    at_rest = InitDistribution.preset("steer")  # the base starts at rest
    world, mirror_world = (JueyingEnv(init=at_rest, observe_action_filter=observe_action_filter)
                           for _ in range(2))
    obs_mirror = observation_mirror(world.observation_space.shape[0])
    act_mirror = action_mirror()
    q0 = world.nominal_q + rng.normal(0.0, 0.1, 12)
    command = np.array([1.0, 0.3, 0.5])
    obs, _ = world.reset(seed=0, options={"joint_angles": q0, "command": command})
    mirrored_command = obs_mirror(torch.tensor(obs, dtype=torch.float64)).numpy()[GOAL]
    np.testing.assert_allclose(mirrored_command, [1.0, -0.3, -0.5], rtol=1e-6)
    mirrored_q0 = joint_mirror()(torch.tensor(q0)).numpy()
    mirror_obs, _ = mirror_world.reset(seed=0, options={"joint_angles": mirrored_q0,
                                                        "command": mirrored_command})
    np.testing.assert_allclose(mirror_obs, obs_mirror(torch.tensor(obs)).numpy(), atol=1e-6)
    for _ in range(8):
        action = np.tanh(np.tile(CPG_OFFSET_PER_LEG, 4) + rng.normal(0.0, 0.2, 12))
        obs, reward, *_ = world.step(action)
        mirror_obs, mirror_reward, *_ = mirror_world.step(
            act_mirror(torch.tensor(action)).numpy())
        np.testing.assert_allclose(mirror_obs, obs_mirror(torch.tensor(obs)).numpy(),
                                   atol=1e-3)  # measured: within 6e-4 over 25 steps
        assert mirror_reward == pytest.approx(reward, abs=1e-4)
    world.close()
    mirror_world.close()


def test_the_mirror_trot_cpg_steps_as_its_mirror_image():
    """Under the mirror-trot prior, eq. 1-2 from the mirrored state with mirrored feedback
    (per oscillator exchanged, chi as the joints) reach the mirrored next state, and psi is the
    mirror image of psi as the action is; the trot pattern maps onto itself shifted by pi."""
    actor = MLPCPGActor(OBS_DIM, cpg_init="mirror-trot")
    pattern = torch.cat([torch.ones(12), trot_phases(mirror_symmetric=True)])
    shifted = actor.mirror_state(pattern[None])[0, 12:] - pattern[12:]
    torch.testing.assert_close(wrap_phase(shifted), torch.full((12,), math.pi))
    generator = torch.Generator().manual_seed(0)
    state = torch.cat([torch.rand(4, 12, generator=generator),
                       wrap_phase(pattern[12:] + torch.randn(4, 12, generator=generator))], -1)
    f = torch.full((4, 1), 2.0)
    kappa, xi, chi = (torch.randn(4, 12, generator=generator) * 0.3 for _ in range(3))
    per_oscillator = leg_swap(3)

    def step(state, kappa, xi, chi):
        r, theta = state.split(12, -1)
        r1, theta1, psi = hopf_step(r, theta, f, kappa, xi, chi, actor.coupling,
                                    actor.phase_bias, actor.amplitude, actor.offset,
                                    actor.constants)
        return torch.cat([r1, wrap_phase(theta1)], -1), psi

    next_state, psi = step(state, kappa, xi, chi)
    mirror_next, mirror_psi = step(actor.mirror_state(state), per_oscillator(kappa),
                                   per_oscillator(xi), joint_mirror()(chi))
    torch.testing.assert_close(mirror_next, actor.mirror_state(next_state))
    torch.testing.assert_close(mirror_psi, action_mirror()(psi))


def test_the_plain_trot_prior_is_not_its_own_mirror_image():
    actor = MLPCPGActor(OBS_DIM, cpg_init="trot")
    pattern = torch.cat([torch.ones(12), trot_phases()])
    shifted = wrap_phase(actor.mirror_state(pattern[None])[0, 12:] - pattern[12:])
    assert not torch.allclose(shifted, shifted[:1].expand(12))  # not one common shift


def _batch(n: int = 16) -> dict[str, torch.Tensor]:
    generator = torch.Generator().manual_seed(1)
    actor = MLPCPGActor(OBS_DIM, cpg_init="trot")
    state = actor.initial_state(n, generator)
    return {"obs": torch.randn(n, OBS_DIM, generator=generator), "state": state,
            "action": torch.rand(n, 12, generator=generator) * 2 - 1,
            "reward": torch.rand(n, generator=generator),
            "next_obs": torch.randn(n, OBS_DIM, generator=generator),
            "next_state": actor.initial_state(n, generator),
            "done": torch.zeros(n)}


def test_an_update_with_every_transition_mirrored_is_the_update_on_the_mirrored_batch():
    torch.manual_seed(0)
    mirroring = SAC(MLPCPGActor(OBS_DIM, cpg_init="trot"), OBS_DIM, 12,
                    SACConfig(mirror_probability=1.0))
    plain = copy.deepcopy(mirroring)
    plain.config, plain.mirrors = SACConfig(), None
    batch = _batch()
    noise = mirroring.draw_noise(16, torch.Generator().manual_seed(2))
    assert noise["mirror"].all()
    plain_noise = plain.draw_noise(16, torch.Generator().manual_seed(2))
    assert set(plain_noise) == {"action", "perturbation", "next_action"}
    for key, value in plain_noise.items():  # the mirror draw comes after the others
        assert torch.equal(value, noise[key])
    mirrored = {key: mirroring.mirrors[key](value) if key in mirroring.mirrors else value
                for key, value in batch.items()}
    mirroring.update(batch, noise)
    plain.update(mirrored, plain_noise)
    for a, b in zip(mirroring.parameters(), plain.parameters(), strict=True):
        torch.testing.assert_close(a, b)


def test_stacked_runs_mirror_their_batches_as_single_runs_do():
    torch.manual_seed(0)
    agents = [SAC(MLPCPGActor(OBS_DIM, cpg_init="mirror-trot"), OBS_DIM, 12,
                  SACConfig(mirror_probability=0.5)) for _ in range(2)]
    single = copy.deepcopy(agents[0])
    stacked = StackedSAC(agents)
    noise = stacked.draw_noise(16, [torch.Generator().manual_seed(k) for k in range(2)])
    assert noise["mirror"].shape == (2, 16)
    batch = _batch()
    mirrored = stacked._mirrored({key: torch.stack([value, value]) for key, value in
                                  batch.items()}, noise["mirror"])
    expected = single._mirrored(batch, noise["mirror"][0])
    for key, value in expected.items():
        torch.testing.assert_close(mirrored[key][0], value)


def test_half_the_transitions_are_mirrored_at_probability_one_half():
    sac = SAC(MLPCPGActor(OBS_DIM), OBS_DIM, 12, SACConfig(mirror_probability=0.5))
    mask = sac.draw_noise(4000, torch.Generator().manual_seed(0))["mirror"]
    assert 0.47 < mask.float().mean() < 0.53
    batch = _batch()
    mask = torch.arange(16) % 2 == 0
    mixed = sac._mirrored(batch, mask)
    assert torch.equal(mixed["obs"][1], batch["obs"][1])
    assert torch.equal(mixed["obs"][0], observation_mirror()(batch["obs"][0]))
    assert torch.equal(mixed["reward"], batch["reward"])


def _symmetrised(actor: MLPCPGActor) -> MLPCPGActor:
    """`actor` with feedback weights made mirror-equivariant by hand: the feedback MLP sees
    only the (mirror-invariant) forward velocity goal and outputs the same chi on every joint
    but the hip rolls (chi there 0), so mu(M s, M c) = M mu(s, c) under mirror-trot."""
    with torch.no_grad():
        for layer in actor.feedback[::2]:
            layer.weight.zero_()
        first, last = actor.feedback[0], actor.feedback[-1]
        first.weight[:, OBS_DIM - 3] = 1.0  # v_x goal
        chi = slice(1 + 24, 1 + 36)
        last.weight[chi] = 0.5
        last.weight[chi][::3] = 0.0  # hip roll setpoints stay 0
        last.bias[chi] = 0.0
    return actor


def test_the_mirror_loss_vanishes_for_an_equivariant_actor_and_not_for_a_random_one():
    batch = _batch()
    obs, state = batch["obs"], batch["state"]
    torch.manual_seed(0)
    sac = SAC(_symmetrised(MLPCPGActor(OBS_DIM, cpg_init="mirror-trot")), OBS_DIM, 12,
              SACConfig(mirror_loss_weight=1.0))
    mean = sac.actor(obs, state).mean
    assert sac._mirror_loss(obs, state, mean).max() < 1e-10
    plain_trot = SAC(_symmetrised(MLPCPGActor(OBS_DIM, cpg_init="trot")), OBS_DIM, 12,
                     SACConfig(mirror_loss_weight=1.0))  # its coupling is not symmetric
    assert plain_trot._mirror_loss(obs, state, plain_trot.actor(obs, state).mean) > 1e-4
    random = SAC(MLPCPGActor(OBS_DIM, cpg_init="mirror-trot"), OBS_DIM, 12,
                 SACConfig(mirror_loss_weight=1.0))
    with torch.no_grad():
        random.actor.feedback[-1].weight.normal_(0, 0.1)
    by_hand = (random.actor(observation_mirror()(obs), random.actor.mirror_state(state)).mean
               - action_mirror()(random.actor(obs, state).mean)).pow(2).sum(-1).mean()
    loss = random._mirror_loss(obs, state, random.actor(obs, state).mean)
    assert loss > 1e-2
    torch.testing.assert_close(loss, by_hand)


def test_the_mirror_loss_weight_enters_the_actor_step_and_its_loss_is_logged():
    torch.manual_seed(0)
    weighted = SAC(MLPCPGActor(OBS_DIM, cpg_init="mirror-trot"), OBS_DIM, 12,
                   SACConfig(mirror_loss_weight=10.0))
    with torch.no_grad():
        weighted.actor.feedback[-1].weight.normal_(0, 0.1)
    plain = copy.deepcopy(weighted)
    plain.config, plain.mirrors = SACConfig(), None
    batch = _batch()
    noise = weighted.draw_noise(16, torch.Generator().manual_seed(2))
    assert "mirror" not in noise  # no augmentation draw: mirror_probability is 0
    before = weighted._mirror_loss(batch["obs"], batch["state"],
                                   weighted.actor(batch["obs"], batch["state"]).mean).detach()
    metrics = weighted.update(batch, noise)
    assert "loss/mirror" not in plain.update(batch, noise)
    torch.testing.assert_close(metrics["loss/mirror"], before)
    for a, b in zip(weighted.critic.parameters(), plain.critic.parameters(), strict=True):
        torch.testing.assert_close(a, b)  # the critics' step does not see the mirror loss
    assert not torch.allclose(weighted.actor.feedback[-1].weight, plain.actor.feedback[-1].weight)


def test_stacked_runs_take_the_mirror_loss_of_each_run():
    torch.manual_seed(0)
    agents = [SAC(MLPCPGActor(OBS_DIM, cpg_init="mirror-trot"), OBS_DIM, 12,
                  SACConfig(mirror_loss_weight=1.0)) for _ in range(2)]
    for agent in agents:
        with torch.no_grad():
            agent.actor.feedback[-1].weight.normal_(0, 0.1)
    singles = [copy.deepcopy(agent) for agent in agents]
    stacked = StackedSAC(agents)
    batch = _batch()
    stacked_batch = {key: torch.stack([value, value]) for key, value in batch.items()}
    mean = stacked.actor(stacked_batch["obs"], stacked_batch["state"]).mean
    losses = stacked._mirror_loss(stacked_batch["obs"], stacked_batch["state"], mean)
    for k, single in enumerate(singles):
        expected = single._mirror_loss(batch["obs"], batch["state"],
                                       single.actor(batch["obs"], batch["state"]).mean)
        torch.testing.assert_close(losses[k], expected)


def test_the_baseline_clock_mirrors_half_a_cycle_on_and_commutes_with_its_step():
    actor = PhaseMLPActor(OBS_DIM)
    state = actor.initial_state(8, torch.Generator().manual_seed(0))
    mirrored = actor.mirror_state(state)
    torch.testing.assert_close(wrap_phase(mirrored - state), torch.full_like(state, math.pi))
    torch.testing.assert_close(actor.mirror_state(mirrored), state)
    obs = torch.randn(8, OBS_DIM)
    torch.testing.assert_close(actor(observation_mirror()(obs), mirrored).next_state,
                               actor.mirror_state(actor(obs, state).next_state))


def test_the_baseline_trains_with_both_mirror_options():
    config = TrainConfig(configuration="baseline-phase-mlp",
                         sac=SACConfig(mirror_probability=0.5, mirror_loss_weight=1.0))
    actor = PhaseMLPActor(OBS_DIM)
    sac = SAC(actor, OBS_DIM, 12, config.sac)
    batch = {**_batch(), "state": actor.initial_state(16), "next_state": actor.initial_state(16)}
    metrics = sac.update(batch, sac.draw_noise(16, torch.Generator().manual_seed(0)))
    assert torch.isfinite(metrics["loss/mirror"]) and metrics["loss/mirror"] > 0


def test_an_actor_without_a_mirrored_state_and_bad_weights_are_refused():
    with pytest.raises(ValueError, match="needs an actor whose recurrent state has a mirror"):
        SAC(GaussianMLPActor(OBS_DIM, 12), OBS_DIM, 12, SACConfig(mirror_loss_weight=1.0))
    with pytest.raises(ValueError, match=re.escape("sac.mirror_probability must be")):
        SACConfig(mirror_probability=1.5)
    with pytest.raises(ValueError, match=re.escape("sac.mirror_loss_weight must be")):
        SACConfig(mirror_loss_weight=-1.0)
