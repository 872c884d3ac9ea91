"""The Jueying-class quadruped locomotion task of section III as a gymnasium environment.

Control (Fig. 4): the action is the normalised target joint angle in [-1, 1] (the tanh output
of the policy), rescaled to the joint ranges of Table I, low-pass filtered at 5 Hz (at the
1 kHz physics rate; with `action_filter_start_hz`, not from the paper, at a cut-off that each
episode's start moves from that value toward 5 Hz) and tracked by a joint PD law at 1 kHz,
    tau = Kp (q_hat - q) + Kd (0 - qdot),   Kp = 300 N m/rad, Kd = 10 N m s/rad,
clipped to the peak torques; joint speed is capped at 19 rad/s by the solver. One action is held
for 40 physics steps (25 Hz policy).

Observation (float32, 36 values): base linear velocity in the heading frame [m/s] (3), base
angular velocity in the base frame [rad/s] (3), gravity unit vector in the base frame (3),
joint positions [rad] (12), joint velocities [rad/s] (12), all low-pass filtered at 10 Hz (at
the 25 Hz policy rate), then the goal (v_x [m/s], v_y [m/s], yaw rate [rad/s]) unfiltered.
With `observe_action_filter` (not from the paper; 60 values), then the action filter's state
in target units (`ButterworthFilter.readout`): the filtered target joint angles [rad] (12),
about one physics step ahead of the targets the PD tracks, and their rate over the last
physics step [rad/s] (12); at rest, the held target and 0.
The CPG state is not part of the environment: the policy carries it.
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any, ClassVar, NamedTuple

import gymnasium as gym
import numpy as np

from mlpcpg import robot
from mlpcpg.contract import N_JOINTS, OBS_ROBOT_DIM, observation_dim
from mlpcpg.envs.filters import ButterworthFilter, ramped_cutoff
from mlpcpg.envs.observation_noise import ObservationNoise
from mlpcpg.envs.rewards import (
    ACTION_RATE_KEY,
    SWING_CLEARANCE_KEY,
    RewardInputs,
    action_rate,
    compute_reward,
    swing_clearance,
    weighted_terms,
)
from mlpcpg.envs.scenarios import BasePusher, CubeThrower, Payload
from mlpcpg.envs.simulator import pybullet as p
from mlpcpg.envs.terrain import make_terrain
from mlpcpg.settings.env_config import EnvConfig, InitDistribution


class BodyState(NamedTuple):
    """Base and joint state read from the simulator once per policy step (SI units)."""

    position: np.ndarray  # (3,) base position, world frame [m]
    yaw: float  # base heading [rad]
    velocity_heading: np.ndarray  # (3,) base linear velocity, heading frame [m/s]
    velocity_world: np.ndarray  # (3,) base linear velocity, world frame [m/s]
    angular_velocity_heading: np.ndarray  # (3,) heading frame [rad/s]
    angular_velocity_base: np.ndarray  # (3,) base frame [rad/s]
    gravity_base: np.ndarray  # (3,) unit gravity vector, base frame
    joint_position: np.ndarray  # (12,) [rad]
    joint_velocity: np.ndarray  # (12,) [rad/s]


def yaw_rotation(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class JueyingEnv(gym.Env):
    """Flat-ground (or test-terrain) velocity-tracking locomotion with the Table V reward."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, config: EnvConfig | None = None, render_mode: str | None = None,
                 **overrides):
        config = replace(config or EnvConfig(), **overrides)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config, self.render_mode = config, render_mode
        self.metadata = {**self.metadata, "render_fps": round(1 / config.policy_dt)}
        self.limits = robot.joint_limits()
        self.nominal_q = robot.nominal_joint_angles()
        self.base_height_target = robot.nominal_base_height()
        self.action_space = gym.spaces.Box(-1.0, 1.0, (N_JOINTS,), np.float32)
        self.observation_space = gym.spaces.Box(
            -np.inf, np.inf, (observation_dim(config.observe_action_filter),), np.float32)
        self.command = np.zeros(3)
        self.reward_terms = weighted_terms({"swing_stance": config.swing_stance_weight})
        self._build_world()

    # ------------------------------------------------------------------ world
    def _build_world(self) -> None:
        cfg = self.config
        self.client = p.connect(p.DIRECT)
        cid = self.client
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(cfg.physics_dt, physicsClientId=cid)
        self.terrain = make_terrain(
            cfg.terrain, cid, 1.0, np.random.default_rng(cfg.terrain_seed)
        )
        urdf = robot.write_urdf(_urdf_dir())
        flags = p.URDF_USE_INERTIA_FROM_FILE
        if cfg.self_collision:
            flags |= p.URDF_USE_SELF_COLLISION | p.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS
        self.robot = p.loadURDF(str(urdf), [0, 0, 1], flags=flags, physicsClientId=cid)
        names = {
            p.getJointInfo(self.robot, j, physicsClientId=cid)[1].decode(): j
            for j in range(p.getNumJoints(self.robot, physicsClientId=cid))
        }
        legs, kinds = robot.LEG_NAMES, robot.JOINT_KINDS
        self.joint_ids = [names[f"{leg}_{k}"] for leg in legs for k in kinds]
        # Link index == index of the joint that attaches it.
        self.hip_links = [names[f"{leg}_hip_pitch"] for leg in legs]
        self.upper_links = {names[f"{leg}_hip_pitch"] for leg in legs}
        self.lower_links = [names[f"{leg}_knee"] for leg in legs]
        self.foot_links = [names[f"{leg}_foot_fixed"] for leg in legs]
        for j in self.joint_ids:
            p.changeDynamics(self.robot, j, maxJointVelocity=robot.PEAK_VELOCITY,
                             linearDamping=0, angularDamping=0, physicsClientId=cid)
        for link in self.foot_links:
            p.changeDynamics(self.robot, link, lateralFriction=cfg.foot_friction,
                             physicsClientId=cid)
        # Torque control: switch off PyBullet's default velocity motors.
        p.setJointMotorControlArray(self.robot, self.joint_ids, p.VELOCITY_CONTROL,
                                    forces=[0.0] * N_JOINTS, physicsClientId=cid)
        self.total_mass = sum(
            p.getDynamicsInfo(self.robot, link, physicsClientId=cid)[0]
            for link in range(-1, p.getNumJoints(self.robot, physicsClientId=cid))
        )
        self.payload = Payload(cid, self.robot, cfg.payload_kg) if cfg.payload_kg > 0 else None
        if self.payload is not None:
            self.total_mass += cfg.payload_kg
        self.cubes = CubeThrower(cid, self.robot, cfg.cube_interval_s)
        self.pusher = BasePusher(cid, self.robot, cfg.push_period_steps, cfg.push_speed)
        self.observation_noise = ObservationNoise(cfg.observation_noise)
        self.obs_filter = (
            ButterworthFilter(cfg.observation_filter_hz, 1 / cfg.policy_dt, OBS_ROBOT_DIM)
            if cfg.observation_filter_hz else None
        )
        # policy steps since the env was built, across episodes: the clock of the action
        # filter's ramp (restored with the env's random state when a run resumes)
        self.lifetime_steps = 0
        self.action_filter = self._action_filter() if cfg.action_filter_hz else None

    def _action_filter(self) -> ButterworthFilter:
        """The action filter (at the physics rate) for an episode starting now."""
        return ButterworthFilter(self._action_filter_cutoff(), 1 / self.config.physics_dt,
                                 N_JOINTS)

    def _action_filter_cutoff(self) -> float:
        """[Hz] The action filter's cut-off for an episode starting now: action_filter_hz, or
        on its ramp from action_filter_start_hz (EnvConfig)."""
        cfg = self.config
        if cfg.action_filter_start_hz is None:
            return cfg.action_filter_hz
        return ramped_cutoff(cfg.action_filter_start_hz, cfg.action_filter_hz,
                             cfg.action_filter_ramp_steps, self.lifetime_steps)

    def close(self) -> None:
        if getattr(self, "client", None) is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None

    # ------------------------------------------------------------------ reset
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        init, rng, cid = self.config.init, self.np_random, self.client
        q0 = np.clip(self.nominal_q + rng.normal(0.0, init.joint_std, N_JOINTS),
                     self.limits.lower, self.limits.upper)
        if "joint_angles" in options:
            q0 = np.asarray(options["joint_angles"], dtype=float)
        for j, q in zip(self.joint_ids, q0, strict=True):
            p.resetJointState(self.robot, j, q, 0.0, physicsClientId=cid)
        p.resetBasePositionAndOrientation(self.robot, [0, 0, 1], [0, 0, 0, 1], physicsClientId=cid)
        lowest = min(
            p.getAABB(self.robot, link, physicsClientId=cid)[0][2]
            for link in range(-1, p.getNumJoints(self.robot, physicsClientId=cid))
        )
        start_z = 1.0 - lowest + 0.001 + self.terrain.height_at(0.0, 0.0)
        p.resetBasePositionAndOrientation(self.robot, [0, 0, start_z], [0, 0, 0, 1],
                                          physicsClientId=cid)
        velocity = [rng.uniform(*init.base_vx), rng.uniform(*init.base_vy), 0.0]
        yaw_rate = rng.uniform(*init.base_yaw_rate)
        p.resetBaseVelocity(self.robot, velocity, [0, 0, yaw_rate], physicsClientId=cid)
        if self.payload is not None:
            self.payload.place()
        command = options.get("command")
        if command is None:
            self._draw_command()
        else:
            self.set_command(command)
        self.cubes.reset(rng)
        self.pusher.reset(rng)
        self.steps = 0
        self.sim_time = 0.0
        self.previous_action: np.ndarray | None = None  # normalised, for the action-rate term
        if self.action_filter is not None:
            if self._action_filter_cutoff() != self.action_filter.cutoff_hz:  # on its ramp
                self.action_filter = self._action_filter()
            self.action_filter.reset(q0)
        body = self._read_base_and_joints()
        raw = self.observation_noise.apply(self._robot_observation(body), self.np_random)
        if self.obs_filter is not None:
            self.obs_filter.reset(raw)
        obs = self._observation(raw)
        return obs, self._base_info(body)

    def set_command(self, command) -> None:
        """Set the goal (v_x [m/s], v_y [m/s], yaw rate [rad/s]) seen from the next step on."""
        command = np.asarray(command, dtype=float)
        if command.shape != (3,) or not np.all(np.isfinite(command)):
            raise ValueError(f"command must be 3 finite numbers (vx, vy, yaw rate), got {command}")
        self.command = command

    def _draw_command(self) -> None:
        """A goal from the init distribution, in the heading frame (m/s, m/s, rad/s)."""
        init, rng = self.config.init, self.np_random
        self.command = np.array([rng.uniform(*init.command_vx), rng.uniform(*init.command_vy),
                                 rng.uniform(*init.command_yaw_rate)])

    # ------------------------------------------------------------------ step
    def step(self, action):
        action = np.asarray(action, dtype=float)
        if action.shape != (N_JOINTS,):
            raise ValueError(f"action must have shape ({N_JOINTS},), got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action contains NaN or inf: {action}")
        action = np.clip(action, -1.0, 1.0)
        target = self.limits.to_joint_angles(action)
        self.pusher.maybe_push(self.steps)
        n = self.config.action_repeat
        targets = (self.action_filter.hold_response(target, n) if self.action_filter is not None
                   else np.broadcast_to(target, (n, N_JOINTS)))
        energy, torques = self._run_pd(targets)
        torque = torques[-1]
        self.steps += 1
        self.lifetime_steps += 1
        body = self._read_base_and_joints()
        raw = self.observation_noise.apply(self._robot_observation(body), self.np_random)
        obs_robot = self.obs_filter.step(raw) if self.obs_filter is not None else raw
        state, contacts, lower_leg_contacts = self._reward_inputs(body, torque)
        reward, terms = compute_reward(state, self.reward_terms)
        terms[ACTION_RATE_KEY] = action_rate(action, self.previous_action,
                                             self.config.action_rate_weight)
        terms[SWING_CLEARANCE_KEY] = swing_clearance(state.foot_height,
                                                     self.config.swing_clearance_weight)
        reward += terms[ACTION_RATE_KEY] + terms[SWING_CLEARANCE_KEY]
        self.previous_action = action
        tilt = math.acos(float(np.clip(-state.gravity_base[2], -1.0, 1.0)))
        terminated = bool(state.body_ground_contact or tilt > self.config.max_tilt_rad)
        truncated = self.steps >= self.config.max_episode_steps
        info = {
            **self._base_info(body), **terms,
            "foot_contact": contacts, "lower_leg_contact": lower_leg_contacts,
            "joint_torque": torque, "joint_torque_samples": torques, "energy": energy,
            "target_joint_angles": target, "tilt": tilt,
        }
        return self._observation(obs_robot), reward, terminated, truncated, info

    def _run_pd(self, targets: np.ndarray) -> tuple[float, np.ndarray]:
        """The 1 kHz PD loop; returns mechanical energy sum |tau qdot| dt [J] and the torque
        [N m] of every physics step, shape (n_steps, 12).

        The loop body is the per-millisecond cost the physics pays for the exact PD law, so it
        works on plain floats: for 12 joints, Python arithmetic is cheaper than NumPy calls
        (the same IEEE operations, so the same torques)."""
        cid, rob, ids, cfg = self.client, self.robot, self.joint_ids, self.config
        kp, kd, dt = cfg.kp, cfg.kd, cfg.physics_dt
        limits = self.limits.torque.tolist()
        power = 0.0  # sum over the steps of sum_j |tau_j qdot_j| [W]
        torques: list[list[float]] = []
        for target in targets.tolist():
            states = p.getJointStates(rob, ids, physicsClientId=cid)
            forces: list[float] = []
            for (q, qd, _, _), q_hat, limit in zip(states, target, limits, strict=True):
                tau = kp * (q_hat - q) - kd * qd
                tau = limit if tau > limit else (-limit if tau < -limit else tau)
                forces.append(tau)
                power += abs(tau * qd)
            torques.append(forces)
            p.setJointMotorControlArray(rob, ids, p.TORQUE_CONTROL, forces=forces,
                                        physicsClientId=cid)
            self.cubes.maybe_throw(self.sim_time)
            p.stepSimulation(physicsClientId=cid)
            self.sim_time += dt
        return power * dt, np.array(torques)

    # ------------------------------------------------------------------ sensing
    def _read_base_and_joints(self) -> BodyState:
        """The base and joint state after the last physics step, read once per policy step."""
        cid, rob = self.client, self.robot
        pos, orn = p.getBasePositionAndOrientation(rob, physicsClientId=cid)
        rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        lin, ang = p.getBaseVelocity(rob, physicsClientId=cid)
        lin, ang = np.array(lin), np.array(ang)
        heading = yaw_rotation(yaw)
        joints = p.getJointStates(rob, self.joint_ids, physicsClientId=cid)
        return BodyState(
            position=np.array(pos), yaw=yaw,
            velocity_heading=heading.T @ lin, velocity_world=lin,
            angular_velocity_heading=heading.T @ ang, angular_velocity_base=rot.T @ ang,
            gravity_base=rot.T @ np.array([0.0, 0.0, -1.0]),
            joint_position=np.array([s[0] for s in joints]),
            joint_velocity=np.array([s[1] for s in joints]),
        )

    @staticmethod
    def _robot_observation(body: BodyState) -> np.ndarray:
        return np.concatenate([
            body.velocity_heading, body.angular_velocity_base, body.gravity_base,
            body.joint_position, body.joint_velocity,
        ])

    def _observation(self, robot_obs: np.ndarray) -> np.ndarray:
        parts = [robot_obs, self.command]
        if self.config.observe_action_filter:
            last, before = self.action_filter.readout()
            parts += [last, (last - before) / self.config.physics_dt]
        return np.concatenate(parts).astype(np.float32)

    def _reward_inputs(self, body: BodyState, torque: np.ndarray
                       ) -> tuple[RewardInputs, np.ndarray, np.ndarray]:
        """The reward's inputs, and per leg (FL, FR, RL, RR) whether its foot and whether its
        lower leg (shank, above the foot) touch the terrain. A lower leg on the ground ends no
        episode (section III terminates on the trunk and thighs): a policy may kneel, and the
        walk check counts it."""
        cid, rob = self.client, self.robot
        pos = body.position
        links = p.getLinkStates(rob, self.hip_links + self.foot_links, computeLinkVelocity=1,
                                physicsClientId=cid)
        hips, feet = links[:4], links[4:]
        foot_pos = np.array([f[0] for f in feet])
        foot_vel = np.array([f[6] for f in feet])
        ground = np.array([self.terrain.height_at(x, y) for x, y, _ in foot_pos])
        contacts, lower_leg_contacts = np.zeros(4, dtype=bool), np.zeros(4, dtype=bool)
        body_contact = self_contact = False
        terrain_ids = set(self.terrain.body_ids)
        for c in p.getContactPoints(bodyA=rob, physicsClientId=cid):
            other, link = c[2], c[3]
            if other == rob:
                self_contact = True
            elif other in terrain_ids:
                if link in self.foot_links:
                    contacts[self.foot_links.index(link)] = True
                elif link in self.lower_links:
                    lower_leg_contacts[self.lower_links.index(link)] = True
                elif link == -1 or link in self.upper_links:
                    body_contact = True
        lin_h = body.velocity_heading
        state = RewardInputs(
            command=self.command,
            base_velocity=np.array([lin_h[0], lin_h[1], body.velocity_world[2]]),
            angular_velocity=body.angular_velocity_heading,
            gravity_base=body.gravity_base,
            base_height=float(pos[2] - self.terrain.height_at(pos[0], pos[1])),
            base_height_target=self.base_height_target,
            joint_torque=torque,
            joint_velocity=body.joint_velocity,
            foot_height=foot_pos[:, 2] - robot.FOOT[0] - ground,
            foot_speed=np.linalg.norm(foot_vel[:, :2], axis=1),
            foot_xy=foot_pos[:, :2],
            hip_xy=np.array([h[4][:2] for h in hips]),  # hip-pitch axes, in the leg planes
            base_xy=pos[:2],
            body_ground_contact=body_contact,
            self_collision=self_contact,
        )
        return state, contacts, lower_leg_contacts

    def _base_info(self, body: BodyState) -> dict[str, Any]:
        return {"base_position": body.position, "base_yaw": body.yaw,
                "command": self.command.copy(), "time": self.steps * self.config.policy_dt}

    # ------------------------------------------------------------------ render
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        pos, _ = p.getBasePositionAndOrientation(self.robot, physicsClientId=self.client)
        return render_rgb(self.client, pos)


