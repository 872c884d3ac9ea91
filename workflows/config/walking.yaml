# The walking recipe of the campaign (results/reference/README.md, issue 12), for every
# configuration: merged over default.yaml,
#   snakemake --cores 2 figures --configfile workflows/config/walking.yaml
# Each choice below is not from the paper (the paper's settings are default.yaml's); each is
# an `mlpcpg train` option of the same name. At about 70-95 environment steps/s per core, one
# 250k-step run takes 45-60 minutes; 5 configurations x 2 seeds about 4-5 hours on 2 cores.
task: steer  # commands drawn per episode: v_x 0-2 m/s, v_y +-0.5 m/s, yaw rate +-1 rad/s
seeds: [0, 1]
train:
  steps: 250000
  cpg_init: trot  # coupling and phase bias start from a trot prior (then learned)
  cpg_start: locked  # episodes start with the phases on that trot pattern
  next_cpg_state: recomputed  # the critic target's c' from the current actor
  filters: false  # no Butterworth filters (the paper's Fig. 4 has them)
  updates_per_step: 1  # 1 SAC update per env step (the paper: 4); about 3x the env steps/hour
