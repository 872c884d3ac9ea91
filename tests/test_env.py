"""The quadruped environment: gymnasium contract, PD law, standing, reward, termination."""

import math

import gymnasium as gym
import numpy as np
import pybullet
import pytest
from gymnasium.utils.env_checker import check_env

import mlpcpg
from mlpcpg import robot
from mlpcpg.contract import (
    FILTERED_TARGET,
    FILTERED_TARGET_RATE,
    GRAVITY,
    JOINT_VELOCITIES,
    N_JOINTS,
    OBS_DIM,
    OBS_ROBOT_DIM,
)
from mlpcpg.envs.filters import ButterworthFilter, ramped_cutoff
from mlpcpg.envs.jueying import JueyingEnv
from mlpcpg.envs.observation_noise import half_widths
from mlpcpg.envs.rewards import (
    ACTION_RATE_KEY,
    EXTRA_TERM_KEYS,
    REWARD_TERMS,
    SWING_CLEARANCE_KEY,
    WEIGHT_DENOMINATOR,
    action_rate,
    rbf,
    rbf_each,
    rbf_scalar,
    swing_clearance,
    weighted_terms,
)
from mlpcpg.settings.env_config import EnvConfig, InitDistribution

NOMINAL_ACTION = np.tanh(np.tile(robot.CPG_OFFSET_PER_LEG, 4))


def nominal_steps(steps: int = 5, **env_options) -> list[tuple[float, dict]]:
    """(reward, info) of `steps` policy steps of the nominal action from the forward start
    (seed 1), in an env built with `env_options`."""
    env = JueyingEnv(EnvConfig(init=InitDistribution.preset("forward"), **env_options))
    try:
        env.reset(seed=1)
        return [(reward, info) for _, reward, _, _, info in
                (env.step(NOMINAL_ACTION) for _ in range(steps))]
    finally:
        env.close()


@pytest.fixture(scope="module")
def forward_env():
    env = JueyingEnv(EnvConfig(init=InitDistribution.preset("forward")))
    yield env
    env.close()


def test_robot_matches_table_one():
    limits = robot.joint_limits()
    assert limits.lower[:3].tolist() == [-0.523, -2.792, 0.698]
    assert limits.upper[:3].tolist() == [0.523, 0.349, 2.792]
    assert limits.torque[:3].tolist() == [75.0, 75.0, 130.0]
    assert np.all(limits.velocity == 19.0)
    env = JueyingEnv()
    assert math.isclose(env.total_mass, 42.0, abs_tol=1e-6)
    env.close()
    q = robot.nominal_joint_angles()
    assert math.isclose(q[1], -0.7929, abs_tol=1e-3) and math.isclose(q[2], 1.6406, abs_tol=1e-3)


def test_check_env_passes():
    env = gym.make(mlpcpg.ENV_ID)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_nominal_posture_stands_for_ten_seconds(forward_env):
    _, info = forward_env.reset(seed=0, options={"joint_angles": robot.nominal_joint_angles()})
    start = info["base_position"][2]
    heights = []
    for _ in range(250):
        _, _, terminated, truncated, info = forward_env.step(NOMINAL_ACTION)
        heights.append(info["base_position"][2])
        assert not terminated
    assert truncated
    assert max(abs(h - start) for h in heights) < 0.05
    assert info["tilt"] < math.radians(5)


