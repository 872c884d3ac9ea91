"""Sweep, gait and CPG readings computed from a synthetic trace with known answers."""

import math

import numpy as np
import pandas as pd
import pytest
import torch

from mlpcpg.evaluation import interpret, locomotion
from mlpcpg.evaluation.columns import FREQUENCY_SOURCES
from mlpcpg.evaluation.rollout import LEGS
from mlpcpg.policies.build import build_actor
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.evaluation_settings import GAIT_SPEEDS, EvalSettings

DT = 0.04  # [s]
MASS = 42.0  # [kg]
LEG_PHASE = {"FL": 0.0, "FR": math.pi, "RL": math.pi, "RR": 0.0}  # trot


def walker(speed=1.5, frequency=2.0, seconds=8.0, power=600.0, hip=0.5, knee=0.3):
    """A rollout-like record of a robot trotting straight along +x."""
    t = np.arange(0, seconds, DT)
    frame = pd.DataFrame({"time": t, "vx": speed, "x": speed * t, "y": 0.0,
                          "energy": power * DT, "fell": False, "frequency": frequency})
    for k, leg in enumerate(LEGS):
        phase = 2 * np.pi * frequency * t + LEG_PHASE[leg]
        frame[f"contact_{leg}"] = np.round(np.mod(phase / (2 * np.pi), 1.0), 9) < 0.5
        frame[f"foot_x_{leg}"] = speed * t + (0.3 if k < 2 else -0.3)
        frame[f"foot_y_{leg}"] = 0.2 if leg in ("FL", "RL") else -0.2
        for j, amplitude in enumerate((0.0, hip, knee)):
            frame[f"state_{3 * k + j}"] = amplitude
            frame[f"state_{12 + 3 * k + j}"] = np.mod(phase + 0.5 * j, 2 * np.pi)
            # setpoint: +-0.1 alternating each step on the knees, constant 0.2 elsewhere
            frame[f"setpoint_{3 * k + j}"] = (0.1 * (-1.0) ** np.arange(len(t)) if j == 2
                                              else 0.2)
    return frame


@pytest.fixture(scope="module")
def cpg_actor():
    return build_actor(CONFIGURATIONS["adaptive-curve"].spec())


@pytest.fixture(scope="module")
def phase_actor():
    return build_actor(CONFIGURATIONS["baseline-phase-mlp"].spec())


SETTINGS = EvalSettings(sweep_seconds=8.0, warmup_seconds=2.0)


def test_sweep_row_of_a_known_walker(cpg_actor):
    row = locomotion.sweep_row(walker(), 1.5, cpg_actor, MASS, SETTINGS)
    assert row["measured_speed"] == pytest.approx(1.5)
    assert row["cost_of_transport"] == pytest.approx(600.0 / (MASS * 9.81 * 1.5))  # P / (m g v)
    assert row["step_frequency"] == pytest.approx(2.0, abs=0.03)
    assert row["frequency_feedback"] == pytest.approx(2.0)
    assert row["step_length_velocity"] == pytest.approx(0.75, abs=0.015)
    # touchdowns fall on 25 Hz samples 12 or 13 apart: 0.72 or 0.78 m
    assert row["step_length_touchdown"] == pytest.approx(0.75, abs=0.01)
    assert row["hip_amplitude"] == pytest.approx(0.5)
    assert row["knee_amplitude"] == pytest.approx(0.3)
    for leg in LEGS:
        assert row[f"duty_{leg}"] == pytest.approx(0.5, abs=0.03)  # 12.5 samples per cycle
    assert row["fell"] is False


def test_a_fall_during_warm_up_gives_nan_statistics(cpg_actor):
    trace = walker(seconds=1.0)
    trace.loc[trace.index[-1], "fell"] = True
    row = locomotion.sweep_row(trace, 1.5, cpg_actor, MASS, SETTINGS)
    assert row["fell"] is True
    assert math.isnan(row["measured_speed"]) and math.isnan(row["cost_of_transport"])
    assert math.isnan(row["step_frequency"]) and math.isnan(row["hip_amplitude"])


def test_phase_mlp_has_no_cpg_amplitudes(phase_actor):
    trace = walker().drop(columns=[f"state_{i}" for i in range(1, 24)])
    row = locomotion.sweep_row(trace, 1.5, phase_actor, MASS, SETTINGS)
    assert math.isnan(row["hip_amplitude"]) and math.isnan(row["knee_amplitude"])
    assert row["step_frequency"] == pytest.approx(2.0, abs=0.03)
    readings = interpret.joint_readings(trace, phase_actor, DT)
    assert readings[["frequency", *FREQUENCY_SOURCES, "amplitude", "phase"]].isna().all().all()
    assert interpret.cpg_matrices(phase_actor)["value"].isna().all()


def test_gait_table_holds_steady_hip_pitch_phases(cpg_actor):
    traces = {v: walker(speed=v, frequency=v) for v in GAIT_SPEEDS}
    table = locomotion.gait(traces, cpg_actor, SETTINGS)
    assert set(table["command_speed"]) == set(GAIT_SPEEDS)
    assert table["time"].min() >= 2.0 - 1e-9
    at2 = table[table["command_speed"] == 2.0]
    assert at2["step_frequency"].iloc[0] == pytest.approx(2.0, abs=0.03)
    # trot: FR lags FL by half a cycle
    lag = np.mod(at2["phase_FR"] - at2["phase_FL"], 2 * np.pi)
    np.testing.assert_allclose(lag, math.pi, atol=1e-6)


