"""A group of runs in one learner (mlpcpg/training/group_sac_algorithm.py): run folders,
determinism, resume."""

import json
import random
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from helpers import TINY_RUN, budget_flags

from mlpcpg.checkpoint import load_checkpoint, load_policy, save_checkpoint
from mlpcpg.cli import main
from mlpcpg.training.dispatch import run_folders, train, train_group, trainer
from mlpcpg.training.run_folder import NEXT_CHECKPOINT, settle_checkpoints

pytestmark = pytest.mark.numerics
GROUP_TINY = replace(TINY_RUN, steps=160, learning_starts=40, eval_interval=80,
                     checkpoint_interval=40, collector="process")
SEEDS = (0, 1)


@pytest.fixture(scope="module")
def group_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("group")
    train_group(GROUP_TINY, SEEDS, run_folders(out / "seed{seed}", SEEDS), progress=False)
    return out


def _same_actor(a, b) -> bool:
    return all(torch.equal(x, y) for x, y in zip(a.state_dict().values(),
                                                 b.state_dict().values(), strict=True))


def test_each_run_of_a_group_has_the_files_of_a_single_run(group_run):
    for seed in SEEDS:
        folder = group_run / f"seed{seed}"
        for name in ("checkpoint.pt", "best_policy.pt", "policy.pt", "metrics.csv",
                     "timing.csv", "progress.json", "run.json"):
            assert (folder / name).stat().st_size > 0, name
        assert not (folder / NEXT_CHECKPOINT).exists()
        metrics = pd.read_csv(folder / "metrics.csv")
        assert metrics["step"].tolist() == [40, 80, 120, 160]
        for column in ("train/episode_return", "reward/forward_velocity", "loss/critic",
                       "loss/frequency", "saturation/kappa", "eval/walk_success_rate"):
            assert column in metrics.columns, column
        run = json.loads((folder / "run.json").read_text())
        assert (run["seed"], run["config"]["seed"], run["steps"]) == (seed, seed, 160)
        assert run["group"] == {"seeds": list(SEEDS)}
        actor, payload = load_policy(folder / "policy.pt", "adaptive-curve")
        assert payload["provenance"]["seed"] == seed and type(actor).__name__ == "MLPCPGActor"
        _, best = load_policy(folder / "best_policy.pt")
        best_step = load_checkpoint(folder / "checkpoint.pt")["progress"]["best"]["step"]
        assert best["progress"]["step"] == best_step and best_step in (80, 160)
    # the runs differ, and a policy file holds its own run's weights only
    first, second = (load_policy(group_run / f"seed{s}" / "policy.pt")[0] for s in SEEDS)
    assert not _same_actor(first, second)
    assert (group_run / "seed0" / "best_policy.pt").stat().st_size < 1.5 * \
        (group_run / "seed0" / "policy.pt").stat().st_size


def test_a_run_does_not_depend_on_the_other_runs_of_its_group(group_run, tmp_path):
    # seed 0 beside seed 3 instead of seed 1, with its envs in the learner's process instead of
    # a worker: the same numbers
    other = replace(GROUP_TINY, env_workers=0)
    train_group(other, (3, 0), run_folders(tmp_path / "seed{seed}", (3, 0)), progress=False)
    reference = (group_run / "seed0" / "metrics.csv").read_text()
    assert (tmp_path / "seed0" / "metrics.csv").read_text() == reference
    assert (tmp_path / "seed3" / "metrics.csv").read_text() != \
        (group_run / "seed1" / "metrics.csv").read_text()
    assert _same_actor(load_policy(tmp_path / "seed0" / "best_policy.pt")[0],
                       load_policy(group_run / "seed0" / "best_policy.pt")[0])


