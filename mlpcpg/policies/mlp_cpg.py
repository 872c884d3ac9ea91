"""The MLP-CPG actor (section III-D): a feedback MLP modulating 12 coupled Hopf oscillators.

Feedback bounds the paper leaves open (docs/spec.md lists every such choice), chosen here:
* f in [0, 3] Hz (paper), one frequency for all oscillators; optionally floored at
  `min_frequency` and capped at `max_frequency` instead of 3 Hz (neither from the paper:
  Gait in Eight bounds f to [1, 4] Hz), with the untrained f at 1.5 Hz, the centre of the
  paper's range, whatever the bounds;
* kappa in [-0.8, 0.6], so the target amplitude eta + kappa of hip pitch and knee (eta = 0.8)
  spans [0, 1.4]: the policy can stop a joint's oscillation, and with gamma dt = 0.48 the
  Euler update of r stays stable (it diverges above eta + kappa = 1.44);
* initial kappa on hip pitch and knee (output bias) set so that the untrained CPG swings with
  `initial_amplitude` (default 0.2) instead of eta = 0.8 (not from the paper). Through the tanh
  and the joint-range rescaling, 0.8 swings the hip pitch by about +-1 rad, which topples the
  untrained robot within about a second;
* xi in [-xi_bound, xi_bound] rad/s, by default 2 pi (at most one extra cycle per second);
  what trained policies do with it is in results/reference/CAMPAIGN.md;
* chi in [-1, 1] (pre-tanh units, the same as psi);
* sigma in [0.05, 0.5] (see policies/base.py).

The networks see the CPG state as the paper does: r and theta mod 2 pi, 24 inputs (a phase
jumps from 2 pi to 0 once per cycle, so actor and critics learn functions that are
discontinuous there).

Initial coupling and phase bias (the paper learns both and leaves their start open):
* `zero`: eps = phi = 0, so each oscillator keeps the random phase it starts from;
* `trot` (committed policies only, LOADABLE_CPG_INITS; no new run starts from it): a trot
  prior the DRL then adapts: eps = 0.3 rad/s between every pair and phi locking
  the diagonal pairs (FL, RR) and (FR, RL) in anti-phase, with each knee's phase pi/2 ahead of
  its hip pitch. From random initial phases the network locks within about 1 s (the pull on one
  oscillator is at most 11 x 0.3 = 3.3 rad/s, below the xi bound, so the MLP can override it).
* `mirror-trot` (not from the paper): the trot prior with each right leg's hip-roll oscillator
  half a cycle from its place in `trot`. A trot is its own left-right mirror image half a cycle
  later; in `trot` the hip rolls are not (FL and FR roll in anti-phase, so their mirror image
  rolls the other way for the same swing), and policies that swing the hip rolls (trained ones
  reach r = 0.2-0.8) then learn a gait whose mirror image is not theirs. `mirror-trot` is mapped
  onto itself by `mirror_state` (shifted by pi as a whole), so eq. 1-2 and psi commute with the
  mirror (tests/test_symmetry.py).
With `learn_coupling=False` (not from the paper) eps and phi stay at their initial values
(buffers, not parameters).

Initial CPG state of an episode (`cpg_start`):
* `paper` (section III-H): r ~ U(0, pi/4) and theta ~ U(0, 2 pi) for each oscillator;
* `locked` (not from the paper): r as in the paper, theta on the trot pattern of the prior
  above (`mirror-trot`'s with that prior, `trot`'s otherwise), shifted by one common phase
  ~ U(0, 2 pi), plus N(0, 0.1 rad) noise per oscillator: the legs start coordinated instead
  of at random relative phases.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from mlpcpg.contract import JOINTS_PER_LEG, LEGS, N_JOINTS, POLICY_DT
from mlpcpg.cpg import CPGConstants, hopf_step, wrap_phase
from mlpcpg.policies.base import (
    LOG_STD_MAX,
    LOG_STD_MIN,
    ActorOutput,
    mlp,
    observation_scale,
)
from mlpcpg.robot import CPG_OFFSET_PER_LEG
from mlpcpg.settings.actor_bounds import (
    AMPLITUDE_PER_LEG,
    CPG_STARTS,
    INITIAL_AMPLITUDE,
    INITIAL_FREQUENCY,
    KAPPA_RANGE,
    LOADABLE_CPG_INITS,
    MAX_FREQUENCY,
    XI_BOUND,
    check_initial_amplitude,
)
from mlpcpg.symmetry import leg_swap

N_OSC = N_JOINTS  # one oscillator per joint
#: The state's r and theta, each joint's taking its mirror joint's place (mirror_state).
STATE_SWAP = leg_swap(len(AMPLITUDE_PER_LEG)) + leg_swap(len(AMPLITUDE_PER_LEG))
CHI_BOUND = 1.0
LOCKED_START_NOISE = 0.1  # [rad] std of the per-oscillator phase noise of the locked start
TROT_LEG_PHASE = (0.0, math.pi, math.pi, 0.0)  # FL, FR, RL, RR [rad]
TROT_JOINT_PHASE = (0.0, 0.0, math.pi / 2)  # hip roll, hip pitch, knee [rad] within a leg
TROT_COUPLING = 0.3  # [rad/s] eps_ij for i != j
#: Output groups of the feedback MLP, in order, with their sizes.
OUTPUT_GROUPS = (("frequency", 1), ("kappa", N_OSC), ("xi", N_OSC), ("chi", N_OSC),
                 ("log_std", N_OSC))


def trot_phases(mirror_symmetric: bool = False) -> torch.Tensor:
    """The trot pattern theta* [rad] of the 12 oscillators (legs FL, FR, RL, RR); with
    `mirror_symmetric`, each right leg's hip roll shifted by pi (`mirror-trot`)."""
    return torch.tensor([leg + joint + (math.pi if mirror_symmetric and kind == "hip_roll"
                                        and name.endswith("R") else 0.0)
                         for name, leg in zip(LEGS, TROT_LEG_PHASE, strict=True)
                         for kind, joint in zip(JOINTS_PER_LEG, TROT_JOINT_PHASE, strict=True)])


