"""The Snakemake pipeline (Snakefile, workflows/): DAG, config validation, rerun triggers.

The default tests are dry runs in a temporary working directory (seconds each); the smoke run
end to end is marked slow (`pytest -m slow tests/test_pipeline.py`).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEFILE = ROOT / "Snakefile"
SCHEMA = ROOT / "workflows" / "schemas" / "config.schema.yaml"
DEFAULT = ROOT / "workflows" / "config" / "default.yaml"
SMOKE = ROOT / "workflows" / "config" / "smoke.yaml"
PAPER = ROOT / "workflows" / "config" / "paper.yaml"
CROSSQ = ROOT / "workflows" / "config" / "crossq.yaml"
FILTER_RAMP = ROOT / "workflows" / "config" / "filter-ramp.yaml"

pytest.importorskip("snakemake")


def snakemake(workdir: Path, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run Snakemake on the project's Snakefile with `workdir` as working directory."""
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "--snakefile", str(SNAKEFILE),
         "--directory", str(workdir), *args],
        capture_output=True, text=True, timeout=timeout, check=False,
    )


def job_counts(output: str) -> dict[str, int]:
    """The first 'Job stats' table of a Snakemake run: rule name -> number of jobs."""
    counts: dict[str, int] = {}
    lines = output.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("Job stats:"))
    for line in lines[start + 3:]:
        match = re.fullmatch(r"(\S+)\s+(\d+)", line.strip())
        if not match or match.group(1) == "total":
            break
        counts[match.group(1)] = int(match.group(2))
    return counts


def write_config(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data))
    return path


def expected_jobs(config: dict, grouped: bool = False) -> dict[str, int]:
    """The jobs of the whole DAG; `grouped`: each configuration's seeds in one training job
    (the workstation profile's train_jobs, which Snakemake applies by itself: profiles/)."""
    runs = len(config["configurations"]) * len(config["seeds"])
    training = {"train_group": len(config["configurations"])} if grouped else {"train": runs}
    return {**training, "evaluate": runs, "snapshots": 5, "video": runs, "walk_check": runs,
            "aggregate": 1, "walk_check_table": 1, "figure": 8, "all": 1}


@pytest.mark.parametrize("configfiles", [(), (SMOKE,), (PAPER,), (CROSSQ,), (CROSSQ, FILTER_RAMP)],
                         ids=["default", "smoke", "paper", "crossq", "crossq+filter-ramp"])
def test_dry_run_lists_every_rule(tmp_path, configfiles):
    args = ["-n"] + (["--configfile", *map(str, configfiles)] if configfiles else [])
    result = snakemake(tmp_path, *args)
    assert result.returncode == 0, result.stderr
    config = yaml.safe_load(DEFAULT.read_text())
    for configfile in configfiles:
        config = merged(config, yaml.safe_load(configfile.read_text()))
    assert job_counts(result.stdout) == expected_jobs(config)


def test_dry_run_with_the_default_profile(tmp_path):
    """The workstation profile trains one run per job, with the config's settings."""
    profile = ROOT / "workflows" / "profiles" / "default"
    result = snakemake(tmp_path, "-n", "-p", "--workflow-profile", str(profile))
    assert result.returncode == 0, result.stderr
    assert job_counts(result.stdout) == expected_jobs(yaml.safe_load(DEFAULT.read_text()))
    assert ("mlpcpg train --configuration adaptive-curve --seed 0 --task steer --out "
            "results/runs/adaptive-curve/seed0 ") in result.stdout
    assert "--phase-features" not in result.stdout  # retired; the config may say wrapped
    for option in ("--cpg-init mirror-trot", "--no-filters",
                   "--xi-bound 6.283185307179586", "--collector inline", "--discount 0.95",
                   "--updates-per-step 1", "--next-cpg-state recomputed", "--no-learn-coupling",
                   "--mirror-probability 0.5", "--temporal-weight 0.1"):
        assert f" {option} " in result.stdout, option
    assert "--target-entropy" not in result.stdout  # null: the code's default


