# Machine facts for one workstation (2 cores, a few GB of RAM), the machine the reference
# timings were measured on. Use with:
#   snakemake --workflow-profile workflows/profiles/default figures
# (Snakemake only finds a default profile by itself under profiles/default/; this one must be
# named. Without any profile the rules' own threads/resources apply, which equal these.)
cores: 2
printshellcmds: true
show-failed-logs: true
keep-going: true
# A killed training job leaves no outputs, only its rolling checkpoint.pt; rerunning it
# continues from there (the rule passes --resume).
rerun-incomplete: true
# Global limits the scheduler packs jobs into.
resources:
  mem_mb: 8000
default-resources:
  mem_mb: 1000
  runtime: 60  # [min]; ignored by the local executor, kept for consistency
set-threads:
  train: 1  # SAC on small networks: the physics dominates, one thread per run is best
  evaluate: 1
set-resources:
  train:
    mem_mb: 2000
    runtime: 240  # [min] 200k steps at ~25 steps/s
