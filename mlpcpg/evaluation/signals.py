"""Gait measurements from sampled signals: step frequency, duty factor, stride length, CoT.

Everything here is a pure function of arrays sampled at the policy rate (25 Hz), so each can be
checked on synthetic signals with known answers.

Step frequency is the stride frequency (cycles of one leg per second, the quantity the CPG
frequency f sets). It is measured by time-frequency analysis (`scipy.signal.spectrogram`,
Hann window, mean removed per window, zero-padded to `NFFT` bins) of the four foot-contact
signals (1 = stance, 0 = swing): their power spectra are summed over legs and the peak in
`FREQUENCY_BAND` is refined by parabolic interpolation. A signal with no modulation in a
window (a foot that never lifts) gives NaN.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

G = 9.81  # [m/s^2]
NFFT = 1024  # spectrogram FFT length (zero padding): 25 Hz / 1024 = 0.024 Hz bins
FREQUENCY_BAND = (0.3, 6.0)  # [Hz] where a stride frequency is searched
MIN_PEAK_POWER = 1e-9  # below this summed power a window counts as unmodulated


def _spectrogram(signals: np.ndarray, fs: float, window_s: float,
                 sliding: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Summed spectrogram of `signals` (n_signals, n_samples): (freqs [Hz], times [s], power)."""
    x = np.atleast_2d(np.asarray(signals, dtype=float))
    nperseg = min(max(round(window_s * fs), 2), x.shape[1])
    noverlap = nperseg - 1 if sliding else nperseg // 2
    freqs, times, power = signal.spectrogram(
        x, fs=fs, window="hann", nperseg=nperseg, noverlap=noverlap,
        nfft=max(NFFT, nperseg), detrend="constant", scaling="spectrum", axis=-1,
    )
    return freqs, times, power.sum(axis=0)


def _peak_frequency(freqs: np.ndarray, power: np.ndarray) -> float:
    """Peak of one power spectrum inside FREQUENCY_BAND [Hz], parabola-refined; NaN if flat."""
    band = np.flatnonzero((freqs >= FREQUENCY_BAND[0]) & (freqs <= FREQUENCY_BAND[1]))
    k = band[np.argmax(power[band])]
    if power[k] <= MIN_PEAK_POWER:
        return float("nan")
    if 0 < k < len(freqs) - 1:
        left, mid, right = power[k - 1], power[k], power[k + 1]
        curvature = left - 2 * mid + right
        if curvature < 0:
            shift = 0.5 * (left - right) / curvature
            return float(freqs[k] + shift * (freqs[1] - freqs[0]))
    return float(freqs[k])


def step_frequency(contacts: np.ndarray, fs: float, window_s: float = 4.0) -> float:
    """Stride frequency [Hz] of a steady gait: the peak of the time-averaged spectrogram.

    contacts: (n_samples, n_legs) booleans or 0/1, sampled at `fs` [Hz]. The window is cut to
    the signal length when the signal is shorter. NaN for fewer than 4 samples.
    """
    x = np.asarray(contacts, dtype=float)
    if x.shape[0] < 4:
        return float("nan")
    freqs, _, power = _spectrogram(x.T, fs, window_s, sliding=False)
    return _peak_frequency(freqs, power.mean(axis=-1))


def sliding_step_frequency(contacts: np.ndarray, fs: float, window_s: float = 2.0) -> np.ndarray:
    """Stride frequency [Hz] per sample from a sliding window (one window per sample).

    Each window's peak is assigned to the window centre and interpolated onto the samples;
    samples closer than half a window to either end are NaN.
    """
    x = np.asarray(contacts, dtype=float)
    n = x.shape[0]
    if n < max(round(window_s * fs), 4):
        return np.full(n, np.nan)
    freqs, times, power = _spectrogram(x.T, fs, window_s, sliding=True)
    peaks = np.array([_peak_frequency(freqs, power[:, i]) for i in range(power.shape[1])])
    return np.interp(np.arange(n) / fs, times, peaks, left=np.nan, right=np.nan)


def duty_factors(contacts: np.ndarray) -> np.ndarray:
    """Stance fraction per leg: contacts (n_samples, n_legs) -> (n_legs,); NaN if empty."""
    x = np.asarray(contacts, dtype=float)
    return x.mean(axis=0) if len(x) else np.full(x.shape[1], np.nan)


def touchdowns(contact: np.ndarray) -> np.ndarray:
    """Sample indices where one foot's contact switches from swing to stance."""
    c = np.asarray(contact, dtype=bool)
    return np.flatnonzero(~c[:-1] & c[1:]) + 1


def stride_length(contacts: np.ndarray, foot_xy: np.ndarray) -> float:
    """Mean planar distance [m] between successive touchdowns of the same foot, over all legs.

    contacts: (n_samples, n_legs); foot_xy: (n_samples, n_legs, 2) world foot positions [m].
    The foot position at the touchdown sample is taken as the footprint. NaN if no leg has
    two touchdowns.
    """
    lengths: list[float] = []
    for leg in range(np.shape(contacts)[1]):
        prints = foot_xy[touchdowns(contacts[:, leg]), leg]
        lengths += np.linalg.norm(np.diff(prints, axis=0), axis=1).tolist()
    return float(np.mean(lengths)) if lengths else float("nan")


def path_length(x: np.ndarray, y: np.ndarray) -> float:
    """Planar length [m] of a sampled path."""
    return float(np.hypot(np.diff(x), np.diff(y)).sum())


def cost_of_transport(energy_j: float, mass_kg: float, distance_m: float) -> float:
    """CoT = E / (m g d): mechanical energy E = sum_j |tau_j qdot_j| dt [J] over mass m [kg]
    times g times distance d [m]; dimensionless. NaN when the robot did not move."""
    if not distance_m > 0:
        return float("nan")
    return float(energy_j / (mass_kg * G * distance_m))


def rms(values: np.ndarray) -> float:
    """Root mean square; NaN for no values. For vectors (n, k) the norm of each row is used."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return float("nan")
    squares = (v**2).sum(axis=1) if v.ndim == 2 else v**2
    return float(np.sqrt(squares.mean()))
