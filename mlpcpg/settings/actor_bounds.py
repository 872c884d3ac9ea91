"""The MLP-CPG actor's amplitude bounds and option vocabularies (mlpcpg.policies.mlp_cpg explains
each), without torch: training settings and the command line name them at import."""

from __future__ import annotations

import math

AMPLITUDE_PER_LEG = (0.0, 0.8, 0.8)  # eta of Table II (hip roll, hip pitch, knee)
KAPPA_RANGE = (-0.8, 0.6)  # bound of the amplitude feedback kappa
XI_BOUND = 2 * math.pi  # [rad/s] default bound of the phase feedback xi
INITIAL_FREQUENCY = 1.5  # [Hz] f of the untrained actor: the centre of the paper's [0, 3] Hz
MAX_FREQUENCY = 3.0  # [Hz] the paper's cap on the learned f
INITIAL_AMPLITUDE = 0.2  # hip pitch and knee target amplitude eta + kappa at initialisation
#: Open interval of initial amplitudes: eta (0.8) plus the kappa range.
INITIAL_AMPLITUDE_RANGE = (AMPLITUDE_PER_LEG[1] + KAPPA_RANGE[0],
                           AMPLITUDE_PER_LEG[1] + KAPPA_RANGE[1])
#: main's last commit with the options of the experiments abandoned in the walking campaign
#: (issue 30): a run or actor that used one is re-made there (docs/campaign.md lists each
#: option with the committed runs that used it; mlpcpg.settings.train_config.RETIRED_KEYS).
PRUNED_AT = "0f32215"
CPG_INITS = ("zero", "mirror-trot")  # initial coupling and phase bias of a new run
#: Initial coupling and phase bias no new run uses (mlpcpg.settings.train_config.RETIRED_VALUES) but
#: committed policies were built with: the actor still accepts them, so that they load and
#: evaluate as trained (`trot`: 15 runs under results/reference/, docs/campaign.md).
LOADABLE_CPG_INITS = (*CPG_INITS, "trot")
CPG_STARTS = ("paper", "locked")  # initial CPG state of an episode


def check_initial_amplitude(value: float, name: str = "initial_amplitude") -> None:
    """Refuse an initial amplitude outside the open INITIAL_AMPLITUDE_RANGE."""
    low, high = INITIAL_AMPLITUDE_RANGE
    if isinstance(value, bool) or not isinstance(value, int | float) or \
            not (math.isfinite(value) and low < value < high):
        raise ValueError(f"{name} must be a number in ({low:g}, {high:g}) (eta + the kappa "
                         f"range), got {value!r}")
