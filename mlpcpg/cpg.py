"""Hopf-oscillator CPG of eq. 1-2 as one stateless, differentiable step.

    theta_dot_i = 2 pi f + sum_j eps_ij sin(theta_j - theta_i - phi_ij) + xi_i
    r_dot_i     = gamma r_i ((eta_i + kappa_i)^2 - r_i^2)
    theta_i'    = theta_i + theta_dot_i dt,   r_i' = r_i + r_dot_i dt        (explicit Euler)
    psi_i       = r_i' cos(theta_i') + chi_i + o_i

The previous state (r, theta) is an input and the new state an output (section III-C), so the
step is a plain feed-forward function: no back-propagation through time is needed.

r is clamped to [min_amplitude, max_amplitude] after the Euler step (not from the paper).
Since dr/dt is proportional to r, r = 0 is a fixed point: with gamma dt = 0.48 one Euler step
from an overshoot (r about 1.5) toward a small target amplitude lands below 0, and a clamp at 0
would switch that oscillator off for good. The floor of 0.01 keeps every oscillator
recoverable: from it, r grows back to within 5 % of a target of 0.8 in about 0.8 s.
Phases are in rad, f in Hz, dt in s, xi in rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from mlpcpg.contract import POLICY_DT

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class CPGConstants:
    """Fixed CPG constants (Table II). `offset` and `amplitude` have one value per oscillator."""

    dt: float = POLICY_DT  # [s] one Euler step per policy step (mlpcpg.contract)
    gamma: float = 12.0  # amplitude convergence rate
    min_amplitude: float = 0.01  # r is clamped to [min_amplitude, max_amplitude] after each
    max_amplitude: float = 2.0  # step: the floor keeps r = 0 (a fixed point) unreachable


def coupling_term(theta: torch.Tensor, coupling: torch.Tensor, phase_bias: torch.Tensor
                  ) -> torch.Tensor:
    """The coupling part of eq. 1's phase velocity [rad/s]: sum_j eps_ij sin(theta_j - theta_i
    - phi_ij), shape (..., N), for phases theta [rad] of shape (..., N) and eps, phi (N, N)."""
    # phase_diff[..., i, j] = theta_j - theta_i - phi_ij
    phase_diff = theta.unsqueeze(-2) - theta.unsqueeze(-1) - phase_bias
    return (coupling * torch.sin(phase_diff)).sum(-1)


def hopf_step(
    r: torch.Tensor,
    theta: torch.Tensor,
    frequency: torch.Tensor,
    kappa: torch.Tensor,
    xi: torch.Tensor,
    chi: torch.Tensor,
    coupling: torch.Tensor,
    phase_bias: torch.Tensor,
    amplitude: torch.Tensor,
    offset: torch.Tensor,
    constants: CPGConstants = CPGConstants(),
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """One step of eq. 1-2 for a batch of CPG networks.

    Args:
        r, theta: previous amplitude and phase [rad], shape (..., N).
        frequency: f [Hz], shape (..., 1) (one frequency for all oscillators).
        kappa, xi, chi: amplitude, phase [rad/s] and setpoint feedback, shape (..., N).
        coupling, phase_bias: eps_ij and phi_ij [rad], shape (N, N).
        amplitude, offset: desired amplitude eta and offset o, shape (N,).

    Returns:
        (r_new, theta_new, psi), each of shape (..., N). theta_new is not wrapped.
    """
    theta_dot = TWO_PI * frequency + coupling_term(theta, coupling, phase_bias) + xi
    r_dot = constants.gamma * r * ((amplitude + kappa) ** 2 - r**2)
    theta_new = theta + theta_dot * constants.dt
    r_new = (r + r_dot * constants.dt).clamp(constants.min_amplitude, constants.max_amplitude)
    psi = r_new * torch.cos(theta_new) + chi + offset
    return r_new, theta_new, psi


def wrap_phase(theta: torch.Tensor) -> torch.Tensor:
    """Phase wrapped to [0, 2 pi), as the networks see it."""
    return torch.remainder(theta, TWO_PI)
