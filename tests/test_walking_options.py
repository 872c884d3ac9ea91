"""Options of the walking campaign (issue 12): initial CPG state, held coupling, amplitude,
filters, the steer task, heading hold and yaw-rate tracking in the walk check."""

import json
import math
import re

import numpy as np
import pytest
import torch

from mlpcpg.checkpoint import load_policy
from mlpcpg.cli import main
from mlpcpg.contract import OBS_DIM
from mlpcpg.cpg import wrap_phase
from mlpcpg.envs.jueying import make_env
from mlpcpg.evaluation.walking import heading_hold
from mlpcpg.policies.build import build_actor
from mlpcpg.policies.mlp_cpg import MLPCPGActor, trot_phases
from mlpcpg.rl.sac import SAC, SACConfig
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.env_config import InitDistribution
from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.training.dispatch import trainer


def test_locked_start_puts_the_phases_on_the_trot_pattern_with_one_common_phase():
    actor = MLPCPGActor(OBS_DIM, cpg_start="locked")
    state = actor.initial_state(500, torch.Generator().manual_seed(0))
    r, theta = state[:, :12], state[:, 12:]
    assert (r >= 0).all() and (r <= math.pi / 4).all()  # r as in the paper
    relative = wrap_phase(theta - theta[:, :1] - (trot_phases() - trot_phases()[0]) + math.pi)
    spread = (relative - math.pi)[:, 1:]  # the difference of two N(0, 0.1) draws per entry
    assert spread.std().item() == pytest.approx(0.1 * math.sqrt(2), rel=0.1)
    common = theta[:, 0]  # the common phase itself is uniform over the cycle
    assert common.min() < 0.3 and common.max() > 2 * math.pi - 0.3
    paper = MLPCPGActor(OBS_DIM).initial_state(500, torch.Generator().manual_seed(0))
    paper_spread = wrap_phase(paper[:, 13] - paper[:, 12] + math.pi) - math.pi
    assert paper_spread.std() > 1.5  # independent uniform phases


def test_fixed_coupling_is_not_trained_but_kept_in_the_policy():
    actor = MLPCPGActor(OBS_DIM, cpg_init="trot", learn_coupling=False)
    assert actor.cpg_parameters() == []
    assert "coupling" in actor.state_dict() and "phase_bias" in actor.state_dict()
    assert not any(p is actor.coupling for p in actor.parameters())
    before = actor.coupling.clone()
    sac = SAC(actor, OBS_DIM, 12, SACConfig())
    obs = torch.zeros(64, OBS_DIM)
    state = actor.initial_state(64, torch.Generator().manual_seed(0))
    sac.update({"obs": obs, "state": state, "action": torch.zeros(64, 12),
                "reward": torch.ones(64), "next_obs": obs, "next_state": state,
                "done": torch.zeros(64)})
    assert torch.equal(actor.coupling, before)


def test_initial_amplitude_sets_the_untrained_target_amplitude():
    actor = MLPCPGActor(OBS_DIM, initial_amplitude=0.1)
    terms = actor.feedback_terms(torch.zeros(1, OBS_DIM), actor.initial_state(1))
    target = actor.amplitude + terms["kappa"][0]
    assert torch.allclose(target[1::3], torch.tensor(0.1), atol=2e-3)  # hip pitch
    assert torch.allclose(target[2::3], torch.tensor(0.1), atol=2e-3)  # knee
    with pytest.raises(ValueError, match=r"initial_amplitude must be a number in \(0, 1.4\)"):
        MLPCPGActor(OBS_DIM, initial_amplitude=1.5)
    with pytest.raises(ValueError, match=re.escape("train.initial_amplitude")):
        TrainConfig(initial_amplitude=math.nan)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"cpg_start": "random"}, "train.cpg_start must be one of paper, locked"),
    ({"filters": "no"}, "train.filters must be true or false"),
    ({"learn_coupling": 1}, "train.learn_coupling must be true or false"),
    ({"task": "trot"}, "train.task must be one of paper, forward, steer, got 'trot'"),
])
def test_bad_campaign_options_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        TrainConfig(**kwargs)
    with pytest.raises(ValueError, match=re.escape("sac.next_cpg_state must be one of stored")):
        SACConfig(next_cpg_state="fresh")