def make_env(task: str, **overrides) -> JueyingEnv:
    """The environment of `task`, with EnvConfig fields overridden (TrainConfig.env_overrides)."""
    return JueyingEnv(EnvConfig(init=InitDistribution.preset(task), **overrides))


def camera_matrices(client: int, target, width: int, height: int, distance: float, yaw: float,
                    pitch: float, fov: float) -> tuple[tuple, tuple]:
    """PyBullet's view and projection matrices (column-major 4 x 4, OpenGL) of a camera
    `distance` [m] from `target` (world, m) at `yaw`, `pitch` [deg], with a vertical field of
    view `fov` [deg]."""
    view = p.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0, 2,
                                               physicsClientId=client)
    proj = p.computeProjectionMatrixFOV(fov, width / height, 0.05, 50, physicsClientId=client)
    return view, proj


def render_rgb(client: int, target, width: int = 320, height: int = 240,
               distance: float = 2.5, yaw: float = 30.0, pitch: float = -20.0,
               fov: float = 60.0) -> np.ndarray:
    """A TinyRenderer (CPU, headless) snapshot looking at `target`, shape (height, width, 3)."""
    view, proj = camera_matrices(client, target, width, height, distance, yaw, pitch, fov)
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        renderer=p.ER_TINY_RENDERER, physicsClientId=client)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]


def _urdf_dir() -> Path:
    """A per-user cache folder for the generated URDF (the package may be read-only)."""
    return Path(tempfile.gettempdir()) / f"mlpcpg-urdf-{os.getuid()}"
