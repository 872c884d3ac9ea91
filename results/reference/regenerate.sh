#!/usr/bin/env bash
# Regenerate what results/reference/ holds beside the training itself, figures/ included:
#   results/reference/regenerate.sh                      # from the committed policy.pt files
#   results/reference/regenerate.sh --export RUNS_DIR    # first export RUNS_DIR/<config>/
#                                                        # checkpoint.pt (and best_policy.pt)
#                                                        # where RUNS_DIR has one
# <config> is adaptive-curve and baseline-phase-mlp. Every step is an `mlpcpg` command with the
# pipeline's default settings (seed 0); walk-check uses episode seeds 100000-100009, disjoint
# from the in-training evaluation seeds that selected best_policy.pt.
set -euo pipefail
cd "$(dirname "$0")/../.."
mlpcpg=.venv/bin/mlpcpg
ref=results/reference
configs=(adaptive-curve baseline-phase-mlp)
if [[ ${1:-} == --export ]]; then
  runs=${2:?usage: regenerate.sh --export RUNS_DIR}
  for config in "${configs[@]}"; do
    if [[ ! -f $runs/$config/checkpoint.pt ]]; then
      echo "regenerate.sh: no $runs/$config/checkpoint.pt; keeping the committed $config policy"
      continue
    fi
    $mlpcpg export-policy --checkpoint "$runs/$config/checkpoint.pt" --out "$ref/$config/policy.pt"
    if [[ -f $runs/$config/best_policy.pt ]]; then
      cp "$runs/$config/best_policy.pt" "$ref/$config/best_policy.pt"
    fi
  done
fi
walk_check() {  # policy file, output stem
  $mlpcpg walk-check --checkpoint "$1" --episodes 10 --out "$2.json" > "$2.txt"
}
for config in "${configs[@]}"; do
  walk_check "$ref/$config/policy.pt" "$ref/$config/walk_check"
  if [[ -f $ref/$config/best_policy.pt ]]; then
    walk_check "$ref/$config/best_policy.pt" "$ref/$config/walk_check_best"
  fi
  $mlpcpg evaluate --checkpoint "$ref/$config/policy.pt" --config "$config" \
    --out "$ref/eval/$config/seed0"
done
$mlpcpg aggregate --evals "$ref"/eval/*/seed0 --out "$ref/tables"
$mlpcpg snapshots --checkpoint "$ref/adaptive-curve/policy.pt" --out "$ref/snapshots"
$mlpcpg figures --evals "$ref"/eval/*/seed0 --runs "${configs[@]/#/$ref/}" \
  --snapshots "$ref/snapshots" --out "$ref/figures"