#: A group's learner runs other kernels than a single run's (vmap-ed batched matmuls against
#: one mm per run), which may round otherwise (they do under AVX2 and agree under AVX-512), and
#: a rollout amplifies a last-bit difference: so a run of a group is compared with the run
#: trained alone over a short horizon (40 updates), within tolerances that rounding stays
#: inside. Measured (AVX2 and default kernels on an AVX-512 machine): metrics at most 3e-3
#: relative (an evaluation episode's velocity; losses below 1e-4), policy weights 1e-4 of their
#: norm. A run with one update fewer (learning from step 41) fails both: its frequency reading
#: is 1 % off at step 80 and its coupling weights more than 1e-3 of their norm.
SHORT_HORIZON = replace(GROUP_TINY, steps=80, log_interval=20)
METRICS_RTOL, WEIGHTS_RTOL = 1e-2, 1e-3


def _assert_same_metrics(got: Path, want: Path) -> None:
    """Two metrics.csv files with the same rows and columns, values within METRICS_RTOL."""
    a, b = pd.read_csv(got), pd.read_csv(want)
    assert a.columns.tolist() == b.columns.tolist() and a["step"].tolist() == b["step"].tolist()
    for column in a.select_dtypes("number").columns:
        assert np.allclose(a[column], b[column], rtol=METRICS_RTOL, atol=1e-6, equal_nan=True), \
            (column, a[column].tolist(), b[column].tolist())


def _assert_close_actors(got, want) -> None:
    for (name, a), b in zip(got.state_dict().items(), want.state_dict().values(), strict=True):
        assert (a - b).norm() <= WEIGHTS_RTOL * b.norm() + 1e-9, name


@pytest.mark.parametrize(("collector", "decay_start"),
                         [("process", None), ("inline", None), ("inline", 0.5)])
def test_a_run_of_a_group_is_the_run_trained_alone(collector, decay_start, tmp_path):
    """A run of a group draws its random numbers as the single run does with the same
    collector, wherever it sits in the group, and decays its learning rates as the single run
    does: the same run, up to the rounding of the batched kernels (SHORT_HORIZON)."""
    config = replace(SHORT_HORIZON, collector=collector,
                     sac=replace(SHORT_HORIZON.sac, learning_rate_decay_start=decay_start))
    train_group(config, (2, 0), run_folders(tmp_path / "seed{seed}", (2, 0)), progress=False)
    train(config, tmp_path / "alone", progress=False)
    _assert_same_metrics(tmp_path / "seed0" / "metrics.csv", tmp_path / "alone" / "metrics.csv")
    _assert_close_actors(load_policy(tmp_path / "seed0" / "policy.pt")[0],
                         load_policy(tmp_path / "alone" / "policy.pt")[0])


def test_sigkill_then_resume_matches_the_uninterrupted_group(group_run, tmp_path):
    args = [sys.executable, "-m", "mlpcpg.cli", "train", "--config", "adaptive-curve",
            "--seeds", *map(str, SEEDS), "--out", str(tmp_path / "seed{seed}"),
            "--collector", "process", "--no-progress", *budget_flags(GROUP_TINY)]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    first = tmp_path / "seed0" / "checkpoint.pt"
    deadline = time.time() + 120
    while not first.exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(random.uniform(0.0, 1.5))  # an arbitrary moment after the first checkpoint
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (tmp_path / "seed0" / "run.json").exists(), "the group finished before the kill"
    subprocess.run([*args, "--resume"], check=True, timeout=300)
    for seed in SEEDS:
        resumed, reference = tmp_path / f"seed{seed}", group_run / f"seed{seed}"
        assert (resumed / "metrics.csv").read_text() == (reference / "metrics.csv").read_text()
        assert _same_actor(load_policy(resumed / "best_policy.pt")[0],
                           load_policy(reference / "best_policy.pt")[0])


def _checkpoints_at(tmp_path, steps: dict[str, int]) -> list:
    paths = []
    for name, step in steps.items():
        (tmp_path / name).mkdir(parents=True)
        paths.append(tmp_path / name / "checkpoint.pt")
        save_checkpoint(paths[-1], {"progress": {"step": step}})
    return paths


def _steps(paths) -> list[int]:
    return [load_checkpoint(path)["progress"]["step"] for path in paths]