def test_joint_readings_of_known_oscillators(cpg_actor):
    readings = interpret.joint_readings(walker(frequency=1.5), cpg_actor, DT)
    readings = readings.set_index("joint")
    np.testing.assert_allclose(readings["frequency"], 1.5, atol=1e-9)
    assert readings.loc["FL_hip_pitch", "amplitude"] == pytest.approx(0.5)
    assert readings.loc["RR_knee", "amplitude"] == pytest.approx(0.3)
    assert readings.loc["FL_hip_pitch", "phase"] == pytest.approx(0.0, abs=1e-9)
    assert readings.loc["FR_hip_pitch", "phase"] == pytest.approx(math.pi)
    assert readings.loc["FL_knee", "phase"] == pytest.approx(0.5)
    # over whole cycles the std of r cos(theta) is r / sqrt 2; the setpoints as drawn
    assert readings.loc["FL_hip_pitch", "oscillation_std"] == pytest.approx(0.5 / math.sqrt(2),
                                                                            rel=1e-3)
    assert readings.loc["RL_hip_roll", "oscillation_std"] == 0.0
    assert readings.loc["FR_hip_pitch", "setpoint_std"] == pytest.approx(0.0, abs=1e-12)
    assert readings.loc["FR_hip_pitch", "setpoint_step"] == pytest.approx(0.0, abs=1e-12)
    assert readings.loc["RR_knee", "setpoint_std"] == pytest.approx(0.1)
    assert readings.loc["RR_knee", "setpoint_step"] == pytest.approx(0.2)


def test_the_frequency_is_taken_apart_into_f_coupling_and_xi():
    actor = build_actor(CONFIGURATIONS["adaptive-curve"].spec())
    with torch.no_grad():  # only the FL knee (2) drives the FL hip pitch (1), phi = 0
        actor.coupling.zero_()
        actor.coupling[1, 2] = 2.0
    trace = walker(frequency=1.5).assign(frequency=1.2)  # f recorded 1.2 Hz; theta runs 1.5
    readings = interpret.joint_readings(trace, actor, DT).set_index("joint")
    np.testing.assert_allclose(readings["intrinsic_frequency"], 1.2)
    # the walker's knee phase leads its hip pitch by 0.5 rad: 2 sin(0.5) rad/s
    coupled = 2.0 * math.sin(0.5) / (2 * math.pi)
    assert readings.loc["FL_hip_pitch", "coupling_frequency"] == pytest.approx(coupled)
    assert (readings.drop(index="FL_hip_pitch")["coupling_frequency"] == 0).all()
    assert readings.loc["FL_hip_pitch", "feedback_frequency"] == pytest.approx(0.3 - coupled)
    assert readings.loc["RR_knee", "feedback_frequency"] == pytest.approx(0.3)
    total = readings[["intrinsic_frequency", "coupling_frequency", "feedback_frequency"]].sum(1)
    np.testing.assert_allclose(total, readings["frequency"])


def test_motion_sources_are_nan_without_a_cpg_or_setpoint_record(cpg_actor, phase_actor):
    assert interpret.motion_sources(walker(), phase_actor).isna().all().all()
    old_record = walker().drop(columns=[f"setpoint_{i}" for i in range(12)])
    sources = interpret.motion_sources(old_record, cpg_actor)
    assert sources["setpoint_std"].isna().all() and sources["oscillation_std"].notna().all()


def test_cpg_matrices_long_format(cpg_actor):
    table = interpret.cpg_matrices(cpg_actor)
    assert len(table) == 2 * 144
    assert set(table["matrix"]) == {"coupling", "phase_bias"}
    assert table[["i", "j"]].max().tolist() == [11, 11]


def test_sweep_speeds_and_shared_episodes():
    settings = EvalSettings(speed_step=0.5)
    assert settings.sweep_speeds == (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0)
    assert EvalSettings(speed_step=1.5).sweep_speeds == (0.0, 1.5, 3.0)
    speeds = locomotion.required_speeds(EvalSettings(speed_step=2.0), {"sweep", "gait"})
    assert speeds == (0.0, 1.0, 2.0, 3.0, 4.0)
    assert locomotion.required_speeds(settings, {"ramp"}) == ()


def test_settings_reject_bad_values():
    with pytest.raises(ValueError, match="trials"):
        EvalSettings(trials=0)
    with pytest.raises(ValueError, match="warmup_seconds"):
        EvalSettings(sweep_seconds=2.0, warmup_seconds=3.0)
    with pytest.raises(ValueError, match="ramp_seconds"):
        EvalSettings(ramp_seconds=float("nan"))


def test_rollout_records_foot_positions_on_the_ground(cpg_actor):
    from mlpcpg.evaluation.evaluation_env import evaluation_env
    from mlpcpg.evaluation.rollout import rollout
    from mlpcpg.robot import FOOT

    env = evaluation_env(1.0)
    try:
        trace = rollout(cpg_actor, env, 0, np.array([1.0, 0.0, 0.0]), steps=10)
    finally:
        env.close()
    for leg in LEGS:
        stance = trace[trace[f"contact_{leg}"]]
        assert len(stance) > 0
        # a foot in contact has its sphere centre one radius above the flat ground
        np.testing.assert_allclose(stance[f"foot_z_{leg}"], FOOT[0], atol=0.01)
    front = trace["foot_x_FL"] - trace["x"]
    assert (front > 0.1).all()  # the front-left foot is ahead of the base
