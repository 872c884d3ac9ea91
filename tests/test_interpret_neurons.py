"""Per-neuron readings of the MLP-CPG at one state."""

import math

import numpy as np
import torch
from helpers import neuron_readings

from mlpcpg.contract import OBS_DIM
from mlpcpg.policies.mlp_cpg import MLPCPGActor
from mlpcpg.settings.actor_bounds import INITIAL_AMPLITUDE


def test_uncoupled_neurons_run_at_the_intrinsic_frequency():
    torch.manual_seed(0)
    actor = MLPCPGActor(OBS_DIM, fixed_frequency=1.5)
    with torch.no_grad():  # no xi feedback: the neuron frequency is f alone
        actor.feedback[-1].weight[1 + 12 : 1 + 24].zero_()
        actor.feedback[-1].bias[1 + 12 : 1 + 24].zero_()
    state = actor.initial_state(1, torch.Generator().manual_seed(0))[0].numpy()
    table = neuron_readings(actor, np.zeros(OBS_DIM), state)
    assert len(table) == 12 and table["joint"].iloc[1] == "FL_hip_pitch"
    assert np.allclose(table["frequency"], 1.5, atol=1e-4)
    initial = INITIAL_AMPLITUDE
    assert np.allclose(table["target_amplitude"].iloc[[1, 2]], initial, atol=1e-3)


def test_coupling_shows_in_the_neuron_frequency():
    actor = MLPCPGActor(OBS_DIM, fixed_frequency=1.0)
    with torch.no_grad():
        actor.feedback[-1].weight.zero_()
        actor.feedback[-1].bias[1 + 12 : 1 + 24].zero_()
        actor.coupling[0, 1] = 2.0
    state = np.zeros(24)
    state[12 + 1] = math.pi / 2  # theta_1 - theta_0 = pi / 2: sin = 1
    table = neuron_readings(actor, np.zeros(OBS_DIM), state)
    assert math.isclose(table["frequency"].iloc[0], 1.0 + 2.0 / (2 * math.pi), rel_tol=1e-4)