def test_one_training_job_per_configuration_when_asked(tmp_path):
    """train_jobs=per-configuration: each configuration's seeds as one group in one learner,
    into the run folders of single runs."""
    result = snakemake(tmp_path, "-n", "-p", "--config", "train_jobs=per-configuration")
    assert result.returncode == 0, result.stderr
    config = yaml.safe_load(DEFAULT.read_text())
    assert job_counts(result.stdout) == expected_jobs(config, grouped=True)
    assert ("mlpcpg train --configuration adaptive-curve --seeds 0 1 --task steer --out "
            "'results/runs/adaptive-curve/seed{seed}' ") in result.stdout
    assert "--env-workers 0 --threads 1 " in result.stdout


def test_a_ppo_run_gets_its_options_and_a_core_per_worker(tmp_path):
    ppo = ROOT / "workflows" / "config" / "smoke-ppo.yaml"
    result = snakemake(tmp_path, "results/runs/adaptive-curve/seed0/policy.pt", "-n", "-p",
                       "--cores", "2", "--configfile", str(SMOKE), str(ppo))
    assert result.returncode == 0, result.stderr
    for option in ("--algo ppo", "--ppo-num-envs 4", "--ppo-workers 1", "--steps 384",
                   "--threads 1 "):
        assert f" {option}" in result.stdout, option
    assert job_counts(result.stdout) == {"train": 1}


def test_nested_and_list_config_overrides_work_as_a_configfile_does(tmp_path):
    """Snakemake reads --config values below the top level as strings; the Snakefile types
    them by the schema before validating."""
    result = snakemake(tmp_path, "results/runs/adaptive-curve/seed0/policy.pt", "-n", "-p",
                       "--config", "train={steps: 100, filters: false, sac: {target_entropy: "
                       "null, temporal_weight: 1e-2}}", "seeds=[0]",
                       "configurations=[adaptive-curve]",
                       "figures={seed: 0}")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert job_counts(result.stdout) == {"train": 1}
    for option in ("--steps 100 ", "--no-filters ", "--temporal-weight 0.01 "):
        assert f" {option}" in result.stdout, option
    assert "--target-entropy" not in result.stdout
    bad = snakemake(tmp_path, "-n", "--config", "train={steps: many}")
    assert bad.returncode != 0 and "'many' is not of type 'integer'" in bad.stdout + bad.stderr


@pytest.mark.parametrize("policy", ["final", "best"])
def test_every_check_after_training_uses_the_delivered_policy(tmp_path, policy):
    """config policy: the evaluations, walk checks, videos and snapshots all read the run's
    final actor (policy.pt) or all its best in-training evaluation's (best_policy.pt), which
    training then has as an output."""
    result = snakemake(tmp_path, "-n", "-p", "--config", f"policy={policy}")
    assert result.returncode == 0, result.stderr
    name = {"final": "policy.pt", "best": "best_policy.pt"}[policy]
    checks = re.findall(r"mlpcpg (evaluate|walk-check|video|snapshots) --checkpoint (\S+)",
                        result.stdout)
    assert {command for command, _ in checks} == {"evaluate", "walk-check", "video", "snapshots"}
    assert all(Path(path).name == name for _, path in checks), checks
    assert ("results/runs/adaptive-curve/seed0/best_policy.pt" in result.stdout) == \
        (policy == "best")


def test_one_configuration_gets_its_own_train_settings(tmp_path):
    """train_by_configuration: adaptive-free's entry reaches adaptive-free's runs only, its
    sac block merged key by key over train.sac; the others keep the train block."""
    override = {"train_by_configuration": {"adaptive-free": {
        "min_frequency": 1.0, "sac": {"pre_squash_weight": 0.001}}}}
    result = snakemake(tmp_path, "-n", "-p", "--configfile",
                       str(write_config(tmp_path / "af.yaml", override)))
    assert result.returncode == 0, result.stderr
    commands = [line for line in result.stdout.splitlines() if "mlpcpg train " in line]
    assert len(commands) == 10
    for command in commands:
        own = "--configuration adaptive-free " in command
        assert (" --min-frequency 1.0 " in command) == own, command
        assert (" --pre-squash-weight 0.001 " in command) == own, command
        assert " --temporal-weight 0.1 " in command  # the train block's, kept
    schema = yaml.safe_load(SCHEMA.read_text())["properties"]
    entry = schema["train_by_configuration"]["additionalProperties"]["properties"]
    assert set(entry) - {"sac"} == set(schema["train"]["properties"]) - {"sac", "ppo"}
    assert "default" not in json.dumps(entry)  # a default would overwrite the train block


