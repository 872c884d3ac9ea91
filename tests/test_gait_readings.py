"""Gait readings on synthetic gaits with hand-computed values, and on a short real rollout."""

import math

import numpy as np
import pytest

from mlpcpg import robot
from mlpcpg.contract import LEGS
from mlpcpg.evaluation import gait_readings as gait
from mlpcpg.evaluation.evaluation_env import evaluation_env
from mlpcpg.evaluation.signals import duty_factors
from mlpcpg.policies.build import build_actor
from mlpcpg.settings.configurations import CONFIGURATIONS

DT = 0.04  # [s] 25 Hz policy
PERIOD, HALF = 20, 10  # samples: a 0.8 s stride, half of it
SWING_SHAPE = np.array([0.2, 0.5, 0.8, 1.0, 0.9, 0.7, 0.5, 0.3, 0.2, 0.1])  # apex 1 at k = 3
LIMITS = robot.joint_limits().torque


def trot(cycles: int, stance: int = HALF) -> np.ndarray:
    """Contacts (n, 4) of a trot: FL and RR down for the first `stance` samples of each
    PERIOD-sample stride, FR and RL the same half a stride later; one stance sample of every
    foot closes the record, so the last swings are complete."""
    phase = np.arange(cycles * PERIOD) % PERIOD
    first = phase < stance
    second = (phase - HALF) % PERIOD < stance
    contact = np.stack([first, second, second, first], axis=1)
    return np.vstack([contact, np.ones((1, 4), dtype=bool)])


def swing_heights(contact: np.ndarray, apexes: list[float]) -> np.ndarray:
    """Foot heights [m]: 0 in stance, SWING_SHAPE scaled to the next of `apexes` in every
    10-sample swing, for every foot."""
    height = np.zeros(contact.shape)
    for foot in range(contact.shape[1]):
        for swing, apex in zip(gait.complete_swings(contact[:, foot]), apexes, strict=False):
            height[swing, foot] = apex * SWING_SHAPE[: swing.stop - swing.start]
    return height


def test_torque_saturation_per_joint_and_joint_type():
    n = 1000
    torque = np.tile(0.5 * LIMITS, (n, 1))  # half the limit: never saturated
    clipped = np.arange(n) < 300  # 30 % of the samples at the limit
    pitch = [3 * leg + 1 for leg in range(4)]
    torque[np.ix_(clipped, pitch)] = np.array([1, -1, 1, -1]) * LIMITS[pitch]  # either sign
    torque[:100, 2] = 0.95 * LIMITS[2]  # FL knee: exactly 95 % counts (10 %) ...
    torque[:100, 5] = 0.949 * LIMITS[5]  # ... FR knee just below does not
    per_joint = gait.torque_saturation(torque, LIMITS)
    expected = np.zeros(12)
    expected[pitch], expected[2] = 0.3, 0.1
    np.testing.assert_allclose(per_joint, expected)
    assert gait.saturation_per_joint_type(per_joint) == pytest.approx(
        {"hip_roll": 0.0, "hip_pitch": 0.3, "knee": 0.025})


def test_normalised_target_inverts_the_joint_range_mapping():
    limits = robot.joint_limits()
    q_hat = np.linspace(-1, 1, 12)
    np.testing.assert_allclose(gait.normalised_target(limits, limits.to_joint_angles(q_hat)),
                               q_hat, atol=1e-12)


def test_action_change_per_step():
    steps = np.arange(50)[:, None]
    assert gait.action_change_per_step(0.02 * steps * np.ones(12)) == pytest.approx(0.02)
    alternating = np.zeros((50, 12))
    alternating[:, 0] = 0.1 * (-1.0) ** steps[:, 0]  # one joint changes by 0.2 a step
    assert gait.action_change_per_step(alternating) == pytest.approx(0.2 / 12)
    assert math.isnan(gait.action_change_per_step(np.zeros((1, 12))))


