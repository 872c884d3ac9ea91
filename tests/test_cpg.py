"""Eq. 1-2 against hand-computed values, and the behaviour of Fig. 2."""

import math

import torch

from mlpcpg.cpg import CPGConstants, hopf_step, wrap_phase


def _two_oscillators(xi=(0.0, 0.0), kappa=(0.0, 0.0), eta=(0.0, 0.0), phi=0.0, eps=6.0):
    coupling = torch.tensor([[0.0, eps], [eps, 0.0]])
    phase_bias = torch.tensor([[0.0, phi], [-phi, 0.0]])
    return dict(kappa=torch.tensor(kappa), xi=torch.tensor(xi), chi=torch.zeros(2),
                coupling=coupling, phase_bias=phase_bias, amplitude=torch.tensor(eta),
                offset=torch.zeros(2))


def test_one_step_matches_hand_computation():
    # theta_dot_0 = 2 pi 1 + 2 sin(1.0 - 0.2 - 0.3) + 0.5 = 6.2832 + 0.9589 + 0.5
    # r_dot_0 = 12 * 0.5 * ((0.8 + 0.1)^2 - 0.25) = 3.36
    r = torch.tensor([0.5, 0.7])
    theta = torch.tensor([0.2, 1.0])
    args = dict(
        frequency=torch.tensor([1.0]), kappa=torch.tensor([0.1, 0.0]),
        xi=torch.tensor([0.5, 0.0]), chi=torch.tensor([0.05, 0.0]),
        coupling=torch.tensor([[0.0, 2.0], [0.0, 0.0]]),
        phase_bias=torch.tensor([[0.0, 0.3], [0.0, 0.0]]),
        amplitude=torch.tensor([0.8, 0.8]), offset=torch.tensor([0.28, -0.1]),
    )
    r_new, theta_new, psi = hopf_step(r, theta, **args)
    theta_dot0 = 2 * math.pi + 2 * math.sin(1.0 - 0.2 - 0.3) + 0.5
    r_new0 = 0.5 + 0.04 * 12 * 0.5 * (0.9**2 - 0.25)
    theta_new0 = 0.2 + 0.04 * theta_dot0
    assert math.isclose(theta_new[0].item(), theta_new0, rel_tol=1e-6)
    assert math.isclose(r_new[0].item(), r_new0, rel_tol=1e-6)
    assert math.isclose(psi[0].item(), r_new0 * math.cos(theta_new0) + 0.05 + 0.28, rel_tol=1e-6)
    # oscillator 1: no coupling input, r_dot = 12 * 0.7 * (0.64 - 0.49)
    assert math.isclose(r_new[1].item(), 0.7 + 0.04 * 12 * 0.7 * 0.15, rel_tol=1e-6)
    assert math.isclose(theta_new[1].item(), 1.0 + 0.04 * 2 * math.pi, rel_tol=1e-6)


def _simulate(steps, **kw):
    constants = CPGConstants(dt=0.01, gamma=5.0)
    args = _two_oscillators(**kw)
    r, theta = torch.tensor([0.1, 0.1]), torch.tensor([0.0, 2.0])
    for _ in range(steps):
        r, theta, _ = hopf_step(r, theta, torch.tensor([1.0]), **args, constants=constants)
    return r, theta


def test_phases_lock_to_the_bias():
    _, theta = _simulate(500, phi=math.pi / 2, eta=(1.0, 1.0))
    # Steady state: theta_1 - theta_0 = phi_01
    diff = wrap_phase(theta[1] - theta[0]).item()
    assert abs(diff - math.pi / 2) < 1e-3


def test_amplitude_converges_to_eta_plus_kappa():
    r, _ = _simulate(800, eta=(0.0, 0.0), kappa=(0.5, 1.0))
    assert torch.allclose(r, torch.tensor([0.5, 1.0]), atol=1e-3)


def test_xi_shifts_phase_and_kappa_shifts_amplitude():
    # Fig. 2A: a constant xi on one oscillator against coupling 6 settles at a phase offset
    # with sin(offset) = xi / (2 eps) (the coupling must cancel the extra speed).
    _, theta = _simulate(1000, eta=(1.0, 1.0), xi=(3.0, 0.0))
    offset = wrap_phase(theta[0] - theta[1]).item()
    assert abs(math.sin(offset) - 3.0 / 12.0) < 1e-3
    r_small, _ = _simulate(800, eta=(0.5, 0.5))
    r_big, _ = _simulate(800, eta=(0.5, 0.5), kappa=(0.3, 0.3))
    assert torch.allclose(r_big - r_small, torch.tensor([0.3, 0.3]), atol=1e-3)


def test_amplitude_clamped_for_stability():
    # gamma dt = 0.48 as in Table II; a too-large target must not blow up r.
    r = torch.tensor([1.9])
    for _ in range(50):
        r, _, _ = hopf_step(r, torch.zeros(1), torch.tensor([1.0]), torch.tensor([2.0]),
                            torch.zeros(1), torch.zeros(1), torch.zeros(1, 1), torch.zeros(1, 1),
                            torch.tensor([0.8]), torch.zeros(1))
        assert 0.0 <= r.item() <= CPGConstants().max_amplitude


def test_an_oscillator_switched_off_by_an_overshoot_recovers():
    # Regression: from the overshoot trained policies reach (r = 1.5), a target amplitude of 0
    # takes one Euler step below 0 (1.5 - 0.48 * 1.5 * 2.25 < 0); a clamp at 0 then kept r = 0
    # for good, since dr/dt is proportional to r. Hold eta + kappa = 0 for 1 s (25 steps of
    # 0.04 s), then 0.8: r stays positive and is within 5 % of 0.8 within 1 s of the change.
    def step(r, target):
        r, _, _ = hopf_step(r, torch.zeros(1), torch.tensor([1.5]), torch.tensor([target]),
                            torch.zeros(1), torch.zeros(1), torch.zeros(1, 1), torch.zeros(1, 1),
                            torch.zeros(1), torch.zeros(1))
        return r

    r = torch.tensor([1.5])
    for _ in range(25):
        r = step(r, 0.0)
        assert r.item() > 0.0
    history = []
    for _ in range(25):
        r = step(r, 0.8)
        assert r.item() > 0.0
        history.append(r.item())
    assert abs(history[-1] - 0.8) < 0.05 * 0.8
    settled = next(i for i, v in enumerate(history) if abs(v - 0.8) < 0.04)
    assert all(abs(v - 0.8) < 0.04 for v in history[settled:])