def test_pd_torques_follow_the_formula_at_every_physics_step(monkeypatch):
    """Record the torque commanded before each 1 ms physics step and compare it with
    clip(Kp (q_hat - q) - Kd qdot) from the joint state read independently at that moment
    (PyBullet reports no applied torque in TORQUE_CONTROL mode, so the command is checked)."""
    env = JueyingEnv(EnvConfig(action_filter_hz=None, init=InitDistribution.preset("forward")))
    env.reset(seed=3)
    action = np.random.default_rng(0).uniform(-1, 1, 12)
    target = env.limits.to_joint_angles(action)
    original_step, original_control = pybullet.stepSimulation, pybullet.setJointMotorControlArray
    commanded, errors = [], []

    def recording_control(*args, **kwargs):
        if kwargs.get("controlMode", args[2] if len(args) > 2 else None) == pybullet.TORQUE_CONTROL:
            commanded.append(np.array(kwargs["forces"]))
        return original_control(*args, **kwargs)

    def checking_step(*args, **kwargs):
        states = pybullet.getJointStates(env.robot, env.joint_ids, physicsClientId=env.client)
        q = np.array([s[0] for s in states])
        qd = np.array([s[1] for s in states])
        expected = np.clip(300.0 * (target - q) - 10.0 * qd, -env.limits.torque,
                           env.limits.torque)
        errors.append(np.max(np.abs(commanded[-1] - expected)))
        return original_step(*args, **kwargs)

    monkeypatch.setattr(pybullet, "stepSimulation", checking_step)
    monkeypatch.setattr(pybullet, "setJointMotorControlArray", recording_control)
    _, _, _, _, info = env.step(action)
    env.close()
    assert len(errors) == len(commanded) == 40  # 1 kHz physics under a 25 Hz policy
    assert max(errors) < 1e-9
    assert np.any(np.abs(commanded[0]) == env.limits.torque)  # the clip is exercised
    assert np.allclose(info["joint_torque"], commanded[-1])
    np.testing.assert_array_equal(info["joint_torque_samples"], np.array(commanded))


def test_filter_hold_response_equals_sequential_steps():
    a = ButterworthFilter(5.0, 1000.0, 3)
    b = ButterworthFilter(5.0, 1000.0, 3)
    a.reset(np.zeros(3))
    b.reset(np.zeros(3))
    u = np.array([1.0, -2.0, 0.5])
    held = a.hold_response(u, 40)
    stepped = np.stack([b.step(u) for _ in range(40)])
    assert np.allclose(held, stepped)
    assert np.allclose(a.hold_response(u, 40), [b.step(u) for _ in range(40)])


def test_the_observed_action_filter_is_its_state_in_target_units():
    """With observe_action_filter the observation is the plain one (same seed, same actions)
    followed by the action filter's readout, newest row [rad] and its change over the last
    physics step [rad/s], as a filter of our own fed the same targets reads it; at reset, the
    start pose at rest."""
    init = InitDistribution.preset("steer")
    plain, observed = JueyingEnv(init=init), JueyingEnv(init=init, observe_action_filter=True)
    check_env(observed, skip_render_check=True)
    assert observed.observation_space.shape == (OBS_DIM + 24,)
    obs, _ = observed.reset(seed=3)
    np.testing.assert_array_equal(obs[:OBS_DIM], plain.reset(seed=3)[0])
    np.testing.assert_allclose(obs[FILTERED_TARGET], obs[9:21])  # the start pose, at rest
    np.testing.assert_array_equal(obs[FILTERED_TARGET_RATE], np.zeros(12))
    reference = ButterworthFilter(5.0, 1000.0, 12)
    reference.reset(obs[9:21].astype(float))
    rng = np.random.default_rng(0)
    for _ in range(3):
        action = rng.uniform(-0.5, 0.5, 12)
        obs, *_ = observed.step(action)
        np.testing.assert_array_equal(obs[:OBS_DIM], plain.step(action)[0])
        targets = reference.hold_response(observed.limits.to_joint_angles(action), 40)
        newest, before = reference.readout()
        np.testing.assert_allclose(obs[FILTERED_TARGET], newest, rtol=1e-6)
        np.testing.assert_allclose(obs[FILTERED_TARGET_RATE], (newest - before) / 0.001,
                                   rtol=1e-4, atol=1e-4)
        # the readout leads the PD's last target by about one physics step
        rate = (targets[-1] - targets[-2]) / 0.001
        np.testing.assert_allclose(obs[FILTERED_TARGET], targets[-1] + rate * 0.001,
                                   atol=1e-3)
    with pytest.raises(ValueError, match="observe_action_filter needs an action filter"):
        EnvConfig(observe_action_filter=True, action_filter_hz=None)
    plain.close()
    observed.close()