def test_a_configuration_may_not_set_what_the_workflow_reads_for_all(tmp_path):
    bad = {"train_by_configuration": {"adaptive-free": {"steps": 1000,
                                                        "sac": {"learner": "droq"}}}}
    result = snakemake(tmp_path, "-n", "--configfile", str(write_config(tmp_path / "b.yaml", bad)))
    assert result.returncode != 0 and "Job stats" not in result.stdout
    assert ("config train_by_configuration.adaptive-free sets steps, sac.learner: the workflow "
            "reads these for every configuration, so set them in train"
            ) in result.stdout + result.stderr


def test_the_best_policy_needs_an_in_training_evaluation(tmp_path):
    result = snakemake(tmp_path, "-n", "--config", "policy=best",
                       "train={steps: 1000, eval_interval: 2000}")
    assert result.returncode != 0 and "Job stats" not in result.stdout
    assert ("config policy=best needs an in-training evaluation, which writes best_policy.pt: "
            "train.eval_interval (2000; fixed-1.5hz) must be at most train.steps (1000), or "
            "policy=final") in result.stdout + result.stderr


def test_values_are_typed_by_the_schema():
    from mlpcpg.pipeline_schema import typed

    schema = yaml.safe_load(SCHEMA.read_text())
    assert typed({"train": {"steps": "100", "xi_bound": "1.5", "filters": "False",
                            "sac": {"target_entropy": "null"}, "cpg_init": "mirror-trot"},
                  "seeds": ["0", "1"], "task": "steer", "unknown": {"x": "1"}}, schema) == \
        {"train": {"steps": 100, "xi_bound": 1.5, "filters": False,
                   "sac": {"target_entropy": None}, "cpg_init": "mirror-trot"},
         "seeds": [0, 1], "task": "steer", "unknown": {"x": "1"}}


def test_a_run_starts_with_its_training_jobs_and_expected_wall_time(tmp_path):
    """The onstart line (workflows/rules/train.smk), here in --touch mode: no job runs."""
    run_dir = tmp_path / "results" / "runs" / "adaptive-curve" / "seed0"
    run_dir.mkdir(parents=True)
    for name in ("policy.pt", "metrics.csv", "run.json"):
        (run_dir / name).write_text("stand-in for a finished run\n")
    (run_dir / "progress.json").write_text('{"step": 50000}')  # resumed half way
    result = snakemake(tmp_path, "results/runs/adaptive-curve/seed0/policy.pt", "--cores", "2",
                       "--touch", "--forcerun", "train",
                       "--config", "seeds=[0]", "configurations=[adaptive-curve]",
                       "train={steps: 100000}")
    assert result.returncode == 0, result.stderr[-3000:]
    line = next(line for line in result.stdout.splitlines() if line.startswith("training: "))
    assert line.startswith("training: 1 job, 50,000 environment steps in all (SAC with 1 "
                           "update per step): expect about ")
    assert "committed reference runs (results/reference)" in line


def merged(base: dict, override: dict) -> dict:
    """`override` merged over `base` key by key, nested blocks too (as Snakemake merges a
    --configfile over the Snakefile's configfile)."""
    out = dict(base)
    for key, value in override.items():
        out[key] = merged(base[key], value) if isinstance(value, dict) and \
            isinstance(base.get(key), dict) else value
    return out