def test_high_frequency_power_share_of_a_2_hz_sine_with_a_10_hz_part():
    t = np.arange(100) * DT  # 4 s: 2 Hz and 10 Hz fall on periodogram bins
    slow, fast = 0.5 * np.sin(2 * np.pi * 2 * t), 0.2 * np.sin(2 * np.pi * 10 * t)
    q_hat = np.zeros((100, 12))
    q_hat[:, 0] = 0.3 + slow + fast  # the offset is removed first
    q_hat[:, 1] = slow  # smooth: share 0
    # joints 2-11 stand still and are left out of the mean
    share_0 = 0.2**2 / (0.5**2 + 0.2**2)
    assert gait.high_frequency_power_share(q_hat, DT) == pytest.approx(share_0 / 2)
    assert gait.high_frequency_power_share(q_hat[:, :1], DT) == pytest.approx(share_0)
    assert math.isnan(gait.high_frequency_power_share(np.zeros((100, 12)), DT))


def test_complete_swings_leave_out_runs_cut_by_the_record():
    contact = np.array([0, 0, 1, 1, 0, 0, 0, 1, 0, 1, 1, 0], dtype=bool)
    assert gait.complete_swings(contact) == [slice(4, 7), slice(8, 9)]
    assert gait.complete_swings(np.ones(5, dtype=bool)) == []
    # a foot that starts in the air, lands and never lifts again: no complete swing
    assert gait.complete_swings(np.array([0, 0, 1, 1, 1], dtype=bool)) == []
    assert gait.complete_swings(np.zeros(5, dtype=bool)) == []


def test_a_perfect_trot_duty_half_coordination_one_regular_steps():
    contact = trot(cycles=6)
    assert duty_factors(contact[:-1]).tolist() == [0.5] * 4
    assert gait.trot_coordination(contact[:-1]) == 1.0
    periods = gait.step_periods(contact, DT)
    for foot_periods in periods:
        np.testing.assert_allclose(foot_periods, PERIOD * DT)
    assert gait.coefficient_of_variation(np.concatenate(periods)) == pytest.approx(0.0)


def test_trot_coordination_of_overlapping_stances_and_of_a_pace():
    overlapping = trot(cycles=5, stance=12)[:-1]  # duty 0.6: 4 of 20 samples all feet down
    np.testing.assert_allclose(duty_factors(overlapping), 0.6)
    assert gait.trot_coordination(overlapping) == pytest.approx(0.8)
    assert gait.trot_coordination(trot(cycles=5, stance=8)[:-1]) == pytest.approx(0.8)  # flights
    fl_rr, fr_rl = overlapping[:, 0], overlapping[:, 1]
    pace = np.stack([fl_rr, fr_rl, fl_rr, fr_rl], axis=1)  # lateral pairs move together
    assert gait.trot_coordination(pace) == 0.0


def test_foot_clearance_percentiles_of_the_swing_apexes_bounces_left_out():
    contact = trot(cycles=6)
    apexes = [0.05, 0.06, 0.07, 0.08, 0.09, 0.10]
    height = swing_heights(contact, apexes)
    # FR (second pair) starts in a swing cut by the record: 5 complete swings, 0.06-0.10 m
    assert len(gait.complete_swings(contact[:, 1])) == 5
    contact[4, 0], height[4, 0] = False, 0.01  # a one-sample bounce of FL in its stance
    clearance = gait.foot_clearance(contact, height, DT)
    # FL, RR: six apexes 0.05-0.10 m: p10 at rank 0.5 -> 0.055, p50 at rank 2.5 -> 0.075
    np.testing.assert_allclose(clearance[[0, 3]], [[0.055, 0.075]] * 2)
    # FR, RL: five apexes 0.05-0.09 m (their swings take the list from its start)
    np.testing.assert_allclose(clearance[[1, 2]], [[0.054, 0.07]] * 2)
    assert np.isnan(gait.foot_clearance(np.ones((10, 4), bool), np.zeros((10, 4)), DT)).all()


def test_step_period_variation_per_foot_and_pooled():
    contact = np.ones((200, 2), dtype=bool)
    uneven = np.cumsum([10, 15, 25, 15, 25])  # touchdowns 0.6 s and 1.0 s apart
    even = np.cumsum([10, 20, 20, 20, 20])  # touchdowns 0.8 s apart
    for foot, downs in enumerate((uneven, even)):
        for down in downs:
            contact[down - 5:down, foot] = False  # a 0.2 s swing before each touchdown
    periods = gait.step_periods(contact, DT)
    np.testing.assert_allclose(periods[0], [0.6, 1.0, 0.6, 1.0])
    assert gait.coefficient_of_variation(periods[0]) == pytest.approx(0.2 / 0.8)
    assert gait.coefficient_of_variation(periods[1]) == pytest.approx(0.0)
    pooled = gait.coefficient_of_variation(np.concatenate(periods))
    assert pooled == pytest.approx(math.sqrt(0.5) * 0.2 / 0.8)  # std over 8: sqrt(4 * 0.04 / 8)
    assert math.isnan(gait.coefficient_of_variation(np.array([0.8])))