def test_the_filter_readout_is_its_whole_state():
    """A filter rebuilt from another's readout alone gives the same outputs from then on,
    whatever targets came before: the readout is all of the filter's memory."""
    rng = np.random.default_rng(1)
    exact = ButterworthFilter(5.0, 1000.0, 3)
    exact.reset(rng.uniform(-1, 1, 3))
    for _ in range(3):
        exact.hold_response(rng.uniform(-1, 1, 3), 40)
    rebuilt = ButterworthFilter(5.0, 1000.0, 3)
    rebuilt.reset(np.ones(3))  # at rest at 1: its state is the steady state of a unit input
    rebuilt.state = rebuilt.state * exact.readout()
    new = rng.uniform(-1, 1, 3)
    np.testing.assert_allclose(rebuilt.hold_response(new, 40), exact.hold_response(new, 40),
                               rtol=1e-12, atol=1e-12)


def test_filter_gain_at_dc_and_cutoff():
    f = ButterworthFilter(10.0, 25.0, 1)
    f.reset(np.zeros(1))
    assert np.allclose([f.step(np.ones(1)) for _ in range(200)][-1], 1.0, atol=1e-6)
    f = ButterworthFilter(5.0, 1000.0, 1)
    f.reset(np.zeros(1))
    t = np.arange(4000) / 1000.0
    out = np.array([f.step(np.array([math.sin(2 * math.pi * 5.0 * s)]))[0] for s in t])
    assert math.isclose(np.abs(out[2000:]).max(), 1 / math.sqrt(2), abs_tol=0.01)
    with pytest.raises(ValueError, match="Nyquist"):
        ButterworthFilter(13.0, 25.0, 1)


def test_the_action_filter_ramp_moves_its_cutoff_geometrically_at_each_reset():
    """20 -> 5 Hz over 4 policy steps: 10 Hz halfway (20 * (5/20)^0.5), 5 Hz from the end on;
    the env sets it when an episode starts, from its policy steps across episodes."""
    assert [ramped_cutoff(20.0, 5.0, 4, step) for step in (0, 2, 4, 9)] == [20.0, 10.0, 5.0, 5.0]
    env = JueyingEnv(EnvConfig(action_filter_start_hz=20.0, action_filter_ramp_steps=4))
    try:
        env.reset(seed=0)
        assert env.action_filter.cutoff_hz == 20.0
        for _ in range(2):
            env.step(np.zeros(N_JOINTS))
        assert env.action_filter.cutoff_hz == 20.0  # an episode keeps its filter
        env.reset()
        assert env.lifetime_steps == 2 and env.action_filter.cutoff_hz == 10.0
        for _ in range(3):
            env.step(np.zeros(N_JOINTS))
        env.reset()
        assert env.action_filter.cutoff_hz == 5.0
        reference = ButterworthFilter(5.0, 1000.0, N_JOINTS)  # the paper's filter, as built
        np.testing.assert_array_equal(env.action_filter.a, reference.a)
    finally:
        env.close()
    with pytest.raises(ValueError, match=r"env.action_filter_start_hz needs an action filter"):
        EnvConfig(action_filter_hz=None, action_filter_start_hz=20.0, action_filter_ramp_steps=4)
    with pytest.raises(ValueError, match=r"env.action_filter_start_hz must be in \(0, 500\)"):
        EnvConfig(action_filter_start_hz=600.0, action_filter_ramp_steps=4)
    with pytest.raises(ValueError, match=r"env.action_filter_ramp_steps must be an int >= 1"):
        EnvConfig(action_filter_start_hz=20.0)


