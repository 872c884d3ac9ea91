"""Forward-walking evaluations of section IV-A/B/C: velocity sweep, ramp, gait diagrams.

Protocol (see EvalSettings): one deterministic episode per commanded forward speed (0 to
max_speed in speed_step), `sweep_seconds` long; the first `warmup_seconds` are discarded and
every statistic is taken over the rest (the steady state). A robot that falls keeps the
statistics of the steps it walked after the warm-up (NaN if none) and `fell` = True.

Power model of the cost of transport: mechanical power sum_j |tau_j qdot_j| over the 12 joints,
integrated at the 1 kHz physics rate (`info["energy"]` of each step), so
    CoT = (energy of the steady steps) / (m g d),
with m the robot's total mass (incl. any payload) and d the planar path length of the base over
the same steps (so heading drift does not shorten the distance).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from torch import nn

from mlpcpg.contract import POLICY_DT
from mlpcpg.evaluation import signals
from mlpcpg.evaluation.evaluation_env import cpg_start, evaluation_env, initial_cpg
from mlpcpg.evaluation.interpret import HIP_PITCH, KNEE, joint_readings, mean_amplitude, phases
from mlpcpg.evaluation.rollout import LEGS, rollout
from mlpcpg.policies.mlp_cpg import N_OSC
from mlpcpg.settings.evaluation_settings import GAIT_SPEEDS, EvalSettings

N_STATE = 2 * N_OSC  # CPG state columns of a rollout: r (12), theta (12)

CONTACTS = [f"contact_{leg}" for leg in LEGS]

POWER_MODEL = ("CoT = sum_t sum_j |tau_j qdot_j| dt (12 joints, 1 kHz) / (m g d), m total mass "
               "[kg], g = 9.81 m/s^2, d planar path length of the base [m], steady state only")


def constant_speed_traces(actor: nn.Module, speeds: tuple[float, ...], settings: EvalSettings,
                          trained: dict | None = None
                          ) -> tuple[dict[float, pd.DataFrame], float]:
    """One deterministic episode per commanded forward speed [m/s], same seed for all, in the
    trained environment (`trained`, evaluation_env); returns the traces by speed and the
    robot's total mass [kg]."""
    env = evaluation_env(settings.sweep_seconds, trained)
    try:
        traces = {v: rollout(actor, env, settings.seed, np.array([v, 0.0, 0.0]))
                  for v in speeds}
        return traces, env.total_mass
    finally:
        env.close()


def steady_state(trace: pd.DataFrame, settings: EvalSettings) -> pd.DataFrame:
    """The steps after the warm-up (empty if the episode ended before)."""
    return trace[trace["time"] >= settings.warmup_seconds - 1e-9]


def steady_step_frequency(steady: pd.DataFrame, settings: EvalSettings,
                          trace: pd.DataFrame | None = None) -> signals.FrequencyEstimate:
    """Stride frequency [Hz] of the steady-state foot contacts (signals.step_frequency_estimate);
    with the whole episode `trace`, a NaN's reason names a fall before or during the window."""
    if trace is not None and not len(steady):
        return signals.FrequencyEstimate(float("nan"), no_steady_window(trace, settings),
                                         float("nan"))
    estimate = signals.step_frequency_estimate(steady[CONTACTS].to_numpy(dtype=bool),
                                               1 / POLICY_DT, settings.frequency_window_seconds)
    fell = fall_time(trace) if trace is not None else float("nan")
    if estimate.reason and np.isfinite(fell):
        return signals.FrequencyEstimate(estimate.value, f"fell at {fell:.2f} s; "
                                         f"{estimate.reason}", estimate.touchdown_rate)
    return estimate


def fall_time(trace: pd.DataFrame) -> float:
    """Time [s] at the end of the step the robot fell in; NaN if it did not fall."""
    fell = trace["fell"].to_numpy(dtype=bool) if len(trace) else np.zeros(0, dtype=bool)
    return float(trace["time"].to_numpy()[fell][0]) + POLICY_DT if fell.any() else float("nan")


