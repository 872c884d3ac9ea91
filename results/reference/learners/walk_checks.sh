#!/usr/bin/env bash
# Final walk checks of a learner-campaign run (issue 32): plain, heading hold, and +-0.5 rad/s,
# 20 episodes each at 1 m/s, on the walk check's default episode seeds (disjoint from training's).
#   results/reference/learners/walk_checks.sh RUN   (e.g. crossq-lr3e-4-seed0)
set -euo pipefail
cd "$(dirname "$0")/../../.."
run="results/reference/learners/$1"
mkdir -p "$run/walk_checks"
mlpcpg=.venv/bin/mlpcpg
$mlpcpg walk-check --checkpoint "$run/policy.pt" --out "$run/walk_checks/plain.json"
$mlpcpg walk-check --checkpoint "$run/policy.pt" --heading-hold --out "$run/walk_checks/heading_hold.json"
$mlpcpg walk-check --checkpoint "$run/policy.pt" --yaw-rate 0.5 --out "$run/walk_checks/yaw_pos.json"
$mlpcpg walk-check --checkpoint "$run/policy.pt" --yaw-rate -0.5 --out "$run/walk_checks/yaw_neg.json"