def test_reward_terms_weights_and_info(forward_env):
    assert sum(w for _, w in REWARD_TERMS.values()) == WEIGHT_DENOMINATOR == 31
    assert math.isclose(rbf(1.0, 3.0, -0.5), math.exp(-2.0))
    assert math.isclose(rbf_scalar(1.0, 3.0, -0.5), math.exp(-2.0))
    for x, target in np.random.default_rng(0).normal(size=(100, 2)):  # the same operations
        assert rbf_scalar(np.float64(x), target, -4.6) == rbf(x, target, -4.6)
    assert math.isclose(rbf(np.array([1.0, 1.0]), np.zeros(2), -1.0), math.exp(-2.0))
    feet, hips = np.array([[1.0, 0.0], [0.0, 2.0]]), np.array([[0.0, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(rbf_each(feet, hips, -0.5), [math.exp(-0.5), math.exp(-0.5)])
    forward_env.reset(seed=1)
    _, reward, _, _, info = forward_env.step(NOMINAL_ACTION)
    terms = {k: v for k, v in info.items() if k.startswith("reward/")}
    assert set(terms) == {f"reward/{name}" for name in REWARD_TERMS} | set(EXTRA_TERM_KEYS)
    assert EXTRA_TERM_KEYS == (ACTION_RATE_KEY, SWING_CLEARANCE_KEY)
    assert terms[ACTION_RATE_KEY] == terms[SWING_CLEARANCE_KEY] == 0.0  # the paper's reward
    assert math.isclose(sum(terms.values()), reward)
    assert 0.0 <= reward <= 1.0
    assert info["foot_contact"].shape == (4,) and info["joint_torque"].shape == (12,)
    assert info["base_position"].shape == (3,)


def test_the_action_rate_penalty_on_hand_made_actions():
    previous, action = np.full(12, 0.3), np.full(12, 0.5)
    action[0] = -0.5  # one joint moves by 0.8, eleven by 0.2
    assert math.isclose(action_rate(action, previous, 2.0), -2.0 * (0.64 + 11 * 0.04) / 12)
    assert action_rate(action, None, 2.0) == 0.0
    assert action_rate(action, previous, 0.0) == 0.0


def test_the_env_adds_the_action_rate_penalty_of_its_clipped_actions():
    """The penalty of the change since the last step (none at an episode's first), computed on
    the actions as applied (clipped to [-1, 1]), added to the Table V sum."""
    env = JueyingEnv(EnvConfig(init=InitDistribution.preset("forward"), action_rate_weight=0.5))
    try:
        env.reset(seed=1)
        first, second = NOMINAL_ACTION, NOMINAL_ACTION.copy()
        second[1] = 1.7  # applied as 1.0
        rates, rewards = [], []
        for action in (first, second):
            _, reward, _, _, info = env.step(action)
            rates.append(info[ACTION_RATE_KEY])
            rewards.append(reward - sum(v for k, v in info.items()
                                        if k.startswith("reward/") and k != ACTION_RATE_KEY))
        assert rates[0] == 0.0
        assert math.isclose(rates[1], -0.5 * (1.0 - NOMINAL_ACTION[1]) ** 2 / 12)
        np.testing.assert_allclose(rewards, rates, atol=1e-12)
        env.reset(seed=1)
        assert env.step(second)[4][ACTION_RATE_KEY] == 0.0  # a new episode starts afresh
    finally:
        env.close()
    with pytest.raises(ValueError, match=r"env\.action_rate_weight must be a finite number >= 0"):
        EnvConfig(action_rate_weight=-1.0)


def test_a_reweighted_swing_stance_term_changes_that_term_alone():
    """Swing-height shaping: the swing & stance numerator 6 instead of Table V's 2 triples
    that term on the same step and leaves every other term and the denominator 31 as they
    are."""
    assert EnvConfig().swing_stance_weight == REWARD_TERMS["swing_stance"][1] == 2
    assert weighted_terms() == weighted_terms({"swing_stance": 2})
    shaped = dict((key, weight) for key, _, weight in weighted_terms({"swing_stance": 6}))
    assert shaped["reward/swing_stance"] == 6 / 31 and shaped["reward/forward_velocity"] == 8 / 31
    infos = []
    for weight in (2.0, 6.0):
        reward, info = nominal_steps(swing_stance_weight=weight)[-1]
        infos.append(info)
        assert math.isclose(reward, sum(v for k, v in info.items() if k.startswith("reward/")))
    paper, shaped_info = infos
    assert paper["reward/swing_stance"] > 0
    assert math.isclose(shaped_info["reward/swing_stance"], 3 * paper["reward/swing_stance"])
    for key in paper:
        if key.startswith("reward/") and key != "reward/swing_stance":
            assert shaped_info[key] == paper[key], key
    with pytest.raises(ValueError, match=r"unknown reward terms \['swing'\]; the terms are"):
        weighted_terms({"swing": 1.0})
    with pytest.raises(ValueError, match=r"env\.swing_stance_weight must be a finite number >= 0"):
        EnvConfig(swing_stance_weight=math.nan)


def test_the_swing_clearance_reward_on_hand_made_foot_heights():
    """The feet's heights capped at 0.10 m over 0.10 m, averaged, times the numerator over 31:
    a foot on (or below) the ground gives 0, one at 0.05 m half, one at 0.2 m all."""
    heights = np.array([0.0, 0.05, 0.2, -0.01])
    assert math.isclose(swing_clearance(heights, 4.0), 4 / 31 * (0 + 0.5 + 1 + 0) / 4)
    assert swing_clearance(np.full(4, 0.3), 2.0) == 2 / 31
    assert swing_clearance(np.zeros(4), 6.0) == 0.0  # four still stance feet earn nothing
    assert swing_clearance(heights, 0.0) == 0.0


def test_the_env_adds_the_swing_clearance_reward_and_leaves_table_v_as_it_is():
    """With a numerator the term is reported and added to the reward; the Table V terms and
    the motion are those of the env without it (the term changes the reward only)."""
    infos = []
    for weight in (0.0, 4.0):
        steps = nominal_steps(swing_clearance_weight=weight)
        for reward, info in steps:
            assert math.isclose(reward, sum(v for k, v in info.items() if k.startswith("reward/")))
            assert 0.0 <= info[SWING_CLEARANCE_KEY] <= weight / 31
        infos.append([info for _, info in steps])
    for paper, shaped in zip(*infos, strict=True):
        assert paper[SWING_CLEARANCE_KEY] == 0.0
        np.testing.assert_array_equal(paper["base_position"], shaped["base_position"])
        for key in paper:
            if key.startswith("reward/") and key != SWING_CLEARANCE_KEY:
                assert shaped[key] == paper[key], key
    with pytest.raises(ValueError, match=r"env\.swing_clearance_weight must be a finite number"):
        EnvConfig(swing_clearance_weight=-2.0)


def test_a_push_adds_its_speed_to_the_trunk_horizontally_on_its_period():
    """Pushes land before the physics of every period-th step (none at the first), each adding
    push_speed [m/s] to the trunk's velocity in a horizontal direction, its angular velocity
    untouched; the same seed pushes the same way."""
    config = EnvConfig(init=InitDistribution.preset("forward"), push_interval_s=0.08,
                       push_speed=0.7)
    assert config.push_period_steps == 2
    env = JueyingEnv(config)
    try:
        env.reset(seed=3)
        for _ in range(5):  # the step calls at 2 and 4 steps done push
            env.step(NOMINAL_ACTION)
        assert env.pusher.pushed == 2
        before = [np.array(v) for v in pybullet.getBaseVelocity(env.robot, env.client)]
        env.pusher.maybe_push(6)
        after = [np.array(v) for v in pybullet.getBaseVelocity(env.robot, env.client)]
        shove = after[0] - before[0]
        assert math.isclose(np.hypot(*shove[:2]), 0.7, rel_tol=1e-9) and shove[2] == 0.0
        np.testing.assert_array_equal(after[1], before[1])
        env.pusher.maybe_push(7)  # off the period: nothing
        assert env.pusher.pushed == 3
        runs = []
        for _ in range(2):
            env.reset(seed=3)
            runs.append(np.array([env.step(NOMINAL_ACTION)[0] for _ in range(6)]))
        np.testing.assert_array_equal(runs[0], runs[1])
    finally:
        env.close()
    with pytest.raises(ValueError, match=r"env\.push_interval_s must be at least one policy"):
        EnvConfig(push_interval_s=0.01)
    with pytest.raises(ValueError, match=r"env\.push_speed must be a finite number > 0"):
        EnvConfig(push_speed=0.0)


def test_observation_noise_is_uniform_within_its_half_widths_on_the_robot_part_only():
    """The same episode with and without sensor noise: the physics is the same, the robot's
    observation differs by at most level x legged_gym's half-width per quantity (and by a
    good part of it somewhere), the command not at all."""
    level = 2.0
    widths = half_widths(level)
    assert widths[JOINT_VELOCITIES][0] == 3.0 and widths[GRAVITY][0] == 0.1
    envs = [JueyingEnv(EnvConfig(init=InitDistribution.preset("forward"), observation_noise=w,
                                 observation_filter_hz=None))  # the noise as added
            for w in (0.0, level)]
    try:
        readings = [[env.reset(seed=5)[0]] for env in envs]
        for _ in range(4):
            for env, reading in zip(envs, readings, strict=True):
                reading.append(env.step(NOMINAL_ACTION)[0])
        exact, noisy = (np.array(r, dtype=float) for r in readings)
        difference = np.abs(noisy - exact)
        assert np.all(difference[:, :OBS_ROBOT_DIM] <= widths + 1e-6)
        assert np.all(difference[:, :OBS_ROBOT_DIM].max(axis=0) > 0.2 * widths)
        np.testing.assert_array_equal(noisy[:, OBS_ROBOT_DIM:], exact[:, OBS_ROBOT_DIM:])
    finally:
        for env in envs:
            env.close()
    with pytest.raises(ValueError, match=r"env\.observation_noise must be a finite number >= 0"):
        EnvConfig(observation_noise=-0.1)


def test_body_contact_terminates(forward_env):
    forward_env.reset(seed=0)
    upside_down = pybullet.getQuaternionFromEuler([math.pi, 0, 0])
    pybullet.resetBasePositionAndOrientation(forward_env.robot, [0, 0, 0.149], upside_down,
                                             physicsClientId=forward_env.client)
    _, _, terminated, truncated, info = forward_env.step(NOMINAL_ACTION)
    assert terminated and not truncated
    assert info["reward/ground_contact"] == 0.0


def test_a_lower_leg_on_the_ground_is_reported_per_leg(forward_env):
    forward_env.reset(seed=0)
    _, _, _, _, info = forward_env.step(NOMINAL_ACTION)
    assert info["lower_leg_contact"].shape == (4,) and not info["lower_leg_contact"].any()
    cid, rob = forward_env.client, forward_env.robot
    pybullet.resetBasePositionAndOrientation(rob, [0, 0, 0.15], [0, 0, 0, 1],
                                             physicsClientId=cid)
    for hip_pitch, knee in zip(forward_env.joint_ids[1::3], forward_env.joint_ids[2::3],
                               strict=True):  # knees folded up: the shanks reach the ground
        pybullet.resetJointState(rob, hip_pitch, -1.2, physicsClientId=cid)
        pybullet.resetJointState(rob, knee, 2.7, physicsClientId=cid)
    pybullet.performCollisionDetection(physicsClientId=cid)
    _, _, lower_legs = forward_env._reward_inputs(forward_env._read_base_and_joints(),
                                                  np.zeros(12))
    assert lower_legs.all()


def test_time_limit_is_truncation_not_termination():
    env = JueyingEnv(EnvConfig(episode_seconds=0.4, init=InitDistribution.preset("forward")))
    env.reset(seed=0)
    results = [env.step(NOMINAL_ACTION)[2:4] for _ in range(10)]
    env.close()
    assert results[-1] == (False, True) and all(r == (False, False) for r in results[:-1])


def test_paper_initialisation_ranges():
    env = JueyingEnv()
    commands, velocities = [], []
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        commands.append(info["command"])
        velocities.append(obs[:2])
    env.close()
    commands = np.array(commands)
    assert np.all((commands[:, 0] >= -1) & (commands[:, 0] <= 5))
    assert np.all(np.abs(commands[:, 1]) <= 1)
    assert np.all(np.abs(commands[:, 2]) <= math.pi / 2)
    assert np.ptp(commands[:, 0]) > 2.0  # really sampled
    assert np.ptp(np.array(velocities)[:, 0]) > 1.0  # initial base velocity U(-1, 5)


def test_command_can_be_set_from_outside(forward_env):
    obs, _ = forward_env.reset(seed=0, options={"command": [2.0, 0.5, -0.3]})
    assert np.allclose(obs[-3:], [2.0, 0.5, -0.3])
    forward_env.set_command([3.0, 0.0, 0.0])
    obs, *_ = forward_env.step(NOMINAL_ACTION)
    assert np.allclose(obs[-3:], [3.0, 0.0, 0.0])


@pytest.mark.parametrize("action, message", [
    (np.zeros(11), "shape"), (np.full(12, np.nan), "NaN"), (np.full(12, np.inf), "NaN"),
])
def test_bad_actions_are_rejected(forward_env, action, message):
    forward_env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        forward_env.step(action)


def test_unknown_terrain_is_rejected():
    with pytest.raises(ValueError, match=r"unknown terrain 'lava'.*flat, bumps, stairs"):
        EnvConfig(terrain="lava")


@pytest.mark.parametrize("terrain", ["bumps", "stairs"])
def test_test_terrains_have_the_documented_heights(terrain):
    env = JueyingEnv(EnvConfig(terrain=terrain, init=InitDistribution.preset("forward")))
    env.reset(seed=0)
    heights = [env.terrain.height_at(x, 0.0) for x in np.linspace(1.0, 4.5, 200)]
    env.step(NOMINAL_ACTION)
    env.close()
    if terrain == "bumps":
        assert min(heights) >= 0.0 and max(heights) <= 0.1 and np.ptp(heights) > 0.05
    else:
        steps = np.unique(np.round(np.diff(sorted(set(np.round(heights, 4)))), 4))
        assert steps.tolist() == [0.05]


def test_cubes_are_thrown_every_interval_and_payload_adds_mass():
    env = JueyingEnv(EnvConfig(cube_interval_s=0.2, payload_kg=20.0,
                               init=InitDistribution.preset("forward")))
    env.reset(seed=0)
    for _ in range(11):  # 0.44 s
        env.step(NOMINAL_ACTION)
    assert env.cubes.thrown == 2
    assert math.isclose(env.total_mass, 62.0)
    env.close()


def test_robot_stands_with_the_payload():
    env = JueyingEnv(EnvConfig(payload_kg=20.0, init=InitDistribution.preset("forward")))
    _, info = env.reset(seed=0, options={"joint_angles": robot.nominal_joint_angles()})
    start = info["base_position"][2]
    for _ in range(50):
        _, _, terminated, _, info = env.step(NOMINAL_ACTION)
        assert not terminated
    env.close()
    assert abs(info["base_position"][2] - start) < 0.1


def test_rgb_render():
    env = JueyingEnv(render_mode="rgb_array")
    env.reset(seed=0)
    image = env.render()
    env.close()
    assert image.shape == (240, 320, 3) and image.dtype == np.uint8 and image.std() > 0
