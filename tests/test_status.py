"""`mlpcpg status`: a run whose process is gone reads as stopped, each run names the config
file and settings it came from, numbers are rounded, and nothing heavy is loaded."""

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
import yaml

from mlpcpg.cli import main
from mlpcpg.provenance import now_iso
from mlpcpg.settings.train_config import TrainConfig
from mlpcpg.status import (
    PIPELINE_CONFIGS,
    checkpoint_settings,
    config_name,
    pipeline_settings,
    settings_digest,
    status_rows,
)


def pipeline_config(name: str, configuration: str = "adaptive-curve", seed: int = 0,
                    **sac) -> dict:
    """The TrainConfig (as a dict) the pipeline trains with config file `name`, with the SAC
    settings `sac` changed."""
    base = yaml.safe_load((PIPELINE_CONFIGS / "default.yaml").read_text())
    over = yaml.safe_load((PIPELINE_CONFIGS / name).read_text())
    train = {**base["train"], **over.get("train", {})}
    train["sac"] = {**base["train"].get("sac", {}), **over.get("train", {}).get("sac", {}), **sac}
    return TrainConfig.from_dict({**train, "configuration": configuration, "seed": seed,
                                  "task": over.get("task", base["task"])}).to_dict()


def write_run(folder: Path, step: int = 500, steps: int = 1000, config: dict | None = None,
              **record) -> Path:
    folder.mkdir(parents=True)
    progress = {"configuration": "adaptive-curve", "seed": 0, "algo": "sac", "step": step,
                "steps": steps, "steps_per_s": 81.23456, "eta_s": 600.0, "updated": now_iso(),
                "eval_step": step, "eval_survival_s": 9.8765, "eval_distance_m": 2.117614,
                "eval_walk_rate": 0.66667, **record}
    (folder / "progress.json").write_text(json.dumps(progress))
    if config is not None:
        (folder / "run.json").write_text(json.dumps({"config": config}))
    return folder


def rows_by_run(folder: Path) -> dict[str, dict]:
    return {row["run"]: row for row in status_rows(folder)}


def dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid  # reaped: no process has this id until the system reuses it


def test_a_run_whose_process_is_gone_reads_as_stopped(tmp_path):
    here = socket.gethostname()
    write_run(tmp_path / "alive", pid=os.getpid(), host=here)
    write_run(tmp_path / "evaluating", pid=os.getpid(), host=here,  # alive, silent a while
              updated="2026-01-01T00:00:00+00:00")
    write_run(tmp_path / "killed", pid=dead_pid(), host=here)
    write_run(tmp_path / "elsewhere", pid=dead_pid(), host="another-host")  # pid not checkable
    write_run(tmp_path / "done", step=1000, pid=dead_pid(), host=here)
    silent = write_run(tmp_path / "silent", updated="2026-01-01T00:00:00+00:00", pid=1,
                       host="another-host")
    old = write_run(tmp_path / "old-format", updated=None)  # no pid: mtime is the heartbeat
    an_hour_ago = time.time() - 3600
    os.utime(old / "progress.json", (an_hour_ago, an_hour_ago))
    rows = rows_by_run(tmp_path)
    assert rows["alive"]["state"] == "running" and rows["alive"]["ETA"] == "10 min"
    assert rows["killed"]["state"].startswith("stopped (process ")
    assert rows["killed"]["ETA"] == "-"
    assert rows["elsewhere"]["state"] == "running"
    assert rows["evaluating"]["state"] == "running"
    assert rows["done"]["state"] == "done" and rows["done"]["ETA"] == "done"
    assert rows["silent"]["state"].startswith("stopped (silent ")
    assert rows["old-format"]["state"] == "stopped (silent 60 min)"
    assert silent.exists()


def test_numbers_are_rounded(tmp_path):
    write_run(tmp_path / "r", pid=os.getpid(), host=socket.gethostname())
    row = status_rows(tmp_path)[0]
    assert (row["steps/s"], row["survival [s]"], row["distance [m]"], row["walks"]) == \
        ("81.2", "9.9", "2.12", "0.7")
    assert row["step"] == "500 / 1,000" and row["eval at"] == "500"


