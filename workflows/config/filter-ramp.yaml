# The paper's filters, trained in through a ramp (issue 33), merged over crossq.yaml:
#   snakemake --cores 2 figures --configfile workflows/config/crossq.yaml workflows/config/filter-ramp.yaml
# Fig. 4's Butterworth filters (10 Hz on the observation, 5 Hz on the joint targets) with the
# action filter's state in the observation, and the training episodes' action filter started at
# 50 Hz and moved geometrically to the paper's 5 Hz over the first 100k environment steps (not
# from the paper; evaluations filter at 5 Hz), 150k steps so that 50k of them train at 5 Hz.
# With it adaptive-curve and fixed-3hz, seeds 0 and 1 each, walk under the 5 Hz filter
# (results/reference/README.md); adaptive-curve and fixed-3hz train what the ladder's ramp runs
# of seed 0 trained (tests/test_pipeline.py).
train:
  steps: 150000
  filters: true  # the paper's
  observe_action_filter: true  # not from the paper: the action filter's state observed
  action_filter_start: 50.0  # not from the paper: [Hz] the training action filter's first cut-off
  action_filter_ramp: 100000  # not from the paper: environment steps to reach 5 Hz
