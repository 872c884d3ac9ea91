"""MLP-CPG replication pipeline: train -> evaluate, walk checks -> snapshots, videos -> tables
-> figures.

    snakemake --cores 2 figures                                      # walking recipe
    snakemake --cores 2 figures --configfile workflows/config/paper.yaml   # paper's settings
    snakemake --cores 2 figures --configfile workflows/config/smoke.yaml   # minutes

Experiment facts are in workflows/config/ (validated by workflows/schemas/), machine facts
(threads, resources, executor) in workflows/profiles/. See workflows/README.md.
"""

import yaml
from snakemake.utils import min_version, update_config, validate

from mlpcpg.pipeline_schema import SCHEMA, typed
from mlpcpg.settings.train_config import misplaced_keys

min_version("9.0")


configfile: os.path.join(workflow.basedir, "workflows/config/default.yaml")


# `--config` values below the top level arrive as strings: typed by the schema, so that
# `--config train='{steps: 100}'` and `--config 'seeds=[0, 1]'` work as a --configfile does
update_config(config, typed(workflow.config_settings.overwrite_config,
                            yaml.safe_load(SCHEMA.read_text())))
# a flat train block of older configs (SAC settings beside the run's) is refused with where
# each key belongs, before the schema would only call it unexpected
if misplaced := misplaced_keys(config.get("train") or {}):
    raise ValueError(f"config: {misplaced}")
validate(config, "workflows/schemas/config.schema.yaml")


report: "workflows/report/workflow.rst"


include: "workflows/rules/common.smk"
include: "workflows/rules/train.smk"
include: "workflows/rules/evaluate.smk"
include: "workflows/rules/snapshots.smk"
include: "workflows/rules/videos.smk"
include: "workflows/rules/walk_checks.smk"
include: "workflows/rules/aggregate.smk"
include: "workflows/rules/figures.smk"


rule all:
    default_target: True
    input:
        figure_files(),
        table_files(),
        walk_check_tables(),
        video_files(),


rule figures:
    """The figures, the across-seed tables they summarise, the walk checks and the videos, so
    that `--report` works after it (the report shows them all)."""
    input:
        figure_files(),
        table_files(),
        walk_check_tables(),
        video_files(),


rule tables:
    input:
        table_files(),
        walk_check_tables(),


rule videos:
    input:
        video_files(),
