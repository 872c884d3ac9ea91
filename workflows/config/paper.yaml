# The paper's settings (Table III and section III), merged over default.yaml:
#   snakemake --cores 2 figures --configfile workflows/config/paper.yaml
# A faithful run that does not walk at this budget: with these settings no policy walked in
# the campaign (results/reference/CAMPAIGN.md, "Does it walk?" in docs/campaign.md). 15 runs of
# 200k steps at 4 SAC updates per step: about 15-16 h of training on 2 cores.
# Each key undoes one departure of default.yaml's walking recipe.
seeds: [0, 1, 2]
task: forward  # 1 m/s straight ahead (the reduced task)
train:
  steps: 200000
  eval_yaw_rate: 0.0
  checkpoint_seconds: 300
  cpg_init: zero  # coupling and phase bias start at zero and are learned
  cpg_start: paper  # r ~ U(0, pi/4), theta ~ U(0, 2 pi) per oscillator (section III-H)
  learn_coupling: true
  filters: true  # the 10 Hz observation and 5 Hz action Butterworth filters of Fig. 4
  sac:
    next_cpg_state: stored  # the next CPG state stored with the transition
    updates_per_step: 4
    mirror_probability: 0.0
    mirror_loss_weight: 0.0
    temporal_weight: 0.001  # lambda_T of Table III
