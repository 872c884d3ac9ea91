"""What one training run is: `TrainConfig`, with its `SACConfig` and `PPOConfig` nested.

Every field is declared once with `mlpcpg.settings.options.option` (default, help, bounds), and
from that declaration come its validation, its `mlpcpg train --<field-name>` flag (flat: the
SAC settings as `--<field-name>`, the PPO settings as `--ppo-<field-name>`) and its key in the
pipeline config's `train` block, nested as here (`train: {steps: ..., sac: {...}, ppo: {...}}`;
workflows/schemas/config.schema.yaml is generated from these fields). Options marked "not from
the paper" are choices of the walking campaign (results/reference/CAMPAIGN.md).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields

from mlpcpg.contract import POLICY_DT, observation_dim
from mlpcpg.settings.actor_bounds import (
    CPG_INITS,
    CPG_STARTS,
    INITIAL_AMPLITUDE,
    INITIAL_AMPLITUDE_RANGE,
    INITIAL_FREQUENCY,
    MAX_FREQUENCY,
    PRUNED_AT,
    XI_BOUND,
)
from mlpcpg.settings.actor_spec import ActorSpec
from mlpcpg.settings.configurations import CONFIGURATIONS
from mlpcpg.settings.env_config import TASKS, EnvConfig
from mlpcpg.settings.options import option, validate
from mlpcpg.settings.ppo_config import PPOConfig
from mlpcpg.settings.sac_config import SACConfig

ALGOS = ("sac", "ppo")
#: How SAC collects experience (mlpcpg.rl.collector): in the learner's process or beside it.
COLLECTORS = ("inline", "process")
DEVICES = ("cpu", "cuda")
#: TrainConfig fields that are MLPCPGActor keyword options.
ACTOR_OPTIONS = ("cpg_init", "xi_bound", "cpg_start", "initial_amplitude", "learn_coupling",
                 "min_frequency", "max_frequency")
#: Settings that no longer exist, by block ("train": TrainConfig's own, "sac"), each with the
#: commit where a run that sets it can still be made (None: any value does what the code does
#: now, sac.use_frequency_loss following from the configuration alone). A checkpoint's record
#: drops them when read (`from_checkpoint`); a config is refused with that commit
#: (`retired_settings`), except that it may still name the value in NEUTRAL.
RETIRED_KEYS = {"train": {"command_resample_s": PRUNED_AT, "yaw_rate_kernel": PRUNED_AT,
                          "phase_features": PRUNED_AT},
                "sac": {"use_frequency_loss": None}}
#: The value of a retired setting that does what the code does now (one command per episode,
#: Table V's yaw kernel width, the paper's wrapped phases): a config may still carry it.
NEUTRAL = {"command_resample_s": 0.0, "yaw_rate_kernel": -1.87, "phase_features": "wrapped"}
#: Values no new run may take, with the commit where such a run can be made; the committed
#: runs that took them still load and evaluate (`from_checkpoint`, LOADABLE_CPG_INITS,
#: configurations.RETIRED_CONFIGURATIONS).
RETIRED_VALUES = {("train", "task"): {"turn": PRUNED_AT},
                  ("train", "cpg_init"): {"trot": PRUNED_AT},
                  ("train", "configuration"): {"fixed-2hz": PRUNED_AT},
                  ("sac", "next_cpg_state"): {"action": PRUNED_AT}}
#: The settings nested in a TrainConfig (and in the pipeline config's train block): key -> class.
NESTED = {"sac": SACConfig, "ppo": PPOConfig}


@dataclass(frozen=True)
class TrainConfig:
    """One training run. Budgets are in environment (policy) steps of 0.04 s."""

    configuration: str = option("adaptive-curve", "policy configuration",
                                choices=tuple(CONFIGURATIONS), flag="--config")
    seed: int = option(0, "run seed", ge=0)
    steps: int = option(200_000, "environment steps (25 Hz)", ge=1)
    task: str = option("forward", "initial-state and goal distribution: paper (section "
                       "III-H), forward (1 m/s straight ahead) or steer (commands drawn per "
                       "episode; not from the paper)", choices=TASKS)
    learning_starts: int = option(5_000, "steps collected with the initial policy before the "
                                  "first update", ge=0)
    replay_capacity: int = option(1_000_000, "replay buffer size [transitions]", ge=1)
    log_interval: int = option(1_000, "steps between metrics.csv rows", ge=1)
    eval_interval: int = option(10_000, "steps between deterministic evaluations", ge=1)
    eval_episodes: int = option(5, "episodes per evaluation", ge=1)
    eval_yaw_rate: float = option(0.0, "yaw-rate command of the in-training turning "
                                  "evaluation: eval_episodes more episodes at +this and at "
                                  "-this each, and best_policy.pt chosen by walk rate plus "
                                  "tracked rate; 0: none (not from the paper)", ge=0,
                                  unit="rad/s")
    checkpoint_interval: int = option(10_000, "steps between checkpoints", ge=1)
    checkpoint_seconds: float = option(300.0, "also checkpoint once this much wall time has "
                                       "passed since the last checkpoint (a machine fact: may "
                                       "change on resume)", gt=0, unit="s")
    threads: int = option(1, "torch threads (a machine fact: may change on resume)", ge=1)
    cpg_init: str = option("zero", "MLP-CPG initial coupling and phase bias: zero, or "
                           "mirror-trot, a trot prior with the right hip rolls half a cycle "
                           "on, its own mirror image (not from the paper)", choices=CPG_INITS)
    xi_bound: float = option(XI_BOUND, "bound of the MLP-CPG phase feedback xi", gt=0,
                             unit="rad/s")
    cpg_start: str = option("paper", "initial CPG state of an episode: paper (random phase per "
                            "oscillator, section III-H) or locked (trot pattern with one "
                            "random common phase; not from the paper)", choices=CPG_STARTS)
    initial_amplitude: float = option(INITIAL_AMPLITUDE, "hip pitch and knee CPG amplitude of "
                                      "the untrained actor (not from the paper)",
                                      gt=INITIAL_AMPLITUDE_RANGE[0],
                                      lt=INITIAL_AMPLITUDE_RANGE[1])
    learn_coupling: bool = option(True, "train the MLP-CPG coupling and phase bias (the "
                                  "paper); --no-learn-coupling holds them at cpg_init")
    min_frequency: float = option(0.0, "floor of the learned MLP-CPG frequency f (0: the "
                                  "paper's [0, 3] Hz; a floor is not from the paper; "
                                  "configurations with a fixed frequency take 0 only)", ge=0,
                                  lt=INITIAL_FREQUENCY, unit="Hz")
    max_frequency: float = option(MAX_FREQUENCY, "cap of the learned MLP-CPG frequency f "
                                  "(3: the paper's [0, 3] Hz; another cap is not from the "
                                  "paper; configurations with a fixed frequency take 3 only)",
                                  gt=INITIAL_FREQUENCY, unit="Hz")
    filters: bool = option(True, "the Butterworth observation and action filters of Fig. 4; "
                           "--no-filters trains and checks without them (not from the paper)")
    observation_filter: bool = option(True, "with filters: the 10 Hz observation filter; "
                                      "--no-observation-filter leaves it out alone (not from "
                                      "the paper)")
    action_filter: bool = option(True, "with filters: the 5 Hz filter of the target joint "
                                 "angles; --no-action-filter leaves it out alone (not from the "
                                 "paper)")
    action_filter_start: float = option(0.0, "with the action filter: its cut-off in the first "
                                        "training episode, moving geometrically to the "
                                        "paper's 5 Hz over action_filter_ramp environment "
                                        "steps (0: 5 Hz throughout; the evaluations filter at "
                                        "5 Hz; a ramp is not from the paper)", ge=0, lt=500,
                                        unit="Hz")
    action_filter_ramp: int = option(0, "with action_filter_start: environment steps over "
                                     "which the cut-off reaches 5 Hz (set at each training "
                                     "episode's start)", ge=0)
    observe_action_filter: bool = option(False, "with the action filter: append its state, "
                                         "the filtered targets [rad] and their rate [rad/s], "
                                         "to what actor and critic observe (not from the "
                                         "paper: else the state is hidden)")
    action_rate_weight: float = option(0.0, "weight w of an action-rate penalty on the reward, "
                                       "-w * mean over the joints of the squared change of the "
                                       "normalised joint target per policy step (0: the "
                                       "paper's reward; a penalty is not from the paper)", ge=0)
    swing_stance_weight: float = option(
        EnvConfig.swing_stance_weight, "numerator over 31 of Table V's swing & stance term, "
        "which rewards swing feet at 0.10 m and still stance feet (2: the paper's; another "
        "value is swing-height shaping, not from the paper)", ge=0)
    swing_clearance_weight: float = option(
        EnvConfig.swing_clearance_weight, "numerator over 31 of a swing-clearance reward, the "
        "feet's mean height above the terrain capped at 0.10 m over 0.10 m, which pays for "
        "lifted feet and not for still ones (0: the paper's reward; not from the paper)", ge=0)
    push_interval: float = option(0.0, "shove the trunk in the training episodes every this "
                                  "long, rounded to whole policy steps (0: never; the "
                                  "evaluations are never pushed; not from the paper)", ge=0,
                                  unit="s")
    push_speed: float = option(0.5, "with push_interval: the horizontal velocity a push adds "
                               "to the trunk, in a random direction (not from the paper)",
                               gt=0, unit="m/s")
    observation_noise: float = option(0.0, "sensor noise level of the training episodes: "
                                      "uniform noise on the robot's observation, this times "
                                      "legged_gym's half-widths (0.1 m/s, 0.2 rad/s, 0.05, "
                                      "0.01 rad, 1.5 rad/s); 0: none; the evaluations are "
                                      "exact (not from the paper)", ge=0)
    collector: str = option("inline", "inline: collect and learn in turn; process: collect in "
                            "a child process while the learner updates (uses a second core)",
                            choices=COLLECTORS)
    env_workers: int = option(1, "processes stepping the environments of a group of runs in "
                              "one learner (mlpcpg train --seeds; 0: the learner's process; a "
                              "machine fact: changes no number)", ge=0)
    device: str = option("cpu", "torch device of the learner of a group of runs (mlpcpg train "
                         "--seeds): cpu, or cuda (a GPU rounds otherwise than the CPU)",
                         choices=DEVICES)
    algo: str = option("sac", "trainer: sac (the paper's SAC, Table III) or ppo (rsl-rl-lib's "
                       "PPO over vectorised envs; not from the paper)", choices=ALGOS)
    sac: SACConfig = field(default_factory=SACConfig)  # SAC hyperparameters (Table III)
    ppo: PPOConfig = field(default_factory=PPOConfig)  # PPO settings, when algo is ppo

    def __post_init__(self) -> None:
        validate(self, "train")
        if CONFIGURATIONS[self.configuration].fixed_frequency is not None:
            for name, paper in (("min_frequency", 0.0), ("max_frequency", MAX_FREQUENCY)):
                if getattr(self, name) != paper:
                    raise ValueError(f"train.{name} must be {paper:g} for configuration "
                                     f"{self.configuration} (its frequency is fixed), got "
                                     f"{getattr(self, name)!r}")
        if 0 < self.push_interval < POLICY_DT:
            raise ValueError(f"train.push_interval must be 0 or at least one policy step "
                             f"({POLICY_DT} s), got {self.push_interval!r}")
        if self.action_filter_start:
            if not (self.filters and self.action_filter):
                raise ValueError("train.action_filter_start needs the action filter "
                                 "(train.filters and train.action_filter true)")
            if self.action_filter_ramp < 1:
                raise ValueError(f"train.action_filter_ramp must be >= 1 environment step with "
                                 f"train.action_filter_start, got {self.action_filter_ramp!r}")
            if self.algo != "sac":
                raise ValueError(f"train.action_filter_start: a ramp is kept across a resume "
                                 f"by SAC runs only (algo sac), got algo {self.algo!r}")
        if self.observe_action_filter and not (self.filters and self.action_filter):
            raise ValueError("train.observe_action_filter needs the action filter "
                             "(train.filters and train.action_filter true)")

    def to_dict(self) -> dict:
        return asdict(self)

    def actor_options(self) -> dict:
        """The MLP-CPG actor's keyword options (see MLPCPGActor)."""
        return {name: getattr(self, name) for name in ACTOR_OPTIONS}

    def actor_spec(self) -> ActorSpec:
        """The actor this run trains: its configuration with the MLP-CPG options."""
        return CONFIGURATIONS[self.configuration].spec(
            observation_dim(self.observe_action_filter), **self.actor_options())

    def env_overrides(self) -> dict:
        """EnvConfig fields this run changes from the defaults in every env it trains or is
        evaluated in (the filters, the action-rate penalty, a reweighted swing & stance term, the
        swing-clearance reward)."""
        overrides = {}
        if not (self.filters and self.observation_filter):
            overrides["observation_filter_hz"] = None
        if not (self.filters and self.action_filter):
            overrides["action_filter_hz"] = None
        if self.observe_action_filter:
            overrides["observe_action_filter"] = True
        if self.action_rate_weight:
            overrides["action_rate_weight"] = self.action_rate_weight
        if self.swing_stance_weight != EnvConfig.swing_stance_weight:
            overrides["swing_stance_weight"] = self.swing_stance_weight
        if self.swing_clearance_weight:
            overrides["swing_clearance_weight"] = self.swing_clearance_weight
        return overrides

    def training_env_overrides(self) -> dict:
        """EnvConfig fields of the envs this run collects its experience in: those of every env
        (`env_overrides`) and the action filter's ramp, the pushes and the sensor noise, which
        the evaluations leave out."""
        overrides = self.env_overrides()
        if self.action_filter_start:
            overrides |= {"action_filter_start_hz": self.action_filter_start,
                          "action_filter_ramp_steps": self.action_filter_ramp}
        if self.push_interval:
            overrides |= {"push_interval_s": self.push_interval, "push_speed": self.push_speed}
        if self.observation_noise:
            overrides["observation_noise"] = self.observation_noise
        return overrides

    @classmethod
    def from_dict(cls, data: dict) -> TrainConfig:
        """Build from plain data nested as a TrainConfig is (a YAML/JSON config, `to_dict`);
        unknown keys fail with their name, a nested setting at the top level with where it
        belongs (`misplaced_keys`)."""
        data = dict(data)
        nested = {key: dict(data.pop(key, {})) for key in NESTED}
        if message := misplaced_keys(data) or retired_settings({"train": data, **nested}):
            raise ValueError(message)
        data = {k: v for k, v in data.items() if k not in RETIRED_KEYS["train"]}
        for keys, where, allowed in ((data, "train", cls), *((nested[key], key, NESTED[key])
                                                            for key in NESTED)):
            names = {f.name for f in fields(allowed)}
            unknown = sorted(set(keys) - names)
            if unknown:
                raise ValueError(f"unknown {where} config key(s) {unknown}; allowed: "
                                 f"{', '.join(sorted(names))}")
        return cls(**data, **{key: NESTED[key](**nested[key]) for key in NESTED})

    @classmethod
    def from_checkpoint(cls, data: dict) -> TrainConfig:
        """The config a checkpoint recorded, to read the run it made (its seed, the env it
        trained in): retired settings (RETIRED_KEYS) dropped, and a retired value
        (RETIRED_VALUES: a committed run of an abandoned experiment) read as today's default
        of its setting; the record itself keeps what the run used."""
        blocks = {"train": dict(data), "sac": dict(data.get("sac", {}))}
        for block, keys in RETIRED_KEYS.items():
            for key in keys:
                blocks[block].pop(key, None)
        defaults = {"train": cls(), "sac": SACConfig()}
        for (block, key), values in RETIRED_VALUES.items():
            if blocks[block].get(key) in values:
                blocks[block][key] = getattr(defaults[block], key)
        return cls.from_dict({**blocks["train"], "sac": blocks["sac"]})


