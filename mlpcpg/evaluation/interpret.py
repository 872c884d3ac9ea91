"""Interpretability readings of the MLP-CPG (section IV-C): what the CPG neurons say.

Oscillator order: FL, FR, RL, RR x (hip roll, hip pitch, knee); the actor state is
[r (12), theta (12)] (mlpcpg/policies/mlp_cpg.py). Readings are taken from a rollout record
(`rollout.rollout`), whose `state_i` columns hold the CPG state each policy step started from.
The phase-MLP baseline has no oscillators: every CPG quantity is NaN for it.

Per joint i over a window of consecutive steps:
* frequency [Hz]: mean phase velocity (d theta_i / dt) / 2 pi, i.e. f + (xi_i + coupling
  term_i) / 2 pi as the policy integrated it (phase steps unwrapped to (-pi, pi]);
* where that frequency comes from (`schema.FREQUENCY_SOURCES`) [Hz]: the mean intrinsic
  frequency f, the mean coupling term sum_j eps_ij sin(theta_j - theta_i - phi_ij) / 2 pi at
  the recorded phases, and the phase feedback xi_i / 2 pi as the rest. A coupling term far from
  0 means the oscillators lock away from the learned phase biases, which makes the whole
  network run faster (or slower) than f;
* amplitude: mean r_i (pre-tanh action units, like eta and o);
* phase [rad]: circular mean of theta_i - theta_(FL hip pitch), wrapped to [0, 2 pi);
* where the joint's motion comes from (`motion_sources`), psi_i = r_i cos theta_i + chi_i + o_i
  of eq. 2 taken apart: `oscillation_std`, the standard deviation of the oscillator term
  r_i cos theta_i, `setpoint_std` that of the setpoint feedback chi_i, and `setpoint_step`, the
  mean |chi_i(t+1) - chi_i(t)| per policy step (all in pre-tanh action units). A policy whose
  rhythm the oscillators make has oscillation_std well above setpoint_std and a small
  setpoint_step; one that moves its joints through chi step by step has the opposite.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import torch
from torch import nn

from mlpcpg.contract import LEGS
from mlpcpg.cpg import coupling_term
from mlpcpg.evaluation.columns import FREQUENCY_SOURCES, MOTION_SOURCES
from mlpcpg.policies.mlp_cpg import N_OSC, MLPCPGActor
from mlpcpg.robot import JOINT_KINDS

JOINT_NAMES = tuple(f"{leg}_{kind}" for leg in LEGS for kind in JOINT_KINDS)
HIP_PITCH = tuple(JOINT_NAMES.index(f"{leg}_hip_pitch") for leg in LEGS)
KNEE = tuple(JOINT_NAMES.index(f"{leg}_knee") for leg in LEGS)
REFERENCE_JOINT = JOINT_NAMES.index("FL_hip_pitch")


def has_cpg(actor: nn.Module) -> bool:
    """Whether the actor carries the 12 Hopf oscillators of eq. 1-2."""
    return isinstance(actor, MLPCPGActor)


def amplitudes(trace: pd.DataFrame, actor: nn.Module) -> np.ndarray:
    """CPG amplitudes r, shape (n_steps, 12); all NaN without a CPG."""
    if not has_cpg(actor):
        return np.full((len(trace), N_OSC), np.nan)
    return trace[[f"state_{i}" for i in range(N_OSC)]].to_numpy(dtype=float)


def phases(trace: pd.DataFrame, actor: nn.Module) -> np.ndarray:
    """CPG phases theta wrapped to [0, 2 pi) [rad], shape (n_steps, 12); NaN without a CPG."""
    if not has_cpg(actor):
        return np.full((len(trace), N_OSC), np.nan)
    theta = trace[[f"state_{N_OSC + i}" for i in range(N_OSC)]].to_numpy(dtype=float)
    return np.mod(theta, 2 * np.pi)


def mean_amplitude(trace: pd.DataFrame, actor: nn.Module, joints: tuple[int, ...]) -> np.ndarray:
    """Per-step mean amplitude over `joints` (e.g. HIP_PITCH), shape (n_steps,)."""
    return amplitudes(trace, actor)[:, list(joints)].mean(axis=1)


def motion_sources(trace: pd.DataFrame, actor: nn.Module) -> pd.DataFrame:
    """Per joint (rows in JOINT_NAMES order): oscillation_std, setpoint_std and setpoint_step
    over the trace (module docstring); NaN without a CPG or with fewer than 2 steps, and the
    setpoint readings NaN for a record without `setpoint_i` columns (recorded before them)."""
    frame = pd.DataFrame({name: np.full(N_OSC, np.nan) for name in MOTION_SOURCES})
    if not has_cpg(actor) or len(trace) < 2:
        return frame
    oscillation = amplitudes(trace, actor) * np.cos(phases(trace, actor))
    frame["oscillation_std"] = oscillation.std(axis=0)
    columns = [f"setpoint_{i}" for i in range(N_OSC)]
    if set(columns) <= set(trace.columns):
        setpoint = trace[columns].to_numpy(dtype=float)
        frame["setpoint_std"] = setpoint.std(axis=0)
        frame["setpoint_step"] = np.abs(np.diff(setpoint, axis=0)).mean(axis=0)
    return frame


def joint_readings(trace: pd.DataFrame, actor: nn.Module, dt: float) -> pd.DataFrame:
    """Per-joint frequency [Hz] and its sources, amplitude, relative phase [rad] and motion
    sources over the trace (see module docstring); columns joint, frequency,
    FREQUENCY_SOURCES, amplitude, phase and MOTION_SOURCES; NaN without a CPG or < 2 steps."""
    frame = pd.concat([pd.DataFrame({"joint": JOINT_NAMES, "frequency": np.nan,
                                     **{name: np.nan for name in FREQUENCY_SOURCES},
                                     "amplitude": np.nan, "phase": np.nan}),
                       motion_sources(trace, actor)], axis=1)
    if not has_cpg(actor) or len(trace) < 2:
        return frame
    theta, r = phases(trace, actor), amplitudes(trace, actor)
    steps = np.angle(np.exp(1j * np.diff(theta, axis=0)))
    relative = np.exp(1j * (theta - theta[:, [REFERENCE_JOINT]]))
    frame["frequency"] = steps.mean(axis=0) / (2 * np.pi * dt)
    # each step's phase velocity is eq. 1 at the phases the step started from
    with torch.no_grad():
        coupled = coupling_term(torch.as_tensor(theta[:-1]), actor.coupling.double(),
                                actor.phase_bias.double()).numpy()
    frame["intrinsic_frequency"] = trace["frequency"].iloc[:-1].mean()
    frame["coupling_frequency"] = coupled.mean(axis=0) / (2 * np.pi)
    frame["feedback_frequency"] = (frame["frequency"] - frame["intrinsic_frequency"]
                                   - frame["coupling_frequency"])
    frame["amplitude"] = r.mean(axis=0)
    frame["phase"] = np.mod(np.angle(relative.mean(axis=0)), 2 * np.pi)
    return frame


def cpg_matrices(actor: nn.Module) -> pd.DataFrame:
    """Learned coupling eps_ij and phase bias phi_ij [rad] in long format (matrix, i, j, value),
    i the driven and j the driving oscillator; NaN values for an actor without a CPG."""
    if has_cpg(actor):
        values = {"coupling": actor.coupling.detach().numpy(),
                  "phase_bias": actor.phase_bias.detach().numpy()}
    else:
        values = {"coupling": np.full((N_OSC, N_OSC), np.nan),
                  "phase_bias": np.full((N_OSC, N_OSC), np.nan)}
    i, j = np.meshgrid(np.arange(N_OSC), np.arange(N_OSC), indexing="ij")
    return pd.concat([
        pd.DataFrame({"matrix": name, "i": i.ravel(), "j": j.ravel(), "value": m.ravel()})
        for name, m in values.items()
    ], ignore_index=True)