def test_the_paper_config_meets_the_experiment_design():
    """paper.yaml over default.yaml is the paper's experiment: the four configurations of
    section IV and the external-phase baseline, at least 3 seeds, SAC with Table III's
    settings, the Fig. 4 filters, the paper's CPG start and learned coupling, and section IV's
    evaluation protocol (speed sweep 0-4 m/s in 0.5 m/s steps, 10 s per speed; robustness at
    1 m/s, 10 s, at least 10 trials)."""
    from mlpcpg.settings.train_config import TrainConfig

    config = merged(yaml.safe_load(DEFAULT.read_text()), yaml.safe_load(PAPER.read_text()))
    assert config["configurations"] == ["fixed-1.5hz", "fixed-3hz", "adaptive-curve",
                                        "adaptive-free", "baseline-phase-mlp"]
    assert len(set(config["seeds"])) == len(config["seeds"]) >= 3
    assert config["task"] == "forward"
    train = TrainConfig.from_dict({"configuration": "adaptive-curve", **config["train"]})
    table_iii = {"discount": 0.95, "target_smoothing": 0.999, "learning_rate": 3e-4,
                 "weight_decay": 1e-6, "batch_size": 128, "updates_per_step": 4,
                 "temporal_weight": 1e-3, "spatial_weight": 1e-3, "frequency_weight": 1e-2,
                 "critic_hidden": 256, "learner": "sac", "mirror_probability": 0.0,
                 "mirror_loss_weight": 0.0, "next_cpg_state": "stored"}
    assert {key: getattr(train.sac, key) for key in table_iii} == table_iii
    assert (train.filters, train.cpg_start, train.learn_coupling, train.cpg_init) == \
        (True, "paper", True, "zero")
    evaluate = config["evaluate"]
    assert (evaluate["speed_step"], evaluate["max_speed"], evaluate["sweep_seconds"]) == \
        (0.5, 4.0, 10.0)
    assert (evaluate["robustness_speed"], evaluate["robustness_seconds"]) == (1.0, 10.0)
    assert evaluate["trials"] >= 10


@pytest.mark.parametrize(("overlays", "configuration", "reference_run"), [
    ((CROSSQ,), "adaptive-curve", "learners/crossq-lr5e-4-critic1e-3-seed0"),
    ((CROSSQ,), "adaptive-free",
     "learners/adaptive-free-min-frequency-1-pre-squash-1e-3-crossq-lr5e-4-critic1e-3-seed0"),
    ((CROSSQ, FILTER_RAMP), "adaptive-curve",
     "ladder/filters-observed-ramp-50hz-100k-crossq-lr5e-4-critic1e-3-seed0"),
    ((CROSSQ, FILTER_RAMP), "fixed-3hz",
     "ladder/fixed-3hz-filters-observed-ramp-50hz-100k-crossq-lr5e-4-critic1e-3-seed0"),
], ids=["crossq-adaptive-curve", "crossq-adaptive-free", "filter-ramp-adaptive-curve",
        "filter-ramp-fixed-3hz"])
def test_the_crossq_configs_train_what_the_reference_runs_trained(overlays, configuration,
                                                                   reference_run):
    """crossq.yaml over default.yaml (and filter-ramp.yaml over both) is the run that
    campaign.sh made (its run.json), machine facts and the run's seed aside, for each
    configuration with its entry of train_by_configuration; and it delivers the best policy."""
    from mlpcpg.settings.train_config import TrainConfig
    from mlpcpg.training.run_folder import changed_settings

    config = yaml.safe_load(DEFAULT.read_text())
    for overlay in overlays:
        config = merged(config, yaml.safe_load(overlay.read_text()))
    train = merged(config["train"], config["train_by_configuration"].get(configuration, {}))
    run = ROOT / "results/reference" / reference_run / "run.json"
    recorded = json.loads(run.read_text())["config"]
    pipeline = TrainConfig.from_dict({"configuration": configuration, "seed": recorded["seed"],
                                      "task": config["task"], **train})
    assert pipeline.sac.learner == "crossq"
    assert changed_settings(recorded, pipeline.to_dict()) == []
    assert config["policy"] == "best"


def test_the_default_config_marks_each_departure_that_paper_yaml_restores():
    """default.yaml is the walking recipe: every training setting that paper.yaml sets back
    (but the budget and bookkeeping) differs from the paper there and is marked "not from the
    paper" on its line, and the task too."""
    paper = yaml.safe_load(PAPER.read_text())
    lines = DEFAULT.read_text().splitlines()
    bookkeeping = {"steps", "eval_yaw_rate", "checkpoint_seconds"}
    departures = [key for key in paper["train"] if key not in bookkeeping | {"sac"}] + \
        list(paper["train"]["sac"]) + ["task"]
    for key in departures:
        line = next(line for line in lines if line.lstrip().startswith(f"{key}:"))
        assert "not from the paper" in line, line
    default = yaml.safe_load(DEFAULT.read_text())
    assert all(default["train"]["sac"][key] != value
               for key, value in paper["train"]["sac"].items())


