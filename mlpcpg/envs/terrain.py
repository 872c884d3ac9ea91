"""The test terrains' PyBullet bodies: flat plane, block fields, smooth-bump fields, stairs.

The geometry (sizes, seeded heights, the ground height under a point) is defined once in
mlpcpg/settings/terrain_specs.py, with what the paper supports and what the project chose; this
module only builds it. Every terrain lies on the plane z = 0 and answers `height_at(x, y)`
[m], the ground height under a world point.
"""

from __future__ import annotations

import numpy as np

from mlpcpg.envs.simulator import pybullet as p
from mlpcpg.settings.terrain_specs import (
    TERRAIN_SPECS,
    BlockField,
    SmoothBumpField,
    Stairs,
    TerrainSpec,
)


class Terrain:
    """A terrain's bodies in one PyBullet client: the plane z = 0 and the spec's shapes.

    `spec`: its geometry; `heights`: the seeded heights `spec.generate(rng)` drew;
    `body_ids`: every body of the ground (for contact tests)."""

    def __init__(self, client: int, friction: float, spec: TerrainSpec,
                 rng: np.random.Generator):
        self.client, self.spec = client, spec
        self.heights = spec.generate(rng)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
        self.body_ids = [p.createMultiBody(0, plane, physicsClientId=client)]
        if isinstance(spec, BlockField):
            self._build_blocks(spec)
        elif isinstance(spec, SmoothBumpField):
            self._build_heightfield(spec)
        elif isinstance(spec, Stairs):
            self._build_stairs(spec)
        for body in self.body_ids:
            p.changeDynamics(body, -1, lateralFriction=friction, physicsClientId=client)

    def height_at(self, x: float, y: float) -> float:
        """[m] the ground height under the world point (x, y)."""
        return self.spec.height_at(self.heights, x, y)

    def _add(self, shape: int, position: list[float]) -> None:
        self.body_ids.append(p.createMultiBody(0, shape, basePosition=position,
                                               physicsClientId=self.client))

    def _build_blocks(self, spec: BlockField) -> None:
        shapes: dict[int, int] = {}  # one box shape per height class
        levels = np.round(self.heights / spec.quantum).astype(int)
        for (i, j), level in np.ndenumerate(levels):
            if level == 0:
                continue
            half_height = level * spec.quantum / 2
            if level not in shapes:
                shapes[level] = p.createCollisionShape(
                    p.GEOM_BOX, halfExtents=[spec.cell / 2, spec.cell / 2, half_height],
                    physicsClientId=self.client)
            centre = spec.origin + (np.array([i, j]) + 0.5) * spec.cell
            self._add(shapes[level], [centre[0], centre[1], half_height])

    def _build_heightfield(self, spec: SmoothBumpField) -> None:
        nx, ny = self.heights.shape
        shape = p.createCollisionShape(
            p.GEOM_HEIGHTFIELD, meshScale=[spec.resolution, spec.resolution, 1.0],
            heightfieldData=self.heights.flatten(order="F").tolist(),
            numHeightfieldRows=nx, numHeightfieldColumns=ny, physicsClientId=self.client)
        # Bullet centres a heightfield on its bounding box, heights included.
        centre = spec.origin + spec.size / 2
        self._add(shape, [centre[0], centre[1], (self.heights.min() + self.heights.max()) / 2])

    def _build_stairs(self, spec: Stairs) -> None:
        for k in range(spec.count):
            top = (k + 1) * spec.rise
            length = spec.landing if k == spec.count - 1 else spec.tread
            shape = p.createCollisionShape(
                p.GEOM_BOX, halfExtents=[length / 2, spec.width / 2, top / 2],
                physicsClientId=self.client)
            self._add(shape, [spec.start_x + k * spec.tread + length / 2, 0, top / 2])


def make_terrain(name: str, client: int, friction: float, rng: np.random.Generator) -> Terrain:
    """The terrain `name` (one of terrain_specs.TERRAIN_SPECS) in `client`, its random heights
    drawn from `rng`."""
    if name not in TERRAIN_SPECS:
        raise ValueError(f"unknown terrain {name!r}; allowed: {', '.join(TERRAIN_SPECS)}")
    return Terrain(client, friction, TERRAIN_SPECS[name], rng)