def test_an_interrupted_group_checkpoint_is_finished_or_undone(tmp_path):
    # killed while writing: two of three new checkpoints written -> undone
    paths = _checkpoints_at(tmp_path / "writing", {"a": 40, "b": 40, "c": 40})
    for path in paths[:2]:
        save_checkpoint(path.with_name(NEXT_CHECKPOINT), {"progress": {"step": 80}})
    settle_checkpoints(paths)
    assert _steps(paths) == [40, 40, 40]
    assert not any(path.with_name(NEXT_CHECKPOINT).exists() for path in paths)
    # killed while renaming: one renamed, two pending -> finished
    paths = _checkpoints_at(tmp_path / "renaming", {"a": 80, "b": 40, "c": 40})
    for path in paths[1:]:
        save_checkpoint(path.with_name(NEXT_CHECKPOINT), {"progress": {"step": 80}})
    settle_checkpoints(paths)
    assert _steps(paths) == [80, 80, 80]
    assert not any(path.with_name(NEXT_CHECKPOINT).exists() for path in paths)


def test_a_group_resumes_only_as_a_whole_and_with_its_size(group_run, tmp_path, capsys):
    partial = tmp_path / "partial"
    (partial / "seed0").mkdir(parents=True)
    shutil.copy(group_run / "seed0" / "checkpoint.pt", partial / "seed0" / "checkpoint.pt")
    with pytest.raises(ValueError, match="seed 0 is at step 160, seed 1 has no checkpoint"):
        trainer(GROUP_TINY, run_folders(partial / "seed{seed}", SEEDS), SEEDS, resume=True,
                progress=False)
    # a run of a group of two, resumed alone or in a group of one: another run, afresh
    for resume_alone in (
            lambda out: trainer(GROUP_TINY, [out], resume=True, progress=False),
            lambda out: trainer(GROUP_TINY, [out], (0,), resume=True, progress=False)):
        out = tmp_path / "alone"
        out.mkdir(exist_ok=True)
        shutil.copy(group_run / "seed0" / "checkpoint.pt", out / "checkpoint.pt")
        resume_alone(out).algorithm.close()
        assert "other settings (group size" in capsys.readouterr().err
        assert (out / "checkpoint.stale.pt").exists()


def test_the_cli_names_each_run_folder_of_a_group(tmp_path, capsys):
    assert main(["train", "--config", "adaptive-curve", "--steps", "10", "--seeds", "0", "1",
                 "--out", str(tmp_path / "run")]) == 2
    assert "must name each run's folder with {seed}" in capsys.readouterr().err
    assert main(["train", "--config", "adaptive-curve", "--steps", "10", "--seeds", "0", "1",
                 "--seed", "2", "--out", str(tmp_path / "seed{seed}")]) == 2
    assert "pass --seed or --seeds, not both" in capsys.readouterr().err
    assert run_folders(tmp_path / "s{seed}" / "x", (4, 5)) == [tmp_path / "s4" / "x",
                                                               tmp_path / "s5" / "x"]


def test_a_gpu_learner_is_for_groups_and_needs_a_gpu(tmp_path):
    with pytest.raises(ValueError, match="is for a group of runs: pass --seeds"):
        trainer(replace(GROUP_TINY, device="cuda"), [tmp_path], progress=False)
    if not torch.cuda.is_available():
        with pytest.raises(ValueError, match="finds no GPU"):
            trainer(replace(GROUP_TINY, device="cuda"), [tmp_path], (0,), progress=False)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a GPU")
def test_a_group_on_the_gpu_writes_cpu_run_folders_and_resumes(tmp_path):
    config = replace(GROUP_TINY, device="cuda", steps=80)
    folders = run_folders(tmp_path / "seed{seed}", SEEDS)
    train_group(config, SEEDS, folders, progress=False)
    for folder in folders:
        actor, _ = load_policy(folder / "policy.pt")
        assert all(t.device.type == "cpu" for t in actor.state_dict().values())
        payload = torch.load(folder / "checkpoint.pt", weights_only=False)
        assert all(t.device.type == "cpu" for t in payload["agent"].values())
    resumed = trainer(replace(config, steps=120), folders, SEEDS, resume=True, progress=False)
    assert resumed.step == 80
    resumed.run()
    assert pd.read_csv(folders[1] / "metrics.csv")["step"].tolist()[-1] == 120