def test_schema_names_exactly_the_known_configurations():
    from mlpcpg.settings.configurations import CONFIGURATIONS

    schema = yaml.safe_load(SCHEMA.read_text())
    assert schema["properties"]["configurations"]["items"]["enum"] == list(CONFIGURATIONS)


def test_the_committed_schema_is_generated_from_the_dataclasses():
    """workflows/schemas/config.schema.yaml is what mlpcpg.pipeline_schema makes from the
    template and the settings dataclasses (regenerate with `python -m mlpcpg.pipeline_schema
    --write`); its train block holds every TrainConfig field but the wildcards, the task and
    the machine facts, nested as TrainConfig nests them: every SACConfig field under `sac`
    (as the flat `mlpcpg train` option), every PPOConfig field under `ppo`."""
    from mlpcpg.pipeline_schema import NOT_TRAIN_KEYS, schema_text
    from mlpcpg.settings.ppo_config import PPOConfig
    from mlpcpg.settings.sac_config import SACConfig
    from mlpcpg.settings.train_config import NEUTRAL, TrainConfig

    assert SCHEMA.read_text() == schema_text(), \
        "stale schema: run python -m mlpcpg.pipeline_schema --write"
    schema = yaml.safe_load(SCHEMA.read_text())["properties"]
    train = schema["train"]["properties"]
    assert set(train) == set(TrainConfig.__dataclass_fields__) - set(NOT_TRAIN_KEYS) | set(NEUTRAL)
    sac, ppo = train["sac"]["properties"], train["ppo"]["properties"]
    assert set(sac) == set(SACConfig.__dataclass_fields__)
    assert set(ppo) == set(PPOConfig.__dataclass_fields__)
    assert sac["learner"]["enum"] == ["sac", "crossq", "droq"]
    assert "(`--learner`)" in sac["learner"]["description"]
    assert "(`--ppo-num-envs`)" in ppo["num_envs"]["description"]
    task = schema["task"]
    assert set(task["enum"]) == set(TrainConfig.__dataclass_fields__["task"].metadata["choices"])
    assert task["default"] == TrainConfig().task


def test_the_schema_generator_refuses_unknown_names():
    from mlpcpg.pipeline_schema import _expand, main

    with pytest.raises(ValueError, match="unknown settings 'trian'"):
        _expand({"x-properties-from": "trian"})
    with pytest.raises(ValueError, match="unknown list 'seeds'"):
        _expand({"x-enum-from": "seeds"})
    assert main(["--check"]) == 2


def test_dag_draws_every_figure_and_snapshot_scene(tmp_path):
    """common.smk lists figures and scenes so parsing needs no pybullet; they must match."""
    from mlpcpg.figures.make import FIGURES
    from mlpcpg.figures.snapshots import SCENARIOS

    result = snakemake(tmp_path, "-n", "-p")
    assert result.returncode == 0, result.stderr
    assert set(re.findall(r"mlpcpg figures --only (\S+)", result.stdout)) == set(FIGURES)
    assert set(re.findall(r"--scenario (\S+)", result.stdout)) == set(SCENARIOS)


