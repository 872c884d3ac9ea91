"""rsl-rl PPO on the vectorised env: models, CPG state carry, gradient path, runner, run folder."""

import json
import shutil
from dataclasses import replace
from functools import partial
from types import SimpleNamespace

import pandas as pd
import pytest
import torch
from outputs import comparable
from tensordict import TensorDict

from mlpcpg.checkpoint import load_checkpoint, load_policy
from mlpcpg.contract import OBS_DIM
from mlpcpg.envs.jueying import make_env
from mlpcpg.envs.vec_env import OBS_GROUP, JueyingVecEnv
from mlpcpg.rl.ppo.algorithm import successor_positions
from mlpcpg.rl.ppo.cpg_env import STATE_GROUP, CPGStateEnv
from mlpcpg.rl.ppo.mirror import mirror_batch
from mlpcpg.rl.ppo.models import CPGActorModel
from mlpcpg.rl.ppo.runner_config import make_runner, runner_config
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.ppo_config import PPOConfig
from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.symmetry import action_mirror, observation_mirror
from mlpcpg.training.dispatch import train

TINY_PPO = PPOConfig(num_envs=4, workers=0, num_steps_per_env=8, num_mini_batches=2,
                     num_learning_epochs=2)
TINY = TrainConfig(steps=96, log_interval=32, eval_interval=96, eval_episodes=1,
                   checkpoint_interval=64, algo="ppo", ppo=TINY_PPO)


