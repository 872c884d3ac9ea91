"""Across-seed statistics, per-seed metrics, claim verdicts and the aggregate tables."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from mlpcpg.evaluation import claims, metrics, statistics
from mlpcpg.evaluation.aggregate import aggregate, per_seed_table
from mlpcpg.evaluation.columns import (
    AGGREGATE_TABLES,
    CLAIMS_COLUMNS,
    PER_SEED_COLUMNS,
    SUMMARY_COLUMNS,
    TABLES,
)
from mlpcpg.evaluation.table_files import write_table

# ---------------------------------------------------------------- statistics


def test_iqm_of_known_numbers():
    assert statistics.iqm(np.arange(1.0, 9.0)) == pytest.approx(4.5)  # mean of 3..6
    assert statistics.iqm(np.array([0.0, 1, 1, 1, 1, 1, 1, 100])) == pytest.approx(1.0)


def test_bootstrap_interval_is_fixed_and_brackets_the_estimate():
    values = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0])
    first = statistics.estimate([values], statistics.mean)
    again = statistics.estimate([values], statistics.mean)
    assert first == again  # fixed random_state
    assert first.value == pytest.approx(4.5) and first.n == 8
    assert 2.5 < first.ci_low < 4.5 < first.ci_high < 6.5


@pytest.mark.parametrize(("successes", "trials", "low", "high"), [
    (9, 10, 0.596, 0.982), (0, 10, 0.0, 0.278), (20, 20, 0.839, 1.0), (10, 10, 0.722, 1.0),
    (1, 2, 0.095, 0.905)])
def test_wilson_interval_of_hand_computed_rates(successes, trials, low, high):
    """Against (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n), z = 1.95996,
    worked by hand to three decimals."""
    interval = statistics.wilson_interval(successes, trials)
    assert interval == pytest.approx((low, high), abs=5e-4)
    assert statistics.wilson_interval(np.int64(successes), np.int64(trials)) == interval
    assert statistics.format_rate(9, 10) == "9/10 [0.60, 0.98]"


@pytest.mark.parametrize(("successes", "trials", "confidence", "message"), [
    (1, 0, 0.95, "trials must be >= 1"), (11, 10, 0.95, "successes must be in"),
    (-1, 10, 0.95, "successes must be in"), (0.5, 10, 0.95, "successes must be a whole number"),
    (1, True, 0.95, "trials must be a whole number"), (1, 2, 1.0, "confidence must be in")])
def test_wilson_interval_refuses_bad_input_naming_it(successes, trials, confidence, message):
    with pytest.raises(ValueError, match=message):
        statistics.wilson_interval(successes, trials, confidence)


def test_degenerate_and_tiny_samples():
    one = statistics.estimate([np.array([3.0, np.nan])])
    assert one.value == 3.0 and one.n == 1 and math.isnan(one.ci_low)
    flat = statistics.estimate([np.array([1.0, 1.0, 1.0])])
    assert (flat.value, flat.ci_low, flat.ci_high) == (1.0, 1.0, 1.0)
    assert math.isnan(statistics.estimate([np.array([np.nan])]).value)


def test_interval_of_two_seeds_is_their_range():
    """claims.py rests its 2-seed rule on this: both seeds must lie beyond a threshold."""
    est = statistics.estimate([np.array([0.2, 0.5])], statistics.iqm)
    assert (est.value, est.ci_low, est.ci_high) == (pytest.approx(0.35), 0.2, 0.5)


def test_stratified_bootstrap_resamples_within_strata():
    """Two strata far apart: a pooled mean always mixes 3 values of each, so its interval
    stays near the middle (an unstratified resample could draw all from one stratum)."""
    low, high = np.array([0.0, 0.1, 0.2]), np.array([10.0, 10.1, 10.2])
    est = statistics.estimate([low, high], statistics.mean)
    assert est.value == pytest.approx(5.1) and est.n == 3
    assert 5.0 <= est.ci_low <= est.ci_high <= 5.2


def test_difference_of_groups():
    est = statistics.difference([np.array([3.0, 3.1, 2.9]), np.array([4.0, 4.2, 3.8])],
                                [np.array([1.0, 1.1, 0.9])])
    assert est.value == pytest.approx(2.5)
    assert 2.0 < est.ci_low < 2.5 < est.ci_high < 3.0


# ---------------------------------------------------------------- per-seed metrics


def sweep_table(frequency_gain=0.5, fell_at_4=False, amplitude_gain=0.1):
    speeds = np.arange(0.0, 4.01, 1.0)
    return pd.DataFrame({
        "command_speed": speeds, "measured_speed": 0.9 * speeds,
        "cost_of_transport": 1.0 + 0.1 * speeds, "step_frequency": 1.0 + frequency_gain * speeds,
        "frequency_feedback": 1.2 + frequency_gain * speeds,
        "step_length_velocity": 0.2 + 0.1 * speeds, "step_length_touchdown": 0.2 + 0.1 * speeds,
        "hip_amplitude": 0.3 + amplitude_gain * speeds, "knee_amplitude": 0.2 + 0.05 * speeds,
        "step_frequency_note": "", "touchdown_frequency": 1.0 + frequency_gain * speeds,
        **{f"duty_{leg}": 0.6 for leg in ("FL", "FR", "RL", "RR")},
        "fell": [False] * 4 + [fell_at_4],
        "fell_time": [np.nan] * 4 + [5.0 if fell_at_4 else np.nan],
        "cpg_start": "paper", "as_trained": True,
    })


def test_paper_start_rows_get_their_own_metrics_and_leave_the_others_alone():
    trained = sweep_table().assign(cpg_start="locked")
    paper = sweep_table(fell_at_4=True).assign(cpg_start="paper", as_trained=False,
                                                 measured_speed=0.5)
    m = metrics.sweep_metrics(pd.concat([trained, paper], ignore_index=True))
    assert m == {**metrics.sweep_metrics(trained), **{
        f"sweep/paper_start_{c}@{v:g}": (0.5 if c == "measured_speed" else float(v == 4))
        for v in range(5) for c in ("measured_speed", "fell")}}


def test_sweep_metrics_of_a_known_table():
    m = metrics.sweep_metrics(sweep_table())
    assert m["sweep/frequency_speed_slope"] == pytest.approx(0.5 / 0.9)
    assert m["sweep/step_length_hip_amplitude_corr"] == pytest.approx(1.0)
    assert m["sweep/speed_shortfall@4"] == pytest.approx(0.4)
    assert m["sweep/cost_of_transport@1"] == pytest.approx(1.1)
    assert m["sweep/frequency_mismatch"] == pytest.approx(0.2)
    fallen = metrics.sweep_metrics(sweep_table(fell_at_4=True))
    assert fallen["sweep/speed_shortfall@4"] == 4.0  # a fall does not track
    negative = metrics.sweep_metrics(sweep_table(amplitude_gain=-0.1))
    assert negative["sweep/step_length_hip_amplitude_corr"] == pytest.approx(-1.0)


def test_step_length_speed_corr_by_hand():
    """Walking speeds 1, 2, 3 m/s (measured 0.9, 1.8, 2.7) with step lengths 0.3, 0.5, 0.4:
    ranks (1, 2, 3) and (1, 3, 2), d^2 = 0 + 1 + 1, rho = 1 - 6 * 2 / (3 * (9 - 1)) = 0.5.
    The standing row (0 m/s) and the fall (4 m/s) would turn it negative if counted."""
    sweep = sweep_table(fell_at_4=True).assign(step_length_touchdown=[0.6, 0.3, 0.5, 0.4, 0.05])
    assert metrics.sweep_metrics(sweep)["sweep/step_length_speed_corr"] == pytest.approx(0.5)
    assert metrics.sweep_metrics(sweep_table())["sweep/step_length_speed_corr"] == 1.0


def provenance_of(task):
    """An evaluation's provenance.json as evaluate.py writes it, reduced to the run's task."""
    return {"config": {"checkpoint_provenance": {"config": {"task": task}}}}


def test_trained_speed_comes_from_the_recorded_task():
    assert metrics.trained_metrics(provenance_of("steer")) == {metrics.TRAINED_SPEED: 2.0}
    assert metrics.trained_metrics(provenance_of("paper")) == {metrics.TRAINED_SPEED: 5.0}
    assert metrics.trained_metrics(provenance_of("forward")) == {metrics.TRAINED_SPEED: 1.0}
    assert metrics.trained_metrics({"config": {"checkpoint_provenance": None}}) == {}
    assert metrics.trained_metrics(None) == {}


def test_robustness_metrics_average_trials():
    trials = pd.DataFrame({"scenario": ["stairs"] * 4, "trial": range(4),
                           "success": [False, True, False, True],
                           "no_fall": [True, True, False, True], "distance": [4.0, 7, 1, 8],
                           "commanded_distance": 10.0,
                           "velocity_tracking_error": [0.1, 0.2, 0.3, 0.2]})
    m = metrics.robustness_metrics(trials)
    assert m["robustness/success_rate@stairs"] == 0.5
    assert m["robustness/no_fall_rate@stairs"] == 0.75
    assert m["robustness/distance@stairs"] == 5.0
    assert m["robustness/trials@stairs"] == 4


def test_a_robustness_table_from_before_the_progress_rule_reads_under_both_rules():
    """Its `success` was "no fall": it becomes no_fall, and success is recomputed from the
    distance and the commanded distance of the recorded settings (NaN without them)."""
    legacy = pd.DataFrame({"scenario": ["stairs"] * 3, "trial": range(3),
                           "success": [True, True, False], "distance": [2.0, 8.0, 9.0],
                           "velocity_tracking_error": 0.1})
    record = {"config": {"settings": {"robustness_speed": 1.0, "robustness_seconds": 10.0}}}
    m = metrics.robustness_metrics(legacy, record)
    assert m["robustness/no_fall_rate@stairs"] == pytest.approx(2 / 3)
    assert m["robustness/success_rate@stairs"] == pytest.approx(1 / 3)  # 8 m of 10 m only
    unknown = metrics.robustness_metrics(legacy)
    assert np.isnan(unknown["robustness/success_rate@stairs"])
    assert unknown["robustness/no_fall_rate@stairs"] == pytest.approx(2 / 3)


# ---------------------------------------------------------------- claims


def per_seed(values: dict[tuple[str, str], list[float]]) -> pd.DataFrame:
    """(configuration, metric) -> per-seed values, as a per_seed table."""
    return pd.DataFrame([{"configuration": c, "seed": s, "metric": m, "value": v}
                         for (c, m), vs in values.items() for s, v in enumerate(vs)],
                        columns=list(PER_SEED_COLUMNS))


SLOPE = "sweep/frequency_speed_slope"


@pytest.mark.parametrize(("curve", "free", "verdict"), [
    ([0.4, 0.5, 0.6], [0.3, 0.5, 0.4], claims.REPRODUCED),
    ([0.4, 0.5, 0.6], [-0.3, -0.5, -0.4], claims.NOT_REPRODUCED),
    ([0.4, 0.5, 0.6], [-0.5, 0.6, 0.1], claims.INCONCLUSIVE),  # interval straddles 0
    ([0.4, 0.5], [0.1, 0.3], claims.REPRODUCED),  # 2 seeds, both above
    ([0.4, 0.5], [-0.1, -0.3], claims.NOT_REPRODUCED),  # 2 seeds, both below
    ([0.4, 0.5], [0.5, -0.1], claims.INCONCLUSIVE),  # 2 seeds disagree: no verdict
    ([0.4, 0.5, 0.6], [0.5, np.nan], claims.NOT_TESTABLE),  # one seed with a value
    ([0.4, 0.5, 0.6], [], claims.NOT_TESTABLE),  # configuration not evaluated
])
def test_threshold_claim_verdicts(curve, free, verdict):
    data = per_seed({("adaptive-curve", SLOPE): curve, ("adaptive-free", SLOPE): free})
    evidence, got = claims.SLOPE_CLAIM.judge(data)
    assert got == verdict
    assert "adaptive-curve sweep/frequency_speed_slope: IQM" in evidence  # shown in every case
    if verdict == claims.NOT_TESTABLE:
        assert "adaptive-free sweep/frequency_speed_slope: " + (
            "1 of 2 seed(s) with a value, need 2" if free else "not evaluated") in evidence


COT = "sweep/cost_of_transport@low"


@pytest.mark.parametrize(("fixed", "adaptive", "configs", "verdict"), [
    ([2.0, 2.1, 1.9], [1.0, 1.1, 0.9], claims.CPG_CONFIGURATIONS, claims.REPRODUCED),
    ([1.0, 1.1, 0.9], [2.0, 2.1, 1.9], claims.CPG_CONFIGURATIONS, claims.NOT_REPRODUCED),
    ([2.0, 2.1], [1.0, 1.1], claims.CPG_CONFIGURATIONS, claims.REPRODUCED),
    ([2.0, 2.1, 1.9], [1.0, 1.1, 0.9], ("fixed-1.5hz", *claims.ADAPTIVE),
     claims.NOT_TESTABLE),
])
def test_difference_claim_verdicts(fixed, adaptive, configs, verdict):
    values = {(c, COT): fixed if c in claims.FIXED else adaptive for c in configs}
    evidence, got = claims.COT_CLAIM.judge(per_seed(values))
    assert got == verdict
    assert ("difference" in evidence) == (verdict != claims.NOT_TESTABLE)


def tracking_data(trained, shortfall, speeds=(0.0, 1.0, 2.0, 3.0, 4.0)):
    """fixed-1.5hz seeds with trained/command_vx_max `trained` (NaN: not recorded) and
    speed_shortfall `shortfall` at 2 m/s and 4 m/s (0 at the other sweep speeds)."""
    values = {("fixed-1.5hz", metrics.TRAINED_SPEED): trained}
    for v in speeds:
        values["fixed-1.5hz", f"sweep/speed_shortfall@{v:g}"] = [
            shortfall if v in (2.0, 4.0) else 0.0 for _ in trained]
    return per_seed(values)


@pytest.mark.parametrize(("trained", "shortfall", "speed", "verdict"), [
    ([5.0, 5.0], 1.5, 4.0, claims.REPRODUCED),  # the paper's range: tested at 4 m/s
    ([2.0, 2.0], 1.5, 2.0, claims.REPRODUCED),  # steer: tested at 2 m/s
    ([2.0, 2.0], 0.1, 2.0, claims.NOT_REPRODUCED),
    ([5.0, 2.0], 1.5, 2.0, claims.REPRODUCED),  # inside every seed's range
    ([2.5, 2.5], 1.5, 2.0, claims.REPRODUCED),  # the highest sweep speed below 2.5 m/s
])
def test_tracking_claim_tests_the_highest_trained_sweep_speed(trained, shortfall, speed,
                                                               verdict):
    claim = claims.tracking_claim(tracking_data(trained, shortfall))
    assert claim.metrics == (f"sweep/speed_shortfall@{speed:g}",)
    assert claim.claim.startswith(f"Fixed 1.5 Hz fails to track {speed:g} m/s (")
    assert ("the paper: 4 m/s" in claim.claim) == (speed != 4.0)
    assert claim.judge(tracking_data(trained, shortfall))[1] == verdict


@pytest.mark.parametrize(("data", "why"), [
    (tracking_data([1.0, 1.0], 1.5, speeds=(0.0, 2.0, 4.0)), "no sweep speed in (0, 1] m/s"),
    (tracking_data([2.0, np.nan], 1.5), "seed(s) 1: trained forward-command range not "
                                        "recorded"),
    (per_seed({}), "fixed-1.5hz sweep/speed_shortfall@4: not evaluated"),
    (tracking_data([2.0], 1.5), "fixed-1.5hz sweep/speed_shortfall@2: 1 of 1 seed(s)"),
])
def test_tracking_claim_not_testable(data, why):
    claim = claims.tracking_claim(data)
    evidence, verdict = claim.judge(data)
    assert verdict == claims.NOT_TESTABLE
    assert why in evidence


def test_step_length_speed_claim_needs_all_four_cpg_configurations():
    metric = "sweep/step_length_speed_corr"
    rising = {(c, metric): [0.8, 0.9] for c in claims.CPG_CONFIGURATIONS}
    assert claims.STEP_LENGTH_SPEED_CLAIM.judge(per_seed(rising))[1] == claims.REPRODUCED
    flat = {**rising, ("fixed-3hz", metric): [-0.2, -0.4]}
    assert claims.STEP_LENGTH_SPEED_CLAIM.judge(per_seed(flat))[1] == claims.NOT_REPRODUCED
    baseline = {**rising, ("baseline-phase-mlp", metric): [-1.0, -1.0]}
    assert claims.STEP_LENGTH_SPEED_CLAIM.judge(per_seed(baseline))[1] == claims.REPRODUCED


def test_robustness_claim_and_claims_table():
    scenarios = [f"robustness/success_rate@{s}" for s in
                 ("uneven_terrain", "perturbation", "stairs", "load")]
    passing = {(c, m): [1.0, 1.0, 0.9] for c in claims.CPG_CONFIGURATIONS for m in scenarios}
    assert claims.ROBUSTNESS_CLAIM.judge(per_seed(passing))[1] == claims.REPRODUCED
    failing = {**passing, ("fixed-1.5hz", scenarios[2]): [0.0, 0.1, 0.0]}
    assert claims.ROBUSTNESS_CLAIM.judge(per_seed(failing))[1] == claims.NOT_REPRODUCED
    table = claims.judge(per_seed(passing))
    assert table.columns.tolist() == list(CLAIMS_COLUMNS)
    assert len(table) == len(claims.section_iv_claims(per_seed(passing))) == 6
    assert set(table["verdict"]) == {claims.REPRODUCED, claims.NOT_TESTABLE}


# ---------------------------------------------------------------- aggregate


def write_eval(folder, configuration, seed, frequency_gain, task=None):
    """An evaluation folder; with `task`, a provenance.json recording the run's task."""
    write_table(folder, "velocity_sweep.csv", sweep_table(frequency_gain), configuration, seed)
    if task:
        (folder / "provenance.json").write_text(json.dumps(provenance_of(task)))
    trials = pd.DataFrame({"scenario": ["stairs", "load", "blocks_2cm"], "trial": [0, 0, 0],
                           "trial_seed": [0, 0, 0], "success": [True, True, False],
                           "no_fall": [True, True, True], "distance": [8.0, 9.0, 1.0],
                           "commanded_distance": 10.0,
                           "velocity_tracking_error": [0.1, 0.2, 0.3]})
    write_table(folder, "robustness.csv", trials, configuration, seed)
    return folder


