"""MLP-CPG and baseline actors: shapes, bounds, the stateless gradient path, tanh log-prob."""

import math
from dataclasses import replace

import pytest
import torch

from mlpcpg.contract import OBS_DIM, POLICY_DT
from mlpcpg.cpg import hopf_step
from mlpcpg.policies.base import LOG_STD_MAX, LOG_STD_MIN, sample_squashed
from mlpcpg.policies.build import build_actor
from mlpcpg.policies.mlp_cpg import MAX_FREQUENCY, MLPCPGActor
from mlpcpg.rl.sac import SAC, SACConfig
from mlpcpg.settings.actor_bounds import KAPPA_RANGE, PRUNED_AT
from mlpcpg.settings.actor_spec import ActorSpec
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.train_config import TrainConfig


def _batch(actor, n=8):
    g = torch.Generator().manual_seed(0)
    return torch.randn(n, OBS_DIM, generator=g), actor.initial_state(n, g)


@pytest.mark.parametrize("name", list(CONFIGURATIONS))
def test_output_shapes_and_bounds(name):
    actor = build_actor(CONFIGURATIONS[name].spec())
    obs, state = _batch(actor)
    out = actor(obs, state)
    assert out.mean.shape == (8, 12) and out.log_std.shape == (8, 12)
    assert out.next_state.shape == state.shape
    assert torch.all(out.log_std >= LOG_STD_MIN - 1e-6) and torch.all(out.log_std <= LOG_STD_MAX)
    assert torch.all(out.frequency >= 0) and torch.all(out.frequency <= MAX_FREQUENCY)


def test_actor_spec_round_trips_and_rebuilds_the_same_actor():
    """One value fixes an actor: its dict (what checkpoints store) rebuilds it exactly, the
    CPG steps at the env's policy step, and the frequency loss is a property of the spec."""
    config = TrainConfig(configuration="adaptive-curve", cpg_init="mirror-trot", cpg_start="locked",
                         xi_bound=3.0, learn_coupling=False)
    spec = config.actor_spec()
    assert ActorSpec.from_dict(spec.to_dict()) == spec
    assert spec.frequency_loss and spec.fixed_frequency is None and spec.dt == POLICY_DT
    assert spec.cpg_options == config.actor_options()
    torch.manual_seed(0)
    first = build_actor(spec)
    torch.manual_seed(0)
    again = build_actor(ActorSpec.from_dict(spec.to_dict()))
    assert all(torch.equal(a, b) for a, b in zip(first.state_dict().values(),
                                                 again.state_dict().values(), strict=True))
    assert first.constants.dt == POLICY_DT and first.xi_bound == 3.0
    assert first.cpg_start == "locked" and not first.coupling.requires_grad
    baseline = TrainConfig(configuration="baseline-phase-mlp", cpg_init="mirror-trot").actor_spec()
    assert baseline.cpg_options == {} and baseline.fixed_frequency == 2.0  # its clock [Hz]
    assert build_actor(baseline).clock_frequency == 2.0


@pytest.mark.parametrize(("fields", "message"), [
    ({"actor_type": "lstm"}, "unknown actor_type 'lstm'; allowed: mlp-cpg, phase-mlp"),
    ({"actor_type": "phase-mlp", "fixed_frequency": 2.0, "cpg_options": {"cpg_init": "trot"}},
     "no CPG options"),
    ({"actor_type": "phase-mlp"}, "needs its clock frequency"),
    ({"actor_type": "mlp-cpg", "fixed_frequency": 1.5, "frequency_loss": True},
     "cannot train with the frequency loss"),
    ({"actor_type": "mlp-cpg", "fixed_frequency": -1.0}, "fixed_frequency must be > 0"),
    ({"actor_type": "mlp-cpg", "dt": 0.0}, "dt must be > 0"),
])
def test_impossible_actor_specs_fail_naming_the_field(fields, message):
    with pytest.raises(ValueError, match=message):
        ActorSpec(**fields)


def test_fixed_frequency_is_constant():
    actor = build_actor(CONFIGURATIONS["fixed-3hz"].spec())
    assert torch.all(actor(*_batch(actor)).frequency == 3.0)


def test_initial_cpg_state_distribution():
    actor = MLPCPGActor(OBS_DIM)
    state = actor.initial_state(4000, torch.Generator().manual_seed(1))
    r, theta = state[:, :12], state[:, 12:]
    assert r.min() >= 0 and r.max() <= math.pi / 4 and abs(r.mean() - math.pi / 8) < 0.02
    assert theta.min() >= 0 and theta.max() <= 2 * math.pi


