#!/usr/bin/env bash
# Regenerate results/reference/mirror-loss-learned-coupling/ (the section IV evaluations, tables, snapshots,
# videos and figures of the walking campaign's mirror-loss-learned-coupling policies (the recipe
# before lambda_T 0.1 and the held coupling), before the reference set of
# issue 17: set/, tables/, figures/) from the committed policies of the walking campaign
# (walking/) and the external-phase baseline:
#   results/reference/regenerate.sh [JOBS]        # JOBS evaluations at a time (default 2)
# For each policy below: the walk checks in every mode (walk_checks.sh, beside the policy),
# the section IV evaluations into mirror-loss-learned-coupling/eval/<configuration>/seed<seed>/; then, in
# mirror-loss-learned-coupling/, the across-seed tables (tables/), the snapshots of Adaptive Curve seed 0
# (snapshots/), its rollout videos in every scene (videos/) and the figures (figures/).
# Every step is an `mlpcpg` command with the pipeline's default settings; the walk checks use
# episode seeds 100000-100019, disjoint from the in-training evaluation seeds that selected
# best_policy.pt. (The committed outputs were made with the defaults of then: 10 walk-check
# episodes, seeds 100000-100009, and 10 robustness trials per scene.)
set -euo pipefail
cd "$(dirname "$0")/../.."
mlpcpg=.venv/bin/mlpcpg
ref=results/reference
out=$ref/mirror-loss-learned-coupling
jobs=${1:-2}
# policy folder (under results/reference/), configuration, seed
policies=(
  "walking/adaptive-curve-mirror-loss-learned-coupling-seed0 adaptive-curve 0"
  "walking/adaptive-curve-mirror-loss-learned-coupling-seed1 adaptive-curve 1"
  "walking/fixed-2hz-steer-seed0 fixed-2hz 0"
  "baseline-phase-mlp baseline-phase-mlp 0"
)
printf '%s\n' "${policies[@]}" | xargs -P "$jobs" -L 1 sh -c '
  folder=$0 config=$1 seed=$2
  '"$ref"'/walk_checks.sh '"$ref"'/$folder
  '"$mlpcpg"' evaluate --checkpoint '"$ref"'/$folder/policy.pt --config $config \
    --out '"$out"'/eval/$config/seed$seed > /dev/null'
folders=()
for entry in "${policies[@]}"; do folders+=("$ref/${entry%% *}"); done
$mlpcpg aggregate --evals "$out"/eval/*/seed* --out "$out/tables"
$mlpcpg snapshots --checkpoint "$ref/walking/adaptive-curve-mirror-loss-learned-coupling-seed0/policy.pt" \
  --out "$out/snapshots"
$mlpcpg video --checkpoint "$ref/walking/adaptive-curve-mirror-loss-learned-coupling-seed0/policy.pt" \
  --out "$out/videos/adaptive-curve/seed0"
$mlpcpg figures --evals "$out"/eval/*/seed* --runs "${folders[@]}" --snapshots "$out/snapshots" \
  --out "$out/figures"