def test_aggregate_writes_every_table(tmp_path):
    folders = [write_eval(tmp_path / f"{c}{s}", c, s, 0.4 + 0.05 * s, "steer")
               for c in ("adaptive-curve", "adaptive-free") for s in range(3)]
    folders += [write_eval(tmp_path / f"fixed{s}", "fixed-1.5hz", s, 0.0, "steer")
                for s in range(2)]
    written = aggregate(folders, tmp_path / "tables")
    assert sorted(p.name for p in written) == sorted([*AGGREGATE_TABLES, "provenance.json"])
    record = json.loads((tmp_path / "tables" / "provenance.json").read_text())
    assert {"git_commit", "package_version", "started", "finished"} <= set(record)
    assert len(record["sources"]) == len(folders)
    summary = pd.read_csv(tmp_path / "tables" / "summary.csv")
    assert summary.columns.tolist() == list(SUMMARY_COLUMNS)
    slope = summary[(summary["metric"] == SLOPE)
                    & (summary["configuration"] == "adaptive-curve")].iloc[0]
    assert slope["n_seeds"] == 3 and slope["iqm_ci_low"] > 0
    group = summary[summary["metric"] == "robustness/success_rate"].iloc[0]
    assert group["strata"] == 2 and group["iqm"] == 1.0  # the paper's scenes only
    graded = summary[summary["metric"] == "robustness/success_rate@blocks_2cm"].iloc[0]
    assert graded["iqm"] == 0.0
    assert not summary["metric"].str.startswith("robustness/trials").any()  # counts
    claims_table = pd.read_csv(tmp_path / "tables" / "claims.csv")
    assert claims_table.loc[0, "verdict"] == claims.REPRODUCED
    tracking = claims_table.loc[1]  # steer runs: tested at 2 m/s, where the shortfall is 0.2
    assert tracking["claim"].startswith("Fixed 1.5 Hz fails to track 2 m/s")
    assert tracking["metric"] == "sweep/speed_shortfall@2"
    assert tracking["verdict"] == claims.NOT_REPRODUCED
    assert (claims_table.loc[2:, "verdict"] == claims.NOT_TESTABLE).all()  # fixed-3hz missing
    md = (tmp_path / "tables" / "summary.md").read_text()
    assert "## adaptive-curve (n = 3 seeds: 0, 1, 2)" in md and "Power model" in md
    stairs = next(line for line in md.splitlines() if "robustness/success_rate@stairs" in line)
    assert stairs.endswith("| 0: 1/1 [0.21, 1.00], 1: 1/1 [0.21, 1.00], 2: 1/1 [0.21, 1.00] |")
    blocks = next(line for line in md.splitlines()
                  if "robustness/no_fall_rate@blocks_2cm" in line)
    assert blocks.endswith("| 0: 1/1 [0.21, 1.00], 1: 1/1 [0.21, 1.00], 2: 1/1 [0.21, 1.00] |")
    claims_md = (tmp_path / "tables" / "claims.md").read_text()
    assert "adaptive-free: 3, fixed-1.5hz: 2" in claims_md
    assert "both seeds agree" in claims_md


