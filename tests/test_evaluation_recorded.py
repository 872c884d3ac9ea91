"""Gait measurements on recorded rollouts of real policies (tests/data/README.md)."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from mlpcpg.evaluation import locomotion, signals
from mlpcpg.evaluation.rollout import LEGS
from mlpcpg.policies.build import build_actor
from mlpcpg.settings.configurations import CONFIGURATIONS, RETIRED_CONFIGURATIONS
from mlpcpg.settings.evaluation_settings import EvalSettings

DATA = Path(__file__).parent / "data"
FS = 25.0  # [Hz]
MASS = 42.0  # [kg]
CONTACTS = [f"contact_{leg}" for leg in LEGS]


def recorded(name: str) -> pd.DataFrame:
    return pd.read_csv(DATA / f"{name}.csv.gz")


def actor(configuration: str):
    return build_actor({**CONFIGURATIONS, **RETIRED_CONFIGURATIONS}[configuration].spec())


@pytest.mark.parametrize("speed", ["0.5", "1.5"])
def test_irregular_baseline_gait_gets_the_touchdown_rhythm_not_the_band_edge(speed):
    """The baseline's own sweep episodes (2 Hz clock): feet touch down about 2.1-2.3 times a
    second once bounces are removed; the step frequency must be near that, far above the
    0.3 Hz band edge, and speed / frequency must agree with the touchdown stride."""
    row = locomotion.sweep_row(recorded(f"baseline-phase-mlp_{speed}mps"), float(speed),
                               actor("baseline-phase-mlp"), MASS, EvalSettings())
    assert not row["fell"] and row["step_frequency_note"] == ""
    assert 1.8 < row["step_frequency"] < 2.6
    assert row["step_frequency"] == pytest.approx(row["touchdown_frequency"], rel=0.15)
    assert row["step_length_velocity"] == pytest.approx(row["step_length_touchdown"], rel=0.25)


def test_fixed_2hz_policy_steps_at_its_cpg_frequency():
    trace = recorded("fixed-2hz_1mps")
    row = locomotion.sweep_row(trace, 1.0, actor("fixed-2hz"), MASS, EvalSettings())
    assert row["frequency_feedback"] == pytest.approx(2.0)
    assert row["step_frequency"] == pytest.approx(2.0, abs=0.25)
    assert row["measured_speed"] == pytest.approx(0.87, abs=0.05)
    # the hip-pitch CPG phases advance at about that rate (1.7-2.0 Hz: xi slows them a little)
    joints = locomotion.joint_readings(locomotion.steady_state(trace, EvalSettings()),
                                       actor("fixed-2hz"), 1 / FS)
    hip = joints[joints["joint"].str.endswith("hip_pitch")]["frequency"]
    assert np.allclose(hip, row["step_frequency"], atol=0.5)


def test_whole_band_peak_would_be_wrong_on_the_recorded_baseline():
    """Why the search is tied to the touchdown rate: on these contacts the largest power of
    the whole band lies at its bottom edge."""
    steady = recorded("baseline-phase-mlp_0.5mps").query("time >= 3 - 1e-9")
    x = signals.without_bounces(steady[CONTACTS].to_numpy(dtype=bool), FS)
    freqs, _, power = signals._spectrogram(x.T, FS, 4.0, sliding=False)
    band = (freqs >= signals.FREQUENCY_BAND[0]) & (freqs <= signals.FREQUENCY_BAND[1])
    assert freqs[band][np.argmax(power.mean(axis=-1)[band])] < 0.5


def test_a_fall_before_the_warm_up_says_so_in_sweep_and_gait():
    trace = recorded("fixed-2hz_1mps").iloc[:30].copy()  # 1.2 s
    trace.loc[trace.index[-1], "fell"] = True
    row = locomotion.sweep_row(trace, 1.0, actor("fixed-2hz"), MASS, EvalSettings())
    assert np.isnan(row["step_frequency"]) and row["fell_time"] == pytest.approx(1.2)
    assert row["step_frequency_note"] == "fell at 1.20 s, before the 3 s warm-up ended"
    traces = {v: trace for v in (1.0, 2.0, 3.0, 4.0)}
    gait = locomotion.gait(traces, actor("fixed-2hz"), EvalSettings())
    assert len(gait) == 4 and gait["time"].isna().all()  # one row per speed says why
    assert (gait["step_frequency_note"] == row["step_frequency_note"]).all()


def test_short_or_unclear_rhythms_give_nan_with_a_reason():
    still = np.ones((100, 4), dtype=bool)
    estimate = signals.step_frequency_estimate(still, FS)
    assert np.isnan(estimate.value) and "touchdowns" in estimate.reason
    freqs = np.linspace(0, 12.5, 513)
    falling = 1.0 / (0.1 + freqs)  # no local peak near 2 Hz: the maximum is on the window edge
    value, reason = signals._peak_near(freqs, falling, 2.0)
    assert np.isnan(value) and "edge" in reason
    bump = 1.0 + 0.5 * np.exp(-((freqs - 2.0) / 0.1) ** 2)  # 1.5 x the median: too weak
    value, reason = signals._peak_near(freqs, bump, 2.0)
    assert np.isnan(value) and "prominence" in reason
    value, reason = signals._peak_near(freqs, 1.0 + 5 * np.exp(-((freqs - 2.0) / 0.1) ** 2), 2.0)
    assert value == pytest.approx(2.0, abs=0.02) and reason == ""


def test_bounces_are_not_steps():
    contact = np.array([1, 0, 1, 0, 0, 1, 0, 0, 0, 1], dtype=bool)[:, None]  # 0.04, 0.08 s lifts
    np.testing.assert_array_equal(signals.without_bounces(contact, FS)[:, 0],
                                  [1, 1, 1, 1, 1, 1, 0, 0, 0, 1])
