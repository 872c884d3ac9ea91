"""Fig. 2: two coupled Hopf oscillators whose phase (A) and amplitude (B) are moved by feedback.

The figure is of the CPG model itself (eq. 1-2), so it simulates it here with `hopf_step`:
eps_12 = eps_21 = 6, gamma = 5, dt = 0.01 s, and eta = chi = o = phi = 0 (caption of Fig. 2).
The paper gives neither f, the feedback values nor their timing; they are the fields of
`TwoOscillatorExperiment`. With phi = 0 the pair locks in phase; a constant xi on oscillator 2
holds the phase difference theta_2 - theta_1 at arcsin(xi / (2 eps)), and because eta = 0 each
amplitude settles at eta + kappa = kappa.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from mlpcpg.cpg import CPGConstants, hopf_step
from mlpcpg.figures import style

CONSTANTS = CPGConstants(dt=0.01, gamma=5.0)


@dataclass(frozen=True)
class TwoOscillatorExperiment:
    """Settings of the Fig. 2 simulation (SI units)."""

    coupling: float = 6.0  # eps_12 = eps_21
    frequency: float = 1.0  # [Hz] f
    duration_s: float = 6.0
    switch_s: float = 3.0  # the feedback of oscillator 2 changes at this time
    kappa: float = 1.0  # kappa of both oscillators before the switch (eta = 0)
    xi_after: float = 6.0  # [rad/s] xi of oscillator 2 after the switch in panel A
    kappa_after: float = 0.5  # kappa of oscillator 2 after the switch in panel B
    initial_amplitude: float = 0.1  # r of both oscillators at t = 0 (r = 0 is a fixed point)
    initial_phases: tuple[float, float] = (0.0, np.pi / 2)  # [rad]


def simulate(experiment: TwoOscillatorExperiment, xi_after: float,
             kappa_after: float) -> pd.DataFrame:
    """Run the pair; from `switch_s` on oscillator 2 gets xi = `xi_after` [rad/s] and
    kappa = `kappa_after`. Columns: time [s], r_1, r_2, theta_1, theta_2 [rad] (unwrapped),
    psi_1, psi_2, xi_2 [rad/s], kappa_2."""
    e = experiment
    coupling = torch.tensor([[0.0, e.coupling], [e.coupling, 0.0]], dtype=torch.float64)
    zeros = torch.zeros(2, dtype=torch.float64)
    phase_bias = torch.zeros(2, 2, dtype=torch.float64)
    frequency = torch.tensor([e.frequency], dtype=torch.float64)
    r = torch.full((2,), e.initial_amplitude, dtype=torch.float64)
    theta = torch.tensor(e.initial_phases, dtype=torch.float64)
    rows = []
    for k in range(round(e.duration_s / CONSTANTS.dt)):
        time = (k + 1) * CONSTANTS.dt
        after = time > e.switch_s
        xi = torch.tensor([0.0, xi_after if after else 0.0], dtype=torch.float64)
        kappa = torch.tensor([e.kappa, kappa_after if after else e.kappa], dtype=torch.float64)
        r, theta, psi = hopf_step(r, theta, frequency, kappa, xi, zeros, coupling, phase_bias,
                                  amplitude=zeros, offset=zeros, constants=CONSTANTS)
        rows.append((time, *r.tolist(), *theta.tolist(), *psi.tolist(), float(xi[1]),
                     float(kappa[1])))
    return pd.DataFrame(rows, columns=["time", "r_1", "r_2", "theta_1", "theta_2", "psi_1",
                                       "psi_2", "xi_2", "kappa_2"])


def figure_2(out_dir: Path, experiment: TwoOscillatorExperiment | None = None) -> list[Path]:
    """Fig. 2 (single column): CPG outputs psi (top) and phase difference / amplitudes
    (bottom) for (A) a step of xi_2 and (B) a step of kappa_2."""
    e = experiment or TwoOscillatorExperiment()
    phase_run = simulate(e, xi_after=e.xi_after, kappa_after=e.kappa)
    amplitude_run = simulate(e, xi_after=0.0, kappa_after=e.kappa_after)
    with style.paper_style():
        fig = style.new_figure(style.SINGLE_COLUMN, 2.6)
        axes = fig.subplots(2, 2, sharex=True)
        for column, (letter, run, feedback) in enumerate((
            ("A", phase_run, rf"$\xi_2$: 0 $\to$ {e.xi_after:g} rad/s"),
            ("B", amplitude_run, rf"$\kappa_2$: {e.kappa:g} $\to$ {e.kappa_after:g}"),
        )):
            top, bottom = axes[:, column]
            for i, leg_color in ((1, "#1f77b4"), (2, "#d62728")):
                top.plot(run["time"], run[f"psi_{i}"], color=leg_color, label=rf"$\psi_{i}$")
            style.panel_letter(top, letter, feedback)
            top.set_ylabel(r"output $\psi$")
            top.set_ylim(-1.2, 1.8)  # room for the legend
            for ax in (top, bottom):
                ax.axvline(e.switch_s, color="black", linestyle=":", linewidth=0.6)
            bottom.set_xlabel("time [s]")
        axes[0, 0].legend(loc="upper right", ncol=2)
        difference = phase_run["theta_2"] - phase_run["theta_1"]
        axes[1, 0].plot(phase_run["time"], difference, color="black")
        axes[1, 0].set_ylabel(r"$\theta_2-\theta_1$ [rad]")
        for i, leg_color in ((1, "#1f77b4"), (2, "#d62728")):
            axes[1, 1].plot(amplitude_run["time"], amplitude_run[f"r_{i}"], color=leg_color,
                            label=rf"$r_{i}$")
        axes[1, 1].set_ylabel("amplitude $r$")
        axes[1, 1].legend(loc="lower left", ncol=2)
        return style.save_figure(fig, out_dir, "fig2_cpg")
