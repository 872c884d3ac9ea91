"""results/reference/publish.sh: what it copies from a pipeline checkout, and what it refuses."""

import shutil
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "results" / "reference" / "publish.sh"


def _pipeline_checkout(root: Path) -> Path:
    """A checkout shaped as the pipeline leaves it: one finished run, its outputs, a figure."""
    workdir = root / "work"
    run = workdir / "results" / "runs" / "fixed-3hz" / "seed0"
    run.mkdir(parents=True)
    for name in ("policy.pt", "best_policy.pt", "metrics.csv", "timing.csv", "run.json",
                 "checkpoint.pt"):
        (run / name).write_text(name)
    for folder in ("eval/fixed-3hz/seed0", "walk_checks/fixed-3hz/seed0", "tables",
                   "videos/fixed-3hz/seed0", "logs/train/fixed-3hz"):
        (workdir / "results" / folder).mkdir(parents=True)
    (workdir / "results" / "tables" / "claims.md").write_text("claims")
    (workdir / "results" / "videos" / "fixed-3hz" / "seed0" / "flat.gif").write_text("gif")
    (workdir / "paper_figures").mkdir()
    for suffix in ("png", "pdf"):
        (workdir / "paper_figures" / f"fig6_compare.{suffix}").write_text(suffix)
    subprocess.run(["git", "init", "-q", str(workdir)], check=True)
    subprocess.run(["git", "-C", str(workdir), "-c", "user.name=t", "-c", "user.email=t@t",
                    "commit", "-q", "--allow-empty", "-m", "pipeline"], check=True)
    return workdir


def _publish(workdir: Path, dest: Path) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", str(SCRIPT), str(workdir), str(dest)],
                          capture_output=True, text=True)


def test_publish_copies_the_set_without_checkpoints_and_replaces_old_tables_and_figures(tmp_path):
    workdir = _pipeline_checkout(tmp_path)
    dest = tmp_path / "reference"
    (dest / "figures").mkdir(parents=True)
    (dest / "figures" / "stale.png").write_text("old")
    (dest / "tables").mkdir()
    (dest / "tables" / "stale.md").write_text("old")
    result = _publish(workdir, dest)
    assert result.returncode == 0, result.stderr
    run = dest / "set" / "runs" / "fixed-3hz" / "seed0"
    assert sorted(p.name for p in run.iterdir()) == [
        "best_policy.pt", "metrics.csv", "policy.pt", "run.json", "timing.csv"]
    assert sorted(p.name for p in (dest / "tables").iterdir()) == ["claims.md"]
    assert (dest / "tables" / "claims.md").read_text() == "claims"
    assert (dest / "set" / "videos" / "fixed-3hz" / "seed0" / "flat.gif").exists()
    assert sorted(p.name for p in (dest / "figures").iterdir()) == [
        "fig6_compare.pdf", "fig6_compare.png"]
    head = subprocess.run(["git", "-C", str(workdir), "rev-parse", "HEAD"],
                          capture_output=True, text=True, check=True).stdout
    assert (dest / "set" / "COMMIT").read_text() == head


@pytest.mark.parametrize("missing", ["policy", "tables", "figure files", "figures folder"])
def test_publish_refuses_an_unfinished_checkout_and_copies_nothing(tmp_path, missing):
    workdir = _pipeline_checkout(tmp_path)
    if missing == "policy":
        (workdir / "results" / "runs" / "fixed-3hz" / "seed1").mkdir()
    elif missing == "tables":
        shutil.rmtree(workdir / "results" / "tables")
    else:
        for figure in (workdir / "paper_figures").iterdir():
            figure.unlink()
        if missing == "figures folder":
            (workdir / "paper_figures").rmdir()
    dest = tmp_path / "reference"
    result = _publish(workdir, dest)
    assert result.returncode == 2
    expected = {"policy": "seed1 has no policy.pt", "tables": "no results/tables"}
    assert expected.get(missing, "paper_figures") in result.stderr
    assert not dest.exists()