@pytest.fixture(autouse=True, scope="module")
def one_thread():
    """As a training run (TrainConfig.threads): one torch thread; two fight over loaded cores."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def _spec(configuration="adaptive-curve", **options):
    return CONFIGURATIONS[configuration].spec(**options)


def _env(configuration="adaptive-curve", n=3, **options):
    physics = JueyingVecEnv(partial(make_env, "forward"), n, workers=0)
    return CPGStateEnv(physics, _spec(configuration, **options),
                       torch.Generator().manual_seed(0))


def _runner(configuration="adaptive-curve", ppo=TINY_PPO, **options):
    env = _env(configuration, ppo.num_envs, **options)
    return env, make_runner(env, runner_config(_spec(configuration, **options), ppo))


def test_cpg_state_is_carried_by_the_actor_and_renewed_at_reset():
    env = _env()
    actor = CPGActorModel(env.get_observations(), {"actor": [OBS_GROUP, STATE_GROUP]}, "actor",
                          12, _spec("adaptive-curve").to_dict()).actor
    with pytest.raises(RuntimeError, match="bind"):
        env.step(torch.zeros(3, 12))
    env.bind(actor)
    before = env.get_observations()
    with torch.no_grad():
        expected = actor(before[OBS_GROUP], before[STATE_GROUP]).next_state
    env.env.episode_length_buf[2] = env.max_episode_length - 1  # env 2 times out now
    after, _, dones, extras = env.step(torch.zeros(3, 12))
    assert dones.tolist() == [0, 0, 1]
    assert torch.equal(after[STATE_GROUP][:2], expected[:2])  # c' = actor(s, c).next_state
    assert not torch.equal(after[STATE_GROUP][2], expected[2])  # a fresh initial state
    assert extras["log"]["train/frequency"].shape == (3,)
    env.close()


def test_actions_reach_the_physics_through_tanh():
    env = _env(n=1)
    seen = []
    step = env.env.step
    env.env.step = lambda actions: seen.append(actions) or step(actions)
    env.bind(CPGActorModel(env.get_observations(), {"actor": [OBS_GROUP, STATE_GROUP]},
                           "actor", 12, _spec("adaptive-curve").to_dict()).actor)
    env.step(torch.full((1, 12), 3.0))
    assert torch.allclose(seen[0], torch.tanh(torch.tensor(3.0)).expand(1, 12))
    env.close()


@pytest.mark.parametrize("configuration", ["adaptive-curve", "baseline-phase-mlp"])
def test_ppo_loss_gradient_reaches_the_actor(configuration):
    """The clipped surrogate of rsl-rl's PPO, differentiated at (s, c) in one step: for the
    MLP-CPG it reaches the coupling and the phase bias (through eq. 1-2 and psi)."""
    options = {"cpg_init": "mirror-trot"} if configuration != "baseline-phase-mlp" else {}
    env, runner = _runner(configuration, **options)
    model = runner.alg.get_policy()
    batch = 64
    obs = TensorDict({OBS_GROUP: torch.randn(batch, OBS_DIM) * 0.3,
                      STATE_GROUP: model.actor.initial_state(batch)}, batch_size=[batch])
    with torch.no_grad():
        actions = model(obs, stochastic_output=True)
        old_log_prob = model.get_output_log_prob(actions)
    model(obs, stochastic_output=True)
    ratio = torch.exp(model.get_output_log_prob(actions) - old_log_prob - 0.1)
    advantages = torch.randn(batch)
    surrogate = torch.max(-advantages * ratio, -advantages * ratio.clamp(0.8, 1.2)).mean()
    surrogate.backward()
    names = (["coupling", "phase_bias", "feedback.0.weight"]
             if configuration != "baseline-phase-mlp" else ["net.0.weight"])
    grads = dict(model.actor.named_parameters())
    for name in names:
        assert grads[name].grad is not None and grads[name].grad.abs().sum() > 0, name
        assert torch.isfinite(grads[name].grad).all(), name
    env.close()


def test_successor_positions_stay_in_one_episode():
    # 3 steps x 2 envs; env 1 ends its episode at step 0
    dones = torch.tensor([[0, 1], [0, 0], [1, 0]], dtype=torch.uint8).unsqueeze(-1)
    # flat position t * 2 + i; its successor is t * 2 + i + 2; the last step has none
    assert successor_positions(dones).tolist() == [0, 2, 3]


def test_runner_learns_and_the_cpg_parameters_move():
    env, runner = _runner(cpg_init="mirror-trot")
    actor = runner.alg.get_policy().actor
    before = {name: p.detach().clone() for name, p in actor.named_parameters()}
    runner.learn(num_learning_iterations=3)
    losses = runner.alg.last_losses
    for key in ("value", "surrogate", "entropy", "temporal", "spatial", "frequency"):
        assert key in losses and torch.isfinite(torch.tensor(losses[key])), key
    for name in ("coupling", "phase_bias", "feedback.4.weight"):
        assert not torch.equal(before[name], actor.get_parameter(name)), name
    stored = runner.alg.storage.observations[STATE_GROUP]
    assert stored.shape == (TINY_PPO.num_steps_per_env, TINY_PPO.num_envs, 24)
    env.close()


def test_auxiliary_losses_join_through_the_optimiser_hook():
    env, runner = _runner()
    assert runner.alg.optimizer._optimizer_step_pre_hooks  # registered for adaptive-curve
    runner.learn(num_learning_iterations=1)
    steps = TINY_PPO.num_learning_epochs * TINY_PPO.num_mini_batches
    assert len(runner.alg._auxiliary["temporal"]) == steps  # once per PPO gradient step
    env.close()
    cfg = runner_config(_spec("adaptive-free"), replace(TINY_PPO, temporal_weight=0.0,
                                                     spatial_weight=0.0))
    assert cfg["algorithm"]["frequency_weight"] == 0.0  # only adaptive-curve tracks eq. 6
    env = _env("adaptive-free", TINY_PPO.num_envs)
    assert not make_runner(env, cfg).alg.optimizer._optimizer_step_pre_hooks
    env.close()


@pytest.mark.parametrize("configuration", ["adaptive-curve", "baseline-phase-mlp"])
def test_mirror_batch_appends_the_mirror_image_of_observations_and_actions(configuration):
    env = _env(configuration, cpg_init="mirror-trot")
    obs, actions = env.get_observations(), torch.randn(3, 12)
    both_obs, both_actions = mirror_batch(env, obs, actions)
    assert both_obs.batch_size == torch.Size([6]) and both_actions.shape == (6, 12)
    assert torch.equal(both_obs[:3][OBS_GROUP], obs[OBS_GROUP])
    torch.testing.assert_close(both_obs[3:][OBS_GROUP], observation_mirror()(obs[OBS_GROUP]))
    torch.testing.assert_close(both_obs[3:][STATE_GROUP],
                               env._template.mirror_state(obs[STATE_GROUP]))
    torch.testing.assert_close(both_actions[3:], action_mirror()(actions))
    twice = env.mirror_observations(env.mirror_observations(obs))
    torch.testing.assert_close(twice[OBS_GROUP], obs[OBS_GROUP])
    assert mirror_batch(env, obs=None, actions=actions)[0] is None
    env.close()


def test_ppo_mirror_loss_is_sacs_for_the_same_weight():
    env, runner = _runner(ppo=replace(TINY_PPO, mirror_loss_weight=0.5), cpg_init="mirror-trot")
    symmetry, model = runner.alg.symmetry, runner.alg.get_policy()
    assert symmetry.use_mirror_loss and not symmetry.use_data_augmentation
    actor = model.actor
    with torch.no_grad():
        actor.feedback[-1].weight.normal_(0, 0.1)  # an actor that is not its own mirror image
    obs = env.get_observations()
    batch = SimpleNamespace(observations=obs.clone())
    rsl_rl_loss = symmetry.mirror_loss_coeff * symmetry.compute_loss(model, batch,
                                                                     TINY_PPO.num_envs)
    mirrored = env.mirror_observations(obs)
    sac_loss = 0.5 * (actor(mirrored[OBS_GROUP], mirrored[STATE_GROUP]).mean
                      - action_mirror()(actor(obs[OBS_GROUP], obs[STATE_GROUP]).mean)
                      ).pow(2).sum(-1).mean()
    assert sac_loss > 1e-3
    torch.testing.assert_close(rsl_rl_loss, sac_loss)
    env.close()


def test_runner_learns_with_mirror_augmentation_and_loss():
    ppo = replace(TINY_PPO, mirror_augmentation=True, mirror_loss_weight=1.0)
    env, runner = _runner(ppo=ppo, cpg_init="mirror-trot")
    assert runner_config(_spec(), TINY_PPO)["algorithm"]["symmetry_cfg"] is None
    actor = runner.alg.get_policy().actor
    before = actor.feedback[-1].weight.detach().clone()
    runner.learn(num_learning_iterations=2)
    assert torch.isfinite(torch.tensor(runner.alg.last_losses["symmetry"]))
    assert not torch.equal(before, actor.feedback[-1].weight)
    env.close()


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo-run")
    train(TINY, out, progress=False)
    return out


def test_run_folder_is_that_of_the_sac_trainer(tiny_run):
    for name in ("checkpoint.pt", "policy.pt", "best_policy.pt", "metrics.csv", "timing.csv",
                 "run.json"):
        assert (tiny_run / name).stat().st_size > 0, name
    metrics = pd.read_csv(tiny_run / "metrics.csv")
    assert metrics["step"].tolist() == [32, 64, 96]
    for column in ("episodes", "reward/forward_velocity", "loss/value", "loss/surrogate",
                   "loss/temporal", "loss/frequency", "learning_rate", "train/frequency",
                   "train/frequency_std", "eval/distance_m", "eval/walk_success_rate"):
        assert column in metrics.columns, column
    actor, payload = load_policy(tiny_run / "policy.pt", "adaptive-curve")
    assert type(actor).__name__ == "MLPCPGActor"
    assert set(payload) == {"format_version", "kind", "train_config", "actor_spec", "actor",
                            "provenance", "progress"}
    assert TrainConfig.from_dict(payload["train_config"]) == TINY  # walk-check reads it
    run = json.loads((tiny_run / "run.json").read_text())
    assert run["steps"] == 96 and run["config"]["algo"] == "ppo"
    assert run["config"]["ppo"]["num_envs"] == TINY_PPO.num_envs


def test_baseline_trains_and_loads(tmp_path):
    train(replace(TINY, configuration="baseline-phase-mlp", steps=32), tmp_path,
          progress=False)  # train dispatches on algo
    actor, _ = load_policy(tmp_path / "policy.pt", "baseline-phase-mlp")
    assert type(actor).__name__ == "PhaseMLPActor"


@pytest.mark.numerics
def test_same_seed_same_metrics_on_any_number_of_workers(tiny_run, tmp_path):
    train(replace(TINY, ppo=replace(TINY_PPO, workers=2)), tmp_path, progress=False)
    assert comparable(tmp_path / "metrics.csv") == comparable(tiny_run / "metrics.csv")


@pytest.mark.numerics
def test_resume_continues_and_refuses_changed_settings(tiny_run, tmp_path):
    shutil.copytree(tiny_run, tmp_path / "run")
    train(replace(TINY, steps=160), tmp_path / "run", resume=True, progress=False)
    metrics = pd.read_csv(tmp_path / "run" / "metrics.csv")
    assert metrics["step"].tolist() == [32, 64, 96, 128, 160]
    assert load_checkpoint(tmp_path / "run" / "checkpoint.pt")["progress"]["step"] == 160
    train(replace(TINY, steps=160, ppo=replace(TINY_PPO, clip_param=0.1)),
          tmp_path / "run", resume=True, progress=False)
    assert (tmp_path / "run" / "checkpoint.stale.pt").exists()
    assert pd.read_csv(tmp_path / "run" / "metrics.csv")["step"].tolist()[:2] == [32, 64]


def test_bad_ppo_settings_are_refused():
    with pytest.raises(ValueError, match="num_steps_per_env"):
        PPOConfig(num_steps_per_env=1)
    with pytest.raises(ValueError, match="workers"):
        PPOConfig(num_envs=2, workers=3)
    with pytest.raises(ValueError, match="unknown ppo"):
        PPOConfig.from_dict({"lr": 1e-3})