def test_phase_enters_the_network_wrapped():
    actor = MLPCPGActor(OBS_DIM)
    obs, state = _batch(actor)
    shifted = state.clone()
    shifted[:, 12:] += 2 * math.pi
    assert torch.allclose(actor(obs, state).mean, actor(obs, shifted).mean, atol=1e-5)
    assert torch.all(actor(obs, state).next_state[:, 12:] < 2 * math.pi)


def test_xi_is_bounded_by_xi_bound():
    actor = MLPCPGActor(OBS_DIM, xi_bound=math.pi / 2)
    obs, state = _batch(actor)
    for shift in (100.0, -200.0):  # saturate high, then low
        with torch.no_grad():
            actor.feedback[-1].bias += shift
        xi = actor.feedback_terms(obs, state)["xi"]
        assert torch.allclose(xi.abs(), torch.tensor(math.pi / 2))
    with pytest.raises(ValueError, match="xi_bound must be a finite number > 0"):
        MLPCPGActor(OBS_DIM, xi_bound=0.0)


@pytest.mark.parametrize(("bounds", "low", "high"), [({"min_frequency": 1.0}, 1.0, 3.0),
                                                     ({"min_frequency": 1.0,
                                                       "max_frequency": 4.0}, 1.0, 4.0),
                                                     ({"max_frequency": 4.0}, 0.0, 4.0)])
def test_the_learned_frequency_keeps_its_bounds_and_its_start(bounds, low, high):
    """f in [min_frequency, max_frequency] Hz (the paper: [0, 3]), 1.5 Hz untrained whatever
    the bounds; the paper's actor is unchanged."""
    paper, bounded_actor = MLPCPGActor(OBS_DIM), MLPCPGActor(OBS_DIM, **bounds)
    obs, state = _batch(paper)
    assert paper.feedback[-1].bias[0] == 0.0  # the paper's actor as before the options
    for actor in (paper, bounded_actor):
        assert torch.allclose(actor.feedback_terms(obs, state)["frequency"],
                              torch.tensor(1.5), atol=0.02)  # weights U(-1e-3, 1e-3)
    for shift, expected in ((-100.0, low), (200.0, high)):  # saturate low, then high
        with torch.no_grad():
            bounded_actor.feedback[-1].bias[0] += shift
        f = bounded_actor.feedback_terms(obs, state)["frequency"]
        assert torch.allclose(f, torch.tensor(expected))
    spec = TrainConfig(configuration="adaptive-free", **bounds).actor_spec()
    built = build_actor(spec)
    assert (built.min_frequency, built.max_frequency) == (low, high)


def test_frequency_bounds_are_refused_where_they_cannot_hold():
    """A floor from 1.5 Hz and a cap up to 1.5 Hz are refused (the untrained f is 1.5 Hz), and
    both for the fixed-frequency configurations; a stored spec without the cap (the policies
    before it) builds the paper's 3 Hz."""
    with pytest.raises(ValueError, match=r"min_frequency must be in \[0, 1.5\) Hz"):
        MLPCPGActor(OBS_DIM, min_frequency=1.5)
    with pytest.raises(ValueError, match=r"max_frequency must be a finite number above 1.5 Hz"):
        MLPCPGActor(OBS_DIM, max_frequency=1.5)
    with pytest.raises(ValueError, match=r"train\.min_frequency must be 0 for configuration "
                                         r"fixed-3hz"):
        TrainConfig(configuration="fixed-3hz", min_frequency=1.0)
    with pytest.raises(ValueError, match=r"train\.max_frequency must be 3 for configuration "
                                         r"fixed-1\.5hz"):
        TrainConfig(configuration="fixed-1.5hz", max_frequency=4.0)
    spec = TrainConfig(configuration="adaptive-free", max_frequency=4.0).actor_spec()
    options = dict(spec.cpg_options)
    del options["max_frequency"]
    assert build_actor(replace(spec, cpg_options=options)).max_frequency == MAX_FREQUENCY == 3.0


def test_a_spec_of_the_wrapped_phase_inputs_loads_and_another_names_its_commit():
    """Specs stored before phase_features was removed hold the paper's `wrapped` (every
    committed policy); a spec with any other value is refused, naming the commit that builds
    it."""
    spec = CONFIGURATIONS["adaptive-curve"].spec(cpg_init="mirror-trot")
    stored = {**spec.to_dict(), "cpg_options": {**spec.cpg_options, "phase_features": "wrapped"}}
    assert ActorSpec.from_dict(stored) == spec
    stored["cpg_options"]["phase_features"] = "sincos"
    with pytest.raises(ValueError, match=f"phase_features 'sincos' was removed.*{PRUNED_AT}"):
        ActorSpec.from_dict(stored)


