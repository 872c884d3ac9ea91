"""Helpers shared by all rules: wildcard constraints, target lists, the `mlpcpg` command.

Path layout (results/ is git-ignored except results/reference/):
    results/runs/<configuration>/seed<seed>/    training run (policy.pt, metrics.csv, run.json)
    results/eval/<configuration>/seed<seed>/    evaluation tables of that run
    results/snapshots/                          robot snapshots for the figures
    results/videos/<configuration>/seed<seed>/  rollout GIFs (+ JSON) of every policy, per scene
    results/walk_checks/<configuration>/seed<seed>/  walk checks of every policy, per mode
    results/tables/                             across-seed tables
    paper_figures/                              the figures
    results/logs/, results/benchmarks/          one log and one benchmark file per job
"""

import os
import re
import shlex
import sys
from pathlib import Path

from mlpcpg.evaluation.columns import AGGREGATE_TABLES, TABLES
from mlpcpg.evaluation.walk_checks import WALK_CHECK_MODES
from mlpcpg.figures.catalog import FIGURE_CATALOG, SCENARIOS

# Jobs call the `mlpcpg` console script next to the interpreter that runs Snakemake (the
# project venv), so `.venv/bin/snakemake ...` works without activating the venv.
os.environ.update(
    PATH=os.pathsep.join((str(Path(sys.executable).parent), os.environ.get("PATH", os.defpath)))
)


wildcard_constraints:
    configuration="|".join(re.escape(name) for name in config["configurations"]),
    seed=r"\d+",


# Snapshot scenes of `mlpcpg snapshots` (Fig. 1 shows `flat`, Fig. 10 the other four) and
# figures: file stem (PNG and PDF) -> its `mlpcpg figures --only` number and the inputs it
# reads. From the package's catalog, which loads no plotting or physics.
SNAPSHOT_SCENARIOS = tuple(SCENARIOS)
FIGURES = {entry.stem: (number, entry.needs) for number, entry in FIGURE_CATALOG.items()}


#: Train-block keys the workflow reads for every configuration (job threads, grouping, the
#: expected wall time), which train_by_configuration may not set for one.
SHARED_TRAIN_KEYS = ("steps", "algo", "collector", "sac.learner", "sac.updates_per_step")


def train_block(configuration):
    """The train block of one configuration's runs: `train`, with the configuration's entry of
    `train_by_configuration` merged over it as Snakemake merges a --configfile (nested blocks
    key by key)."""
    from copy import deepcopy

    from snakemake.utils import update_config

    block = deepcopy(config["train"])
    update_config(block, config["train_by_configuration"].get(configuration, {}))
    return block


def check_config():
    """What the JSON schema cannot express: the checks of the dataclasses the jobs build
    (non-finite numbers, cross-field rules), run at parse time so that a bad value fails
    before any job; and cross-field checks of the pipeline config itself."""
    from mlpcpg.settings.evaluation_settings import EvalSettings
    from mlpcpg.settings.video_settings import VideoSettings
    from mlpcpg.settings.train_config import TrainConfig

    for name, own in config["train_by_configuration"].items():
        keys = {key for key in own if key != "sac"} | {f"sac.{key}" for key in own.get("sac", {})}
        if shared := [key for key in SHARED_TRAIN_KEYS if key in keys]:
            raise ValueError(
                f"config train_by_configuration.{name} sets {', '.join(shared)}: the workflow "
                f"reads these for every configuration, so set them in train"
            )
    try:
        runs = [TrainConfig.from_dict({**train_block(name), "configuration": name,
                                       "task": config["task"]})
                for name in config["configurations"]]
        EvalSettings(**config["evaluate"])
        VideoSettings(**config["videos"])
    except ValueError as e:
        raise ValueError(f"config: {e}") from None
    for run in runs:
        if config["policy"] == "best" and run.eval_interval > run.steps:
            raise ValueError(
                f"config policy=best needs an in-training evaluation, which writes "
                f"best_policy.pt: train.eval_interval ({run.eval_interval}; {run.configuration}) "
                f"must be at most train.steps ({run.steps}), or policy=final"
            )
    shot = config["snapshots"]
    if shot["configuration"] not in config["configurations"]:
        raise ValueError(
            f"config snapshots.configuration={shot['configuration']!r} is not trained: "
            f"add it to configurations {config['configurations']}"
        )
    for key, value in (("snapshots.run_seed", shot["run_seed"]),
                       ("figures.seed", config["figures"]["seed"])):
        if value is not None and value not in config["seeds"]:
            raise ValueError(f"config {key}={value} is not one of seeds {config['seeds']}")


check_config()


def cli_options(settings, prefix=""):
    """Config keys as command line options: {"speed_step": 0.5} -> "--speed-step 0.5",
    {"filters": False} -> "--no-filters", {"ppo": {"num_envs": 4}} -> "--ppo-num-envs 4"; a
    null value gives no option (the default).

    Passed as a rule's `params`, so changing any of the values reruns that rule; sorted, so
    reordering the keys of a config file does not."""
    def option(key, value):
        if isinstance(value, dict):
            return cli_options(value, prefix=f"{prefix}{key}_")
        flag = (prefix + key).replace("_", "-")
        if isinstance(value, bool):
            return f"--{flag}" if value else f"--no-{flag}"
        return f"--{flag} {shlex.quote(str(value))}"

    return " ".join(option(key, value) for key, value in sorted(settings.items())
                    if value is not None and value != {})


