"""Across-seed estimates: IQM and mean with 95 % stratified-bootstrap confidence intervals;
and the Wilson score interval of one policy's rate over its episodes (`wilson_interval`).

IQM is the interquartile mean (25 % trimmed mean, `scipy.stats.trim_mean`), as in rliable
(Agarwal et al. 2021). Scores come as strata (e.g. one per robustness scenario), each holding one
value per seed; the stratified bootstrap resamples seeds within every stratum independently
(`scipy.stats.bootstrap` with one sample per stratum, paired=False) and recomputes the statistic
over the pooled resample. Percentile intervals, `N_RESAMPLES` resamples, fixed `RANDOM_STATE`.
A stratum needs at least 2 finite values for an interval; otherwise the interval is NaN.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from numbers import Integral

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
N_RESAMPLES = 2000
RANDOM_STATE = 0


def iqm(values: np.ndarray, axis: int = -1) -> np.ndarray | float:
    """Interquartile mean along `axis`."""
    return stats.trim_mean(values, 0.25, axis=axis)


def mean(values: np.ndarray, axis: int = -1) -> np.ndarray | float:
    return np.mean(values, axis=axis)


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its 95 % confidence interval and the data size behind it."""

    value: float
    ci_low: float
    ci_high: float
    n: int  # finite values per stratum (the smallest stratum)

    def format(self, digits: int = 3) -> str:
        if not np.isfinite(self.value):
            return "n/a"
        if not np.isfinite(self.ci_low):
            return f"{self.value:.{digits}g}"
        return f"{self.value:.{digits}g} [{self.ci_low:.{digits}g}, {self.ci_high:.{digits}g}]"


def _finite(strata: Sequence[np.ndarray]) -> list[np.ndarray]:
    kept = [np.asarray(s, dtype=float) for s in strata]
    return [s[np.isfinite(s)] for s in kept]


def estimate(strata: Sequence[np.ndarray], statistic: Callable = iqm) -> Estimate:
    """`statistic` of the pooled strata with a stratified-bootstrap interval."""
    samples = [s for s in _finite(strata) if s.size]
    if not samples:
        return Estimate(float("nan"), float("nan"), float("nan"), 0)
    n = min(s.size for s in samples)
    value = float(statistic(np.concatenate(samples)))
    if n < 2:
        return Estimate(value, float("nan"), float("nan"), n)

    def pooled(*resampled: np.ndarray, axis: int = -1) -> np.ndarray:
        return statistic(np.concatenate(resampled, axis=axis), axis=axis)

    return _interval(samples, pooled, value, n)


def difference(group_a: Sequence[np.ndarray], group_b: Sequence[np.ndarray],
               statistic: Callable = mean) -> Estimate:
    """Mean over group A's members of `statistic` minus the same over group B, each member
    (e.g. a configuration's per-seed values) a stratum resampled on its own."""
    a, b = _finite(group_a), _finite(group_b)
    if not a or not b or any(s.size == 0 for s in a + b):
        return Estimate(float("nan"), float("nan"), float("nan"), 0)
    n = min(s.size for s in a + b)

    def diff(*resampled: np.ndarray, axis: int = -1) -> np.ndarray:
        first = [statistic(s, axis=axis) for s in resampled[:len(a)]]
        second = [statistic(s, axis=axis) for s in resampled[len(a):]]
        return np.mean(first, axis=0) - np.mean(second, axis=0)

    value = float(diff(*a, *b))
    if n < 2:
        return Estimate(value, float("nan"), float("nan"), n)
    return _interval(a + b, diff, value, n)


def _interval(samples: list[np.ndarray], statistic: Callable, value: float,
              n: int) -> Estimate:
    if all(np.ptp(s) == 0 for s in samples):  # no spread: every resample gives the estimate
        return Estimate(value, value, value, n)
    result = stats.bootstrap(
        samples, statistic, n_resamples=N_RESAMPLES, confidence_level=CONFIDENCE,
        method="percentile", paired=False, vectorized=True, random_state=RANDOM_STATE,
    )
    low, high = result.confidence_interval
    return Estimate(value, float(low), float(high), n)


def wilson_interval(successes: int, trials: int,
                    confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval (Wilson 1927) of a rate of `successes` in `trials`
    independent episodes, as (low, high) fractions in [0, 1]: the rates p whose binomial
    z-test at `confidence` accepts the observed rate. Unlike the normal (Wald) interval it
    keeps its coverage near 0 and 1 and does not collapse there (9/10 -> [0.596, 0.982],
    10/10 -> [0.722, 1]). ValueError naming the argument for a count that is not a whole
    number, no trials, more successes than trials, or a confidence outside (0, 1)."""
    for name, value in (("successes", successes), ("trials", trials)):
        if not isinstance(value, Integral) or isinstance(value, bool):
            raise ValueError(f"wilson_interval: {name} must be a whole number, got {value!r}")
    if trials < 1:
        raise ValueError(f"wilson_interval: trials must be >= 1, got {trials}")
    if not 0 <= successes <= trials:
        raise ValueError(f"wilson_interval: successes must be in [0, trials = {trials}], "
                         f"got {successes}")
    if not 0 < confidence < 1:
        raise ValueError(f"wilson_interval: confidence must be in (0, 1), got {confidence}")
    successes, trials = int(successes), int(trials)  # numpy counts too
    z = float(stats.norm.ppf(0.5 + confidence / 2))
    rate, shrink = successes / trials, 1 + z * z / trials
    centre = (rate + z * z / (2 * trials)) / shrink
    half = z / shrink * math.sqrt(rate * (1 - rate) / trials + z * z / (4 * trials * trials))
    return (0.0 if successes == 0 else centre - half,
            1.0 if successes == trials else centre + half)


def format_rate(successes: int, trials: int) -> str:
    """A rate with its Wilson 95 % interval, e.g. "9/10 [0.60, 0.98]"."""
    low, high = wilson_interval(successes, trials)
    return f"{successes}/{trials} [{low:.2f}, {high:.2f}]"
