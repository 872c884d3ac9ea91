"""`mlpcpg evaluate` / `mlpcpg aggregate` end to end on tiny checkpoints, and bad input."""

import json

import pandas as pd
import pytest
import torch
from outputs import comparable

from mlpcpg.checkpoint import save_checkpoint
from mlpcpg.cli import main
from mlpcpg.evaluation.columns import AGGREGATE_TABLES, ID_COLUMNS, TABLES
from mlpcpg.policies.build import build_actor
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.robustness_scenes import SCENE_SETS, SCENES
from mlpcpg.settings.train_config import TrainConfig

TINY = ["--sweep-seconds", "2", "--warmup-seconds", "0.5", "--speed-step", "2",
        "--frequency-window-seconds", "1", "--ramp-seconds", "1", "--ramp-hold-seconds", "1",
        "--sliding-window-seconds", "1", "--trajectory-seconds", "1",
        "--robustness-seconds", "1", "--trials", "2"]


def policy_file(folder, configuration, seed=0, spec=None):
    """A policy.pt as the trainer writes it, with an untrained actor (of `spec` if given)."""
    policy = CONFIGURATIONS[configuration]
    torch.manual_seed(seed)
    return save_checkpoint(folder / f"{configuration}-{seed}.pt", {
        "kind": "policy",
        "train_config": TrainConfig(configuration=configuration, seed=seed).to_dict(),
        "actor_spec": (spec or policy.spec()).to_dict(),
        "actor": build_actor(policy.spec()).state_dict(),
    })


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    root = tmp_path_factory.mktemp("eval")
    checkpoint = policy_file(root, "adaptive-curve", seed=4)
    out = root / "out"
    assert main(["evaluate", "--checkpoint", str(checkpoint), "--out", str(out), *TINY]) == 0
    return out


def test_evaluate_writes_every_table_with_the_schema_columns(evaluated):
    for name, columns in TABLES.items():
        table = pd.read_csv(evaluated / name)
        assert table.columns.tolist()[:len(ID_COLUMNS) + len(columns)] == \
            [*ID_COLUMNS, *columns], name
        assert len(table) > 0, name
        assert (table["configuration"] == "adaptive-curve").all()
        assert (table["seed"] == 4).all()
    sweep = pd.read_csv(evaluated / "velocity_sweep.csv")
    assert sweep["command_speed"].tolist() == [0.0, 2.0, 4.0]
    gait = pd.read_csv(evaluated / "gait.csv")
    assert set(gait["command_speed"]) <= {1.0, 2.0, 3.0, 4.0}
    summary = pd.read_csv(evaluated / "trajectory_summary.csv")
    assert summary["trajectory"].tolist() == ["square_wave", "cosine_wave", "figure_eight",
                                              "four_leaved_clover"]
    robust = pd.read_csv(evaluated / "robustness.csv")
    assert len(robust) == len(SCENE_SETS["all"]) * 2 and robust["trial_seed"].nunique() == 2
    assert tuple(robust["scenario"].unique()) == SCENE_SETS["all"]
    matrices = pd.read_csv(evaluated / "cpg_matrices.csv")
    assert len(matrices) == 2 * 144
    record = json.loads((evaluated / "provenance.json").read_text())
    assert record["config"]["settings"]["trials"] == 2
    assert "cost_of_transport" in record["config"]["definitions"]
    assert record["git_commit"]


def test_evaluate_is_deterministic(evaluated, tmp_path):
    checkpoint = policy_file(tmp_path, "adaptive-curve", seed=4)
    args = ["evaluate", "--checkpoint", str(checkpoint), "--out", str(tmp_path / "again"),
            "--suite", "sweep", *TINY]
    assert main(args) == 0
    assert comparable(evaluated / "velocity_sweep.csv") == \
        comparable(tmp_path / "again" / "velocity_sweep.csv")
    assert not (tmp_path / "again" / "gait.csv").exists()


def test_phase_mlp_writes_nan_cpg_quantities(tmp_path):
    checkpoint = policy_file(tmp_path, "baseline-phase-mlp")
    out = tmp_path / "out"
    assert main(["evaluate", "--checkpoint", str(checkpoint), "--out", str(out),
                 "--suite", "sweep", "interpret", *TINY]) == 0
    sweep = pd.read_csv(out / "velocity_sweep.csv")
    assert sweep["hip_amplitude"].isna().all() and sweep["knee_amplitude"].isna().all()
    assert pd.read_csv(out / "cpg_matrices.csv")["value"].isna().all()
    assert pd.read_csv(out / "cpg_joints.csv")["amplitude"].isna().all()


