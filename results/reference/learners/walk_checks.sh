#!/usr/bin/env bash
# Final walk checks of a learner-campaign run (issue 32): plain, heading hold, and +-0.5 rad/s,
# 20 episodes each at 1 m/s, on the walk check's default episode seeds (disjoint from training's).
#   results/reference/learners/walk_checks.sh RUN [best]   (e.g. crossq-lr3e-4-seed0)
# checks RUN/policy.pt into RUN/walk_checks/, or with `best` RUN/best_policy.pt into
# RUN/walk_checks_best/.
set -euo pipefail
cd "$(dirname "$0")/../../.."
run="results/reference/learners/$1"
policy="$run/policy.pt" out="$run/walk_checks"
if [ "${2:-}" = best ]; then policy="$run/best_policy.pt" out="$run/walk_checks_best"; fi
mkdir -p "$out"
mlpcpg=.venv/bin/mlpcpg
$mlpcpg walk-check --checkpoint "$policy" --out "$out/plain.json"
$mlpcpg walk-check --checkpoint "$policy" --heading-hold --out "$out/heading_hold.json"
$mlpcpg walk-check --checkpoint "$policy" --yaw-rate 0.5 --out "$out/yaw_pos.json"
$mlpcpg walk-check --checkpoint "$policy" --yaw-rate -0.5 --out "$out/yaw_neg.json"
