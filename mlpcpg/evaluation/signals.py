"""Gait measurements from sampled signals: step frequency, duty factor, stride length, CoT.

Everything here is a pure function of arrays sampled at the policy rate (25 Hz), so each can be
checked on synthetic signals with known answers.

Step frequency is the stride frequency (cycles of one leg per second, the quantity the CPG
frequency f sets), measured from the four foot-contact signals (1 = stance, 0 = swing):
1. bounces are removed: a swing shorter than `MIN_SWING_S` (a foot chattering on the ground,
   not a step) counts as stance;
2. the touchdown rate is counted: per leg with at least `MIN_TOUCHDOWNS` touchdowns, touchdowns
   per second between its first and last touchdown; the median over those legs;
3. time-frequency analysis (`scipy.signal.spectrogram`, Hann window, mean removed per window,
   zero-padded to `NFFT` bins) sums the legs' power spectra, and the peak is searched within
   `TOUCHDOWN_TOLERANCE` of the touchdown rate (inside `FREQUENCY_BAND`), then refined by
   parabolic interpolation.
Irregular real gaits put broadband power at low frequencies: a peak searched over the whole band
lands at its bottom edge (0.3 Hz on the baseline's sweep, whose feet touch down 2.1-2.3 times a
second), which the touchdown count rules out. The estimate is NaN, with the reason given, when a
leg hardly steps, when the spectrum has no local peak near the touchdown rate (the maximum sits
on the edge of the searched window), or when the peak is below `MIN_PROMINENCE` times the median
power of the band (a flat spectrum: no dominant rhythm).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

G = 9.81  # [m/s^2]
NFFT = 1024  # spectrogram FFT length (zero padding): 25 Hz / 1024 = 0.024 Hz bins
FREQUENCY_BAND = (0.3, 6.0)  # [Hz] where a stride frequency is searched
MIN_PEAK_POWER = 1e-9  # below this summed power a window counts as unmodulated
MIN_SWING_S = 0.1  # [s] a shorter swing is a bounce: the foot did not step
MIN_TOUCHDOWNS = 3  # per leg, for a touchdown rate
TOUCHDOWN_TOLERANCE = 0.3  # the peak is searched in [rate / (1 + tol), rate * (1 + tol)]
MIN_PROMINENCE = 2.0  # peak power over the band's median power; below it the rhythm is unclear


@dataclass(frozen=True)
class FrequencyEstimate:
    """A measured stride frequency [Hz] (NaN when unreliable, `reason` then says why; empty
    when the value is finite) and the touchdown rate [Hz] it was checked against."""

    value: float
    reason: str
    touchdown_rate: float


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


def without_bounces(contacts: np.ndarray, fs: float) -> np.ndarray:
    """Contacts (n_samples, n_legs) with every swing shorter than MIN_SWING_S, between two
    stances, counted as stance."""
    x = np.array(contacts, dtype=bool)
    for leg in range(x.shape[1]):
        edges = np.diff(x[:, leg].astype(int))
        lifts, lands = np.flatnonzero(edges == -1) + 1, np.flatnonzero(edges == 1) + 1
        for lift in lifts:
            land = lands[lands > lift]
            if land.size and (land[0] - lift) / fs < MIN_SWING_S:
                x[lift:land[0], leg] = True
    return x


def touchdown_rate(contacts: np.ndarray, fs: float) -> float:
    """Median over legs of the touchdowns per second [Hz] between a leg's first and last
    touchdown; legs with fewer than MIN_TOUCHDOWNS touchdowns are left out (NaN if all are)."""
    rates = []
    for leg in range(np.shape(contacts)[1]):
        down = touchdowns(contacts[:, leg])
        if down.size >= MIN_TOUCHDOWNS:
            rates.append((down.size - 1) * fs / (down[-1] - down[0]))
    return float(np.median(rates)) if rates else float("nan")


def _peak_near(freqs: np.ndarray, power: np.ndarray, rate: float) -> tuple[float, str]:
    """(peak [Hz], "") of one power spectrum near the touchdown `rate`, parabola-refined, or
    (NaN, reason)."""
    if not np.isfinite(rate):
        return float("nan"), f"fewer than {MIN_TOUCHDOWNS} touchdowns on every leg"
    in_band = (freqs >= FREQUENCY_BAND[0]) & (freqs <= FREQUENCY_BAND[1])
    low, high = rate / (1 + TOUCHDOWN_TOLERANCE), rate * (1 + TOUCHDOWN_TOLERANCE)
    window = np.flatnonzero(in_band & (freqs >= low) & (freqs <= high))
    if window.size < 3:
        return float("nan"), f"touchdown rate {rate:.2f} Hz outside the searched band"
    k = window[np.argmax(power[window])]
    if power[k] <= MIN_PEAK_POWER:
        return float("nan"), "no modulation of the contacts"
    if k in (window[0], window[-1]):
        return float("nan"), (f"no spectral peak near the touchdown rate {rate:.2f} Hz "
                              f"(maximum on the edge of {low:.2f}-{high:.2f} Hz)")
    prominence = power[k] / np.median(power[in_band])
    if prominence < MIN_PROMINENCE:
        return float("nan"), (f"low prominence: peak {prominence:.1f} x the median power "
                              f"(< {MIN_PROMINENCE:g})")
    left, mid, right = power[k - 1], power[k], power[k + 1]
    curvature = left - 2 * mid + right
    shift = 0.5 * (left - right) / curvature if curvature < 0 else 0.0
    return float(freqs[k] + shift * (freqs[1] - freqs[0])), ""


def step_frequency_estimate(contacts: np.ndarray, fs: float,
                            window_s: float = 4.0) -> FrequencyEstimate:
    """Stride frequency of a steady gait: the peak of the time-averaged spectrogram near the
    touchdown rate (module docstring), with the reason when it is NaN.

    contacts: (n_samples, n_legs) booleans or 0/1, sampled at `fs` [Hz]. The window is cut to
    the signal length when the signal is shorter.
    """
    x = np.asarray(contacts, dtype=bool)
    if x.shape[0] < 4:
        return FrequencyEstimate(float("nan"), f"only {x.shape[0]} samples", float("nan"))
    x = without_bounces(x, fs)
    rate = touchdown_rate(x, fs)
    freqs, _, power = _spectrogram(x.T, fs, window_s, sliding=False)
    value, reason = _peak_near(freqs, power.mean(axis=-1), rate)
    return FrequencyEstimate(value, reason, rate)


def step_frequency(contacts: np.ndarray, fs: float, window_s: float = 4.0) -> float:
    """Stride frequency [Hz] of a steady gait (`step_frequency_estimate`), NaN if unreliable."""
    return step_frequency_estimate(contacts, fs, window_s).value


def sliding_step_frequency(contacts: np.ndarray, fs: float, window_s: float = 2.0) -> np.ndarray:
    """Stride frequency [Hz] per sample from a sliding window (one window per sample), each
    window measured as `step_frequency_estimate` does (NaN where unreliable).

    Each window's peak is assigned to the window centre and interpolated onto the samples;
    samples closer than half a window to either end are NaN.
    """
    x = np.asarray(contacts, dtype=bool)
    n = x.shape[0]
    if n < max(round(window_s * fs), 4):
        return np.full(n, np.nan)
    size = round(window_s * fs)  # the spectrogram's segment: window i is samples i..i+size-1
    x = without_bounces(x, fs)
    freqs, times, power = _spectrogram(x.T, fs, window_s, sliding=True)
    peaks = np.array([_peak_near(freqs, power[:, i], touchdown_rate(x[i:i + size], fs))[0]
                      for i in range(power.shape[1])])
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