def test_steer_task_draws_commands_in_its_ranges():
    init = InitDistribution.preset("steer")
    assert (init.command_vx, init.command_vy, init.command_yaw_rate) == \
        ((0.0, 2.0), (-0.5, 0.5), (-1.0, 1.0))
    assert init.base_vx == (0.0, 0.0) and init.joint_std == 0.1


def test_heading_hold_is_a_bounded_p_law_on_the_wrapped_heading_error():
    command = heading_hold(1.0)
    assert np.allclose(command(0.0, {}), [1.0, 0.0, 0.0])  # no info yet: hold
    assert np.allclose(command(1.0, {"base_yaw": 0.3}), [1.0, 0.0, -0.3])
    assert np.allclose(command(1.0, {"base_yaw": -2.0}), [1.0, 0.0, 1.0])  # bounded
    assert np.allclose(command(1.0, {"base_yaw": 2 * math.pi - 0.2}), [1.0, 0.0, 0.2])  # wrap


def test_policy_without_filters_is_checked_in_the_env_it_trained_in(tmp_path, capsys):
    config = TrainConfig(steps=40, learning_starts=20, log_interval=20, eval_interval=40,
                         eval_episodes=1, checkpoint_interval=40, replay_capacity=100,
                         configuration="fixed-3hz", cpg_init="mirror-trot", learn_coupling=False,
                         cpg_start="locked", filters=False, initial_amplitude=0.1,
                         sac=SACConfig(next_cpg_state="recomputed", updates_per_step=1))
    loop = trainer(config, [tmp_path], progress=False)
    sac = loop.algorithm
    assert sac.env.obs_filter is None and sac.env.action_filter is None
    assert sac.eval_env.action_filter is None
    loop.run()
    assert sac.env.client is None and sac.eval_env.client is None  # closed at the end
    actor, _ = load_policy(tmp_path / "policy.pt", "fixed-3hz")
    assert actor.cpg_start == "locked" and actor.cpg_parameters() == []
    for mode in (["--heading-hold"], ["--yaw-rate", "0.5"]):
        out = tmp_path / "check.json"
        assert main(["walk-check", "--checkpoint", str(tmp_path / "policy.pt"), "--episodes",
                     "1", "--out", str(out), *mode]) == 0
        summary = json.loads(out.read_text())["summary"]
        assert summary["heading_hold"] == (mode[0] == "--heading-hold")
    assert "tracked the yaw rate in" in capsys.readouterr().out
    assert main(["walk-check", "--checkpoint", str(tmp_path / "policy.pt"), "--heading-hold",
                 "--yaw-rate", "0.5"]) == 2
    metrics = (tmp_path / "metrics.csv").read_text()
    assert "saturation/kappa" in metrics and "saturation/frequency" not in metrics
    assert "cpg/amplitude_mean" in metrics


def test_the_untrained_actor_of_the_walking_recipe_stands():
    """The start SAC learns from (issue 12's protocol: deterministic, 1 m/s forward command,
    8 episodes of 10 s): with the trot prior (the walking recipe's before mirror-trot; committed
    policies still use it) and the locked start of workflows/config/walking.yaml, the untrained
    adaptive-curve actor lasts about 7.8 s on average (5 of 8 the full 10 s); from the paper's
    random phases it lasts about 3.7 s."""
    from mlpcpg.evaluation.walking import walking_episodes

    survival = {}
    for start in ("locked", "paper"):
        config = TrainConfig(cpg_start=start, filters=False)
        torch.manual_seed(0)
        spec = CONFIGURATIONS[config.configuration].spec(**{**config.actor_options(),
                                                            "cpg_init": "trot"})
        actor = build_actor(spec).eval()
        with make_env("forward", **config.env_overrides()) as env:
            survival[start] = walking_episodes(actor, env, 8, seed=0)["length_s"].mean()
    assert survival["locked"] > 6.5
    assert survival["locked"] > survival["paper"] + 2.0
