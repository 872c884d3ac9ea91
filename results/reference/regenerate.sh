#!/usr/bin/env bash
# Regenerate what results/reference/ holds beside the training itself, and paper_figures/,
# from the two reference training checkpoints (git-ignored, about 110 MB each):
#   results/reference/regenerate.sh [RUNS_DIR]   # default RUNS_DIR: runs
# reads RUNS_DIR/ref-adaptive-curve/checkpoint.pt and RUNS_DIR/ref-baseline-phase-mlp/checkpoint.pt.
# Every step is an `mlpcpg` command with the pipeline's default settings (seed 0).
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${1:-runs}
mlpcpg=.venv/bin/mlpcpg
ref=results/reference
configs=(adaptive-curve baseline-phase-mlp)
for config in "${configs[@]}"; do
  $mlpcpg export-policy --checkpoint "$runs/ref-$config/checkpoint.pt" --out "$ref/$config/policy.pt"
  $mlpcpg walk-check --checkpoint "$ref/$config/policy.pt" --episodes 10 \
    --out "$ref/$config/walk_check.json" > "$ref/$config/walk_check.txt"
  $mlpcpg evaluate --checkpoint "$ref/$config/policy.pt" --config "$config" \
    --out "$ref/eval/$config/seed0"
done
$mlpcpg aggregate --evals "$ref"/eval/*/seed0 --out "$ref/tables"
$mlpcpg snapshots --checkpoint "$ref/adaptive-curve/policy.pt" --out "$ref/snapshots"
$mlpcpg figures --evals "$ref"/eval/*/seed0 --runs "${configs[@]/#/$ref/}" \
  --snapshots "$ref/snapshots" --out paper_figures