def no_steady_window(trace: pd.DataFrame, settings: EvalSettings) -> str:
    """Why an episode has no steady state to measure."""
    fell = fall_time(trace)
    if np.isfinite(fell):
        return f"fell at {fell:.2f} s, before the {settings.warmup_seconds:g} s warm-up ended"
    return f"the episode ended before the {settings.warmup_seconds:g} s warm-up"


def sweep_row(trace: pd.DataFrame, command_speed: float, actor: nn.Module, mass_kg: float,
              settings: EvalSettings) -> dict[str, float | bool]:
    """The velocity_sweep.csv row of one constant-speed episode (see schema.TABLES)."""
    steady = steady_state(trace, settings)
    contacts = steady[CONTACTS].to_numpy(dtype=bool)
    estimate = steady_step_frequency(steady, settings, trace)
    frequency = estimate.value
    speed = float(steady["vx"].mean()) if len(steady) else float("nan")
    feet = np.stack([steady[[f"foot_x_{leg}", f"foot_y_{leg}"]].to_numpy() for leg in LEGS],
                    axis=1)
    distance = signals.path_length(steady["x"].to_numpy(), steady["y"].to_numpy())
    duty = signals.duty_factors(contacts)
    return {
        "command_speed": command_speed,
        "measured_speed": speed,
        # row k's energy moved the base from row k-1 to row k: skip the first row's energy
        "cost_of_transport": signals.cost_of_transport(float(steady["energy"].iloc[1:].sum()),
                                                       mass_kg, distance),
        "step_frequency": frequency,
        "step_frequency_note": estimate.reason,
        "touchdown_frequency": estimate.touchdown_rate,
        "frequency_feedback": float(steady["frequency"].mean()) if len(steady) else np.nan,
        "step_length_velocity": speed / frequency if frequency > 0 else float("nan"),
        # bounces are not steps (signals.without_bounces), as for the step frequency
        "step_length_touchdown": signals.stride_length(
            signals.without_bounces(contacts, 1 / POLICY_DT), feet),
        "hip_amplitude": _nanmean(mean_amplitude(steady, actor, HIP_PITCH)),
        "knee_amplitude": _nanmean(mean_amplitude(steady, actor, KNEE)),
        **{f"duty_{leg}": float(d) for leg, d in zip(LEGS, duty, strict=True)},
        "fell": bool(trace["fell"].any()),
        "fell_time": fall_time(trace),
    }


def _nanmean(values: np.ndarray) -> float:
    """Mean that is NaN (without a warning) for empty or all-NaN input."""
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if finite.size else float("nan")


def velocity_sweep(traces: dict[float, pd.DataFrame], actor: nn.Module, mass_kg: float,
                   settings: EvalSettings,
                   paper_traces: dict[float, pd.DataFrame] | None = None) -> pd.DataFrame:
    """velocity_sweep.csv: one row per commanded speed of `settings.sweep_speeds` from the
    initial CPG distribution the policy trained with (`as_trained`), and, given
    `paper_traces` (episodes started from the paper's distribution, for a policy trained with
    another), one more row per speed from those."""
    start = initial_cpg(actor)
    frames = [pd.DataFrame([sweep_row(traces[v], v, actor, mass_kg, settings)
                            for v in settings.sweep_speeds]).assign(cpg_start=start,
                                                                    as_trained=True)]
    if paper_traces is not None:
        frames.append(pd.DataFrame([sweep_row(paper_traces[v], v, actor, mass_kg, settings)
                                    for v in settings.sweep_speeds])
                      .assign(cpg_start="paper", as_trained=False))
    return pd.concat(frames, ignore_index=True)


def paper_start_traces(actor: nn.Module, settings: EvalSettings, trained: dict | None = None
                       ) -> dict[float, pd.DataFrame] | None:
    """The sweep's episodes started from the paper's initial CPG distribution (section III-H)
    for a policy trained from another one (`cpg_start` locked); None when it trained with the
    paper's or has no CPG."""
    if initial_cpg(actor) in ("paper", "none"):
        return None
    with cpg_start(actor, "paper"):
        return constant_speed_traces(actor, settings.sweep_speeds, settings, trained)[0]


