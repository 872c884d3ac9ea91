"""The training entry point: outputs, provenance, determinism, resume after SIGKILL, bad input."""

import datetime
import itertools
import json
import math
import os
import pickletools
import random
import re
import signal
import socket
import subprocess
import sys
import time
import zipfile
from dataclasses import replace
from pathlib import Path

import pandas as pd
import pytest
import torch
from helpers import TINY_RUN, budget_flags
from outputs import comparable

from mlpcpg.checkpoint import CheckpointError, load_checkpoint, load_policy, save_checkpoint
from mlpcpg.cli import main
from mlpcpg.divergence import DivergenceError
from mlpcpg.envs.filters import ramped_cutoff
from mlpcpg.evaluation.columns import MOTION_SOURCES, WALK_FREQUENCIES
from mlpcpg.evaluation.statistics import format_rate, wilson_interval
from mlpcpg.evaluation.walk_checks import GAIT_TITLE, WALK_CHECK_MODES, walk_check_markdown
from mlpcpg.figures.figure_inputs import run_identity
from mlpcpg.policies.mlp_cpg import trot_phases
from mlpcpg.rl.sac import SACConfig
from mlpcpg.settings.actor_bounds import PRUNED_AT
from mlpcpg.settings.train_config import NEUTRAL, TrainConfig
from mlpcpg.training.dispatch import train, trainer
from mlpcpg.training.progress import (
    LEARNING,
    WARMING_UP,
    Heartbeat,
    format_progress,
    progress_record,
)
from mlpcpg.training.run_folder import changed_settings, selection_score
from mlpcpg.training.run_state import RunState

TINY = TINY_RUN


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    train(TINY, out, progress=False)
    return out


