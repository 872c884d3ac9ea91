"""Disturbances: the robustness tests of section IV-E (thrown cubes, a fixed payload) and the
pushes of training (not from the paper)."""

from __future__ import annotations

import math

import numpy as np

from mlpcpg.envs.simulator import pybullet as p

CUBE_MASS = 5.0  # [kg]
CUBE_EDGE = 0.15  # [m]
CUBE_SPEED = 6.0  # [m/s] launch speed toward the trunk
CUBE_DISTANCE = 1.5  # [m] horizontal launch distance from the trunk
CUBE_LIFETIME = 2.0  # [s] a cube is removed this long after its launch


class CubeThrower:
    """Every `interval_s` seconds, throws a 5 kg cube at the trunk from a random side.

    The cube starts `CUBE_DISTANCE` from the trunk at trunk height, in a random horizontal
    direction, with `CUBE_SPEED` toward the trunk centre (gravity bends its path a little).
    Disabled when `interval_s` is None.
    """

    def __init__(self, client: int, robot: int, interval_s: float | None):
        self.client, self.robot, self.interval_s = client, robot, interval_s
        self.cubes: list[tuple[int, float]] = []
        self.thrown = 0
        self._shape = None
        self._rng = np.random.default_rng(0)
        self._next_time = math.inf

    def reset(self, rng: np.random.Generator) -> None:
        for body, _ in self.cubes:
            p.removeBody(body, physicsClientId=self.client)
        self.cubes, self.thrown, self._rng = [], 0, rng
        self._next_time = self.interval_s if self.interval_s else math.inf

    def maybe_throw(self, sim_time: float) -> None:
        if sim_time < self._next_time and not self.cubes:
            return
        if sim_time >= self._next_time:
            self._throw(sim_time)
            self._next_time += self.interval_s
        while self.cubes and sim_time - self.cubes[0][1] > CUBE_LIFETIME:
            p.removeBody(self.cubes.pop(0)[0], physicsClientId=self.client)

    def _throw(self, sim_time: float) -> None:
        cid = self.client
        if self._shape is None:
            self._shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[CUBE_EDGE / 2] * 3,
                                                 physicsClientId=cid)
        base, _ = p.getBasePositionAndOrientation(self.robot, physicsClientId=cid)
        angle = self._rng.uniform(0, 2 * math.pi)
        direction = np.array([math.cos(angle), math.sin(angle), 0.0])
        start = np.array(base) + CUBE_DISTANCE * direction
        cube = p.createMultiBody(CUBE_MASS, self._shape, basePosition=start.tolist(),
                                 physicsClientId=cid)
        flight = CUBE_DISTANCE / CUBE_SPEED
        velocity = -CUBE_SPEED * direction + np.array([0, 0, 9.81 * flight / 2])
        p.resetBaseVelocity(cube, velocity.tolist(), physicsClientId=cid)
        self.cubes.append((cube, sim_time))
        self.thrown += 1


class BasePusher:
    """Every `period_steps` policy steps, shoves the trunk: adds `speed` [m/s] to its linear
    velocity in a random horizontal direction (world frame), drawn from the episode's random
    generator. Not from the paper: a training lever for robustness (issue 33, item 4;
    legged_gym's push_robots sets the horizontal base velocity at random instead of adding to
    it). Disabled when `period_steps` is None.
    """

    def __init__(self, client: int, robot: int, period_steps: int | None, speed: float):
        self.client, self.robot, self.period_steps, self.speed = client, robot, period_steps, speed
        self.pushed = 0
        self._rng = np.random.default_rng(0)

    def reset(self, rng: np.random.Generator) -> None:
        self.pushed, self._rng = 0, rng

    def maybe_push(self, steps: int) -> None:
        """Push if `steps`, the policy steps of the episode so far, is a positive multiple of
        the period (called before the physics of the next step)."""
        if not self.period_steps or steps == 0 or steps % self.period_steps:
            return
        cid = self.client
        angle = self._rng.uniform(0, 2 * math.pi)
        linear, angular = p.getBaseVelocity(self.robot, physicsClientId=cid)
        shove = self.speed * np.array([math.cos(angle), math.sin(angle), 0.0])
        p.resetBaseVelocity(self.robot, (np.array(linear) + shove).tolist(), angular,
                            physicsClientId=cid)
        self.pushed += 1


class Payload:
    """A 0.4 x 0.25 x 0.10 m box of `mass_kg` fixed on top of the trunk (section IV-E)."""

    HALF_EXTENTS = (0.2, 0.125, 0.05)  # [m]

    def __init__(self, client: int, robot: int, mass_kg: float):
        self.client, self.robot = client, robot
        self.offset = 0.15 + self.HALF_EXTENTS[2]  # [m] above the trunk centre
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(self.HALF_EXTENTS),
                                       physicsClientId=client)
        self.body = p.createMultiBody(mass_kg, shape, physicsClientId=client)
        self.place()
        p.createConstraint(robot, -1, self.body, -1, p.JOINT_FIXED, [0, 0, 0],
                           [0, 0, self.offset], [0, 0, 0], physicsClientId=client)

    def place(self) -> None:
        """Put the box back on the trunk at rest (after the robot was reset)."""
        cid = self.client
        base, orn = p.getBasePositionAndOrientation(self.robot, physicsClientId=cid)
        rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        position = np.array(base) + rot @ np.array([0.0, 0.0, self.offset])
        p.resetBasePositionAndOrientation(self.body, position.tolist(), orn, physicsClientId=cid)
        p.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=cid)
