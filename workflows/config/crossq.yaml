# The candidate learner of issue 32, merged over default.yaml (not from the paper: the paper
# trains with SAC):
#   snakemake --cores 2 figures --configfile workflows/config/crossq.yaml
# CrossQ (Bhatt et al. 2024: batch-renormalised critics, no target critics, Adam beta1 0.5,
# the actor updated at every third critic update) at the rates the learner campaign found
# (results/reference/learners/README.md), 120k steps with the rates decayed over the second
# half. Adaptive-curve walks at 60-70k steps on seeds 0, 1 and 2 (constant rates); with the
# decay the final policy of seed 0 passes every walk check and that of seed 2 does not (it
# falls 2-3 times in 20 and turns +0.28 / -0.36 rad/s at +-0.5): a candidate, not yet the
# recipe. The other configurations are not yet trained with it. Every run trains what the campaign's
# `learners/crossq-lr5e-4-critic1e-3-decay-0.5-seed0` trained (tests/test_pipeline.py).
train:
  steps: 120000
  eval_interval: 5000  # the campaign's: steps to walk is read from these evaluations
  sac:
    learner: crossq  # not from the paper
    learning_rate: 0.0005  # not from the paper (3e-4): actor and temperature
    critic_learning_rate: 0.001  # not from the paper: CrossQ's published rate
    adam_beta1: 0.5  # not from the paper (0.9): CrossQ's
    policy_delay: 3  # not from the paper (1): CrossQ's
    renorm_warmup: 1000  # critic updates of plain batch normalization before renormalization
    learning_rate_decay_start: 0.5  # not from the paper: constant rates