def retired_settings(blocks: dict[str, dict]) -> str:
    """What a config ({"train": ..., "sac": ...}) asks for that no longer exists (RETIRED_KEYS
    other than at their NEUTRAL value, RETIRED_VALUES), with the commit where such a run can be
    made; "" when nothing."""
    found = []
    for block, keys in RETIRED_KEYS.items():
        for key in sorted(set(keys) & set(blocks.get(block, {}))):
            value = blocks[block][key]
            if key not in NEUTRAL or value != NEUTRAL[key]:
                where = f" (make such a run at commit {keys[key]})" if keys[key] else ""
                found.append(f"{block}.{key} was removed{where}")
    for (block, key), values in RETIRED_VALUES.items():
        value = blocks.get(block, {}).get(key)
        if isinstance(value, str) and value in values:
            found.append(f"{block}.{key} {value} was removed (make such a run at commit "
                         f"{values[value]})")
    return "; ".join(found)



def misplaced_keys(data: dict, where: str = "train") -> str:
    """What is wrong with a train mapping that has SACConfig or PPOConfig fields at its top
    level (the flat train block of older pipeline configs: SAC's settings beside the run's),
    and how to nest them; "" when nothing is. A name both learners have (learning_rate) was
    SAC's in a flat block, so it is named as SAC's."""
    top = {f.name for f in fields(TrainConfig)}
    found: dict[str, list[str]] = {}
    for key in sorted(set(data) - top):
        group = next((g for g, settings in NESTED.items()
                      if key in {f.name for f in fields(settings)}), None)
        if group:
            found.setdefault(group, []).append(key)
    sentences = []
    for group, keys in found.items():
        named = ", ".join(f"{where}.{key}" for key in keys)
        what = (f"is a {NESTED[group].__name__} field: write it" if len(keys) == 1 else
                f"are {NESTED[group].__name__} fields: write them")
        example = ", ".join(f"{key}: ..." for key in keys)
        sentences.append(f"{named} {what} under {where}.{group} "
                         f"({where}: {{{group}: {{{example}}}}})")
    return "; ".join(sentences)


def trained_env(train_config: dict) -> dict:
    """EnvConfig overrides of the environment a checkpoint's policy trained in (its recorded
    `train_config`; e.g. no Butterworth filters): every evaluation runs the policy there."""
    return TrainConfig.from_checkpoint(train_config).env_overrides()
