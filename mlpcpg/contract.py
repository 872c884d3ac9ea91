"""What the environment and the policies and learners agree on, without PyBullet.

The observation (what `JueyingEnv` returns and every actor and critic reads), by slice:
    base linear velocity (heading frame) [m/s], base angular velocity (base frame) [rad/s],
    gravity direction (base frame), joint angles [rad], joint velocities [rad/s]: the robot
    part, filtered when the observation filter is on; then the goal (v_x [m/s], v_y [m/s],
    yaw rate [rad/s]), unfiltered; then, only where the environment observes its action filter
    (`EnvConfig.observe_action_filter`, not from the paper), the filter's state in target
    units: the filtered target joint angles [rad] and their rate [rad/s].
Joints are ordered leg by leg (FL, FR, RL, RR), each hip roll, hip pitch, knee. The policy
steps at 25 Hz: 40 physics steps of 1 ms, and the CPG's Euler step uses the same dt.
"""

from __future__ import annotations

LEGS = ("FL", "FR", "RL", "RR")
JOINTS_PER_LEG = ("hip_roll", "hip_pitch", "knee")
N_JOINTS = len(LEGS) * len(JOINTS_PER_LEG)

BASE_VELOCITY = slice(0, 3)
ANGULAR_VELOCITY = slice(3, 6)
GRAVITY = slice(6, 9)
JOINT_ANGLES = slice(9, 9 + N_JOINTS)
JOINT_VELOCITIES = slice(9 + N_JOINTS, 9 + 2 * N_JOINTS)
OBS_ROBOT_DIM = 9 + 2 * N_JOINTS
GOAL = slice(OBS_ROBOT_DIM, OBS_ROBOT_DIM + 3)
PLANAR_COMMAND = slice(OBS_ROBOT_DIM, OBS_ROBOT_DIM + 2)  # (v_x, v_y) of the goal [m/s]
OBS_DIM = OBS_ROBOT_DIM + 3
FILTERED_TARGET = slice(OBS_DIM, OBS_DIM + N_JOINTS)  # [rad], with the action filter observed
FILTERED_TARGET_RATE = slice(OBS_DIM + N_JOINTS, OBS_DIM + 2 * N_JOINTS)  # [rad/s]
OBS_DIM_WITH_ACTION_FILTER = FILTERED_TARGET_RATE.stop


def observation_dim(observe_action_filter: bool) -> int:
    """Values in the observation: OBS_DIM, or OBS_DIM_WITH_ACTION_FILTER where the environment
    observes its action filter."""
    return OBS_DIM_WITH_ACTION_FILTER if observe_action_filter else OBS_DIM


def observes_action_filter(obs_dim: int) -> bool:
    """Whether an observation of `obs_dim` values holds the action filter's readout; any size
    but OBS_DIM and OBS_DIM_WITH_ACTION_FILTER is refused."""
    if obs_dim not in (OBS_DIM, OBS_DIM_WITH_ACTION_FILTER):
        raise ValueError(f"an observation has {OBS_DIM} or {OBS_DIM_WITH_ACTION_FILTER} values, "
                         f"got {obs_dim} ({OBS_DIM_WITH_ACTION_FILTER}: with the action filter "
                         "observed)")
    return obs_dim == OBS_DIM_WITH_ACTION_FILTER

PHYSICS_DT = 0.001  # [s] 1 kHz physics and PD control
ACTION_REPEAT = 40  # physics steps per policy step
POLICY_DT = PHYSICS_DT * ACTION_REPEAT  # [s] 25 Hz policy, and the CPG's Euler step