def trot_prior(mirror_symmetric: bool = False) -> tuple[torch.Tensor, torch.Tensor]:
    """(eps, phi), each (12, 12): phi_ij = theta*_j - theta*_i for the trot phases theta*
    (`trot_phases(mirror_symmetric)`).

    With these, eq. 1's coupling term vanishes exactly on the trot pattern and pulls every
    other phase configuration toward it.
    """
    target = trot_phases(mirror_symmetric)
    phase_bias = target.unsqueeze(0) - target.unsqueeze(1)
    coupling = torch.full((N_OSC, N_OSC), TROT_COUPLING).fill_diagonal_(0.0)
    return coupling, phase_bias


class MLPCPGActor(nn.Module):
    """MLP-CPG policy. Recurrent state = [r (12), theta (12)], theta in rad.

    Args:
        obs_dim: environment observation size (robot observation + goal).
        fixed_frequency: if given [Hz], f is this constant (Fixed 1.5 Hz / 3.0 Hz); otherwise
            f is an MLP output bounded to [min_frequency, max_frequency] Hz.
        hidden: width of the two tanh hidden layers.
        cpg_init: initial coupling and phase bias, one of LOADABLE_CPG_INITS (see the module
            docstring).
        xi_bound: [rad/s] bound of the phase feedback xi.
        cpg_start: initial CPG state of an episode, one of CPG_STARTS.
        initial_amplitude: hip pitch and knee target amplitude eta + kappa of the untrained
            actor, in [0, 1.4] (the kappa range).
        learn_coupling: whether eps and phi are trained (the paper) or held at `cpg_init`.
        min_frequency: [Hz] floor of the learned f, in [0, INITIAL_FREQUENCY) (the paper: 0;
            a floor is not from the paper). The untrained f is INITIAL_FREQUENCY whatever the
            bounds.
        max_frequency: [Hz] cap of the learned f, above INITIAL_FREQUENCY (the paper:
            MAX_FREQUENCY, 3 Hz; another cap is not from the paper).
        dt: [s] the Euler step of the oscillators, one policy step of the env.
    """

    state_dim = 2 * N_OSC
    OUTPUT_GROUPS = OUTPUT_GROUPS

    def __init__(self, obs_dim: int, fixed_frequency: float | None = None, hidden: int = 256,
                 cpg_init: str = "zero", xi_bound: float = XI_BOUND, cpg_start: str = "paper",
                 initial_amplitude: float = INITIAL_AMPLITUDE, learn_coupling: bool = True,
                 min_frequency: float = 0.0, max_frequency: float = MAX_FREQUENCY,
                 dt: float = POLICY_DT):
        super().__init__()
        if cpg_init not in LOADABLE_CPG_INITS:
            raise ValueError(f"unknown cpg_init {cpg_init!r}; allowed: "
                             f"{', '.join(LOADABLE_CPG_INITS)}")
        if cpg_start not in CPG_STARTS:
            raise ValueError(f"unknown cpg_start {cpg_start!r}; allowed: "
                             f"{', '.join(CPG_STARTS)}")
        check_initial_amplitude(initial_amplitude)
        eta = AMPLITUDE_PER_LEG[1]
        if not (math.isfinite(xi_bound) and xi_bound > 0):
            raise ValueError(f"xi_bound must be a finite number > 0 [rad/s], got {xi_bound!r}")
        if not (math.isfinite(min_frequency) and 0.0 <= min_frequency < INITIAL_FREQUENCY):
            raise ValueError(f"min_frequency must be in [0, {INITIAL_FREQUENCY:g}) Hz, got "
                             f"{min_frequency!r}")
        if not (math.isfinite(max_frequency) and max_frequency > INITIAL_FREQUENCY):
            raise ValueError(f"max_frequency must be a finite number above "
                             f"{INITIAL_FREQUENCY:g} Hz, got {max_frequency!r}")
        self.fixed_frequency = fixed_frequency
        self.xi_bound = xi_bound
        self.min_frequency, self.max_frequency = min_frequency, max_frequency
        self.cpg_start = cpg_start
        self.constants = CPGConstants(dt=dt)
        self.feedback = mlp(obs_dim + self.state_dim, 1 + 4 * N_OSC, hidden)
        last = self.feedback[-1]
        nn.init.uniform_(last.weight, -1e-3, 1e-3)
        with torch.no_grad():
            last.bias.zero_()
            low, high = KAPPA_RANGE
            kappa = torch.tensor((0.0, initial_amplitude - eta, initial_amplitude - eta) * 4)
            last.bias[1 : 1 + N_OSC] = torch.atanh((2 * kappa - low - high) / (high - low))
            last.bias[0] = math.atanh((2 * INITIAL_FREQUENCY - min_frequency - max_frequency)
                                      / (max_frequency - min_frequency))
        coupling, phase_bias = (trot_prior(cpg_init == "mirror-trot") if cpg_init != "zero"
                                else (torch.zeros(N_OSC, N_OSC), torch.zeros(N_OSC, N_OSC)))
        self.register_buffer("start_pattern", trot_phases(cpg_init == "mirror-trot"),
                             persistent=False)  # theta* of the locked start
        self.register_buffer("mirror_phase_shift", torch.tensor(
            [math.pi if kind == "hip_roll" else 0.0 for _ in LEGS for kind in JOINTS_PER_LEG]),
            persistent=False)
        if learn_coupling:
            self.coupling = nn.Parameter(coupling)  # eps_ij [rad/s]
            self.phase_bias = nn.Parameter(phase_bias)  # phi_ij [rad]
        else:
            self.register_buffer("coupling", coupling)
            self.register_buffer("phase_bias", phase_bias)
        self.register_buffer("amplitude", torch.tensor(AMPLITUDE_PER_LEG * 4))  # eta
        self.register_buffer("offset", torch.tensor(CPG_OFFSET_PER_LEG * 4))  # o
        self.register_buffer("obs_scale", observation_scale(obs_dim))
        # Every output is bounded as low + (tanh + 1) / 2 (high - low): one tanh and one
        # affine map over all 49 outputs (f, kappa, xi, chi, log sigma).
        bounds = ([(min_frequency, max_frequency)] + [KAPPA_RANGE] * N_OSC
                  + [(-xi_bound, xi_bound)] * N_OSC + [(-CHI_BOUND, CHI_BOUND)] * N_OSC
                  + [(LOG_STD_MIN, LOG_STD_MAX)] * N_OSC)
        low, high = torch.tensor(bounds).T
        self.register_buffer("output_centre", (low + high) / 2, persistent=False)
        self.register_buffer("output_half_range", (high - low) / 2, persistent=False)

    def cpg_parameters(self) -> list[nn.Parameter]:
        """The trained coupling and phase bias (none when they are held fixed)."""
        return [p for p in (self.coupling, self.phase_bias) if isinstance(p, nn.Parameter)]

    def state_features(self, state: torch.Tensor) -> torch.Tensor:
        """Network view of the CPG state: r, then theta wrapped to [0, 2 pi)."""
        r, theta = state.split(N_OSC, dim=-1)
        return torch.cat([r, wrap_phase(theta)], dim=-1)

    def initial_state(self, batch: int, generator: torch.Generator | None = None) -> torch.Tensor:
        """r ~ U(0, pi/4) and theta ~ U(0, 2 pi) (section III-H, `paper`), or theta locked on
        the trot pattern with a random common phase (`locked`); theta wrapped to [0, 2 pi)."""
        u = torch.rand(batch, self.state_dim, generator=generator)
        r, theta = u[:, :N_OSC] * math.pi / 4, u[:, N_OSC:] * 2 * math.pi
        if self.cpg_start == "locked":
            noise = torch.randn(batch, N_OSC, generator=generator) * LOCKED_START_NOISE
            theta = wrap_phase(self.start_pattern + theta[:, :1] + noise)
        return torch.cat([r, theta], dim=-1)

    def mirror_state(self, state: torch.Tensor) -> torch.Tensor:
        """Left-right mirror image of CPG states (mlpcpg.symmetry; not from the paper): every
        oscillator takes its mirror joint's r and theta, and a hip roll's theta is shifted by pi,
        so that its oscillation r cos(theta), like its joint, changes sign: psi then mirrors as
        the action does. Under the `mirror-trot` prior eq. 1-2 commute with this map."""
        r, theta = STATE_SWAP(state).split(N_OSC, dim=-1)
        return torch.cat([r, wrap_phase(theta + self.mirror_phase_shift)], dim=-1)

    def feedback_terms(self, obs: torch.Tensor, state: torch.Tensor) -> dict[str, torch.Tensor]:
        """The MLP's bounded outputs f [Hz], kappa, xi [rad/s], chi and log sigma, and its raw
        outputs before their tanh (`pre_squash`)."""
        x = torch.cat([obs * self.obs_scale, self.state_features(state)], dim=-1)
        pre_squash = self.feedback(x)
        out = torch.addcmul(self.output_centre, self.output_half_range, torch.tanh(pre_squash))
        terms = dict(zip([name for name, _ in OUTPUT_GROUPS],
                         out.split([size for _, size in OUTPUT_GROUPS], dim=-1), strict=True))
        if self.fixed_frequency is not None:
            terms["frequency"] = torch.full_like(terms["frequency"], self.fixed_frequency)
        terms["pre_squash"] = pre_squash
        return terms

    def forward(self, obs: torch.Tensor, state: torch.Tensor) -> ActorOutput:
        fb = self.feedback_terms(obs, state)
        r, theta = state.split(N_OSC, dim=-1)
        r_new, theta_new, psi = hopf_step(
            r, theta, fb["frequency"], fb["kappa"], fb["xi"], fb["chi"],
            self.coupling, self.phase_bias, self.amplitude, self.offset, self.constants,
        )
        return ActorOutput(
            mean=psi, log_std=fb["log_std"],
            next_state=torch.cat([r_new, wrap_phase(theta_new)], dim=-1),
            frequency=fb["frequency"], setpoint=fb["chi"], pre_squash=fb["pre_squash"],
        )