def train_options(configuration):
    """Every key of the configuration's train block (train_block), as the `mlpcpg train`
    option of its name: the SAC settings (train.sac) as flat as the command line has them
    (`--learning-rate`), the PPO settings (train.ppo) as `--ppo-<name>` and only for a PPO run;
    a retired key (which the schema allows only at the value that changes nothing) as none."""
    from mlpcpg.settings.train_config import RETIRED_KEYS

    train = train_block(configuration)
    run = {key: value for key, value in train.items()
           if key not in ("sac", "ppo", *RETIRED_KEYS["train"])}  # retired: at NEUTRAL only
    return cli_options({**run, **train["sac"],
                        **({"ppo": train["ppo"]} if train["algo"] == "ppo" else {})})


def grouped_training():
    """Whether each configuration's seeds train as one group (config train_jobs; SAC with
    learner sac only: PPO, CrossQ and DroQ runs train one per job whatever it says)."""
    train = config["train"]
    return config["train_jobs"] == "per-configuration" and train["algo"] == "sac" and \
        train["sac"]["learner"] == "sac"


def helper_processes():
    """Processes a train job runs beside its learner: PPO's env workers, or SAC's process
    collector (for a group of runs, the worker stepping their environments); each takes a core
    of the job."""
    train = config["train"]
    if train["algo"] == "ppo":
        return train["ppo"]["workers"]
    return int(train["collector"] == "process")


def run_dirs():
    """One training run folder per configured configuration and seed."""
    return expand(
        "results/runs/{configuration}/seed{seed}",
        configuration=config["configurations"],
        seed=config["seeds"],
    )


def eval_dirs():
    """The evaluation folder of every run."""
    return expand(
        "results/eval/{configuration}/seed{seed}",
        configuration=config["configurations"],
        seed=config["seeds"],
    )


def eval_tables():
    """Every evaluation table (mlpcpg/evaluation/columns.py TABLES) of every run."""
    return [f"{folder}/{name}" for folder in eval_dirs() for name in TABLES]


def eval_outputs(folder):
    """The evaluation tables of one folder, named by table: {"velocity_sweep": ".../x.csv"}."""
    return {Path(name).stem: f"{folder}/{name}" for name in TABLES}


def table_outputs():
    """The across-seed tables (columns.py AGGREGATE_TABLES), each in the report with its
    caption workflows/report/<stem>.rst."""
    return {
        name.replace(".", "_"): report(
            f"results/tables/{name}",
            caption=f"../report/{Path(name).stem}.rst",
            category="Tables",
            labels={"table": name},
        )
        for name in AGGREGATE_TABLES
    }


def snapshot_policy():
    """The delivered actor (config policy) of the run the snapshots show (config snapshots)."""
    shot = config["snapshots"]
    return DELIVERED_POLICY.format(configuration=shot["configuration"], seed=shot["run_seed"])


def figure_inputs(wildcards):
    """What one figure reads (see FIGURES): evaluation tables, training curves, snapshots."""
    needs = FIGURES[wildcards.figure][1]
    inputs = {}
    if "evals" in needs:
        inputs["evals"] = eval_tables()
    if "runs" in needs:
        inputs["runs"] = [f"{run}/{name}" for run in run_dirs()
                          for name in ("metrics.csv", "run.json")]
    if "snapshots" in needs:
        inputs["snapshots"] = expand("results/snapshots/{scenario}.npz",
                                     scenario=SNAPSHOT_SCENARIOS)
    return inputs


def figure_options(wildcards):
    """`mlpcpg figures` options naming the input folders of one figure."""
    needs = FIGURES[wildcards.figure][1]
    options = [f"--only {FIGURES[wildcards.figure][0]}"]
    if "evals" in needs:
        options.append("--evals " + " ".join(eval_dirs()))
    if "runs" in needs:
        options.append("--runs " + " ".join(run_dirs()))
    if "snapshots" in needs:
        options.append("--snapshots results/snapshots")
    if config["figures"]["seed"] is not None:
        options.append(f"--seed {config['figures']['seed']}")
    return " ".join(options)


def figure_files():
    """Every figure, PNG and PDF: the `figures` target."""
    return expand("paper_figures/{figure}.{ext}", figure=FIGURES, ext=("png", "pdf"))


def video_files():
    """A rollout GIF of every trained policy in every scene: the `videos` target."""
    return expand(
        "results/videos/{configuration}/seed{seed}/{scenario}.gif",
        configuration=config["configurations"],
        seed=config["seeds"],
        scenario=SNAPSHOT_SCENARIOS,
    )


def table_files():
    """Every across-seed table: the `tables` target."""
    return expand("results/tables/{name}", name=AGGREGATE_TABLES)


def walk_check_commands(wildcards, input, output):
    """The `mlpcpg walk-check` command of every mode (WALK_CHECK_MODES), in output order."""
    options = cli_options(config["walk_check"])
    return " && ".join(
        f"mlpcpg walk-check --checkpoint {input.policy} {flags} {options} --out {path}"
        for flags, path in zip(WALK_CHECK_MODES.values(), output.checks, strict=True)
    )


def walk_check_files():
    """The walk checks of every trained policy in every mode."""
    return expand(
        "results/walk_checks/{configuration}/seed{seed}/{mode}.json",
        configuration=config["configurations"],
        seed=config["seeds"],
        mode=WALK_CHECK_MODES,
    )


def walk_check_tables():
    """The walk-check table: part of the `tables` target."""
    return ["results/tables/walk_checks.md", "results/tables/walk_checks.csv"]