@pytest.mark.parametrize(
    ("bad", "field", "message"),
    [
        ({"trian": {"steps": 10}}, "trian", "Additional properties are not allowed"),
        ({"train": {"steps": "many"}}, "['train']['steps']", "is not of type 'integer'"),
        ({"configurations": ["fixed-4hz"]}, "fixed-4hz", "is not one of"),
        ({"train": {"steps": 0}}, "['train']['steps']", "less than the minimum of 1"),
        ({"train": {"cpg_init": "pace"}}, "['train']['cpg_init']", "is not one of"),
        ({"train": {"collector": "thread"}}, "['train']['collector']", "is not one of"),
        ({"train": {"phase_features": "angle"}}, "['train']['phase_features']", "is not one of"),
        ({"train": {"xi_bound": 0}}, "['train']['xi_bound']", "less than or equal to the minimum"),
        ({"train": {"sac": {"discount": 1.0}}}, "['train']['sac']['discount']",
         "greater than or equal to the"),
        ({"train": {"sac": {"next_cpg_state": "fresh"}}}, "['train']['sac']['next_cpg_state']",
         "is not one of"),
        ({"policy": "latest"}, "['policy']", "is not one of ['final', 'best']"),
        ({"train_by_configuration": {"adaptive-fre": {}}}, "adaptive-fre", "is not one of"),
        ({"train_by_configuration": {"adaptive-free": {"min_frequncy": 1.0}}}, "min_frequncy",
         "Additional properties are not allowed"),
    ],
    ids=["unknown-key", "wrong-type", "unknown-configuration", "zero-budget", "unknown-cpg-init",
         "unknown-collector", "unknown-phase-features", "zero-xi-bound", "discount-one",
         "unknown-next-cpg-state", "unknown-policy", "unknown-configuration-entry",
         "unknown-key-of-a-configuration"],
)
def test_invalid_config_is_rejected_naming_the_field(tmp_path, bad, field, message):
    config = write_config(tmp_path / "bad.yaml", bad)
    result = snakemake(tmp_path, "-n", "--configfile", str(config))
    output = result.stdout + result.stderr  # Snakemake 9 logs errors to stdout off a terminal
    assert result.returncode != 0
    assert "Error validating config file" in output
    assert message in output
    assert field in output


def test_a_flat_train_block_is_refused_with_how_to_nest_it(tmp_path):
    """Older configs wrote the SAC settings beside the run's; the Snakefile refuses such a
    block when it is parsed (before the schema, which would only call the keys unexpected),
    naming each misplaced key and where it goes, so that even a dry run schedules no job."""
    flat = {"train": {"steps": 250000, "updates_per_step": 1, "temporal_weight": 0.1,
                      "cpg_start": "locked"}}
    result = snakemake(tmp_path, "-n", "--configfile", str(write_config(tmp_path / "f.yaml", flat)))
    output = result.stdout + result.stderr
    assert result.returncode != 0 and "Job stats" not in output
    assert ("train.temporal_weight, train.updates_per_step are SACConfig fields: write them "
            "under train.sac (train: {sac: {temporal_weight: ..., updates_per_step: ...}})"
            ) in output
    again = snakemake(tmp_path, "-n", "--config", "train={learning_rate: 1e-3}")
    assert again.returncode != 0
    assert ("train.learning_rate is a SACConfig field: write it under train.sac (train: {sac: "
            "{learning_rate: ...}})") in again.stdout + again.stderr


@pytest.mark.parametrize(("bad", "message"), [
    ({"train": {"xi_bound": float("nan")}}, "train.xi_bound must be a finite number > 0"),
    ({"train": {"sac": {"temporal_weight": float("nan")}}},
     "sac.temporal_weight must be a finite number >= 0"),
    ({"evaluate": {"sweep_seconds": float("inf")}},
     "eval.sweep_seconds must be a finite number > 0, got inf"),
    ({"evaluate": {"warmup_seconds": 20.0}}, "eval.warmup_seconds (20.0) must be shorter"),
    ({"videos": {"fps": 10.0}}, "video.fps must be the policy rate of 25 Hz divided by a whole"),
], ids=["nan-xi-bound", "nan-sac-setting", "inf-sweep", "warmup-over-sweep", "fps-not-a-divisor"])
def test_values_the_dataclasses_refuse_fail_at_parse_time(tmp_path, bad, message):
    """Non-finite numbers pass JSON-schema validation; the dataclass checks run when the
    workflow is parsed, so even a dry run fails before any job."""
    result = snakemake(tmp_path, "-n", "--configfile", str(write_config(tmp_path / "b.yaml", bad)))
    assert result.returncode != 0
    assert message in result.stdout + result.stderr