def test_each_run_names_the_config_file_and_settings_it_came_from(tmp_path):
    pipeline = pipeline_settings()
    assert {"default.yaml", "paper.yaml", "smoke.yaml"} <= set(pipeline)
    for name in ("default.yaml", "paper.yaml", "smoke.yaml"):
        assert config_name(pipeline_config(name), pipeline) == name
    changed = pipeline_config("default.yaml", temporal_weight=0.001)
    assert config_name(changed, pipeline) == "default.yaml but sac.temporal_weight=0.001"
    # the digest names the settings, not the configuration and seed that use them
    assert settings_digest(pipeline_config("default.yaml", "fixed-3hz", 1)) == \
        settings_digest(pipeline_config("default.yaml"))
    assert settings_digest(changed) != settings_digest(pipeline_config("default.yaml"))

    write_run(tmp_path / "walking", config=pipeline_config("default.yaml"))
    write_run(tmp_path / "new")  # neither run.json nor checkpoint yet
    rows = rows_by_run(tmp_path)
    assert rows["walking"]["config"] == "default.yaml"
    assert rows["walking"]["settings"] == settings_digest(pipeline_config("default.yaml"))
    assert rows["new"]["config"].startswith("?") and rows["new"]["settings"] == ""


def test_committed_runs_are_named_by_the_nested_config_files():
    """A run's recorded config (run.json) has always nested the SAC settings; so do the config
    files now. A run that predates settings (no algo, no learner, the retired
    use_frequency_loss) takes the config's value for those."""
    pipeline = pipeline_settings()
    reference = PIPELINE_CONFIGS.parents[1] / "results" / "reference"

    def recorded(run: str) -> dict:
        return json.loads((reference / run / "run.json").read_text())["config"]

    older = recorded("adaptive-curve")
    assert "algo" not in older and "use_frequency_loss" in older["sac"]
    assert config_name(older, pipeline) == "paper.yaml but steps=400000"
    assert config_name(recorded("set/runs/adaptive-curve/seed0"), pipeline) == "default.yaml"
    lambda_t = recorded("walking/adaptive-free-walking-recipe-temporal-weight-0.001-seed0")
    assert config_name(lambda_t, pipeline) == "default.yaml but sac.temporal_weight=0.001"


def test_a_checkpoints_settings_are_read_without_torch(tmp_path):
    config = pipeline_config("default.yaml")
    path = tmp_path / "checkpoint.pt"
    torch.save({"format_version": 1, "train_config": config,
                "agent": {"actor.w": torch.ones(3)}, "replay": {"obs": torch.zeros(5, 2)},
                "rng": {"numpy": (1, 2)}}, path)
    assert checkpoint_settings(path) == config
    path.write_bytes(path.read_bytes()[:100])  # cut short, as while it is written
    assert checkpoint_settings(path) is None


@pytest.mark.parametrize("folder", ["results/reference/learners", "a-missing-folder"])
def test_status_loads_no_heavy_module(folder):
    probe = ("import json, sys, time\nstart = time.perf_counter()\nfrom mlpcpg.cli import main\n"
             f"code = main(['status', {folder!r}])\n"
             "print(json.dumps([code, sorted(m for m in ('torch', 'pybullet', 'pandas', "
             "'scipy', 'matplotlib', 'gymnasium') if m in sys.modules), "
             "time.perf_counter() - start]))")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                            check=True)
    code, heavy, seconds = json.loads(result.stdout.strip().splitlines()[-1])
    assert heavy == [] and code == (2 if folder == "a-missing-folder" else 0)
    print(f"mlpcpg status {folder}: {float(seconds):.2f} s")


def test_the_command_prints_the_table(tmp_path, capsys):
    write_run(tmp_path / "adaptive-curve" / "seed0", pid=os.getpid(), host=socket.gethostname())
    assert main(["status", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "adaptive-curve/seed0" in out and "running" in out and "2.12" in out


def test_a_progress_file_that_is_no_runs_is_left_out(tmp_path):
    """A progress.json without a training loop's fields (another tool's file of that name, a
    test's stand-in) is not a run: the table lists the runs beside it."""
    write_run(tmp_path / "run")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "progress.json").write_text('{"step": 50000}')
    assert list(rows_by_run(tmp_path)) == ["run"]
