#!/usr/bin/env bash
# The learner campaign (issue 32): adaptive-curve on the walking recipe (the train block of
# workflows/config/default.yaml, steer task), one learner or setting per run, in-training
# evaluation every 5k steps (5 episodes, also turning at +-0.5 rad/s), 120k steps.
#   results/reference/learners/campaign.sh NAME SEED [extra mlpcpg train flags...]
# writes results/reference/learners/NAME-seedSEED/ (checkpoints are not committed) and resumes
# a killed run. Each run's command is recorded in its run.json (config) and train.log.
set -euo pipefail
cd "$(dirname "$0")/../../.."
name=$1 seed=$2
shift 2
out="results/reference/learners/$name-seed$seed"
mkdir -p "$out"
exec .venv/bin/mlpcpg train --configuration adaptive-curve --seed "$seed" --task steer \
    --out "$out" --steps 120000 --eval-interval 5000 --eval-episodes 5 --eval-yaw-rate 0.5 \
    --cpg-init mirror-trot --cpg-start locked --next-cpg-state recomputed --no-filters \
    --updates-per-step 1 --mirror-probability 0.5 --mirror-loss-weight 1.0 \
    --temporal-weight 0.1 --no-learn-coupling --checkpoint-seconds 120 --threads 1 \
    --resume --no-progress "$@" >> "$out/train.log" 2>&1
