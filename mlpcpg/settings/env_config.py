"""Typed configuration of the quadruped environment, validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from mlpcpg.contract import ACTION_REPEAT, PHYSICS_DT, POLICY_DT
from mlpcpg.settings.terrain_specs import TERRAIN_SPECS

TERRAINS = tuple(TERRAIN_SPECS)  # mlpcpg/settings/terrain_specs.py
TASKS = ("paper", "forward", "steer")

Range = tuple[float, float]


@dataclass(frozen=True)
class InitDistribution:
    """Initial-state and goal distributions of section III-H (uniform ranges, SI units).

    The paper's target turning rate U(pi/2, pi/2) is degenerate; it is read as U(-pi/2, pi/2).
    """

    base_vx: Range = (-1.0, 5.0)  # [m/s] initial forward velocity, heading frame
    base_vy: Range = (-1.0, 1.0)  # [m/s] initial lateral velocity, heading frame
    base_yaw_rate: Range = (-math.pi, math.pi)  # [rad/s] initial yaw rate
    joint_std: float = math.pi / 4  # [rad] std of N(q_nominal, std), clipped to the joint range
    command_vx: Range = (-1.0, 5.0)  # [m/s] target forward velocity
    command_vy: Range = (-1.0, 1.0)  # [m/s] target lateral velocity
    command_yaw_rate: Range = (-math.pi / 2, math.pi / 2)  # [rad/s] target turning rate

    @classmethod
    def preset(cls, task: str) -> InitDistribution:
        """`paper`: section III-H as written. `forward`: a fixed 1 m/s forward command, the
        robot started at rest with mild joint noise (std 0.1 rad) — the reduced task used for
        the short-budget reference runs on 2-core machines. `steer` (not from the paper): the
        same start, and a command drawn per episode from v_x in [0, 2] m/s, v_y in [-0.5, 0.5]
        m/s and yaw rate in [-1, 1] rad/s, so that a policy learns to steer (speed sweeps,
        heading hold and trajectory following need it) on a budget a 2-core machine has."""
        if task == "paper":
            return cls()
        if task == "forward":
            return cls(
                base_vx=(0.0, 0.0), base_vy=(0.0, 0.0), base_yaw_rate=(0.0, 0.0),
                joint_std=0.1, command_vx=(1.0, 1.0), command_vy=(0.0, 0.0),
                command_yaw_rate=(0.0, 0.0),
            )
        if task == "steer":
            return cls(
                base_vx=(0.0, 0.0), base_vy=(0.0, 0.0), base_yaw_rate=(0.0, 0.0),
                joint_std=0.1, command_vx=(0.0, 2.0),
                command_vy=(-0.5, 0.5),
                command_yaw_rate=(-1.0, 1.0),
            )
        raise ValueError(f"unknown task {task!r}; allowed: {', '.join(TASKS)}")

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, tuple):
                if len(value) != 2 or not all(math.isfinite(v) for v in value):
                    raise ValueError(f"init.{f.name} must be two finite numbers, got {value}")
                if value[0] > value[1]:
                    raise ValueError(f"init.{f.name} must be (low, high) with low <= high")
            elif not (math.isfinite(value) and value >= 0):
                raise ValueError(f"init.{f.name} must be finite and >= 0, got {value}")


@dataclass(frozen=True)
class EnvConfig:
    """Simulation, control and test-scenario settings (section III, Fig. 4, section IV-E)."""

    physics_dt: float = PHYSICS_DT  # [s] 1 kHz physics and PD control
    action_repeat: int = ACTION_REPEAT  # physics steps per policy step: 25 Hz policy
    kp: float = 300.0  # [N m/rad]
    kd: float = 10.0  # [N m s/rad]
    observation_filter_hz: float | None = 10.0  # Butterworth cut-off, runs at the policy rate
    action_filter_hz: float | None = 5.0  # Butterworth cut-off, runs at the physics rate
    # Not from the paper (issue 33, item 3): the action filter's cut-off starts at this [Hz]
    # and moves geometrically to action_filter_hz over the env's first action_filter_ramp_steps
    # policy steps (counted across episodes), set at each reset
    # (mlpcpg.envs.filters.ramped_cutoff); None: action_filter_hz throughout.
    action_filter_start_hz: float | None = None
    action_filter_ramp_steps: int = 0
    # Not from the paper: append the action filter's state in target units (filtered targets
    # and their rate, mlpcpg.contract.FILTERED_TARGET) to the observation, so that actor and
    # critic see it.
    observe_action_filter: bool = False
    # Not from the paper (issue 33, item 4): weight of the action-rate penalty added to the
    # Table V reward, -w * mean_j (change of the normalised joint target since the last policy
    # step)^2 (mlpcpg.envs.rewards.action_rate); 0 is the paper's reward.
    action_rate_weight: float = 0.0
    # Table V's numerator (over 31) of the swing & stance term (mlpcpg.envs.rewards.swing_stance:
    # swing feet at 0.10 m, stance feet still); the paper's 2. Another value is swing-height
    # shaping (issue 33, item 4; not from the paper).
    swing_stance_weight: float = 2.0
    # Not from the paper (issue 33, item 4): numerator over 31 of a swing-clearance reward, the
    # feet's mean height above the terrain capped at 0.10 m over 0.10 m
    # (mlpcpg.envs.rewards.swing_clearance); 0 is the paper's reward.
    swing_clearance_weight: float = 0.0
    episode_seconds: float = 10.0  # time limit, reported as truncation
    max_tilt_rad: float = math.radians(60.0)  # early termination: base tilt from upright
    self_collision: bool = True  # leg-leg collisions (trunk-leg pairs are excluded)
    terrain: str = "flat"  # one of TERRAINS
    terrain_seed: int = 0  # seed of the random bump and block heights
    cube_interval_s: float | None = None  # throw a 5 kg cube at the body every N s
    # Not from the paper (issue 33, item 4): every N s (rounded to whole policy steps), add
    # push_speed [m/s] to the trunk's velocity in a random horizontal direction
    # (mlpcpg.envs.scenarios.BasePusher).
    push_interval_s: float | None = None
    push_speed: float = 0.5  # [m/s]
    # Not from the paper (issue 33, item 4): uniform sensor noise on the robot's observation,
    # this level times legged_gym's half-widths (mlpcpg.envs.observation_noise); 0: none.
    observation_noise: float = 0.0
    payload_kg: float = 0.0  # extra mass fixed on top of the trunk
    foot_friction: float = 1.0
    init: InitDistribution = field(default_factory=InitDistribution)

    @property
    def policy_dt(self) -> float:
        """[s] One policy step: mlpcpg.contract.POLICY_DT, which physics_dt x action_repeat
        must equal (checked on construction), since the CPG integrates one Euler step of it
        per env step."""
        return POLICY_DT

    @property
    def max_episode_steps(self) -> int:
        return round(self.episode_seconds / self.policy_dt)

    @property
    def push_period_steps(self) -> int | None:
        """Policy steps between pushes (push_interval_s rounded), None without pushes."""
        if self.push_interval_s is None:
            return None
        return round(self.push_interval_s / self.policy_dt)

    def __post_init__(self) -> None:
        if self.terrain not in TERRAINS:
            raise ValueError(f"unknown terrain {self.terrain!r}; allowed: {', '.join(TERRAINS)}")
        positive = ("physics_dt", "kp", "kd", "episode_seconds", "max_tilt_rad", "foot_friction")
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"env.{name} must be a finite number > 0, got {value!r}")
        if not (isinstance(self.action_repeat, int) and self.action_repeat >= 1):
            raise ValueError(f"env.action_repeat must be an int >= 1, got {self.action_repeat!r}")
        if not math.isclose(self.physics_dt * self.action_repeat, POLICY_DT, rel_tol=1e-9):
            raise ValueError(
                f"env.physics_dt x env.action_repeat must be the policy step "
                f"mlpcpg.contract.POLICY_DT = {POLICY_DT} s, which the CPG integrates once per "
                f"env step; got {self.physics_dt} s x {self.action_repeat} = "
                f"{self.physics_dt * self.action_repeat:g} s (change POLICY_DT to change both)")
        for name in ("observation_filter_hz", "action_filter_hz", "cube_interval_s",
                     "push_interval_s"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"env.{name} must be > 0 or None, got {value!r}")
        if self.action_filter_start_hz is not None:
            nyquist = 0.5 / self.physics_dt
            if self.action_filter_hz is None:
                raise ValueError("env.action_filter_start_hz needs an action filter "
                                 "(env.action_filter_hz), got None")
            if not (math.isfinite(self.action_filter_start_hz)
                    and 0 < self.action_filter_start_hz < nyquist):
                raise ValueError(f"env.action_filter_start_hz must be in (0, {nyquist:g}) Hz "
                                 f"(the physics rate's Nyquist), got "
                                 f"{self.action_filter_start_hz!r}")
            if not (isinstance(self.action_filter_ramp_steps, int)
                    and self.action_filter_ramp_steps >= 1):
                raise ValueError(f"env.action_filter_ramp_steps must be an int >= 1 with "
                                 f"env.action_filter_start_hz, got "
                                 f"{self.action_filter_ramp_steps!r}")
        if self.observe_action_filter and self.action_filter_hz is None:
            raise ValueError("env.observe_action_filter needs an action filter "
                             "(env.action_filter_hz), got None")
        for name in ("action_rate_weight", "swing_stance_weight",
                     "swing_clearance_weight"):  # reward weights
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"env.{name} must be a finite number >= 0, got {value!r}")
        if self.push_interval_s is not None and self.push_interval_s < self.policy_dt:
            raise ValueError(f"env.push_interval_s must be at least one policy step "
                             f"({self.policy_dt} s), got {self.push_interval_s!r}")
        if not (math.isfinite(self.push_speed) and self.push_speed > 0):
            raise ValueError(f"env.push_speed must be a finite number > 0, got "
                             f"{self.push_speed!r}")
        if not (math.isfinite(self.observation_noise) and self.observation_noise >= 0):
            raise ValueError(f"env.observation_noise must be a finite number >= 0, got "
                             f"{self.observation_noise!r}")
        if not (math.isfinite(self.payload_kg) and self.payload_kg >= 0):
            raise ValueError(f"env.payload_kg must be >= 0, got {self.payload_kg!r}")