def test_stance_slip_speed_averages_the_feet_in_contact():
    contact = np.array([[1, 0], [1, 1], [0, 1]], dtype=bool)
    speed = np.array([[0.1, 2.0], [0.3, 0.2], [3.0, 0.0]])
    assert gait.stance_slip_speed(contact, speed) == pytest.approx((0.1 + 0.3 + 0.2 + 0.0) / 4)
    assert math.isnan(gait.stance_slip_speed(np.zeros((2, 2), bool), speed[:2]))


def test_gait_readings_of_a_synthetic_trot():
    contact = trot(cycles=6)
    n = len(contact)
    torque = np.tile(0.5 * LIMITS, (40 * n, 1))
    torque[: 12 * n, 4] = LIMITS[4]  # FR hip pitch at its limit 30 % of the 1 kHz samples
    t = np.arange(n)[:, None] * DT
    signals = gait.GaitSignals(
        torque=torque, torque_limit=LIMITS, q_hat=0.5 * np.sin(2 * np.pi * 1.25 * t) * np.ones(12),
        contact=contact, foot_height=swing_heights(contact, [0.08] * 6),
        foot_speed=np.where(contact, 0.05, 1.5), policy_dt=DT)
    readings = gait.gait_readings(signals)
    assert all(key.startswith(gait.READING_PREFIX) for key in readings)
    values = {key.removeprefix(gait.READING_PREFIX): value for key, value in readings.items()}
    assert values["torque_saturation_hip_pitch"] == pytest.approx(0.3 / 4)
    assert values["torque_saturation_max_joint_type"] == pytest.approx(0.3 / 4)
    assert values["torque_saturation_max_joint"] == pytest.approx(0.3)
    assert values["torque_saturation_knee"] == 0.0
    assert values["action_power_above_5hz"] < 0.01  # a 1.25 Hz sine: no rough part
    assert values["action_change_per_step"] > 0
    for leg in LEGS:
        assert values[f"clearance_p10_{leg}"] == pytest.approx(0.08)
        assert values[f"step_period_cv_{leg}"] == pytest.approx(0.0)
    assert values["clearance_p10_lowest"] == values["clearance_p50_mean"] == pytest.approx(0.08)
    assert values["duty_factor_mean"] == pytest.approx((0.5 * 120 + 1) / 121)
    assert values["trot_coordination"] == pytest.approx(120 / 121)
    assert values["step_period_cv_pooled"] == pytest.approx(0.0)
    assert values["stance_slip_speed"] == pytest.approx(0.05)


def test_recorded_rollout_of_an_untrained_policy():
    actor = build_actor(CONFIGURATIONS["adaptive-curve"].spec())
    env = evaluation_env(2.0)
    try:
        trace, signals = gait.record_gait(actor, env, 0, np.array([1.0, 0.0, 0.0]), steps=40)
    finally:
        env.close()
    n = len(trace)
    assert signals.torque.shape == (40 * n, 12) and signals.q_hat.shape == (n, 12)
    assert signals.contact.shape == signals.foot_height.shape == signals.foot_speed.shape == (n, 4)
    assert np.all(np.abs(signals.torque) <= LIMITS)
    last_of_each_step = signals.torque[39::40]
    np.testing.assert_allclose(last_of_each_step, trace[[f"tau_{i}" for i in range(12)]])
    assert np.all(np.abs(signals.q_hat) <= 1 + 1e-9)
    np.testing.assert_allclose(signals.foot_height[signals.contact], 0.0, atol=0.01)
    readings = gait.gait_readings(signals)
    assert all(isinstance(value, float) for value in readings.values())
    always_defined = ("torque_saturation_max_joint", "action_change_per_step",
                      "action_power_above_5hz", "duty_factor_mean", "trot_coordination")
    for name in always_defined:
        assert math.isfinite(readings[gait.READING_PREFIX + name]), name
