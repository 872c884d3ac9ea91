# The candidate recipe of issue 32, merged over default.yaml (not from the paper: the paper
# trains with SAC and reports its final policies):
#   snakemake --cores 2 figures --configfile workflows/config/crossq.yaml
# CrossQ (Bhatt et al. 2024: batch-renormalised critics, no target critics, Adam beta1 0.5,
# the actor updated at every third critic update) at the rates the learner campaign found
# (results/reference/learners/README.md), 120k steps at constant rates, and each run's best
# in-training evaluation's actor delivered to every check. Adaptive-curve walks at 70k, 60k
# and 60k steps on seeds 0, 1 and 2 and falls in at most 0.2 of an evaluation after; its
# best_policy.pt passes every walk check on the three seeds (one fall in 80 episodes, seed 1),
# where the final policies of seeds 0 and 2 turn too little. The other configurations are not
# yet trained with it. Every run trains what the campaign's `learners/crossq-lr5e-4-critic1e-3-seed0`
# trained (tests/test_pipeline.py).
policy: best  # not from the paper: best_policy.pt (the final actor's turning swings in training)
train:
  steps: 120000
  eval_interval: 5000  # the campaign's: steps to walk is read from these evaluations, and the
                       # delivered actor is chosen among them
  sac:
    learner: crossq  # not from the paper
    learning_rate: 0.0005  # not from the paper (3e-4): actor and temperature
    critic_learning_rate: 0.001  # not from the paper: CrossQ's published rate
    adam_beta1: 0.5  # not from the paper (0.9): CrossQ's
    policy_delay: 3  # not from the paper (1): CrossQ's
    renorm_warmup: 1000  # critic updates of plain batch normalization before renormalization
train_by_configuration:
  adaptive-free:  # issue 33's fix for its still oscillators (not from the paper): f floored
                  # at 1 Hz and the pre-tanh outputs held off their bounds; with it f stays off
                  # its floor on seeds 0 and 1, and the step frequency rises with speed on seed
                  # 0 only (flat on seed 1; results/reference/README.md)
    min_frequency: 1.0
    sac:
      pre_squash_weight: 0.001
