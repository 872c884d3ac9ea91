"""The SLURM profile (workflows/profiles/slurm) on a real one-node SLURM cluster.

`.ci/slurm-cluster up` starts slurmctld, slurmd and munge from Debian's packages on this
machine; the tests then run Snakemake with the profile, so every job is one `sbatch`
submission, and compare what comes out with a plain local run. Slow (about 30 min on 2 busy
cores: 17-20 for the smoke DAG twice, 15 for the fault path) and root only:
`pytest -m slow tests/test_slurm.py`. The fixture takes the cluster down again if it brought
it up.
"""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest
import yaml
from outputs import assert_same_outputs, comparable, comparable_tree
from test_pipeline import SMOKE, expected_jobs, snakemake, write_config

ROOT = Path(__file__).resolve().parents[1]
CLUSTER = ROOT / ".ci" / "slurm-cluster"
PROFILE = ROOT / "workflows" / "profiles" / "slurm"
DEFAULT = ROOT / "workflows" / "config" / "default.yaml"
# Facts of the test cluster, not of the profile: no accounting database, so job states come
# from squeue (MinJobAge=600 s keeps finished jobs there); status checks every 5 s rather than
# the plugin's polite 40 s; keep the SLURM logs of successful jobs, which name each job's rule.
LOCAL_CLUSTER = ("--workflow-profile", str(PROFILE), "--slurm-status-command", "squeue",
                 "--slurm-init-seconds-before-status-checks", "5",
                 "--slurm-keep-successful-logs")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def slurm_cluster():
    pytest.importorskip("snakemake_executor_plugin_slurm")
    if os.geteuid() != 0:
        pytest.skip("bringing up the SLURM cluster needs root")
    was_up = subprocess.run([CLUSTER, "status"], capture_output=True, check=False).returncode == 0
    subprocess.run([CLUSTER, "up"], check=True, capture_output=True, timeout=600)
    yield
    if not was_up:
        subprocess.run([CLUSTER, "down"], check=True, capture_output=True, timeout=120)


def slurm_jobs(workdir: Path) -> dict[str, list[tuple[str, str]]]:
    """The SLURM jobs of the runs in `workdir`: rule -> [(SLURM job id, final job state)], from
    the plugin's per-job logs (.snakemake/slurm_logs/rule_<rule>/[<wildcards>/]<id>.log) and the
    cluster's job completion log."""
    config = subprocess.run(["scontrol", "show", "config"], capture_output=True, text=True,
                            check=True).stdout
    # one line per finished job (JobCompType=jobcomp/filetxt in .ci/slurm-cluster)
    jobcomp = Path(re.search(r"^JobCompLoc\s*=\s*(\S+)", config, re.MULTILINE).group(1))
    states = {}
    for line in jobcomp.read_text().splitlines():
        fields = dict(re.findall(r"(\w+)=(\S*)", line))
        if fields["WorkDir"] == str(workdir):
            states[fields["JobId"]] = fields["JobState"]
    jobs: dict[str, list[tuple[str, str]]] = {}
    logs = workdir / ".snakemake" / "slurm_logs"
    for log in sorted(logs.rglob("*.log"), key=lambda log: int(log.stem)):
        rule = log.relative_to(logs).parts[0].removeprefix("rule_")
        jobs.setdefault(rule, []).append((log.stem, states.get(log.stem, "missing")))
    return jobs


def test_smoke_pipeline_through_slurm_equals_a_local_run(slurm_cluster, tmp_path):
    """Every job of the smoke DAG is an sbatch job that completes; the outputs are the local
    run's, each the same as it by the rule of tests/outputs.py (same machine, same kernels)."""
    on_slurm, local = tmp_path / "slurm", tmp_path / "local"
    result = snakemake(on_slurm, "all", *LOCAL_CLUSTER, "--configfile", str(SMOKE), timeout=2400)
    assert result.returncode == 0, result.stderr[-5000:]
    reference = snakemake(local, "all", "--cores", "2", "--configfile", str(SMOKE), timeout=1200)
    assert reference.returncode == 0, reference.stderr[-5000:]

    config = {**yaml.safe_load(DEFAULT.read_text()), **yaml.safe_load(SMOKE.read_text())}
    jobs = slurm_jobs(on_slurm)
    expected = {rule: n for rule, n in expected_jobs(config).items() if rule != "all"}
    assert {rule: len(ids) for rule, ids in jobs.items()} == expected
    assert {state for ids in jobs.values() for _, state in ids} == {"COMPLETED"}
    assert_same_outputs(comparable_tree(on_slurm), comparable_tree(local))


def test_time_limit_kill_is_resubmitted_and_resumes_from_the_checkpoint(slurm_cluster, tmp_path):
    """A training job over its 1-min SLURM time limit is killed (state TIMEOUT), resubmitted
    by the profile's retries and continues from its checkpoint.pt (`--resume`) until it
    completes; its metrics.csv equals an uninterrupted local run's."""
    smoke = yaml.safe_load(SMOKE.read_text())
    # ~4000 steps: 100 s at an idle machine's ~40 steps/s, so at least one kill at the 1-min
    # limit (SLURM enforces it within 30 s after). Each attempt keeps what it trained through
    # a checkpoint every 10 s of wall time whatever the machine's speed (the smoke config's
    # 300-step interval is 50 s at the 6 steps/s of a loaded 2-core machine: attempts of 1 min
    # less ~15 s of start-up then never reached a checkpoint and the run never advanced).
    # Up to 20 retries: ~15 attempts at 6 steps/s.
    config = write_config(tmp_path / "long.yaml", {
        "seeds": [0], "configurations": ["adaptive-curve"],
        "train": {**smoke["train"], "steps": 4000, "eval_interval": 2000,
                  "checkpoint_seconds": 10.0},
    })
    target = "results/runs/adaptive-curve/seed0/metrics.csv"
    on_slurm, local = tmp_path / "slurm", tmp_path / "local"
    result = snakemake(on_slurm, target, *LOCAL_CLUSTER, "--configfile", str(config),
                       "--set-resources", "train:runtime=1", "--retries", "20", timeout=3000)
    assert result.returncode == 0, result.stderr[-5000:]
    reference = snakemake(local, target, "--cores", "1", "--configfile", str(config),
                          timeout=1200)
    assert reference.returncode == 0, reference.stderr[-5000:]

    states = [state for _, state in slurm_jobs(on_slurm)["train"]]
    assert "TIMEOUT" in states and states[-1] == "COMPLETED", states
    assert set(states[:-1]) == {"TIMEOUT"}, states
    last_attempt = (on_slurm / "results/logs/train/adaptive-curve/seed0.log").read_text()
    assert re.search(r"resuming \S+checkpoint.pt at step [1-9]", last_attempt), last_attempt
    assert comparable(on_slurm / target) == comparable(local / target)