def test_aggregate_cli_on_evaluations(evaluated, tmp_path):
    assert main(["aggregate", "--evals", str(evaluated), "--out", str(tmp_path)]) == 0
    for name in AGGREGATE_TABLES:
        assert (tmp_path / name).is_file()
    verdicts = pd.read_csv(tmp_path / "claims.csv")["verdict"]
    assert (verdicts == "not testable at this budget").all()  # one seed of one configuration


def corrupt_file(folder):
    (folder / "bad.pt").write_text("not a checkpoint")
    return folder / "bad.pt"


def foreign_file(folder):
    torch.save({"weights": 1}, folder / "foreign.pt")
    return folder / "foreign.pt"


@pytest.mark.parametrize(("make", "extra", "message"), [
    (lambda d: d / "missing.pt", [], "checkpoint not found"),
    (corrupt_file, [], "corrupt or truncated"),
    (foreign_file, [], "not an mlpcpg checkpoint"),
    (lambda d: policy_file(d, "adaptive-curve", spec=CONFIGURATIONS["baseline-phase-mlp"].spec()),
     [], "does not fit its 'phase-mlp' actor spec"),
    (lambda d: policy_file(d, "adaptive-curve"), ["--config", "fixed-3hz"],
     "expected 'fixed-3hz'"),
    (lambda d: policy_file(d, "adaptive-curve"), ["--trajectory", "spiral"],
     "unknown trajectory 'spiral'; allowed: square_wave"),
    (lambda d: policy_file(d, "adaptive-curve"), ["--trials", "0"], "trials"),
])
def test_bad_input_fails_at_once_naming_the_problem(tmp_path, capsys, make, extra, message):
    checkpoint = make(tmp_path)
    out = tmp_path / "out"
    assert main(["evaluate", "--checkpoint", str(checkpoint), "--out", str(out), *extra]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_unknown_suite_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["evaluate", "--checkpoint", "x.pt", "--out", str(tmp_path), "--suite", "walk"])
    assert stop.value.code == 2
    assert "invalid choice: 'walk'" in capsys.readouterr().err


def test_library_rejects_unknown_suite():
    from mlpcpg.evaluation.evaluate import resolve_suites

    with pytest.raises(ValueError, match="unknown suite 'walk'; allowed: all, sweep"):
        resolve_suites(["sweep", "walk"])
    assert resolve_suites(["interpret", "sweep"]) == ("sweep", "interpret")
    assert len(resolve_suites(["all"])) == 6


def test_every_suite_runs_in_the_env_the_policy_trained_in(tmp_path, monkeypatch):
    """A policy trained without filters and from the locked CPG start: every evaluation env is
    built without filters, the sweep also runs from the paper's start, provenance says so."""
    from mlpcpg.envs import jueying

    built = []

    class Recording(jueying.JueyingEnv):
        def __init__(self, config):
            built.append(config)
            super().__init__(config)

    monkeypatch.setattr(jueying, "JueyingEnv", Recording)
    config = TrainConfig(configuration="fixed-3hz", filters=False, cpg_start="locked")
    spec = config.actor_spec()
    checkpoint = save_checkpoint(tmp_path / "p.pt", {
        "kind": "policy", "train_config": config.to_dict(), "actor_spec": spec.to_dict(),
        "actor": build_actor(spec).state_dict(),
    })
    out = tmp_path / "out"
    assert main(["evaluate", "--checkpoint", str(checkpoint), "--out", str(out), "--suite",
                 "sweep", "ramp", "trajectory", "robustness", "--trajectory", "cosine_wave",
                 *TINY]) == 0
    # sweep, paper-start sweep, ramp, curve, and the scenes (a bump or block field per trial)
    worlds = sum(2 if SCENES[name].seeded_terrain else 1 for name in SCENE_SETS["all"])
    assert worlds == 2 + 1 + 1 + 1 + (1 + 2 * 5)
    assert len(built) == 1 + 1 + 1 + 1 + worlds
    assert all(c.observation_filter_hz is None and c.action_filter_hz is None for c in built)
    environment = json.loads((out / "provenance.json").read_text())["config"]["environment"]
    assert environment == {"env_overrides": config.env_overrides(), "cpg_start": "locked",
                           "paper_cpg_start_sweep": True}
    sweep = pd.read_csv(out / "velocity_sweep.csv")
    assert sweep.groupby("cpg_start")["as_trained"].all().to_dict() == {"locked": True,
                                                                          "paper": False}
    assert (sweep.groupby("cpg_start").size() == 3).all()