def test_outputs_and_provenance(tiny_run):
    for name in ("checkpoint.pt", "policy.pt", "metrics.csv", "timing.csv", "run.json"):
        assert (tiny_run / name).stat().st_size > 0, name
    metrics = pd.read_csv(tiny_run / "metrics.csv")
    assert metrics["step"].tolist() == [40, 80, 120, 160, 200, 240]
    for column in ("train/episode_return", "reward/forward_velocity", "reward/foot_placement",
                   "loss/critic", "loss/actor", "loss/frequency", "temperature",
                   "train/frequency", "eval/distance_m", "eval/walk_success_rate"):
        assert column in metrics.columns, column
    assert metrics["loss/critic"].iloc[-1] > 0
    run = json.loads((tiny_run / "run.json").read_text())
    for key in ("config", "seed", "package_version", "git_commit", "started", "finished"):
        assert key in run, key
    assert run["arithmetic"]["cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert run["arithmetic"]["threads"] == TINY.threads
    assert run["resumed_under_other_arithmetic"] == []
    assert run["config"]["configuration"] == "adaptive-curve" and run["steps"] == 240
    actor, payload = load_policy(tiny_run / "policy.pt", "adaptive-curve")
    assert payload["provenance"]["seed"] == 0
    assert type(actor).__name__ == "MLPCPGActor"


def test_best_policy_is_the_actor_of_the_best_evaluation(tiny_run):
    evals = pd.read_csv(tiny_run / "metrics.csv").dropna(subset=["eval/distance_m"])
    assert len(evals) == 2  # at 120 and 240 steps
    scores = list(zip(evals["eval/walk_success_rate"], evals["eval/distance_m"], strict=True))
    best_step = int(evals["step"].iloc[scores.index(max(scores))])
    _, payload = load_policy(tiny_run / "best_policy.pt", "adaptive-curve")
    assert payload["progress"]["step"] == best_step
    best = load_checkpoint(tiny_run / "checkpoint.pt")["progress"]["best"]
    assert best["step"] == best_step and best["distance_m"] == max(scores)[1]


def test_the_turning_evaluation_is_logged_chooses_the_best_and_leaves_training_alone(
        tiny_run, tmp_path):
    out = tmp_path / "turning"
    train(replace(TINY, eval_yaw_rate=0.5), out, progress=False)
    metrics, plain = pd.read_csv(out / "metrics.csv"), pd.read_csv(tiny_run / "metrics.csv")
    evals = metrics.dropna(subset=["eval/yaw_tracked_rate"])
    assert evals["step"].tolist() == [120, 240]
    assert evals["eval/yaw_tracked_rate"].between(0, 1).all()
    assert {"eval/yaw_rate_pos", "eval/yaw_rate_neg"} <= set(metrics.columns)
    trained = [c for c in plain.columns if not c.startswith("eval/")]
    pd.testing.assert_frame_equal(metrics[trained], plain[trained])  # same training numbers
    best = load_checkpoint(out / "checkpoint.pt")["progress"]["best"]
    scores = [selection_score({k.removeprefix("eval/"): v for k, v in row.items()})
              for _, row in evals.iterrows()]
    assert best["step"] == int(evals["step"].iloc[scores.index(max(scores))])
    assert "yaw_tracked_rate" in best
    assert "turns" in format_progress(json.loads((out / "progress.json").read_text()))


def test_selection_score_adds_the_tracked_rate_where_turning_was_evaluated():
    walker = {"walk_success_rate": 0.6, "distance_m": 8.0}
    assert selection_score(walker) == (0.6, 8.0)
    turner = {"walk_success_rate": 0.4, "yaw_tracked_rate": 0.5, "distance_m": 6.0}
    assert selection_score(turner) > selection_score({**walker, "yaw_tracked_rate": 0.2})


@pytest.mark.numerics
def test_same_seed_same_metrics_and_different_seed_differs(tiny_run, tmp_path):
    """Bit for bit: the same process, capability and thread count run the same kernels."""
    train(TINY, tmp_path / "again", progress=False)
    train(replace(TINY, seed=1), tmp_path / "other", progress=False)
    reference = comparable(tiny_run / "metrics.csv")
    assert comparable(tmp_path / "again" / "metrics.csv") == reference
    assert comparable(tmp_path / "other" / "metrics.csv") != reference
    assert comparable(tmp_path / "again" / "run.json") == comparable(tiny_run / "run.json")


@pytest.fixture(scope="module")
def tiny_process_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("process-run")
    train(replace(TINY, collector="process"), out, progress=False)
    return out


@pytest.mark.numerics
def test_inline_and_process_collectors_draw_the_same_streams(tmp_path):
    """Without updates the acting weights never change, so the two collectors differ in
    nothing: the same episodes, the same replay buffer, the same metrics."""
    no_updates = replace(TINY, steps=120, learning_starts=120, eval_interval=120)
    buffers = []
    for collector in ("inline", "process"):
        train(replace(no_updates, collector=collector), tmp_path / collector, progress=False)
        buffers.append(load_checkpoint(tmp_path / collector / "checkpoint.pt")["buffer"])
    assert comparable(tmp_path / "inline" / "metrics.csv") == \
        comparable(tmp_path / "process" / "metrics.csv")
    inline, process = buffers
    assert (inline["size"], inline["data"].keys()) == (process["size"], process["data"].keys())
    for name, value in inline["data"].items():
        assert torch.equal(value, process["data"][name]), name


def test_a_checkpoint_of_another_seed_plan_is_not_resumed(tiny_run, tmp_path):
    payload = load_checkpoint(tiny_run / "checkpoint.pt")
    del payload["rng"]["seed_plan"]  # as written before seed plan 2
    out = tmp_path / "plan1"
    out.mkdir()
    save_checkpoint(out / "checkpoint.pt", payload)
    (out / "run.json").write_text((tiny_run / "run.json").read_text())
    with pytest.raises(ValueError, match="written with seed plan 1; this code draws seed plan 2"):
        trainer(replace(TINY, steps=480), [out], resume=True, progress=False)


@pytest.mark.numerics
@pytest.mark.parametrize("collector", ["inline", "process"])
def test_sigkill_then_resume_matches_uninterrupted_run(collector, request, tmp_path):
    """Bit for bit: resumed on the machine and capability that made the checkpoint."""
    reference = request.getfixturevalue("tiny_run" if collector == "inline"
                                        else "tiny_process_run")
    out = tmp_path / "killed"
    args = [sys.executable, "-m", "mlpcpg.cli", "train", "--config", "adaptive-curve",
            "--out", str(out), "--no-progress", "--collector", collector, *budget_flags(TINY)]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not (out / "checkpoint.pt").exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(random.uniform(0.0, 1.0))  # an arbitrary moment after the first checkpoint
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    step_at_kill = load_checkpoint(out / "checkpoint.pt")["progress"]["step"]
    assert step_at_kill < 240, "the run finished before it could be killed"
    subprocess.run([*args, "--resume"], check=True, timeout=300)
    assert comparable(out / "metrics.csv") == comparable(reference / "metrics.csv")
    resumed, _ = load_policy(out / "best_policy.pt")
    uninterrupted, _ = load_policy(reference / "best_policy.pt")
    for a, b in zip(resumed.state_dict().values(), uninterrupted.state_dict().values(),
                    strict=True):
        assert torch.equal(a, b)


def test_resume_after_a_settings_change_starts_afresh_and_keeps_the_old_checkpoint(
        tiny_run, tmp_path, capsys):
    out = tmp_path / "changed"
    out.mkdir()
    (out / "checkpoint.pt").write_bytes((tiny_run / "checkpoint.pt").read_bytes())
    loop = trainer(replace(TINY, log_interval=20, threads=2), [out], resume=True,
                   progress=False)
    assert loop.step == 0
    assert "other settings (log_interval); moved to checkpoint.stale.pt" in \
        capsys.readouterr().err
    assert (out / "checkpoint.stale.pt").exists() and not (out / "checkpoint.pt").exists()
    # a machine fact alone (threads) does not invalidate a checkpoint
    resumed = trainer(replace(TINY, threads=2), [tiny_run], resume=True, progress=False)
    assert resumed.step == 240
    resumed.algorithm.close()


def test_a_resumed_run_can_extend_its_budget_but_not_cut_it(tiny_run, tmp_path, capsys):
    out = tmp_path / "extended"
    out.mkdir()
    (out / "checkpoint.pt").write_bytes((tiny_run / "checkpoint.pt").read_bytes())
    loop = trainer(replace(TINY, steps=280), [out], resume=True, progress=False)
    assert loop.step == 240
    loop.run()
    metrics = pd.read_csv(out / "metrics.csv")
    assert metrics["step"].tolist()[-2:] == [240, 280]
    (out / "checkpoint.stale.pt").unlink(missing_ok=True)
    trainer(replace(TINY, steps=200), [out], resume=True, progress=False)
    assert "steps (below the checkpoint's step)" in capsys.readouterr().err


@pytest.mark.parametrize("recorded", ["other", "unknown"])
def test_a_resume_under_other_arithmetic_says_so_and_continues(recorded, tiny_run, tmp_path,
                                                              capsys):
    """A checkpoint written under another capability (or before the arithmetic was recorded)
    resumes, with a warning and a note in run.json: the continuation is not bit-identical."""
    payload = load_checkpoint(tiny_run / "checkpoint.pt")
    if recorded == "other":
        payload["provenance"]["arithmetic"]["cpu_capability"] = "OTHER"  # none of torch's
    else:
        for key in ("arithmetic", "resumed_under_other_arithmetic"):  # as written before them
            del payload["provenance"][key]
    out = tmp_path / recorded
    out.mkdir()
    save_checkpoint(out / "checkpoint.pt", payload)
    loop = trainer(replace(TINY, steps=280), [out], resume=True, progress=False)
    err = capsys.readouterr().err
    assert loop.step == 240
    if recorded == "other":
        assert "WARNING" in err and "cpu_capability: OTHER -> " in err
        assert "no longer bit-identical to an uninterrupted run" in err
    else:
        assert "arithmetic of " in err and " is unknown" in err
    loop.run()
    notes = json.loads((out / "run.json").read_text())["resumed_under_other_arithmetic"]
    assert [note["step"] for note in notes] == [240]
    assert (notes[0]["checkpoint_arithmetic"] is None) == (recorded == "unknown")


def test_divergence_stops_with_the_step_and_keeps_the_checkpoint(tmp_path, monkeypatch):
    # The paper's start (section III-H): its first episodes end within a few steps, so
    # checkpoints fall before the divergence at step 100.
    loop = trainer(replace(TINY, task="paper", checkpoint_interval=20), [tmp_path],
                   progress=False)
    original = loop.algorithm.agent.update

    def poisoned(batch, noise, **options):
        metrics = original(batch, noise, **options)
        if loop.step >= 100:
            metrics["loss/critic"] = torch.tensor(math.nan)
        return metrics

    monkeypatch.setattr(loop.algorithm.agent, "update", poisoned)
    with pytest.raises(DivergenceError, match="loss/critic became nan at step 100"):
        loop.run()
    assert 20 <= load_checkpoint(tmp_path / "checkpoint.pt")["progress"]["step"] < 100


@pytest.mark.parametrize("kwargs, message", [
    ({"steps": 0}, "train.steps must be an integer >= 1, got 0"),
    ({"steps": -5}, "train.steps must be an integer >= 1"),
    ({"steps": 1.5}, "train.steps must be an integer >= 1, got 1.5"),
    ({"steps": True}, "train.steps must be an integer >= 1, got True"),
    ({"configuration": "fixed-4hz"},
     "train.configuration must be one of fixed-1.5hz, fixed-3hz, adaptive-curve"),
    ({"task": "moon"}, "train.task must be one of paper, forward, steer, got 'moon'"),
    ({"seed": -1}, "train.seed must be an integer >= 0"),
    ({"cpg_init": "pace"}, "train.cpg_init must be one of zero, mirror-trot, got 'pace'"),
    ({"xi_bound": -1.0}, "train.xi_bound must be a finite number > 0 [rad/s], got -1.0"),
    ({"collector": "thread"}, "train.collector must be one of inline, process, got 'thread'"),
    ({"learning_starts": -1}, "train.learning_starts must be an integer >= 0"),
    ({"xi_bound": math.inf}, "train.xi_bound must be a finite number > 0 [rad/s], got inf"),
    ({"filters": "no"}, "train.filters must be true or false, got 'no'"),
    ({"initial_amplitude": 1.4}, "train.initial_amplitude must be a finite number in (0, 1.4)"),
    ({"threads": 0}, "train.threads must be an integer >= 1"),
    ({"observe_action_filter": True, "action_filter": False},
     "train.observe_action_filter needs the action filter"),
    ({"observe_action_filter": True, "filters": False},
     "train.observe_action_filter needs the action filter"),
])
def test_bad_train_config(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        replace(TINY, **kwargs)


def test_unknown_config_key_is_named():
    with pytest.raises(ValueError, match=r"unknown train config key\(s\) \['stepz'\]"):
        TrainConfig.from_dict({"stepz": 10})
    with pytest.raises(ValueError, match=r"unknown sac config key\(s\) \['gamma'\]"):
        TrainConfig.from_dict({"sac": {"gamma": 0.9}})
    with pytest.raises(ValueError, match=re.escape(
            "train.batch_size is a SACConfig field: write it under train.sac (train: {sac: "
            "{batch_size: ...}}); train.num_envs is a PPOConfig field: write it under train.ppo")):
        TrainConfig.from_dict({"steps": 10, "batch_size": 16, "num_envs": 2})
    assert TrainConfig.from_dict(TINY.to_dict()) == TINY


@pytest.mark.parametrize(("data", "message"), [
    ({"command_resample_s": 4.0}, "train.command_resample_s was removed"),
    ({"yaw_rate_kernel": -4.6}, "train.yaw_rate_kernel was removed"),
    ({"phase_features": "sincos"}, "train.phase_features was removed"),
    ({"task": "turn"}, "train.task turn was removed"),
    ({"cpg_init": "trot"}, "train.cpg_init trot was removed"),
    ({"configuration": "fixed-2hz"}, "train.configuration fixed-2hz was removed"),
    ({"sac": {"next_cpg_state": "action"}}, "sac.next_cpg_state action was removed"),
])
def test_a_config_of_an_abandoned_experiment_is_refused_naming_the_commit_that_makes_it(
        data, message):
    """Options of abandoned experiments are gone (docs/campaign.md); a config asking for one
    names the commit where such a run is still made. The value that does what the code does
    now (NEUTRAL) is still accepted, and changes nothing."""
    with pytest.raises(ValueError, match=re.escape(f"{message} (make such a run at commit "
                                                   f"{PRUNED_AT})")):
        TrainConfig.from_dict(data)
    assert TrainConfig.from_dict(dict(NEUTRAL)) == TrainConfig()


def test_a_committed_run_of_an_abandoned_experiment_still_reads():
    """A run.json/checkpoint record with retired settings reads (seed, env) with them dropped
    and a retired value read as today's default; its resume is refused as a changed setting."""
    recorded = {**TrainConfig(seed=3).to_dict(), "task": "turn", "cpg_init": "trot",
                "command_resample_s": 4.0, "phase_features": "wrapped",
                "sac": {**TrainConfig().to_dict()["sac"], "next_cpg_state": "action",
                        "use_frequency_loss": True}}
    config = TrainConfig.from_checkpoint(recorded)
    assert (config.seed, config.task, config.cpg_init, config.sac.next_cpg_state) == \
        (3, "forward", "zero", "stored")
    assert changed_settings(recorded, TrainConfig(seed=3).to_dict()) == \
        ["command_resample_s", "cpg_init", "sac.next_cpg_state", "task"]


REFERENCE = Path(__file__).resolve().parents[1] / "results" / "reference"


def test_every_committed_checkpoint_holds_its_settings_as_plain_data():
    """A checkpoint records its settings as plain data (TrainConfig.to_dict), never as a
    pickled class of the package, so the committed checkpoints of every format load, settings
    included, wherever the settings classes live (they moved to mlpcpg/settings/)."""
    paths = sorted(REFERENCE.rglob("*.pt"))
    assert len(paths) > 50
    for path in paths:
        with zipfile.ZipFile(path) as archive:
            pickled = archive.read(next(n for n in archive.namelist() if n.endswith("data.pkl")))
        assert not [arg for _, arg, _ in pickletools.genops(pickled)
                    if isinstance(arg, str) and arg.startswith("mlpcpg")], path
        _, payload = load_policy(path)
        assert TrainConfig.from_checkpoint(payload["train_config"]).seed >= 0


def test_non_finite_parameters_never_overwrite_the_checkpoint(tmp_path):
    loop = trainer(TINY, [tmp_path], progress=False)
    loop._checkpoint(loop.clock())
    good = (tmp_path / "checkpoint.pt").read_bytes()
    with torch.no_grad():
        loop.algorithm.actor.coupling[0, 0] = math.inf
    with pytest.raises(DivergenceError, match=r"parameter actor\.coupling is not finite at step 0"):
        loop._checkpoint(loop.clock())
    loop.algorithm.close()
    assert (tmp_path / "checkpoint.pt").read_bytes() == good


def test_nan_in_a_config_value_is_rejected():
    message = r"sac\.learning_rate must be a finite number > 0, got nan"
    with pytest.raises(ValueError, match=message):
        SACConfig(learning_rate=math.nan)
    with pytest.raises(ValueError, match=re.escape("sac.discount must be a finite number in "
                                                   "(0, 1), got 1.0")):
        SACConfig(discount=1.0)
    with pytest.raises(ValueError, match=re.escape("sac.target_entropy must be a finite number "
                                                   "or null, got nan")):
        SACConfig(target_entropy=math.nan)


def test_every_config_field_is_a_train_option(tmp_path):
    """`mlpcpg train --<field-name>` sets every TrainConfig and SACConfig field."""
    import argparse
    from dataclasses import fields

    from mlpcpg.cli import _add_train
    from mlpcpg.settings.options import from_arguments
    parser = argparse.ArgumentParser()
    _add_train(parser.add_subparsers(dest="command"))
    args = parser.parse_args([
        "train", "--config", "fixed-3hz", "--steps", "7", "--out", str(tmp_path),
        "--no-filters", "--no-learn-coupling", "--discount", "0.9", "--cpg-lr", "1e-4",
        "--updates-per-step", "2", "--next-cpg-state", "recomputed", "--target-entropy", "-6"])
    config = TrainConfig(**from_arguments(args, TrainConfig),
                         sac=SACConfig(**from_arguments(args, SACConfig)))
    assert (config.configuration, config.steps, config.filters, config.learn_coupling) == \
        ("fixed-3hz", 7, False, False)
    assert (config.sac.discount, config.sac.cpg_learning_rate, config.sac.updates_per_step,
            config.sac.next_cpg_state, config.sac.target_entropy) == \
        (0.9, 1e-4, 2, "recomputed", -6)
    defaults = TrainConfig(configuration="fixed-3hz", steps=7)
    untouched = {f.name for f in fields(TrainConfig)} - {
        "configuration", "steps", "filters", "learn_coupling", "sac"}
    assert all(getattr(config, name) == getattr(defaults, name) for name in untouched)


@pytest.mark.parametrize(("flags", "observation_hz", "action_hz"), [
    ([], 10.0, 5.0), (["--no-filters"], None, None),
    (["--no-observation-filter"], None, 5.0), (["--no-action-filter"], 10.0, None),
    (["--no-filters", "--observation-filter"], None, None)])
def test_each_filter_can_be_left_out_alone(flags, observation_hz, action_hz):
    """--no-observation-filter and --no-action-filter leave one Fig. 4 filter out of every
    env the run trains and is evaluated in; --no-filters leaves out both, whatever the two."""
    import argparse

    from mlpcpg.cli import _add_train
    from mlpcpg.envs.jueying import make_env
    from mlpcpg.settings.options import from_arguments
    parser = argparse.ArgumentParser()
    _add_train(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["train", "--config", "fixed-3hz", "--steps", "7", "--out", "x",
                              *flags])
    config = TrainConfig(**from_arguments(args, TrainConfig))
    with make_env("forward", **config.env_overrides()) as env:
        robot = env.unwrapped
        assert (robot.config.observation_filter_hz, robot.config.action_filter_hz) == \
            (observation_hz, action_hz)
        assert [robot.obs_filter is not None, robot.action_filter is not None] == \
            [observation_hz is not None, action_hz is not None]


def test_cli_reports_bad_input_clearly(tmp_path, capsys):
    assert main(["train", "--config", "adaptive-curve", "--steps", "0",
                 "--out", str(tmp_path)]) == 2
    assert "train.steps must be an integer >= 1" in capsys.readouterr().err
    locked = tmp_path / "locked"
    locked.mkdir()
    os.chmod(locked, 0o500)
    if os.access(locked, os.W_OK):  # root ignores permissions: use a path under a file
        locked = tmp_path / "a_file"
        locked.write_text("")
        locked = locked / "run"
    assert main(["train", "--config", "adaptive-curve", "--steps", "10",
                 "--out", str(locked)]) == 2
    err = capsys.readouterr().err
    assert "mlpcpg train: error:" in err and str(locked) in err


def test_corrupt_truncated_and_foreign_checkpoints(tiny_run, tmp_path):
    data = (tiny_run / "policy.pt").read_bytes()
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="corrupt or truncated"):
        load_policy(truncated)
    with pytest.raises(CheckpointError, match="not found"):
        load_policy(tmp_path / "missing.pt")
    with pytest.raises(CheckpointError, match="holds configuration 'adaptive-curve'"):
        load_policy(tiny_run / "policy.pt", "fixed-3hz")
    payload = torch.load(tiny_run / "policy.pt", weights_only=False)

    def resave(name, data):
        save_checkpoint(tmp_path / name, {k: v for k, v in data.items() if k != "format_version"})

    resave("foreign.pt", {**payload, "actor_spec": {"actor_type": "phase-mlp",
                                                    "fixed_frequency": 2.0}})
    with pytest.raises(CheckpointError, match="does not fit its 'phase-mlp' actor spec"):
        load_policy(tmp_path / "foreign.pt")
    resave("bad-spec.pt", {**payload, "actor_spec": {"actor_type": "mlp-lstm"}})
    with pytest.raises(CheckpointError, match=r"invalid actor spec.*unknown actor_type"):
        load_policy(tmp_path / "bad-spec.pt")
    # written before the spec was stored: actor_type, and the options in train_config
    older = {k: v for k, v in payload.items() if k != "actor_spec"}
    resave("older.pt", {**older, "actor_type": "mlp-cpg"})
    actor, _ = load_policy(tmp_path / "older.pt")
    assert actor.cpg_start == payload["train_config"]["cpg_start"]
    resave("older-foreign.pt", {**older, "actor_type": "phase-mlp"})
    with pytest.raises(CheckpointError, match="holds a 'phase-mlp' actor"):
        load_policy(tmp_path / "older-foreign.pt")
    payload["format_version"] = 99
    torch.save(payload, tmp_path / "future.pt")
    with pytest.raises(CheckpointError, match="format version 99"):
        load_policy(tmp_path / "future.pt")


def test_export_policy_from_a_training_checkpoint(tiny_run, tmp_path):
    out = tmp_path / "exported" / "policy.pt"
    assert main(["export-policy", "--checkpoint", str(tiny_run / "checkpoint.pt"),
                 "--out", str(out)]) == 0
    actor, payload = load_policy(out, "adaptive-curve")
    reference, _ = load_policy(tiny_run / "policy.pt")
    for a, b in zip(actor.state_dict().values(), reference.state_dict().values(), strict=True):
        assert torch.equal(a, b)
    assert payload["progress"]["step"] == 240
    assert comparable(out.parent / "metrics.csv") == comparable(tiny_run / "metrics.csv")
    exported_run = json.loads((out.parent / "run.json").read_text())
    trained_run = json.loads((tiny_run / "run.json").read_text())
    for key in ("config", "seed", "git_commit", "steps", "episodes", "started"):
        assert exported_run[key] == trained_run[key]
    assert run_identity(out.parent) == ("adaptive-curve", trained_run["seed"])
    assert main(["export-policy", "--checkpoint", str(tiny_run / "policy.pt"),
                 "--out", str(tmp_path / "x.pt")]) == 2


def test_walk_check_cli(tiny_run, tmp_path, capsys):
    out = tmp_path / "walking.json"
    assert main(["walk-check", "--checkpoint", str(tiny_run / "policy.pt"), "--episodes", "2",
                 "--out", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["summary"]["episodes"] == 2 and len(report["episodes"]) == 2
    assert report["summary"]["walked"] == sum(e["walked"] for e in report["episodes"])
    assert "walked" in capsys.readouterr().out
    assert report["arithmetic"]["cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    again = tmp_path / "again.json"  # the same check, at another time: the same output
    assert main(["walk-check", "--checkpoint", str(tiny_run / "policy.pt"), "--episodes", "2",
                 "--out", str(again)]) == 0
    assert comparable(again) == comparable(out)
    assert main(["walk-check", "--checkpoint", str(tmp_path / "none.pt")]) == 2
    assert "checkpoint not found" in capsys.readouterr().err


def test_a_walk_check_without_frequency_readings_shows_none():
    row = {"configuration": "baseline-phase-mlp", "seed": 0, "step": 10, "heading_hold": "1/1",
           "oscillation_std": float("nan"), "setpoint_std": float("nan"),
           "setpoint_step": float("nan")}  # a check written before the frequency readings
    assert walk_check_markdown(pd.DataFrame([row])).splitlines()[-1].endswith("| n/a |")


def test_walk_checks_of_every_mode_make_one_table(tiny_run, tmp_path, capsys):
    paths = []
    for mode, flags in WALK_CHECK_MODES.items():
        paths.append(tmp_path / f"{mode}.json")
        assert main(["walk-check", "--checkpoint", str(tiny_run / "policy.pt"), "--episodes",
                     "1", *flags.split(), "--out", str(paths[-1])]) == 0
    assert main(["walk-check-table", "--checks", *map(str, paths),
                 "--out", str(tmp_path / "tables" / "walk_checks.md")]) == 0
    table = pd.read_csv(tmp_path / "tables" / "walk_checks.csv")
    assert (table["configuration"].tolist(), table["seed"].tolist()) == (
        [TINY.configuration], [TINY.seed])
    yaw = json.loads(paths[2].read_text())["summary"]
    assert yaw["commanded_yaw_rate"] == 0.5
    assert table["yaw+0.5_mean_yaw_rate"].item() == pytest.approx(yaw["mean_yaw_rate"])
    assert table["yaw+0.5_tracked"].item() == yaw["tracked_yaw_rate"]
    markdown = (tmp_path / "tables" / "walk_checks.md").read_text()
    assert "| configuration | seed | step | plain | heading hold | yaw +0.5 rad/s |" in markdown
    hold = json.loads(paths[1].read_text())["summary"]
    assert table["setpoint_std"].item() == pytest.approx(hold["setpoint_std"])
    assert table["kneeling"].item() == pytest.approx(hold["kneeling"])
    assert 0.0 < hold["base_height"] < 1.0
    assert " / ".join(f"{hold[name]:.2f}" for name in MOTION_SOURCES) in markdown
    parts = [hold[name] for name in WALK_FREQUENCIES[1:]]
    assert hold["oscillator_frequency"] == pytest.approx(sum(parts))
    assert f"{hold['oscillator_frequency']:.2f} = {parts[0]:.2f} + " in markdown
    assert table["coupling_frequency"].item() == pytest.approx(hold["coupling_frequency"])
    tracked = format_rate(yaw["tracked_yaw_rate"], 1)  # with its Wilson interval
    assert f"{tracked} tracked, mean {yaw['mean_yaw_rate']:+.2f} rad/s" in markdown
    low, high = wilson_interval(hold["walked"], 1)
    assert (table["heading_hold_walked_ci_low"].item(),
            table["heading_hold_walked_ci_high"].item()) == pytest.approx((low, high))
    assert table["heading_hold_episodes"].item() == 1
    # the gait readings of the heading-hold episodes, in the summary, the CSV and the Markdown
    assert 0.0 <= hold["gait/torque_saturation_max_joint_type"] <= 1.0
    assert table["gait/action_change_per_step"].item() == \
        pytest.approx(hold["gait/action_change_per_step"])
    assert GAIT_TITLE in markdown
    assert f"{hold['gait/torque_saturation_max_joint_type']:.2f} / " \
        f"{hold['gait/action_change_per_step']:.2f} / " in markdown
    assert "specific to the CPU" in json.loads(paths[1].read_text())["episodes_note"]
    renamed = tmp_path / "check.json"
    renamed.write_text(paths[0].read_text())
    capsys.readouterr()
    assert main(["walk-check-table", "--checks", str(renamed), "--out",
                 str(tmp_path / "t.md")]) == 2
    assert "must be one of plain.json" in capsys.readouterr().err


def test_a_policy_is_rebuilt_with_its_architecture_options(tmp_path):
    config = replace(TINY, steps=60, learning_starts=20, log_interval=20, eval_interval=60,
                     checkpoint_interval=60, cpg_init="mirror-trot", xi_bound=1.0)
    loop = trainer(config, [tmp_path], progress=False)
    loop.run()
    actor, _ = load_policy(tmp_path / "policy.pt", "adaptive-curve")
    assert torch.equal(actor.start_pattern, trot_phases(True)) and actor.xi_bound == 1.0
    trained = loop.algorithm.actor
    obs = torch.zeros(1, trained.feedback[0].in_features - 24)  # all but the CPG state
    state = trained.initial_state(1, torch.Generator().manual_seed(0))
    assert torch.equal(actor(obs, state).mean, trained.eval()(obs, state).mean)


def test_a_run_observing_its_action_filter_trains_mirrors_and_is_checked_observing_it(
        tmp_path):
    """observe_action_filter: the actor and the critics read 60 values, the mirror
    augmentation mirrors the readout too, and the policy is walk-checked in an env that
    observes its filter (the checkpoint's settings)."""
    config = replace(TINY, steps=60, learning_starts=20, log_interval=20, eval_interval=60,
                     checkpoint_interval=60, observe_action_filter=True,
                     sac=replace(TINY.sac, mirror_probability=0.5))
    loop = trainer(config, [tmp_path], progress=False)
    loop.run()
    trained = loop.algorithm.actor
    state = trained.initial_state(1)
    assert loop.algorithm.agent.critic_features(torch.zeros(1, 60), state).shape[-1] == \
        60 + trained.state_features(state).shape[-1]
    actor, _ = load_policy(tmp_path / "policy.pt", "adaptive-curve")
    assert actor.feedback[0].in_features == 60 + 24 and actor.obs_scale.numel() == 60
    assert main(["walk-check", "--checkpoint", str(tmp_path / "policy.pt"), "--episodes", "1",
                 "--out", str(tmp_path / "check.json")]) == 0


def test_a_run_with_an_action_rate_penalty_trains_on_it_and_logs_it(tiny_run, tmp_path):
    """action_rate_weight reaches the env the run collects in: its term is logged (negative:
    an untrained policy's targets move) beside Table V's; without it the term is 0."""
    config = replace(TINY, steps=40, learning_starts=20, log_interval=20, eval_interval=40,
                     checkpoint_interval=40, action_rate_weight=0.5)
    assert config.env_overrides() == {"action_rate_weight": 0.5}
    trainer(config, [tmp_path], progress=False, tensorboard=False).run()
    metrics = pd.read_csv(tmp_path / "metrics.csv")
    assert (metrics["reward/action_rate"] < 0).all()
    assert (pd.read_csv(tiny_run / "metrics.csv")["reward/action_rate"] == 0).all()
    with pytest.raises(ValueError, match=r"train\.action_rate_weight must be"):
        TrainConfig(steps=7, action_rate_weight=-0.1)


def test_a_reweighted_swing_stance_term_reaches_every_env_of_the_run():
    """swing_stance_weight (swing-height shaping) is an override of the envs the run trains
    and is evaluated in, none at the paper's numerator 2."""
    assert TrainConfig().env_overrides() == {}
    config = TrainConfig(swing_stance_weight=6.0)
    assert config.env_overrides() == {"swing_stance_weight": 6.0}
    assert config.training_env_overrides() == {"swing_stance_weight": 6.0}
    with pytest.raises(ValueError, match=r"train\.swing_stance_weight must be"):
        TrainConfig(steps=7, swing_stance_weight=-1.0)


def test_a_swing_clearance_reward_reaches_every_env_of_the_run():
    """swing_clearance_weight is an override of the envs the run trains and is evaluated in,
    none at 0 (the paper's reward)."""
    config = TrainConfig(swing_clearance_weight=4.0)
    assert config.env_overrides() == {"swing_clearance_weight": 4.0}
    assert config.training_env_overrides() == {"swing_clearance_weight": 4.0}
    with pytest.raises(ValueError, match=r"train\.swing_clearance_weight must be"):
        TrainConfig(steps=7, swing_clearance_weight=-1.0)


def test_pushes_and_noise_reach_the_envs_a_run_collects_in_and_not_its_evaluations(tmp_path):
    """push_interval, push_speed and observation_noise go to the training env only: the
    in-training evaluation (and every later evaluation of the policy, through env_overrides)
    runs undisturbed and exact."""
    config = replace(TINY, push_interval=2.0, push_speed=0.3, observation_noise=0.5)
    assert config.training_env_overrides() == {**config.env_overrides(), "push_interval_s": 2.0,
                                               "push_speed": 0.3, "observation_noise": 0.5}
    assert not {"push_interval_s", "observation_noise"} & set(config.env_overrides())
    assert TINY.training_env_overrides() == TINY.env_overrides()
    loop = trainer(config, [tmp_path], progress=False, tensorboard=False)
    try:
        assert loop.algorithm.env.pusher.period_steps == 50
        assert loop.algorithm.eval_env.pusher.period_steps is None
        assert loop.algorithm.env.observation_noise.widths is not None
        assert loop.algorithm.eval_env.observation_noise.widths is None
    finally:
        loop.algorithm.close()
    with pytest.raises(ValueError, match=r"train\.push_interval must be 0 or at least one"):
        TrainConfig(steps=7, push_interval=0.01)
    with pytest.raises(ValueError, match=r"train\.push_speed must be"):
        TrainConfig(steps=7, push_speed=0.0)
    with pytest.raises(ValueError, match=r"train\.observation_noise must be"):
        TrainConfig(steps=7, observation_noise=-1.0)


def test_the_action_filter_ramp_trains_alone_and_keeps_its_clock_across_a_resume(tmp_path):
    """action_filter_start goes to the training env only (evaluations filter at the paper's 5
    Hz); the env's policy steps, the ramp's clock, travel with the collector's random state,
    so a run resumed from a checkpoint filters its next episode as the uninterrupted run."""
    config = replace(TINY, action_filter_start=20.0, action_filter_ramp=100)
    assert config.training_env_overrides() == {**config.env_overrides(),
                                               "action_filter_start_hz": 20.0,
                                               "action_filter_ramp_steps": 100}
    loop = trainer(config, [tmp_path], progress=False, tensorboard=False)
    try:
        collector, env = loop.algorithm.collector, loop.algorithm.env
        assert env.action_filter.cutoff_hz == 20.0
        assert loop.algorithm.eval_env.action_filter.cutoff_hz == 5.0
        while collector.step().episode is None:
            pass
        saved = collector.rng_state()
        steps = saved["env_lifetime_steps"]
        assert steps == env.lifetime_steps > 0
        env.lifetime_steps = 0  # as in a process that restarts from the checkpoint
        collector.set_rng_state(saved)
        collector.step()  # the next episode's start
        assert env.action_filter.cutoff_hz == ramped_cutoff(20.0, 5.0, 100, steps) < 20.0
    finally:
        loop.algorithm.close()
    with pytest.raises(ValueError, match=r"train\.action_filter_start needs the action filter"):
        TrainConfig(steps=7, filters=False, action_filter_start=20.0, action_filter_ramp=10)
    with pytest.raises(ValueError, match=r"train\.action_filter_ramp must be >= 1"):
        TrainConfig(steps=7, action_filter_start=20.0)
    with pytest.raises(ValueError, match=r"by SAC runs only \(algo sac\), got algo 'ppo'"):
        TrainConfig(steps=7, algo="ppo", action_filter_start=20.0, action_filter_ramp=10)


def test_progress_is_readable_in_the_log_and_in_status(tiny_run, capsys):
    progress = json.loads((tiny_run / "progress.json").read_text())
    assert (progress["step"], progress["steps"], progress["eval_step"]) == (240, 240, 240)
    assert progress["steps_per_s"] > 0 and progress["eta_s"] == 0
    assert main(["status", str(tiny_run)]) == 0  # the run's own folder: its parent is shared
    table = capsys.readouterr().out
    assert "240 / 240" in table and "done" in table and "adaptive-curve" in table
    assert main(["status", str(tiny_run / "nothing-here")]) == 2


def _fake_clock(seconds_per_reading: float):
    """A wall clock that advances `seconds_per_reading` at every reading."""
    readings = itertools.count()
    return lambda: next(readings) * seconds_per_reading


def _step_of(line: str) -> int:
    return int(re.search(r"step ([\d,]+) /", line).group(1).replace(",", ""))


def test_a_run_without_progress_bar_prints_a_line_per_evaluation(tmp_path, capsys):
    config = replace(TINY, steps=120, eval_interval=60, log_interval=30, checkpoint_interval=120)
    trainer(config, [tmp_path], progress=False, tensorboard=False,
            clock=_fake_clock(1e-3)).run()  # no heartbeat within 120 steps: 30 s not reached
    lines = [line for line in capsys.readouterr().out.splitlines() if "steps/s" in line]
    assert len(lines) == 2  # at 60 and 120 steps
    assert re.match(r"adaptive-curve seed 0: step 60 / 120 \(50 %\), [\d.]+ steps/s, warming up "
                    r"\(no ETA before the updates start\); eval at 60: survives [\d.]+ s, "
                    r"[-\d.]+ m, walks \d+%", lines[0])
    assert re.match(r"adaptive-curve seed 0: step 120 / 120 \(100 %\), [\d.]+ steps/s, "
                    r"ETA 0:00 h; eval at 120", lines[1])
    assert not list(tmp_path.glob("events.out.tfevents.*"))  # tensorboard=False


def test_a_run_without_progress_bar_reports_every_30_s_and_measures_its_eta_when_learning(
        tmp_path, capsys):
    """A fake clock of 1 s per reading (a few readings per step): progress lines from the
    first 30 s on, "warming up" until the updates start (learning_starts 80), then an ETA from
    the learning phase's speed; progress.json rewritten at each line, naming its process."""
    config = replace(TINY, steps=160, eval_interval=160, log_interval=40,
                     checkpoint_interval=160)
    trainer(config, [tmp_path], progress=False, tensorboard=False,
            clock=_fake_clock(1.0)).run()
    lines = [line for line in capsys.readouterr().out.splitlines() if "steps/s" in line]
    steps = [_step_of(line) for line in lines]
    assert steps[0] <= 30 and max(b - a for a, b in itertools.pairwise([0, *steps])) <= 30
    assert all(("warming up" in line) == (step <= 80) for line, step in zip(lines, steps,
                                                                              strict=True))
    assert all("ETA" in line for line in lines if "warming up" not in line)
    record = json.loads((tmp_path / "progress.json").read_text())
    assert (record["pid"], record["host"]) == (os.getpid(), socket.gethostname())
    assert record["phase"] == "learning" and record["step"] == 160
    assert datetime.datetime.fromisoformat(record["updated"]).tzinfo is not None


def test_the_heartbeat_beats_every_30_s_or_1000_steps_and_times_the_learning_phase():
    beat = Heartbeat(step=0, elapsed=0.0)
    assert not beat.due(999, 29.9) and beat.due(1000, 1.0) and beat.due(10, 30.0)
    assert beat.beat(500, 5.0) == (WARMING_UP, 100.0)  # collecting: fast, and no ETA
    beat.updating_since(500, 5.0)
    beat.updating_since(600, 9.0)  # only the first update marks the learning phase
    assert not beat.due(1000, 34.9) and beat.due(1500, 10.0)
    assert beat.beat(1500, 55.0) == (LEARNING, 20.0)
    resumed = Heartbeat(step=40_000, elapsed=3600.0)  # a resumed run, learning at once
    resumed.updating_since(40_000, 3600.0)
    assert resumed.beat(40_000, 3601.0)[0] == WARMING_UP  # nothing measured yet
    assert resumed.beat(40_250, 3610.0) == (LEARNING, 25.0)
    record = progress_record(TINY, 120, LEARNING, 2.0, None)
    assert record["eta_s"] == 60.0 and "ETA 0:01 h" in format_progress(record)
    assert progress_record(TINY, 60, WARMING_UP, 50.0, None)["eta_s"] is None


def test_a_run_state_reads_the_progress_every_trainer_wrote_in_format_1():
    older_sac = {"step": 163, "episodes": 9, "rows": [{"step": 100}], "wall_time": 12.5,
                 "next_checkpoint": 150, "started": "2026-01-01T00:00:00+00:00", "best": None}
    state = RunState.from_checkpoint(older_sac, 150)  # before timing and interval were kept
    assert (state.step, state.episodes, state.timing, dict(state.interval),
            state.next_checkpoint) == (163, 9, [], {}, 150)
    older_ppo = {"step": 96, "iteration": 3, "episodes": 2, "rows": [], "timing": [],
                 "interval": {"train/episode_return": [1.0, 2.0]}, "wall_time": 3.0,
                 "started": "2026-01-01T00:00:00+00:00", "best": None}
    state = RunState.from_checkpoint(older_ppo, 64)  # counted its episodes at the log row
    assert (state.episodes, state.next_checkpoint) == (4, 128)
    assert RunState.from_checkpoint(state.to_checkpoint(), 64) == state


def test_tensorboard_events_hold_the_metrics_scalars(tiny_run):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(tiny_run))
    events.Reload()
    metrics = pd.read_csv(tiny_run / "metrics.csv")
    assert set(events.Tags()["scalars"]) == set(metrics.columns) - {"step"}
    for column in metrics.columns.drop("step"):
        logged = metrics[["step", column]].dropna()
        scalars = events.Scalars(column)
        assert [s.step for s in scalars] == logged["step"].tolist(), column
        assert [s.value for s in scalars] == pytest.approx(logged[column].tolist(), rel=1e-6)


def test_a_finished_run_is_not_overwritten_unless_asked(tiny_run, tmp_path, capsys):
    out = tmp_path / "copy"
    out.mkdir()
    (out / "run.json").write_text((tiny_run / "run.json").read_text())
    with pytest.raises(ValueError, match=r"already holds a run \(run.json\); pass --resume"):
        trainer(TINY, [out], progress=False)
    trainer(TINY, [out], progress=False, overwrite=True)  # asked: starts afresh
    trainer(TINY, [tmp_path / "empty"], resume=True, progress=False)
    assert "no checkpoint in" in capsys.readouterr().err


def test_metrics_have_a_header_from_the_start_and_plain_newlines(tmp_path):
    train(replace(TINY, steps=30, learning_starts=10, log_interval=40, eval_interval=40,
                  checkpoint_interval=40), tmp_path, progress=False)  # shorter than one row
    assert (tmp_path / "metrics.csv").read_bytes() == b"step\n"
    train(replace(TINY, steps=80, learning_starts=10, log_interval=40, eval_interval=80,
                  checkpoint_interval=40), tmp_path / "two", progress=False)
    assert b"\r" not in (tmp_path / "two" / "metrics.csv").read_bytes()
    assert len(pd.read_csv(tmp_path / "two" / "metrics.csv")) == 2


def test_a_run_also_checkpoints_by_wall_time(tmp_path):
    # checkpoint_interval beyond the budget: only the wall-time rule can checkpoint mid-run
    # and the paper's start, whose episodes end within a few steps
    config = replace(TINY, steps=120, checkpoint_interval=10_000, checkpoint_seconds=1e-3,
                     task="paper")
    loop = trainer(config, [tmp_path], progress=False)
    saved = []
    original = loop._checkpoint
    loop._checkpoint = lambda t0: saved.append(loop.step) or original(t0)
    loop.run()
    assert len(saved) > 2 and saved[-1] == 120  # at episode ends, and the final one


def test_commands_report_an_unwritable_out_without_a_traceback(tiny_run, tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    assert main(["walk-check", "--checkpoint", str(tiny_run / "policy.pt"), "--episodes", "1",
                 "--out", str(blocker / "check.json")]) == 2
    assert main(["evaluate", "--checkpoint", str(tiny_run / "policy.pt"), "--suite", "sweep",
                 "--sweep-seconds", "0.2", "--warmup-seconds", "0.1", "--max-speed", "0.5",
                 "--out", str(blocker / "eval")]) == 2
    errors = capsys.readouterr().err
    assert errors.count("error:") == 2 and "Traceback" not in errors