def test_aggregate_rejects_bad_folders(tmp_path):
    a = write_eval(tmp_path / "a", "adaptive-curve", 0, 0.5)
    b = write_eval(tmp_path / "b", "adaptive-curve", 0, 0.5)
    with pytest.raises(ValueError, match="evaluated twice"):
        per_seed_table([a, b])
    with pytest.raises(ValueError, match="not found"):
        per_seed_table([tmp_path / "missing"])
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="holds none of"):
        per_seed_table([tmp_path / "empty"])
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "velocity_sweep.csv").write_text("configuration,seed,command_speed\nx,0,1.0\n")
    with pytest.raises(ValueError, match="lacks the schema columns"):
        per_seed_table([bad])


def test_write_table_enforces_the_schema(tmp_path):
    with pytest.raises(ValueError, match="lacks the schema columns"):
        write_table(tmp_path, "robustness.csv", pd.DataFrame({"scenario": ["load"]}), "c", 0)
    frame = pd.DataFrame({c: [0] for c in reversed(TABLES["cpg_joints.csv"])}).assign(extra=1)
    path = write_table(tmp_path, "cpg_joints.csv", frame, "adaptive-curve", 2)
    header = path.read_text().splitlines()[0].split(",")
    assert header == ["configuration", "seed", *TABLES["cpg_joints.csv"], "extra"]
