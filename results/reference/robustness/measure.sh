#!/usr/bin/env bash
# The graded robustness scenes (issue 33, item 2) on the reference set's policies:
#   results/reference/robustness/measure.sh [POLICY ...]   # default: the four below
# POLICY is <configuration>/seed<seed> of results/reference/set/runs/. Each gets 10 trials per
# graded scene (flat; blocks U(0, 0.02), U(0, 0.05), U(0, 0.1) m; smooth bumps U(0, 0.02),
# U(0, 0.05), U(0, 0.1) m; stairs 0.05 m) at 1 m/s for 10 s, on evaluation seed 1: trial seeds
# 1000-1009, which no earlier check used (mlpcpg/seeds.py). Writes
# <configuration>/seed<seed>/robustness.csv and provenance.json (commit, CPU, settings), then
# the table graded.md / graded.json beside this script. MLPCPG: the mlpcpg command (default
# .venv/bin/mlpcpg; the committed tables were made with PYTHONPATH=<worktree>
# /work/main/.venv/bin/mlpcpg from the worktree of branch issue33-session3).
set -euo pipefail
cd "$(dirname "$0")/../../.."
mlpcpg=${MLPCPG:-.venv/bin/mlpcpg}
python=${PYTHON:-$(dirname "$mlpcpg")/python}
out=results/reference/robustness
policies=("$@")
[ ${#policies[@]} -gt 0 ] || policies=(adaptive-curve/seed0 fixed-3hz/seed0 adaptive-curve/seed1
                                       fixed-3hz/seed1)
for policy in "${policies[@]}"; do
  $mlpcpg evaluate --checkpoint results/reference/set/runs/$policy/policy.pt \
    --config "${policy%%/*}" --out $out/$policy --suite robustness --seed 1 --trials 10 \
    --robustness-scenes graded --robustness-speed 1.0 --robustness-seconds 10.0 > /dev/null
done
$python -m mlpcpg.evaluation.robustness_table --evals $out/*/seed* --out $out/graded.md \
  --title "Graded robustness scenes at 1 m/s, 10 trials each (eval seed 1, trial seeds 1000-1009)"
