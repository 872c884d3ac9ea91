"""Verdicts on the section IV claims, computed from the per-seed metrics (never hand-written).

Each claim is a test on 95 % stratified-bootstrap intervals (statistics.py) of per-seed
metrics (metrics.py):
* a threshold claim holds for a set of configurations and metrics: `reproduced` when every
  interval lies above the threshold, `not reproduced` when some interval lies below it;
* a difference claim compares two groups of configurations: `reproduced` when the interval of
  (mean of group A) - (mean of group B) lies above 0, `not reproduced` when it lies below 0.
Anything else is `inconclusive`, and so is every claim whose data are too few: a required
configuration or metric missing, or fewer than MIN_SEEDS seeds with a finite value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from mlpcpg.evaluation import statistics
from mlpcpg.evaluation.robustness import SCENARIOS
from mlpcpg.evaluation.schema import CLAIMS_COLUMNS

REPRODUCED, NOT_REPRODUCED, INCONCLUSIVE = "reproduced", "not reproduced", "inconclusive"
MIN_SEEDS = 3
FIXED = ("fixed-1.5hz", "fixed-3hz")
ADAPTIVE = ("adaptive-curve", "adaptive-free")
CPG_CONFIGURATIONS = FIXED + ADAPTIVE  # "all four configurations" of the paper
TRACKING_TOLERANCE = 0.5  # [m/s] a shortfall above this at 4 m/s is a failure to track
PASS_RATE = 0.8  # success rate at which a robustness test counts as passed


def _values(per_seed: pd.DataFrame, configuration: str, metric: str) -> np.ndarray:
    rows = per_seed[(per_seed["configuration"] == configuration)
                    & (per_seed["metric"] == metric)]
    values = rows["value"].to_numpy(dtype=float)
    return values[np.isfinite(values)]


def _too_few(per_seed: pd.DataFrame, items: list[tuple[str, str]]) -> list[str]:
    """Evidence lines for (configuration, metric) items with fewer than MIN_SEEDS seeds."""
    return [f"{c} {m}: {len(_values(per_seed, c, m))} seed(s), need {MIN_SEEDS}"
            for c, m in items if len(_values(per_seed, c, m)) < MIN_SEEDS]


@dataclass(frozen=True)
class ThresholdClaim:
    """IQM of every (configuration, metric) above `threshold` (>= when `inclusive`)."""

    claim: str
    configurations: tuple[str, ...]
    metrics: tuple[str, ...]
    threshold: float
    inclusive: bool = False

    @property
    def criterion(self) -> str:
        sign = ">=" if self.inclusive else ">"
        return f"IQM 95% CI above the threshold: CI low {sign} {self.threshold:g} for every item"

    def judge(self, per_seed: pd.DataFrame) -> tuple[str, str]:
        items = [(c, m) for c in self.configurations for m in self.metrics]
        missing = _too_few(per_seed, items)
        if missing:
            return "; ".join(missing), INCONCLUSIVE
        lines, above, below = [], [], []
        for c, m in items:
            est = statistics.estimate([_values(per_seed, c, m)], statistics.iqm)
            lines.append(f"{c} {m}: IQM {est.format()} (n={est.n})")
            t = self.threshold
            above.append(est.ci_low >= t if self.inclusive else est.ci_low > t)
            below.append(est.ci_high < t if self.inclusive else est.ci_high <= t)
        verdict = REPRODUCED if all(above) else NOT_REPRODUCED if any(below) else INCONCLUSIVE
        return "; ".join(lines), verdict


@dataclass(frozen=True)
class DifferenceClaim:
    """Mean over `higher` configurations of `metric` minus mean over `lower` exceeds 0."""

    claim: str
    higher: tuple[str, ...]
    lower: tuple[str, ...]
    metric: str

    @property
    def configurations(self) -> tuple[str, ...]:
        return self.higher + self.lower

    @property
    def metrics(self) -> tuple[str, ...]:
        return (self.metric,)

    @property
    def criterion(self) -> str:
        return (f"95% CI of mean({', '.join(self.higher)}) - mean({', '.join(self.lower)}) "
                "above 0")

    def judge(self, per_seed: pd.DataFrame) -> tuple[str, str]:
        missing = _too_few(per_seed, [(c, self.metric) for c in self.configurations])
        if missing:
            return "; ".join(missing), INCONCLUSIVE
        lines = [f"{c}: mean {statistics.estimate([v], statistics.mean).format()} "
                 f"(n={len(v)})" for c in self.configurations
                 for v in [_values(per_seed, c, self.metric)]]
        diff = statistics.difference([_values(per_seed, c, self.metric) for c in self.higher],
                                     [_values(per_seed, c, self.metric) for c in self.lower])
        lines.append(f"difference {diff.format()}")
        verdict = (REPRODUCED if diff.ci_low > 0 else NOT_REPRODUCED if diff.ci_high <= 0
                   else INCONCLUSIVE)
        return "; ".join(lines), verdict


CLAIMS: tuple[ThresholdClaim | DifferenceClaim, ...] = (
    ThresholdClaim("Adaptive configurations raise step frequency with speed (Fig. 6C)",
                   ADAPTIVE, ("sweep/frequency_speed_slope",), 0.0),
    ThresholdClaim(f"Fixed 1.5 Hz fails to track 4 m/s (shortfall > {TRACKING_TOLERANCE} m/s)",
                   ("fixed-1.5hz",), ("sweep/speed_shortfall@4",), TRACKING_TOLERANCE),
    DifferenceClaim("Fixed-frequency policies have higher CoT at low speed (Fig. 6B)",
                    FIXED, ADAPTIVE, "sweep/cost_of_transport@low"),
    ThresholdClaim("Step length grows with CPG amplitude of hip and knee (Fig. 7B/C)",
                   CPG_CONFIGURATIONS, ("sweep/step_length_hip_amplitude_corr",
                                        "sweep/step_length_knee_amplitude_corr"), 0.0),
    ThresholdClaim(f"All configurations pass the four robustness tests "
                   f"(success rate >= {PASS_RATE:g})", CPG_CONFIGURATIONS,
                   tuple(f"robustness/success_rate@{s}" for s in SCENARIOS), PASS_RATE,
                   inclusive=True),
)


def judge(per_seed: pd.DataFrame,
          claims: tuple[ThresholdClaim | DifferenceClaim, ...] = CLAIMS) -> pd.DataFrame:
    """claims.csv: one row per claim with its evidence and verdict."""
    rows = []
    for claim in claims:
        evidence, verdict = claim.judge(per_seed)
        rows.append({"claim": claim.claim, "evidence": evidence, "verdict": verdict,
                     "configurations": " ".join(claim.configurations),
                     "metric": " ".join(claim.metrics), "criterion": claim.criterion})
    return pd.DataFrame(rows, columns=list(CLAIMS_COLUMNS))


def markdown(verdicts: pd.DataFrame, per_seed: pd.DataFrame) -> str:
    seeds = per_seed.groupby("configuration")["seed"].nunique()
    counts = ", ".join(f"{c}: {n}" for c, n in seeds.items()) or "none"
    lines = [
        "# Section IV claims", "",
        f"Seeds per configuration: {counts}. Verdicts are computed from the per-seed metrics "
        f"(95% stratified-bootstrap intervals; inconclusive below {MIN_SEEDS} seeds or with "
        "missing configurations).", "",
        "| claim | verdict | evidence | criterion |", "|---|---|---|---|",
    ]
    lines += [f"| {r.claim} | {r.verdict} | {r.evidence} | {r.criterion} |"
              for r in verdicts.itertuples(index=False)]
    return "\n".join(lines) + "\n"
