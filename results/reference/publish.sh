#!/usr/bin/env bash
# Copy a finished pipeline run (the reference set) into results/reference/set/ and its
# across-seed tables and figures into results/reference/tables/ and figures/:
#   results/reference/publish.sh WORKDIR [DEST]
# WORKDIR is the checkout the pipeline ran in (`snakemake --cores 2 figures`, the walking
# recipe of workflows/config/default.yaml); DEST defaults to this checkout's results/reference.
# Copied: every run's policies, metrics, timing and run.json (not the rolling checkpoint.pt,
# 24-140 MB each), the evaluations, walk checks, snapshots, videos, and each job's log and
# Snakemake benchmark (wall time); the tables (claims.md among them) go to DEST/tables. What
# DEST/set, DEST/tables and DEST/figures held before is replaced. Fails, copying nothing, when
# a trained run lacks policy.pt, results/tables/ is missing or paper_figures/ holds no figure.
set -euo pipefail
workdir=${1:?usage: publish.sh WORKDIR [DEST]}
dest=${2:-"$(dirname "$0")"}
results=$workdir/results
[[ -d $results/runs && -d $results/tables ]] \
  && compgen -G "$workdir/paper_figures/*.png" > /dev/null \
  || { echo "publish.sh: $workdir has no results/runs, no results/tables or no figures in" \
            "paper_figures/" >&2
       exit 2; }
for run in "$results"/runs/*/seed*/; do
  [[ -f $run/policy.pt ]] || { echo "publish.sh: ${run%/} has no policy.pt" >&2; exit 2; }
done
rm -rf "$dest/set" "$dest/tables" "$dest/figures"
mkdir -p "$dest/set/runs" "$dest/figures"
for run in "$results"/runs/*/seed*/; do
  name=${run#"$results"/runs/}
  mkdir -p "$dest/set/runs/$name"
  for file in policy.pt best_policy.pt metrics.csv timing.csv run.json; do
    if [[ -f $run/$file ]]; then cp "$run/$file" "$dest/set/runs/$name"; fi
  done
done
for folder in eval walk_checks snapshots videos logs benchmarks; do
  if [[ -d $results/$folder ]]; then cp -r "$results/$folder" "$dest/set/"; fi
done
cp -r "$results/tables" "$dest/tables"
cp "$workdir"/paper_figures/*.png "$workdir"/paper_figures/*.pdf "$dest/figures/"
git -C "$workdir" rev-parse HEAD > "$dest/set/COMMIT"
echo "published $(ls -d "$dest"/set/runs/*/seed* | wc -l) runs from $workdir" \
  "($(cat "$dest/set/COMMIT")) into $dest"