def gait(traces: dict[float, pd.DataFrame], actor: nn.Module,
         settings: EvalSettings) -> pd.DataFrame:
    """gait.csv: steady-state steps at 1, 2, 3, 4 m/s with the hip-pitch CPG phase of each leg
    [rad, wrapped to [0, 2 pi)], the foot contacts, the measured step frequency with the reason
    when it is NaN, and the fall time [s] (NaN without a fall). A speed without steady steps
    keeps one row, time NaN, that says why."""
    frames = []
    for v in GAIT_SPEEDS:
        steady = steady_state(traces[v], settings)
        estimate = steady_step_frequency(steady, settings, traces[v])
        if not len(steady):
            steady = pd.DataFrame({"time": [np.nan], **{c: [False] for c in CONTACTS},
                                   **{f"state_{i}": [np.nan] for i in range(N_STATE)}})
        theta = phases(steady, actor)[:, list(HIP_PITCH)]
        frame = pd.DataFrame({"command_speed": v, "time": steady["time"].to_numpy()})
        for k, leg in enumerate(LEGS):
            frame[f"phase_{leg}"] = theta[:, k]
        for leg in LEGS:
            frame[f"contact_{leg}"] = steady[f"contact_{leg}"].to_numpy(dtype=bool)
        frame["step_frequency"] = estimate.value
        frame["step_frequency_note"] = estimate.reason
        frame["fell_time"] = fall_time(traces[v])
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def cpg_joints(traces: dict[float, pd.DataFrame], actor: nn.Module,
               settings: EvalSettings) -> pd.DataFrame:
    """cpg_joints.csv: per sweep speed and joint, the steady-state CPG frequency [Hz],
    amplitude and phase relative to the FL hip pitch [rad] (see interpret.py)."""
    frames = [joint_readings(steady_state(traces[v], settings), actor, POLICY_DT)
              .assign(command_speed=v) for v in settings.sweep_speeds]
    return pd.concat(frames, ignore_index=True)


def required_speeds(settings: EvalSettings, suites: set[str]) -> tuple[float, ...]:
    """The constant-speed episodes the chosen suites read (shared between them)."""
    speeds: set[float] = set()
    if suites & {"sweep", "interpret"}:
        speeds |= set(settings.sweep_speeds)
    if "gait" in suites:
        speeds |= set(GAIT_SPEEDS)
    return tuple(sorted(speeds))


def velocity_ramp(actor: nn.Module, settings: EvalSettings,
                  trained: dict | None = None) -> pd.DataFrame:
    """velocity_ramp.csv (Fig. 6 D1-D6): the forward command rises linearly from 0 to
    max_speed over ramp_seconds, then holds for ramp_hold_seconds. Per step: command and
    measured speed [m/s], MLP frequency f and sliding-window measured step frequency [Hz],
    mean hip-pitch and knee CPG amplitudes, front-left joint torques [N m] and velocities
    [rad/s]. The episode ends early if the robot falls."""
    top, ramp = settings.max_speed, settings.ramp_seconds

    def command(t: float, info: dict) -> np.ndarray:
        return np.array([top * min(t / ramp, 1.0), 0.0, 0.0])

    env = evaluation_env(ramp + settings.ramp_hold_seconds, trained)
    try:
        trace = rollout(actor, env, settings.seed, command)
    finally:
        env.close()
    contacts = trace[CONTACTS].to_numpy(dtype=bool)
    frame = pd.DataFrame({
        "time": trace["time"], "command_speed": trace["cmd_vx"], "measured_speed": trace["vx"],
        "frequency_feedback": trace["frequency"],
        "step_frequency": signals.sliding_step_frequency(contacts, 1 / POLICY_DT,
                                                         settings.sliding_window_seconds),
        "hip_amplitude": mean_amplitude(trace, actor, HIP_PITCH),
        "knee_amplitude": mean_amplitude(trace, actor, KNEE),
    })
    for i, kind in enumerate(("hip_roll", "hip_pitch", "knee")):  # FL joints are 0, 1, 2
        frame[f"tau_{kind}"] = trace[f"tau_{i}"]
        frame[f"qd_{kind}"] = trace[f"qd_{i}"]
    return frame

