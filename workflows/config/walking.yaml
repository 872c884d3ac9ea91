# The walking recipe of the campaign (results/reference/README.md, issue 12), for every
# configuration: merged over default.yaml,
#   snakemake --cores 2 figures --configfile workflows/config/walking.yaml
# Each choice below is not from the paper (the paper's settings are default.yaml's); each is
# the `mlpcpg train` option of the same name (those under `sac:` too: `--updates-per-step`).
# At about 65-90 environment steps/s per run, two side by side, one 250k-step run takes 52-72
# minutes; the reference set (5 configurations x 2 seeds, results/reference/) took 587 min of
# training, about 5 hours on 2 cores.
# With it `adaptive-curve` walks and steers on both seeds, its oscillators running near f
# (campaign run c14, commit dbcd1bc; walk checks at 1 m/s with heading hold 10/10 and 10/10,
# yaw +0.5 / -0.5 rad/s -> +0.45 / -0.44 (seed 0, 8 falls in 20) and +0.49 / -0.52 (seed 1,
# tracked 10/10 each); without learn_coupling and sac.temporal_weight below, c11, at
# 0.61 / -0.55 and 0.45 / -0.48).
# Every configuration walks with it (heading hold 9-10/10 on both seeds), but adaptive-free's
# f falls to its lower bound in the first 10k steps (its oscillators stand still): see
# results/reference/README.md.
task: steer  # commands drawn per episode: v_x 0-2 m/s, v_y +-0.5 m/s, yaw rate +-1 rad/s
seeds: [0, 1]
train:
  steps: 250000
  cpg_init: mirror-trot  # coupling and phase bias start from a trot prior that is its own
                         # mirror image (the right hip rolls half a cycle on); held there by
                         # learn_coupling: false below
  cpg_start: locked  # episodes start with the phases on that trot pattern
  filters: false  # no Butterworth filters (the paper's Fig. 4 has them)
  learn_coupling: false  # coupling and phase bias held at the mirror-trot prior: learned, they
                         # drove the oscillators 3.4 Hz faster than f (c13), so f would not set
                         # the step frequency the configurations compare (c14 against c13)
  eval_yaw_rate: 0.5  # the in-training evaluation also turns at +-0.5 rad/s, and best_policy.pt
                      # is chosen on walking and turning (changes no training number)
  checkpoint_seconds: 120  # a machine fact: a session's end loses at most 2 min of a run
  sac:
    next_cpg_state: recomputed  # the critic target's c' from the current actor
    updates_per_step: 1  # 1 SAC update per env step (the paper: 4); about 3x the env steps/hour
    mirror_probability: 0.5  # each sampled transition replaced by its left-right mirror image
                             # with probability 1/2
    mirror_loss_weight: 1.0  # the actor's mirror symmetry loss (Yu et al. 2018): the lever
                             # that made the policy turn both ways (c11 against c10)
    temporal_weight: 0.1  # lambda_T of eq. 4 at 100x Table III's 1e-3: with it the
                          # oscillators, not the setpoint chi, move the joints (c13 against c11)
