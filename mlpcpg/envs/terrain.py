"""Ground models: flat plane, random bumps (0-0.1 m) and stairs (0.05 m steps).

Each terrain creates its PyBullet bodies and answers `height_at(x, y)` [m], the ground height
under a world point, so foot and base heights are measured above the local ground.
"""

from __future__ import annotations

import numpy as np

from mlpcpg.envs.simulator import pybullet as p

BUMP_MAX_HEIGHT = 0.10  # [m]
BUMP_CELL = 0.4  # [m] side of one flat-topped bump
STAIR_RISE = 0.05  # [m]
STAIR_TREAD = 0.30  # [m]
STAIR_COUNT = 12
PATCH_START_X = 1.0  # [m] bumps and stairs begin 1 m ahead of the start position


class Terrain:
    """Flat ground: a plane at z = 0."""

    def __init__(self, client: int, friction: float):
        self.client = client
        shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
        self.body_ids = [p.createMultiBody(0, shape, physicsClientId=client)]
        self._set_friction(friction)

    def _set_friction(self, friction: float) -> None:
        for body in self.body_ids:
            p.changeDynamics(body, -1, lateralFriction=friction, physicsClientId=self.client)

    def height_at(self, x: float, y: float) -> float:
        return 0.0


class BumpsTerrain(Terrain):
    """A 24 m x 8 m patch of flat-topped square bumps of random height U(0, 0.1) m."""

    def __init__(self, client: int, friction: float, rng: np.random.Generator):
        super().__init__(client, friction)
        self.cells_x, self.cells_y = 60, 20
        self.origin = np.array([PATCH_START_X, -self.cells_y * BUMP_CELL / 2])
        self.heights = rng.uniform(0.0, BUMP_MAX_HEIGHT, size=(self.cells_x, self.cells_y))
        half = [BUMP_CELL / 2, BUMP_CELL / 2]
        shapes: dict[int, int] = {}
        levels = np.round(self.heights / 0.005).astype(int)  # 5 mm height classes share a shape
        positions, shape_ids = [], []
        for (i, j), level in np.ndenumerate(levels):
            if level == 0:
                continue
            if level not in shapes:
                shapes[level] = p.createCollisionShape(
                    p.GEOM_BOX, halfExtents=[*half, level * 0.0025], physicsClientId=client
                )
            self.heights[i, j] = level * 0.005
            centre = self.origin + (np.array([i, j]) + 0.5) * BUMP_CELL
            positions.append([centre[0], centre[1], level * 0.0025])
            shape_ids.append(shapes[level])
        for shape, position in zip(shape_ids, positions, strict=True):
            self.body_ids.append(
                p.createMultiBody(0, shape, basePosition=position, physicsClientId=client)
            )
        self._set_friction(friction)

    def height_at(self, x: float, y: float) -> float:
        i, j = np.floor((np.array([x, y]) - self.origin) / BUMP_CELL).astype(int)
        if 0 <= i < self.cells_x and 0 <= j < self.cells_y:
            return float(self.heights[i, j])
        return 0.0


class StairsTerrain(Terrain):
    """Twelve 0.05 m steps of 0.30 m tread up, 8 m wide, then a flat landing."""

    def __init__(self, client: int, friction: float):
        super().__init__(client, friction)
        for k in range(STAIR_COUNT):
            top = (k + 1) * STAIR_RISE
            length = 20.0 if k == STAIR_COUNT - 1 else STAIR_TREAD
            shape = p.createCollisionShape(
                p.GEOM_BOX, halfExtents=[length / 2, 4.0, top / 2], physicsClientId=client
            )
            x = PATCH_START_X + k * STAIR_TREAD + length / 2
            self.body_ids.append(
                p.createMultiBody(0, shape, basePosition=[x, 0, top / 2], physicsClientId=client)
            )
        self._set_friction(friction)

    def height_at(self, x: float, y: float) -> float:
        if x < PATCH_START_X or abs(y) > 4.0:
            return 0.0
        k = min(int((x - PATCH_START_X) / STAIR_TREAD), STAIR_COUNT - 1)
        return (k + 1) * STAIR_RISE


def make_terrain(name: str, client: int, friction: float, rng: np.random.Generator) -> Terrain:
    if name == "flat":
        return Terrain(client, friction)
    if name == "bumps":
        return BumpsTerrain(client, friction, rng)
    if name == "stairs":
        return StairsTerrain(client, friction)
    raise ValueError(f"unknown terrain {name!r}; allowed: flat, bumps, stairs")
