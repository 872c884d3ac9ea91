"""The vectorised env against rsl-rl's VecEnv contract and against single envs stepped by hand."""

from functools import partial

import numpy as np
import pytest
import torch
from rsl_rl.env import VecEnv

from mlpcpg.envs.jueying import make_env
from mlpcpg.envs.rewards import ACTION_RATE_KEY, EXTRA_TERM_KEYS, REWARD_TERMS
from mlpcpg.envs.vec_env import OBS_GROUP, REWARD_KEYS, JueyingVecEnv

EPISODE_STEPS = 5
SHORT = partial(make_env, "forward", episode_seconds=EPISODE_STEPS * 0.04)
N_ENVS, SEED = 3, 7


def _actions(steps: int, n: int = N_ENVS) -> torch.Tensor:
    rng = np.random.default_rng(0)
    return torch.tensor(rng.uniform(-0.3, 0.3, (steps, n, 12)), dtype=torch.float32)


def test_contract_shapes_auto_reset_and_time_outs():
    """The VecEnv contract, with the action-rate penalty weighted so that every reward term
    travels."""
    with JueyingVecEnv(partial(SHORT, action_rate_weight=0.1), N_ENVS, workers=0,
                       seed=SEED) as env:
        assert isinstance(env, VecEnv)
        assert (env.num_envs, env.num_actions, env.max_episode_length) == (3, 12, EPISODE_STEPS)
        obs = env.get_observations()
        assert obs.batch_size == torch.Size([3]) and obs[OBS_GROUP].shape == (3, 36)
        total = torch.zeros(3)
        for t, action in enumerate(_actions(EPISODE_STEPS), start=1):
            obs, rewards, dones, extras = env.step(action)
            assert obs[OBS_GROUP].shape == (3, 36) and obs[OBS_GROUP].dtype == torch.float32
            assert rewards.shape == (3,) and dones.shape == (3,)
            total += rewards
            assert extras["time_outs"].shape == (3,) and extras["time_outs"].dtype == torch.bool
            terms = torch.stack([extras["log"][key] for key in REWARD_KEYS])
            assert terms.shape == (len(REWARD_TERMS) + len(EXTRA_TERM_KEYS), 3)
            assert torch.allclose(terms.sum(0), rewards, atol=1e-5)  # reward = sum of terms
            assert ((extras["log"][ACTION_RATE_KEY] < 0) == (t > 1)).all()  # none at the start
            if t < EPISODE_STEPS:
                assert not dones.any() and env.episode_length_buf.tolist() == [t] * 3
        # the 10 s limit, here 5 steps: every episode ended by time-out and was reset
        assert dones.tolist() == [1, 1, 1] and extras["time_outs"].all()
        assert env.episode_length_buf.tolist() == [0, 0, 0]
        assert extras["log"]["train/episode_length"].tolist() == [EPISODE_STEPS] * 3
        assert torch.allclose(extras["log"]["train/episode_return"], total, atol=1e-5)
        with pytest.raises(ValueError, match="shape"):
            env.step(torch.zeros(2, 12))


def test_termination_is_done_but_not_a_time_out():
    falls_at_once = partial(make_env, "forward", max_tilt_rad=1e-9)  # any tilt terminates
    with JueyingVecEnv(falls_at_once, 2, workers=0) as env:
        _, _, dones, extras = env.step(torch.zeros(2, 12))
        assert dones.tolist() == [1, 1] and not extras["time_outs"].any()


def test_time_limit_follows_episode_length_buf():
    """rsl-rl's init_at_random_ep_len sets episode_length_buf; the limit follows it."""
    with JueyingVecEnv(SHORT, 2, workers=0) as env:
        env.episode_length_buf[1] = EPISODE_STEPS - 1
        _, _, dones, extras = env.step(torch.zeros(2, 12))
        assert dones.tolist() == [0, 1] and extras["time_outs"].tolist() == [False, True]


@pytest.fixture(scope="module")
def worker_trace():
    """Observations, rewards and dones of 3 envs on 2 worker processes over 12 steps."""
    with JueyingVecEnv(SHORT, N_ENVS, workers=2, seed=SEED) as env:
        trace = [env.get_observations()[OBS_GROUP].clone()]
        for action in _actions(12):
            obs, rewards, dones, _ = env.step(action)
            trace.append((obs[OBS_GROUP].clone(), rewards, dones))
        states = env.rng_states()
        first = env.reset(states)[OBS_GROUP].clone()
        again = env.reset(states)[OBS_GROUP].clone()
    return trace, first, again


def test_workers_match_single_envs_stepped_by_hand(worker_trace):
    trace, _, _ = worker_trace
    envs = [SHORT() for _ in range(N_ENVS)]
    obs = np.stack([env.reset(seed=SEED + i)[0] for i, env in enumerate(envs)])
    np.testing.assert_array_equal(trace[0].numpy(), obs)
    for action, (vec_obs, vec_rewards, vec_dones) in zip(_actions(12), trace[1:], strict=True):
        for i, env in enumerate(envs):
            o, r, terminated, truncated, _ = env.step(action[i].double().numpy())
            assert vec_rewards[i].item() == pytest.approx(r, rel=1e-6)
            assert bool(vec_dones[i]) == (terminated or truncated)
            if terminated or truncated:
                o, _ = env.reset()  # auto-reset: the next episode's first observation
            np.testing.assert_array_equal(vec_obs[i].numpy(), o)
    for env in envs:
        env.close()
    assert sum(int(d.sum()) for _, _, d in trace[1:]) == 2 * N_ENVS  # two resets each


def test_an_observed_action_filter_reaches_the_learner_through_the_workers():
    """The longer observation of an env observing its action filter comes through a worker
    whole, as the env steps it by hand."""
    observing = partial(make_env, "forward", episode_seconds=EPISODE_STEPS * 0.04,
                        observe_action_filter=True)
    by_hand = observing()
    first = by_hand.reset(seed=SEED)[0]
    with JueyingVecEnv(observing, 1, workers=1, seed=SEED) as env:
        np.testing.assert_array_equal(env.get_observations()[OBS_GROUP][0].numpy(), first)
        for action in _actions(3, 1):
            obs = env.step(action)[0][OBS_GROUP]
            assert obs.shape == (1, 60)
            np.testing.assert_array_equal(obs[0].numpy(),
                                          by_hand.step(action[0].double().numpy())[0])
    by_hand.close()


def test_reset_on_saved_random_streams_repeats(worker_trace):
    _, first, again = worker_trace
    assert torch.equal(first, again)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="num_envs"):
        JueyingVecEnv(SHORT, 0)
    with pytest.raises(ValueError, match="workers"):
        JueyingVecEnv(SHORT, 2, workers=3)
