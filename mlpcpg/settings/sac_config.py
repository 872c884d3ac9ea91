"""The SAC settings (Table III and the choices the paper leaves open), without torch, so that
the command line and the pipeline can declare, parse and validate them at once. Each field is
an `mlpcpg train --<field-name>` option and a key of the pipeline config's `train.sac` block."""

from __future__ import annotations

from dataclasses import dataclass

from mlpcpg.settings.options import option, validate

NEXT_CPG_STATES = ("stored", "recomputed")
#: The learners, each a variant of the one SAC update (mlpcpg/rl/sac.py): "sac" (the paper),
#: "crossq" (Bhatt et al., ICLR 2024: batch-renormalised critics, no target critics, the
#: (s, a) and (s', a') batches through the critics together) and "droq" (Hiraoka et al. 2022:
#: critics with dropout and layer normalisation, made for many updates per step).
LEARNERS = ("sac", "crossq", "droq")


@dataclass(frozen=True)
class SACConfig:
    """Table III, plus the choices the paper leaves open (marked "open")."""

    discount: float = option(0.95, "discount gamma", gt=0, lt=1)
    target_smoothing: float = option(0.999, "Polyak coefficient of the target critics: "
                                     "target <- 0.999 target + 0.001 online", gt=0, lt=1)
    learning_rate: float = option(3e-4, "Adam(W) learning rate of actor, critics (unless "
                                  "critic_learning_rate) and temperature", gt=0)
    # not from the paper: the critics may learn at a rate of their own (none: learning_rate);
    # CrossQ with the MLP-CPG actor collapses at lr 1e-3 for actor and critics alike, while
    # its critics tolerate 1e-3 (results/reference/learners/README.md).
    critic_learning_rate: float | None = option(None, "Adam(W) learning rate of the critics "
                                                "(none: learning_rate; not from the paper)",
                                                gt=0, flag="--critic-lr")
    cpg_learning_rate: float = option(3e-4, "learning rate of the coupling and phase bias "
                                      "(open)", gt=0, flag="--cpg-lr")
    weight_decay: float = option(1e-6, "decoupled (AdamW) weight decay; the paper says only "
                                 "'weight decay' (mlpcpg/rl/optim.py)", ge=0)
    batch_size: int = option(128, "minibatch size", ge=1)
    updates_per_step: int = option(4, "gradient updates per environment step (the paper's "
                                   "'gradient update steps 4')", ge=1)
    temporal_weight: float = option(1e-3, "lambda_T of eq. 4", ge=0)
    spatial_weight: float = option(1e-3, "lambda_S of eq. 4", ge=0)
    spatial_noise_std: float = option(0.05, "delta of eq. 4, std of the perturbation of the "
                                      "robot observation (open)", ge=0)
    frequency_weight: float = option(1e-2, "lambda_f of eq. 5 (configurations with the "
                                     "frequency loss only)", ge=0)
    initial_temperature: float = option(0.1, "initial entropy temperature alpha (open)", gt=0)
    target_entropy: float | None = option(None, "target entropy (open; none: -action_dim)")
    critic_hidden: int = option(256, "width of the critics' two hidden layers", ge=1)
    # open (not from the paper): how the critics treat the next CPG state c'. "stored": the
    # target uses the c' the acting (older) policy made, as stored in the replay buffer;
    # "recomputed": the target uses the c' the current actor makes from the stored (s, c) (c'
    # is a deterministic function of (s, c) and the actor, eq. 1-2, so recomputing it removes
    # the staleness of stored recurrent states).
    next_cpg_state: str = option("stored", "next CPG state for the critics: stored (made by the "
                                 "acting policy, the paper) or recomputed (by the current actor)",
                                 choices=NEXT_CPG_STATES)
    # not from the paper: left-right symmetry as data augmentation (mlpcpg.symmetry). Each
    # sampled transition is replaced by its mirror image with this probability, so the batch
    # size and the cost of an update stay the same; the reward is mirror-invariant.
    mirror_probability: float = option(0.0, "probability that a sampled transition is replaced "
                                       "by its left-right mirror image (not from the paper)",
                                       ge=0, le=1)
    # not from the paper: left-right symmetry as a loss on the actor, the mirror symmetry loss
    # of Yu, Turk and Liu (SIGGRAPH 2018): the squared distance between the action mean at the
    # mirrored (s, c) and the mirror image of the action mean at (s, c), summed over the
    # joints, averaged over the batch and added to the actor loss with this weight.
    mirror_loss_weight: float = option(0.0, "weight of the actor's mirror symmetry loss "
                                       "|mu(mirror s, mirror c) - mirror mu(s, c)|^2 (not from "
                                       "the paper)", ge=0)

    # not from the paper: the learner (LEARNERS) and the settings its variants tune.
    learner: str = option("sac", "the learner: sac (the paper), crossq (batch-renormalised "
                          "critics without target critics) or droq (critics with dropout and "
                          "layer normalisation); not from the paper but sac",
                          choices=LEARNERS)
    adam_beta1: float = option(0.9, "beta1 of Adam(W) for actor, critics and temperature "
                               "(CrossQ: 0.5)", gt=0, lt=1)
    policy_delay: int = option(1, "actor and temperature updated at every k-th critic update "
                               "(CrossQ: 3; DroQ: updates_per_step, one actor step per env "
                               "step)", ge=1)
    renorm_warmup: int = option(1000, "crossq: critic batches normalised as plain batch "
                                "normalization before batch renormalization starts", ge=0)
    critic_dropout: float = option(0.01, "droq: dropout probability of the critics' hidden "
                                   "layers in training", ge=0, lt=1)
    # not from the paper: SAC's reference implementation (Haarnoja et al. 2018, softlearning)
    # penalises the actor's pre-tanh mean and log std with weight 1e-3, which keeps tanh-bounded
    # outputs off their bounds unless the critic holds them there (Adaptive Free's f sits at a
    # bound of its range from the first 10k steps, results/reference/README.md).
    pre_squash_weight: float = option(0.0, "weight W of a penalty W * sum of the squared raw "
                                      "outputs before their tanh, on the MLP-CPG feedback "
                                      "terms (a fixed f excepted); not from the paper (SAC's "
                                      "reference code: 1e-3)", ge=0)
    # not from the paper: anneal the learning rates over the end of the budget, so that the
    # final policy is not wherever a constant-rate learner's last oscillation left it (the
    # final policies of two of three CrossQ seeds had lost the turning they had at 70k).
    learning_rate_decay_start: float | None = option(
        None, "fraction of the run's steps after which the learning rates of actor, critics "
        "and temperature fall linearly to 0 at the last step (none: constant; not from the "
        "paper)", gt=0, lt=1)

    def __post_init__(self) -> None:
        validate(self, "sac")

    def learning_rate_scale(self, step: int, total_steps: int) -> float:
        """The factor on every configured learning rate at environment step `step` of a run
        of `total_steps`: 1 up to `learning_rate_decay_start` of the steps, then falling
        linearly to 0 at `total_steps`."""
        if self.learning_rate_decay_start is None:
            return 1.0
        remaining = (total_steps - step) / (total_steps * (1 - self.learning_rate_decay_start))
        return min(1.0, max(0.0, remaining))

    @property
    def target_critics(self) -> bool:
        """Whether the learner keeps Polyak-averaged target critics (CrossQ does not)."""
        return self.learner != "crossq"

    @property
    def uses_mirror(self) -> bool:
        """Whether an update needs the left-right mirror maps (augmentation or loss)."""
        return self.mirror_probability > 0 or self.mirror_loss_weight > 0