def test_changing_the_budget_reruns_training(tmp_path):
    """Outputs recorded with one budget are stale under another: params trigger a rerun."""
    target = "results/runs/adaptive-curve/seed0/policy.pt"
    run_dir = tmp_path / "results" / "runs" / "adaptive-curve" / "seed0"
    run_dir.mkdir(parents=True)
    for name in ("policy.pt", "metrics.csv", "run.json"):
        (run_dir / name).write_text("stand-in for a finished run\n")
    small = {"configurations": ["adaptive-curve"], "seeds": [0], "train": {"steps": 100}}
    config = write_config(tmp_path / "small.yaml", small)
    # Record provenance for the stand-in outputs as if they had been made with this config.
    recorded = snakemake(tmp_path, target, "--cores", "1", "--touch", "--forcerun",
                         "train", "--configfile", str(config))
    assert recorded.returncode == 0, recorded.stderr

    same = snakemake(tmp_path, target, "-n", "--configfile", str(config))
    assert same.returncode == 0, same.stderr
    assert "Nothing to be done" in same.stdout + same.stderr

    small["train"]["steps"] = 200
    changed = snakemake(tmp_path, target, "-n", "--configfile", str(write_config(config, small)))
    assert changed.returncode == 0, changed.stderr
    assert job_counts(changed.stdout) == {"train": 1}
    assert "Params have changed since last execution" in changed.stdout


JUSTIFIED_LINT = "Specify a conda environment or container for each rule."


def test_lint_leaves_only_the_justified_warning(tmp_path):
    """workflows/README.md explains the one lint left: no conda env or container per rule.
    Every 'Lints for ...' block of the output is read, and every one of its bullets; a block
    or bullet the parser does not recognise (a changed format) fails the test."""
    result = snakemake(tmp_path, "--lint")
    output = result.stdout + result.stderr
    blocks = re.findall(r"^Lints for (.+?) \(line \d+, .+?\):\n((?:[ \t]+.*\n?)*)", output,
                        re.MULTILINE)
    assert blocks, f"no 'Lints for' block in the lint output:\n{output[-2000:]}"
    assert len(blocks) == output.count("Lints for")
    for name, body in blocks:
        bullets = re.findall(r"^\s+\* (.+?):$", body, re.MULTILINE)
        assert len(bullets) == body.count("* "), (name, body)
        assert set(bullets) == {JUSTIFIED_LINT}, (name, bullets)
    assert {name for name, _ in blocks} >= {"rule train", "rule evaluate"}


@pytest.mark.slow
def test_smoke_ppo_run_through_the_pipeline(tmp_path):
    """The PPO path end to end: one tiny rsl-rl PPO run by the train rule, then walk-checked."""
    ppo = ROOT / "workflows" / "config" / "smoke-ppo.yaml"
    result = snakemake(tmp_path, "results/runs/adaptive-curve/seed0/policy.pt", "--cores", "2",
                       "--configfile", str(SMOKE), str(ppo), timeout=600)
    assert result.returncode == 0, result.stderr[-5000:]
    run = tmp_path / "results" / "runs" / "adaptive-curve" / "seed0"
    assert '"algo": "ppo"' in (run / "run.json").read_text()
    check = subprocess.run([str(Path(sys.executable).parent / "mlpcpg"), "walk-check",
                            "--checkpoint", str(run / "policy.pt"), "--episodes", "1"],
                           capture_output=True, text=True, check=False)
    assert check.returncode == 0, check.stderr
    assert "walked" in check.stdout


@pytest.mark.slow
def test_smoke_pipeline_end_to_end(tmp_path):
    """Every rule runs on the smoke budget; the figures and the report come out."""
    start = time.perf_counter()
    result = snakemake(tmp_path, "figures", "tables", "--cores", "2", "--configfile", str(SMOKE),
                       timeout=1200)
    assert result.returncode == 0, result.stderr[-5000:]
    assert time.perf_counter() - start < 900
    figures = list((tmp_path / "paper_figures").glob("*.png"))
    assert figures
    assert (tmp_path / "results" / "tables" / "summary.csv").is_file()
    walk_checks = pd.read_csv(tmp_path / "results" / "tables" / "walk_checks.csv")
    config = {**yaml.safe_load(DEFAULT.read_text()), **yaml.safe_load(SMOKE.read_text())}
    assert len(walk_checks) == len(config["configurations"]) * len(config["seeds"])
    assert f"training: {len(walk_checks)} jobs, " in result.stdout  # the onstart line
    again = snakemake(tmp_path, "figures", "tables", "-n", "--configfile", str(SMOKE))
    assert "Nothing to be done" in again.stdout + again.stderr
    report = snakemake(tmp_path, "--configfile", str(SMOKE), "--report",
                       str(tmp_path / "report.html"))
    assert report.returncode == 0, report.stderr[-5000:]
    assert (tmp_path / "report.html").stat().st_size > 10_000
