"""Gait measurements on synthetic signals with known answers."""

import math

import numpy as np
import pytest

from mlpcpg.evaluation import signals

FS = 25.0  # [Hz] policy rate


def trot(frequency: float, seconds: float, duty: float = 0.5) -> np.ndarray:
    """Contacts (n, 4) of a trot: FL+RR in phase, FR+RL half a cycle later."""
    t = np.arange(0, seconds, 1 / FS)
    cycle = np.mod(frequency * t[:, None] + np.array([0.0, 0.5, 0.5, 0.0]), 1.0)
    return np.round(cycle, 9) < duty  # rounding: 0.6 - 1e-16 must not count as stance


@pytest.mark.parametrize("frequency", [1.1, 2.0, 2.8])
def test_step_frequency_of_a_known_contact_pattern(frequency):
    assert signals.step_frequency(trot(frequency, 8.0), FS) == pytest.approx(frequency, abs=0.03)


def test_step_frequency_ignores_duty_factor_and_short_windows():
    assert signals.step_frequency(trot(2.0, 8.0, duty=0.7), FS) == pytest.approx(2.0, abs=0.03)
    # a 1.5 s signal is shorter than the 4 s window: the window is cut to the signal
    assert signals.step_frequency(trot(2.0, 1.5), FS) == pytest.approx(2.0, abs=0.15)


def test_no_stepping_gives_nan():
    assert math.isnan(signals.step_frequency(np.ones((100, 4), dtype=bool), FS))
    assert math.isnan(signals.step_frequency(np.ones((2, 4), dtype=bool), FS))


def test_sliding_frequency_follows_a_change_of_frequency():
    contacts = np.concatenate([trot(1.0, 8.0), trot(2.5, 8.0)])
    f = signals.sliding_step_frequency(contacts, FS, window_s=3.0)
    t = np.arange(len(f)) / FS
    assert np.isnan(f[0]) and np.isnan(f[-1])  # within half a window of the ends
    assert np.nanmedian(f[(t > 2) & (t < 6)]) == pytest.approx(1.0, abs=0.05)
    assert np.nanmedian(f[(t > 10) & (t < 14)]) == pytest.approx(2.5, abs=0.05)
    assert np.all(np.isnan(signals.sliding_step_frequency(trot(2.0, 1.0), FS, 3.0)))


def test_duty_factor_of_a_known_pattern():
    duty = signals.duty_factors(trot(2.5, 10.0, duty=0.6))  # 10 samples per cycle
    np.testing.assert_allclose(duty, 0.6, atol=0.01)
    contacts = np.array([[1, 0], [1, 0], [1, 1], [0, 0]], dtype=bool)
    np.testing.assert_allclose(signals.duty_factors(contacts), [0.75, 0.25])
    assert np.all(np.isnan(signals.duty_factors(np.zeros((0, 4)))))


def test_touchdowns_and_stride_length():
    contact = np.array([0, 1, 1, 0, 0, 1, 0, 1], dtype=bool)
    assert signals.touchdowns(contact).tolist() == [1, 5, 7]
    # a foot moving at 1 m/s, stepping at 2 Hz: footprints 0.5 m apart
    contacts = trot(2.0, 6.0)
    t = np.arange(len(contacts)) / FS
    foot_xy = np.zeros((len(t), 4, 2))
    foot_xy[..., 0] = t[:, None] * 1.0
    stride = signals.stride_length(contacts, foot_xy)
    assert stride == pytest.approx(0.5, abs=0.01)
    assert math.isnan(signals.stride_length(np.ones((10, 4), dtype=bool), foot_xy[:10]))


def test_cost_of_transport_of_a_known_power_trace():
    # 42 kg walking 1.5 m/s for 4 s at a constant 600 W: CoT = P / (m g v)
    steps = int(4 * FS)
    energy = np.full(steps, 600.0 / FS)  # [J] per 0.04 s step
    x = np.arange(steps + 1) * 1.5 / FS
    distance = signals.path_length(x, np.zeros_like(x))
    assert distance == pytest.approx(6.0)
    cot = signals.cost_of_transport(energy.sum(), 42.0, distance)
    assert cot == pytest.approx(600.0 / (42.0 * 9.81 * 1.5))
    assert math.isnan(signals.cost_of_transport(10.0, 42.0, 0.0))


def test_rms_of_scalars_and_vectors():
    assert signals.rms(np.array([3.0, -3.0])) == pytest.approx(3.0)
    assert signals.rms(np.array([[3.0, 4.0], [0.0, 5.0]])) == pytest.approx(5.0)
    assert math.isnan(signals.rms(np.array([])))
