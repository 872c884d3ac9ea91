#!/usr/bin/env bash
# The walk checks of one run folder, in every mode, written beside its policies:
#   results/reference/walk_checks.sh FOLDER
# For FOLDER/policy.pt and FOLDER/best_policy.pt (where present), 20 episodes each on seeds
# 100000-100019 at 1 m/s (the committed checks were written with 10, seeds 100000-100009):
# plain (the yaw-rate command held at 0), with heading hold (the yaw rate from the heading
# error, a bounded P law), and with constant yaw-rate commands of +0.5 and -0.5 rad/s. Writes
# walk_check[_best][_MODE].json and .txt.
set -euo pipefail
folder=${1:?usage: walk_checks.sh FOLDER}
mlpcpg="$(dirname "$0")/../../.venv/bin/mlpcpg"
for policy in policy best_policy; do
  [[ -f $folder/$policy.pt ]] || continue
  [[ $policy == best_policy ]] && stem=$folder/walk_check_best || stem=$folder/walk_check
  "$mlpcpg" walk-check --checkpoint "$folder/$policy.pt" --out "$stem.json" > "$stem.txt"
  "$mlpcpg" walk-check --checkpoint "$folder/$policy.pt" --heading-hold \
    --out "${stem}_heading_hold.json" > "${stem}_heading_hold.txt"
  for rate in 0.5 -0.5; do
    "$mlpcpg" walk-check --checkpoint "$folder/$policy.pt" --yaw-rate "$rate" \
      --out "${stem}_yaw${rate}.json" > "${stem}_yaw${rate}.txt"
  done
done
