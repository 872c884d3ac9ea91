"""Verdicts on the section IV claims, computed from the per-seed metrics (never hand-written).

Each claim is a test on 95 % stratified-bootstrap intervals (statistics.py) of per-seed
metrics (metrics.py):
* a threshold claim holds for a set of configurations and metrics: `reproduced` when every
  IQM interval lies above the threshold, `not reproduced` when some interval lies below it;
* a difference claim compares two groups of configurations: `reproduced` when the interval of
  (mean of group A) - (mean of group B) lies above 0, `not reproduced` when it lies below 0.
A tested claim whose intervals decide neither is `inconclusive`. A claim the evaluated runs
cannot test is `not testable at this budget`: a configuration it names has fewer than MIN_SEEDS
seeds with a finite value (not evaluated, or the metric undefined, e.g. too few walking
speeds), or its premise lies outside what the runs trained for (tracking_claim).

Seeds: MIN_SEEDS = 2, because the reference runs have 2 seeds per configuration. One value has
no interval; for the 2 values a, b of one configuration the percentile-bootstrap interval is
their range [min, max] (a resample gives a, (a+b)/2 or b, the ends each with probability
1/4 > 2.5 %). So with 2 seeds a threshold claim is reproduced only when both seeds lie above
the threshold and not reproduced only when both lie below it: a single seed never decides. A
difference claim resamples both seeds of every configuration. This is agreement of the seeds,
not 95 % confidence (two seeds bracket the median of their distribution only half the time);
claims.md says so. Requiring 3 seeds would mark every claim of the reference set not testable
and hide what its seeds agree on; from 3 seeds on the IQM interval is the usual one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from mlpcpg.evaluation import statistics
from mlpcpg.evaluation.columns import CLAIMS_COLUMNS
from mlpcpg.evaluation.metrics import SUCCESS_RATE, TRAINED_SPEED, speed_label
from mlpcpg.settings.robustness_scenes import PAPER_SCENES, PROGRESS_FRACTION

REPRODUCED, NOT_REPRODUCED, INCONCLUSIVE = "reproduced", "not reproduced", "inconclusive"
NOT_TESTABLE = "not testable at this budget"
MIN_SEEDS = 2
FIXED = ("fixed-1.5hz", "fixed-3hz")
ADAPTIVE = ("adaptive-curve", "adaptive-free")
CPG_CONFIGURATIONS = FIXED + ADAPTIVE  # "all four configurations" of the paper
TRACKED = "fixed-1.5hz"  # the configuration that fails to track (section IV-A)
PAPER_TRACKING_SPEED = 4.0  # [m/s] the speed it fails to track in the paper
TRACKING_TOLERANCE = 0.5  # [m/s] a shortfall above this is a failure to track
PASS_RATE = 0.8  # success rate at which a robustness test counts as passed


def _values(per_seed: pd.DataFrame, configuration: str, metric: str) -> np.ndarray:
    rows = per_seed[(per_seed["configuration"] == configuration)
                    & (per_seed["metric"] == metric)]
    values = rows["value"].to_numpy(dtype=float)
    return values[np.isfinite(values)]


def _item(per_seed: pd.DataFrame, configuration: str, metric: str,
          statistic: Callable = statistics.iqm,
          label: str = "IQM") -> tuple[str, statistics.Estimate | None]:
    """Evidence line of one (configuration, metric) and its across-seed estimate; None in
    place of the estimate when fewer than MIN_SEEDS seeds hold a finite value."""
    values = _values(per_seed, configuration, metric)
    evaluated = per_seed.loc[per_seed["configuration"] == configuration, "seed"].nunique()
    name = f"{configuration} {metric}"
    if not evaluated:
        return f"{name}: not evaluated, need {MIN_SEEDS} seeds", None
    if len(values) < MIN_SEEDS:
        return (f"{name}: {len(values)} of {evaluated} seed(s) with a value, need "
                f"{MIN_SEEDS}"), None
    est = statistics.estimate([values], statistic)
    return f"{name}: {label} {est.format()} (n={est.n})", est


@dataclass(frozen=True)
class ThresholdClaim:
    """IQM of every (configuration, metric) above `threshold` (>= when `inclusive`).
    `untestable`, when set, says why the runs cannot test the claim (judged not testable)."""

    claim: str
    configurations: tuple[str, ...]
    metrics: tuple[str, ...]
    threshold: float
    inclusive: bool = False
    untestable: str = ""

    @property
    def criterion(self) -> str:
        sign = ">=" if self.inclusive else ">"
        return f"IQM 95% CI above the threshold: CI low {sign} {self.threshold:g} for every item"

    def judge(self, per_seed: pd.DataFrame) -> tuple[str, str]:
        """(evidence, verdict)."""
        if self.untestable:
            return self.untestable, NOT_TESTABLE
        lines, estimates = zip(*(_item(per_seed, c, m) for c in self.configurations
                                 for m in self.metrics), strict=True)
        if any(e is None for e in estimates):
            return "; ".join(lines), NOT_TESTABLE
        t = self.threshold
        above = [e.ci_low >= t if self.inclusive else e.ci_low > t for e in estimates]
        below = [e.ci_high < t if self.inclusive else e.ci_high <= t for e in estimates]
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
        """(evidence, verdict)."""
        lines, estimates = zip(*(_item(per_seed, c, self.metric, statistics.mean, "mean")
                                 for c in self.configurations), strict=True)
        if any(e is None for e in estimates):
            return "; ".join(lines), NOT_TESTABLE
        diff = statistics.difference([_values(per_seed, c, self.metric) for c in self.higher],
                                     [_values(per_seed, c, self.metric) for c in self.lower])
        verdict = (REPRODUCED if diff.ci_low > 0 else NOT_REPRODUCED if diff.ci_high <= 0
                   else INCONCLUSIVE)
        return "; ".join([*lines, f"difference {diff.format()}"]), verdict


Claim = ThresholdClaim | DifferenceClaim


def _tracking_at(speed: float, note: str = "") -> ThresholdClaim:
    """Fixed 1.5 Hz fails to track `speed` [m/s]: its shortfall there exceeds the tolerance."""
    return ThresholdClaim(
        f"Fixed 1.5 Hz fails to track {speed:g} m/s (shortfall > {TRACKING_TOLERANCE} m/s{note})",
        (TRACKED,), (f"sweep/speed_shortfall@{speed_label(speed)}",), TRACKING_TOLERANCE)


def tracking_claim(per_seed: pd.DataFrame) -> ThresholdClaim:
    """The paper's "Fixed 1.5 Hz fails to track 4 m/s", asked where its runs were trained.

    Tested at the highest sweep speed v with 0 < v <= min(4 m/s, c), c [m/s] the lowest
    trained/command_vx_max of the evaluated fixed-1.5hz seeds (each run's recorded task), so
    that no run is asked to track a speed it never trained for; the claim names v and, when
    v is not 4 m/s, why. Not testable when a seed does not record its trained range or no
    sweep speed lies in (0, min(4, c)] (and, as every claim, with too few seeds).
    """
    own = per_seed[per_seed["configuration"] == TRACKED]
    paper = _tracking_at(PAPER_TRACKING_SPEED)
    seeds = set(own["seed"])
    if not seeds:
        return paper  # not evaluated: judged not testable
    recorded = own[(own["metric"] == TRAINED_SPEED) & np.isfinite(own["value"])]
    unrecorded = sorted(seeds - set(recorded["seed"]))
    if unrecorded:
        return replace(paper, untestable=(
            f"{TRACKED} seed(s) {', '.join(map(str, unrecorded))}: trained forward-command "
            f"range not recorded (no train config in the evaluation's provenance.json)"))
    trained = float(recorded["value"].min())
    ceiling = min(PAPER_TRACKING_SPEED, trained)
    prefix = "sweep/speed_shortfall@"
    speeds = [v for m in own["metric"].unique() if m.startswith(prefix)
              for v in [float(m.removeprefix(prefix))] if 0 < v <= ceiling]
    if not speeds:
        return replace(paper, untestable=(
            f"{TRACKED} trained forward commands up to {trained:g} m/s: no sweep speed in "
            f"(0, {ceiling:g}] m/s"))
    speed = max(speeds)
    if speed == PAPER_TRACKING_SPEED:
        return paper
    return _tracking_at(speed, f"; the highest sweep speed within the trained commands, up to "
                               f"{trained:g} m/s; the paper: {PAPER_TRACKING_SPEED:g} m/s")


SLOPE_CLAIM = ThresholdClaim("Adaptive configurations raise step frequency with speed "
                             "(Fig. 6C)", ADAPTIVE, ("sweep/frequency_speed_slope",), 0.0)
COT_CLAIM = DifferenceClaim("Fixed-frequency policies have higher CoT at low speed (Fig. 6B)",
                            FIXED, ADAPTIVE, "sweep/cost_of_transport@low")
# "All four policies" of the paper: the MLP-CPG configurations, not the external-phase baseline.
STEP_LENGTH_SPEED_CLAIM = ThresholdClaim(
    "All four CPG configurations lengthen their steps with speed (Fig. 7A)",
    CPG_CONFIGURATIONS, ("sweep/step_length_speed_corr",), 0.0)
AMPLITUDE_CLAIM = ThresholdClaim(
    "Step length grows with CPG amplitude of hip and knee (Fig. 7B/C)", CPG_CONFIGURATIONS,
    ("sweep/step_length_hip_amplitude_corr", "sweep/step_length_knee_amplitude_corr"), 0.0)
# Success: no fall and >= 70 % of the commanded distance (robustness_scenes); the paper's
# scenes only, the graded terrains are beyond its claim.
ROBUSTNESS_CLAIM = ThresholdClaim(
    f"All configurations pass the four robustness tests (success rate >= {PASS_RATE:g}; "
    f"success: no fall and >= {PROGRESS_FRACTION:.0%} of the commanded distance)",
    CPG_CONFIGURATIONS, tuple(f"{SUCCESS_RATE}@{s}" for s in PAPER_SCENES), PASS_RATE,
    inclusive=True)


def section_iv_claims(per_seed: pd.DataFrame) -> tuple[Claim, ...]:
    """The section IV claims, the tracking speed set by the data (tracking_claim)."""
    return (SLOPE_CLAIM, tracking_claim(per_seed), COT_CLAIM, STEP_LENGTH_SPEED_CLAIM,
            AMPLITUDE_CLAIM, ROBUSTNESS_CLAIM)


def judge(per_seed: pd.DataFrame, claims: Sequence[Claim] | None = None) -> pd.DataFrame:
    """claims.csv: one row per claim (default: section_iv_claims) with evidence and verdict."""
    rows = []
    for claim in section_iv_claims(per_seed) if claims is None else claims:
        evidence, verdict = claim.judge(per_seed)
        rows.append({"claim": claim.claim, "evidence": evidence, "verdict": verdict,
                     "configurations": " ".join(claim.configurations),
                     "metric": " ".join(claim.metrics), "criterion": claim.criterion})
    return pd.DataFrame(rows, columns=list(CLAIMS_COLUMNS))


def markdown(verdicts: pd.DataFrame, per_seed: pd.DataFrame) -> str:
    """claims.md: the seeds per configuration, the verdict rule, and the claims table."""
    seeds = per_seed.groupby("configuration")["seed"].nunique()
    counts = ", ".join(f"{c}: {n}" for c, n in seeds.items()) or "none"
    lines = [
        "# Section IV claims", "",
        f"Seeds per configuration: {counts}.", "",
        f"Verdicts are computed from the per-seed metrics: per configuration the IQM with its "
        f"{statistics.CONFIDENCE:.0%} stratified percentile-bootstrap interval "
        f"({statistics.N_RESAMPLES} resamples). {REPRODUCED}: every interval beyond the "
        f"threshold; {NOT_REPRODUCED}: an interval short of it; {INCONCLUSIVE}: tested, an "
        f"interval straddles it; {NOT_TESTABLE}: a configuration has fewer than {MIN_SEEDS} "
        "seeds with a value, or the claim's premise lies outside the trained commands (the "
        "claim names the speed it tests). With 2 seeds a configuration's interval is the "
        "range of its two values: a verdict means both seeds agree, not 95 % confidence.", "",
        "| claim | verdict | evidence | criterion |", "|---|---|---|---|",
    ]
    lines += [f"| {r.claim} | {r.verdict} | {r.evidence} | {r.criterion} |"
              for r in verdicts.itertuples(index=False)]
    return "\n".join(lines) + "\n"
