"""Low-pass Butterworth filters (scipy.signal design) in state-space form.

Two uses in the environment (section III-F of the paper):

* the observation filter, 10 Hz cut-off, runs once per policy step (25 Hz);
* the target-joint-angle filter, 5 Hz cut-off, runs at the 1 kHz physics rate inside the PD
  loop. The policy's target is held for the 40 physics steps of one action, so the filter's 40
  outputs are computed in one closed-form matrix product (`hold_response`), which is exactly
  what 40 sequential filter steps would give.
"""

from __future__ import annotations

import numpy as np
from scipy import signal


class ButterworthFilter:
    """A digital Butterworth low-pass filter applied independently to each channel.

    Args:
        cutoff_hz: cut-off frequency [Hz].
        sample_rate_hz: rate at which `step` is called [Hz].
        channels: number of independent signals filtered.
        order: filter order.
    """

    def __init__(self, cutoff_hz: float, sample_rate_hz: float, channels: int, order: int = 2):
        if not 0.0 < cutoff_hz < sample_rate_hz / 2:
            raise ValueError(
                f"cutoff_hz must be in (0, {sample_rate_hz / 2}) (Nyquist), got {cutoff_hz}"
            )
        self.cutoff_hz = cutoff_hz
        b, a = signal.butter(order, cutoff_hz, fs=sample_rate_hz)
        a_mat, b_mat, c_mat, d_mat = signal.tf2ss(b, a)
        self.a, self.b = a_mat, b_mat[:, 0]
        self.c, self.d = c_mat[0], float(d_mat[0, 0])
        self.state = np.zeros((a_mat.shape[0], channels))
        # Steady state for a constant input u: x = (I - A)^-1 B u.
        self._steady = np.linalg.solve(np.eye(a_mat.shape[0]) - self.a, self.b)
        self._hold_cache: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}

    def reset(self, value: np.ndarray) -> None:
        """Put the filter in steady state at `value` (shape (channels,))."""
        self.state = np.outer(self._steady, value)

    def step(self, value: np.ndarray) -> np.ndarray:
        """Filter one sample of every channel; returns the filtered sample."""
        out = self.c @ self.state + self.d * value
        self.state = self.a @ self.state + np.outer(self.b, value)
        return out

    def readout(self) -> np.ndarray:
        """The filter's state in units of its input, shape (order, channels): each state
        variable divided by its value at rest under a unit input, so a filter at rest at u
        reads u in every row. It is the whole state (the future outputs follow from it and the
        inputs). In scipy's controller form the rows are the last outputs of the filter's
        all-pole stage, newest first; the filter's output is their moving average with the
        newest input, b (1, 2, 1) / sum(b) for order 2: the readout leads the output by about
        one sample."""
        return self.state / self._steady[:, None]

    def hold_response(self, value: np.ndarray, steps: int) -> np.ndarray:
        """Outputs for `steps` samples of the constant input `value`, shape (steps, channels).

        Advances the filter state by `steps` samples, as `steps` calls to `step` would.
        """
        if steps not in self._hold_cache:
            n = self.a.shape[0]
            powers = [np.eye(n)]
            for _ in range(steps):
                powers.append(self.a @ powers[-1])
            # y_k = C A^k x0 + (C sum_{j<k} A^j B + D) u
            free = np.stack([self.c @ p for p in powers[:steps]])  # (steps, n)
            sums = np.cumsum([np.zeros(n)] + [p @ self.b for p in powers[: steps - 1]], axis=0)
            forced = sums @ self.c + self.d  # (steps,)
            state_free = powers[steps]
            state_forced = sum(p @ self.b for p in powers[:steps])
            self._hold_cache[steps] = (free, forced, state_free, state_forced)
        free, forced, state_free, state_forced = self._hold_cache[steps]
        out = free @ self.state + np.outer(forced, value)
        self.state = state_free @ self.state + np.outer(state_forced, value)
        return out


def ramped_cutoff(start_hz: float, final_hz: float, ramp_steps: int, step: int) -> float:
    """[Hz] A cut-off that moves geometrically from `start_hz` at step 0 to `final_hz` at
    `ramp_steps` and stays there: start_hz * (final_hz / start_hz) ** min(step / ramp_steps, 1)
    (halfway, 20 -> 5 Hz passes 10 Hz)."""
    progress = min(step / ramp_steps, 1.0)
    return float(start_hz * (final_hz / start_hz) ** progress)
