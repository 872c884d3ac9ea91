"""The figures: each is drawn from small synthetic tables that follow columns.py exactly."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib import image

from mlpcpg.checkpoint import save_checkpoint
from mlpcpg.cli import main
from mlpcpg.evaluation.columns import TABLES
from mlpcpg.evaluation.statistics import estimate, iqm
from mlpcpg.figures import cpg_demo, overlays
from mlpcpg.figures.catalog import FIGURE_CATALOG, SCENARIOS
from mlpcpg.figures.figure_inputs import seed_statistics, table_columns
from mlpcpg.figures.gait import figure_8
from mlpcpg.figures.make import FIGURES, FigureInputs, make_all_figures
from mlpcpg.figures.snapshots import record_snapshots
from mlpcpg.figures.trainers import learning_curve, run_label, step_axis_scale, trainer_comparison
from mlpcpg.policies.build import build_actor
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.train_config import TrainConfig

SEEDS = (0, 1)
SPEEDS = (0.5, 1.0, 2.0, 3.0, 4.0)
DT = 0.04  # [s] policy step
LEGS = ("FL", "FR", "RL", "RR")
BASELINE = "baseline-phase-mlp"


def _velocity_sweep(rng: np.random.Generator, cpg: bool, k: int) -> dict:
    v = np.asarray(SPEEDS)
    measured = v * rng.uniform(0.9, 1.0, v.size)
    frequency = 1.0 + (0.3 + 0.1 * k) * v
    amplitude = 0.5 + (0.1 + 0.02 * k) * v if cpg else np.full(v.size, np.nan)
    return {
        "command_speed": v, "measured_speed": measured,
        "cost_of_transport": (1.0 + 0.2 * k) / (1 + v) + rng.uniform(0, 0.05, v.size),
        "step_frequency": frequency, "step_frequency_note": "", "touchdown_frequency": frequency,
        "frequency_feedback": frequency if cpg else np.nan,
        "step_length_velocity": measured / frequency,
        "step_length_touchdown": measured / frequency * 1.05,
        "hip_amplitude": amplitude, "knee_amplitude": amplitude * 0.8,
        **{f"duty_{leg}": np.full(v.size, 0.5) for leg in LEGS},
        "fell": v > 3.5 if cpg else np.zeros(v.size, bool),  # a fall: left out of the curves
        "fell_time": np.where(v > 3.5, 2.0, np.nan) if cpg else np.nan,
        "cpg_start": "paper" if cpg else "none", "as_trained": True,
    }


def _velocity_ramp(rng: np.random.Generator, cpg: bool, k: int) -> dict:
    t = np.arange(0, 8, DT)
    command = np.minimum(t / 2, 4.0)
    measured = np.minimum(command, 3.0 + 0.3 * k) + rng.normal(0, 0.05, t.size)
    frequency = 1 + (0.3 + 0.1 * k) * command
    phase = 2 * math.pi * 2.0 * t
    return {
        "time": t, "command_speed": command, "measured_speed": measured,
        "frequency_feedback": frequency if cpg else np.nan,
        "step_frequency": frequency + rng.normal(0, 0.05, t.size),
        "hip_amplitude": 0.5 + (0.1 + 0.02 * k) * command if cpg else np.nan,
        "knee_amplitude": 0.4 + (0.1 + 0.02 * k) * command if cpg else np.nan,
        "tau_hip_roll": 10 * np.sin(phase), "tau_hip_pitch": 40 * np.sin(phase),
        "tau_knee": 90 * np.cos(phase), "qd_hip_roll": np.sin(phase),
        "qd_hip_pitch": 8 * np.sin(phase), "qd_knee": 12 * np.cos(phase),
    }


def _gait(rng: np.random.Generator, cpg: bool) -> dict:
    columns: dict[str, list] = {c: [] for c in TABLES["gait.csv"]}
    offsets = dict(zip(LEGS, (0.0, math.pi, math.pi, 0.0), strict=True))  # trot
    for speed in (1.0, 2.0, 3.0, 4.0):
        t = np.arange(0, 3, DT)
        frequency = 0.8 + 0.5 * speed
        columns["command_speed"] += [speed] * t.size
        columns["time"] += list(t)
        columns["step_frequency"] += [frequency] * t.size
        columns["step_frequency_note"] += [""] * t.size
        columns["fell_time"] += [np.nan] * t.size
        for leg in LEGS:
            phase = np.mod(2 * math.pi * frequency * t + offsets[leg], 2 * math.pi)
            columns[f"phase_{leg}"] += list(phase if cpg else np.full(t.size, np.nan))
            columns[f"contact_{leg}"] += list(phase > math.pi)
    return columns


def _trajectories(rng: np.random.Generator) -> tuple[dict, dict]:
    columns: dict[str, list] = {c: [] for c in TABLES["trajectory.csv"]}
    summary: dict[str, list] = {c: [] for c in TABLES["trajectory_summary.csv"]}
    t = np.arange(0, 10, DT)
    paths = {
        "square_wave": (t, np.sign(np.sin(t))), "cosine_wave": (t, np.cos(t)),
        "eight_curve": (2 * np.sin(t), np.sin(2 * t)),
        "four_leaved_clover": (np.cos(2 * t) * np.cos(t), np.cos(2 * t) * np.sin(t)),
    }
    for name, (tx, ty) in paths.items():
        columns["trajectory"] += [name] * t.size
        columns["time"] += list(t)
        for axis, target in (("x", tx), ("y", ty)):
            columns[f"target_{axis}"] += list(target)
            columns[axis] += list(target + rng.normal(0, 0.05, t.size))
        for command, measured in (("command_vx", "vx"), ("command_vy", "vy"),
                                  ("command_yaw_rate", "yaw_rate")):
            signal = np.clip(np.gradient(tx, t), -1, 1)
            columns[command] += list(signal)
            columns[measured] += list(signal + rng.normal(0, 0.05, t.size))
        summary["trajectory"].append(name)
        summary["tracking_error"].append(0.05)
        summary["path_completed"].append(0.9)
        summary["fall_time"].append(np.nan)
        summary["velocity_tracking_error"].append(0.1)
        summary["fell"].append(False)
    return columns, summary


def _other_tables(rng: np.random.Generator) -> dict[str, dict]:
    scenarios = ("uneven_terrain", "perturbation", "stairs", "load")
    return {
        "robustness.csv": {"scenario": list(scenarios), "trial": [0] * 4, "trial_seed": [7] * 4,
                           "success": [True] * 4, "no_fall": [True] * 4, "distance": [9.0] * 4,
                           "commanded_distance": [10.0] * 4,
                           "velocity_tracking_error": [0.1] * 4},
        "cpg_matrices.csv": {"matrix": ["coupling", "phase_bias"], "i": [0, 0], "j": [1, 1],
                             "value": [0.5, math.pi]},
        "cpg_joints.csv": {"command_speed": [1.0], "joint": ["FL_knee"], "frequency": [1.2],
                           "intrinsic_frequency": [1.0], "coupling_frequency": [0.1],
                           "feedback_frequency": [0.1], "amplitude": [0.8], "phase": [0.3],
                           "oscillation_std": [0.5], "setpoint_std": [0.1],
                           "setpoint_step": [0.05]},
    }


def _write(folder, name: str, configuration: str, seed: int, columns: dict) -> None:
    table = pd.DataFrame(columns)
    table.insert(0, "seed", seed)
    table.insert(0, "configuration", configuration)
    assert list(table.columns) == table_columns(name), name  # exactly the schema
    folder.mkdir(parents=True, exist_ok=True)
    table.to_csv(folder / name, index=False)


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory):
    """Evaluation folders and run folders for 2 seeds x 5 configurations."""
    root = tmp_path_factory.mktemp("pipeline")
    evals, runs = [], []
    for k, configuration in enumerate(CONFIGURATIONS):
        cpg = configuration != BASELINE
        for seed in SEEDS:
            rng = np.random.default_rng([k, seed])
            folder = root / "eval" / configuration / f"seed{seed}"
            trajectory, summary = _trajectories(rng)
            tables = {
                "velocity_sweep.csv": _velocity_sweep(rng, cpg, k),
                "velocity_ramp.csv": _velocity_ramp(rng, cpg, k),
                "gait.csv": _gait(rng, cpg), "trajectory.csv": trajectory,
                "trajectory_summary.csv": summary, **_other_tables(rng),
            }
            assert set(tables) == set(TABLES)
            for name, columns in tables.items():
                _write(folder, name, configuration, seed, columns)
            evals.append(folder)
            run = root / "runs" / configuration / f"seed{seed}"
            run.mkdir(parents=True)
            steps = np.arange(1000, 21000 + 1000 * seed, 1000)  # seeds of different lengths
            pd.DataFrame({
                "step": steps, "wall_time_s": steps / 40.0,
                "train/episode_return": np.log(steps) * (10 + k) + rng.normal(0, 2, steps.size),
                "eval/return": np.log(steps) * 12,
            }).to_csv(run / "metrics.csv", index=False)
            runs.append(run)
    return {"evals": evals, "runs": runs, "root": root}


def _check_outputs(paths, count: int) -> None:
    assert len(paths) == 2 * count
    for path in paths:
        assert path.is_file() and path.stat().st_size > 1000, path
        if path.suffix == ".png":
            picture = image.imread(path)
            assert picture.ndim == 3 and picture.shape[0] > 300 and picture.shape[1] > 600, path
        else:
            assert path.read_bytes().startswith(b"%PDF"), path


def test_table_figures_are_written(pipeline, tmp_path):
    inputs = FigureInputs(evals=pipeline["evals"], runs=pipeline["runs"])
    report = make_all_figures(tmp_path, inputs, ["2", "5", "6", "7", "8", "9"])
    _check_outputs(report.written, 6)
    assert not report.skipped
    assert {p.name for p in report.written} == {  # the names the catalog (and the DAG) gives
        f"{FIGURE_CATALOG[n].stem}.{ext}" for n in "256789" for ext in ("png", "pdf")}
    # double-column figures are 7.16 in wide at 300 dpi (bbox tight trims a little)
    width = image.imread(tmp_path / "fig6_compare.png").shape[1]
    assert 1900 < width <= 2200


def test_figures_without_an_input_kind_are_skipped(tmp_path):
    report = make_all_figures(tmp_path, FigureInputs())
    assert FIGURES.keys() == FIGURE_CATALOG.keys()  # every catalogued figure is drawn
    assert set(report.skipped) == set(FIGURES) - {"2", "5"}
    assert "--evals" in report.skipped["7"] and "--runs" in report.skipped["6"]
    _check_outputs(report.written, 2)
    with pytest.raises(ValueError, match=r"Fig\. 7 needs --evals"):
        make_all_figures(tmp_path, FigureInputs(), ["7"])


def test_a_missing_table_is_named(pipeline, tmp_path):
    folder = tmp_path / "eval" / "fixed-3hz" / "seed0"
    folder.mkdir(parents=True)
    with pytest.raises(FileNotFoundError, match=r"seed0/velocity_sweep\.csv"):
        make_all_figures(tmp_path, FigureInputs(evals=[folder]), ["7"])
    (folder / "gait.csv").write_text("configuration,seed,time\nadaptive-curve,0,0.0\n")
    with pytest.raises(ValueError, match=r"gait\.csv lacks the column"):
        make_all_figures(tmp_path, FigureInputs(evals=[folder]), ["8"])


def test_one_configuration_figures_draw_what_was_evaluated(pipeline, tmp_path):
    """Fig. 8 and 9 show Adaptive Curve as the paper does, or else the configuration that was
    evaluated; a configuration asked for by name and absent is named."""
    baseline_only = [e for e in pipeline["evals"] if BASELINE in str(e)]
    report = make_all_figures(tmp_path, FigureInputs(evals=baseline_only), ["7", "8", "9"])
    _check_outputs(report.written, 3)
    gait = FigureInputs(evals=baseline_only).evaluation("gait.csv")
    with pytest.raises(ValueError, match=r"gait\.csv holds no rows of configuration 'adaptive"):
        figure_8(tmp_path, gait, configuration="adaptive-curve")


def test_seed_statistics_band_is_the_tables_iqm_and_bootstrap():
    table = pd.DataFrame({"x": [1, 1, 1, 1, 2], "y": [1.0, 2.0, 3.0, 10.0, 5.0]})
    stats = seed_statistics(table, "x", "y").set_index("x")
    assert stats.loc[1, "iqm"] == pytest.approx(2.5) and stats.loc[1, "n"] == 4  # mean 4.0
    expected = estimate([np.array([1.0, 2.0, 3.0, 10.0])], iqm)
    assert (stats.loc[1, "low"], stats.loc[1, "high"]) == (expected.ci_low, expected.ci_high)
    assert stats.loc[2, "low"] == stats.loc[2, "high"] == 5.0  # one seed: no interval
    assert stats.loc[2, "low"] == stats.loc[2, "high"] == 5.0  # one seed: no band


def test_fig2_phase_locks_and_xi_shifts_it():
    e = cpg_demo.TwoOscillatorExperiment()
    run = cpg_demo.simulate(e, xi_after=e.xi_after, kappa_after=e.kappa)
    difference = run["theta_2"] - run["theta_1"]
    before = difference[run["time"].between(e.switch_s - 0.5, e.switch_s)]
    after = difference[run["time"] > e.duration_s - 0.5]
    assert np.abs(before).max() < 1e-3  # phi = 0: locked in phase from a pi/2 start
    expected = math.asin(e.xi_after / (2 * e.coupling))  # d(theta_2 - theta_1)/dt = 0
    assert np.allclose(after, expected, atol=1e-3)


def test_fig2_amplitude_converges_to_eta_plus_kappa():
    e = cpg_demo.TwoOscillatorExperiment()
    run = cpg_demo.simulate(e, xi_after=0.0, kappa_after=e.kappa_after)
    before = run[run["time"].between(e.switch_s - 0.5, e.switch_s)]
    after = run[run["time"] > e.duration_s - 0.5]
    assert np.allclose(before[["r_1", "r_2"]], e.kappa, atol=1e-3)  # eta = 0
    assert np.allclose(after["r_1"], e.kappa, atol=1e-3)
    assert np.allclose(after["r_2"], e.kappa_after, atol=1e-3)
    assert np.allclose(run["psi_2"], run["r_2"] * np.cos(run["theta_2"]))  # chi = o = 0


def test_overlay_blends_only_changed_pixels():
    background = np.full((4, 4, 3), 200, np.uint8)
    frames = np.repeat(background[None], 2, axis=0)
    frames[0, 0, 0] = frames[1, 3, 3] = 0
    picture = overlays.overlay(frames, background)
    assert picture[1, 1].tolist() == [200] * 3
    assert picture[3, 3].tolist() == [0] * 3  # the last frame is opaque
    assert 0 < picture[0, 0, 0] < 200  # earlier frames are translucent


def test_snapshots_render_and_overlay(tmp_path):
    actor = build_actor(CONFIGURATIONS["adaptive-curve"].spec())
    checkpoint = save_checkpoint(tmp_path / "policy.pt", {
        "kind": "policy", "actor_spec": CONFIGURATIONS["adaptive-curve"].spec().to_dict(),
        "actor": actor.state_dict(),
        "train_config": TrainConfig(configuration="adaptive-curve").to_dict(),
    })
    path = record_snapshots(checkpoint, "flat", tmp_path / "snap", frames=2, width=64,
                            height=48, duration_s=0.4)
    with np.load(path) as data:
        assert data["frames"].shape == (2, 48, 64, 3)
        assert data["background"].shape == (48, 64, 3)
        assert str(data["configuration"]) == "adaptive-curve"
        assert not np.array_equal(data["frames"][0], data["background"])  # the robot shows
    # Fig. 10 reads four scenes: reuse the flat one under their names
    for scenario in SCENARIOS:
        with np.load(path) as data:
            np.savez(tmp_path / "snap" / f"{scenario}.npz", **{**data, "scenario": scenario})
    assert main(["figures", "--snapshots", str(tmp_path / "snap"), "--out",
                 str(tmp_path / "figs"), "--only", "1", "10"]) == 0
    for name in ("fig1_side_overlay", "fig10_robustness"):
        for suffix in (".png", ".pdf"):
            assert (tmp_path / "figs" / f"{name}{suffix}").stat().st_size > 1000


def test_cli_figures_error_names_the_file(pipeline, tmp_path, capsys):
    missing = tmp_path / "nowhere"
    assert main(["figures", "--evals", str(missing), "--out", str(tmp_path),
                 "--only", "7"]) == 2
    assert "nowhere/velocity_sweep.csv" in capsys.readouterr().err



def test_trainer_comparison_draws_the_committed_sac_and_ppo_runs(tmp_path):
    walking = Path(__file__).parents[1] / "results" / "reference" / "walking"
    sac, ppo = walking / "adaptive-curve-steer-seed0", walking / "ppo-adaptive-curve-steer-seed0"
    curve = learning_curve(ppo)
    timing = pd.read_csv(ppo / "timing.csv")
    first = curve.iloc[0]
    assert first["wall_time_h"] * 3600 == pytest.approx(
        np.interp(first["step"], timing["step"], timing["wall_time_s"]))
    assert run_label(sac) == "SAC adaptive-curve seed 0"
    assert run_label(ppo) == "PPO adaptive-curve seed 0"
    assert main(["trainer-comparison", "--runs", str(sac), str(ppo), "--out",
                 str(tmp_path)]) == 0
    for suffix in ("png", "pdf"):
        assert (tmp_path / f"trainer_comparison.{suffix}").stat().st_size > 10_000


def test_trainer_comparison_adds_turning_where_every_run_evaluated_it(tmp_path):
    walking = Path(__file__).parents[1] / "results" / "reference" / "walking"
    turning = tmp_path / "turning"
    shutil.copytree(walking / "adaptive-curve-steer-seed0", turning)
    metrics = pd.read_csv(turning / "metrics.csv")
    metrics["eval/yaw_tracked_rate"] = metrics["eval/walk_success_rate"] / 2
    metrics.to_csv(turning / "metrics.csv", index=False)
    assert "eval/yaw_tracked_rate" in learning_curve(turning)
    assert "eval/yaw_tracked_rate" not in learning_curve(walking / "adaptive-curve-steer-seed0")
    heights = {}
    for name, runs in (("both", [turning, turning]), ("mixed", [turning, walking /
                                                                   "adaptive-curve-steer-seed0"])):
        trainer_comparison(runs, tmp_path, name)
        heights[name] = image.imread(tmp_path / f"{name}.png").shape[0]
    assert heights["both"] > heights["mixed"]  # one more row of panels


def test_step_axis_is_logarithmic_only_for_runs_of_very_different_lengths():
    def curve(*steps):
        return pd.DataFrame({"step": steps})

    sac, sac_longer, ppo = curve(10_000, 250_000), curve(10_000, 900_000), curve(1536, 1_800_000)
    assert step_axis_scale([sac, sac_longer]) == "linear"  # 3.6x apart
    assert step_axis_scale([sac, ppo]) == "log"  # 7.2x apart
    assert step_axis_scale([ppo]) == "linear"


def test_the_figures_name_and_colour_every_configuration_in_its_order():
    from mlpcpg.figures import style

    assert list(style.LABELS) == list(style.COLORS) == list(CONFIGURATIONS)