def test_kappa_respects_its_bounds_and_starts_at_amplitude_0_2():
    actor = MLPCPGActor(OBS_DIM)
    kappa = actor.feedback_terms(*_batch(actor))["kappa"]
    target_amplitude = actor.amplitude + kappa
    assert torch.allclose(target_amplitude[:, [1, 2, 4, 5, 7, 8, 10, 11]], torch.tensor(0.2),
                          atol=0.02)
    low, high = KAPPA_RANGE
    for shift in (100.0, -200.0):  # saturate high, then low
        with torch.no_grad():
            actor.feedback[-1].bias += shift
        kappa = actor.feedback_terms(*_batch(actor))["kappa"]
        assert torch.all(kappa >= low - 1e-6) and torch.all(kappa <= high + 1e-6)
    assert low == -0.8  # eta + kappa >= 0 on hip pitch and knee: a joint can stop oscillating


def test_actor_loss_has_gradients_on_coupling_phase_bias_and_mlp_from_one_transition():
    torch.manual_seed(0)
    actor = MLPCPGActor(OBS_DIM)
    with torch.no_grad():  # away from the zero initialisation, where sin(0) terms vanish
        actor.coupling.normal_(0, 0.5)
        actor.phase_bias.normal_(0, 0.5)
    sac = SAC(actor, OBS_DIM, 12, SACConfig(), frequency_loss=True)
    obs, state = _batch(actor, 1)
    batch = {"obs": obs, "state": state, "action": torch.zeros(1, 12),
             "reward": torch.ones(1), "next_obs": obs, "next_state": state,
             "done": torch.zeros(1)}
    before = {n: p.detach().clone() for n, p in actor.named_parameters()}
    sac.update(batch)
    for name in ("coupling", "phase_bias", "feedback.0.weight", "feedback.4.weight"):
        grad = dict(actor.named_parameters())[name].grad
        assert grad is not None and grad.abs().sum() > 0, name
        assert not torch.equal(before[name], dict(actor.named_parameters())[name]), name


def test_tanh_log_prob_matches_change_of_variables():
    torch.manual_seed(0)
    mean, log_std = torch.randn(5, 3), torch.full((5, 3), -0.5)
    action, log_prob = sample_squashed(mean, log_std)
    base = torch.distributions.Normal(mean, log_std.exp())
    pre = torch.atanh(action.clamp(-1 + 1e-6, 1 - 1e-6))
    expected = (base.log_prob(pre) - torch.log(1 - action.pow(2))).sum(-1)
    assert torch.allclose(log_prob, expected, atol=1e-3)


def test_checkpointed_state_holds_parameters_and_paper_constants_only():
    """Derived constants are not persisted, so checkpoints survive refactors of them."""
    keys = set(MLPCPGActor(OBS_DIM).state_dict())
    assert {"coupling", "phase_bias", "amplitude", "offset", "obs_scale"} <= keys
    assert not any(k.startswith("output_") for k in keys)


def _hopf_run(actor, theta, steps):
    """`steps` CPG steps from phases theta with zero feedback (f 1.5 Hz, r at 0.4)."""
    r, zero = torch.full_like(theta, 0.4), torch.zeros_like(theta)
    for _ in range(steps):
        r, theta, _ = hopf_step(r, theta, torch.full((theta.shape[0], 1), 1.5), zero, zero,
                                zero, actor.coupling, actor.phase_bias, actor.amplitude,
                                actor.offset)
    return theta


def test_trot_prior_leaves_the_trot_pattern_unchanged_and_pulls_random_phases_to_it():
    actor = MLPCPGActor(OBS_DIM, cpg_init="trot")
    # FL, FR, RL, RR x (roll, pitch, knee): diagonal pairs in phase, knee pi/2 ahead
    pi, half = math.pi, math.pi / 2
    trot = torch.tensor([[0, 0, half, pi, pi, pi + half, pi, pi, pi + half, 0, 0, half]])
    free_run = trot + 2 * math.pi * 1.5 * 0.04 * 25
    assert torch.allclose(_hopf_run(actor, trot.clone(), 25), free_run, atol=1e-4)
    theta = torch.rand(64, 12, generator=torch.Generator().manual_seed(0)) * 2 * math.pi
    theta = _hopf_run(actor, theta, 75)  # 3 s
    relative = torch.remainder(theta - theta[:, 1:2] - (trot - trot[:, 1:2]) + pi, 2 * pi) - pi
    assert (relative.abs().max(dim=1).values < 0.3).float().mean() >= 0.9
    assert torch.equal(MLPCPGActor(OBS_DIM).coupling, torch.zeros(12, 12))


def test_unknown_cpg_init_is_refused_with_the_allowed_values():
    with pytest.raises(ValueError, match="zero, mirror-trot, trot"):
        MLPCPGActor(OBS_DIM, cpg_init="pace")
