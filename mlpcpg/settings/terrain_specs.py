"""The test terrains as typed, seeded geometry: what the ground is, without the physics.

Each spec is a frozen dataclass (lengths in m, x forward from the start position, y to the
left, z up; every episode starts at the origin facing +x). `spec.generate(rng)` draws its
seeded heights (an empty array for a terrain without randomness) and
`spec.height_at(heights, x, y)` answers the ground height [m] under a world point, so that
foot and base heights are measured above the local ground. mlpcpg/envs/terrain.py builds the
PyBullet bodies of the same geometry; this module loads no physics, so the env config can
name the terrains (`TERRAIN_SPECS`) at import.

What the paper supports and what is the project's choice (section IV-E: "The uneven terrain
consists of small bumps with height ranging from 0m to 0.1m"; "The stair consists of steps
with height of 0.05m"):
* from the paper: the height range of the bumps, 0 to 0.1 m (read as heights drawn
  U(0, 0.1) m), and the 0.05 m rise of the stairs;
* the project's choice: everything else. The shape of a bump (the paper's "small bumps" and
  its Fig. 10 A do not say whether they are sharp-edged tiles or smooth mounds: `BlockField`
  gives flat-topped 0.4 m square blocks, `SmoothBumpField` raised-cosine mounds on the same
  0.4 m grid), the bump footprint, the size of the patch (24 m x 8 m from 1 m ahead), the
  uniform height distribution, the stair tread (0.30 m), the number of steps (12, stairs up
  only) and the graded height ranges below 0.1 m (0.02 and 0.05 m: not in the paper, they
  tell how far from the paper's field a policy still copes).

One seed gives the same field at every grade: a block field and a smooth-bump field of one
seed draw the same uniform numbers, scaled by their `max_height`, so the graded scenes differ
in height only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PATCH_START_X = 1.0  # [m] bumps and stairs begin 1 m ahead of the start position


@dataclass(frozen=True)
class Flat:
    """Flat ground: the plane z = 0."""

    def generate(self, rng: np.random.Generator) -> np.ndarray:
        return np.zeros(0)

    def height_at(self, heights: np.ndarray, x: float, y: float) -> float:
        return 0.0


@dataclass(frozen=True)
class _BumpGrid:
    """A patch of `cells_x` x `cells_y` square cells of side `cell` [m], from `start_x` ahead
    and centred on y = 0, one bump per cell of peak height U(0, max_height) [m]."""

    max_height: float  # [m]
    cell: float = 0.4  # [m] side of one bump's square footprint
    cells_x: int = 60  # along x: 24 m
    cells_y: int = 20  # along y: 8 m
    start_x: float = PATCH_START_X  # [m]

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_height) and self.max_height > 0):
            raise ValueError(f"max_height must be a finite number > 0 [m], got {self.max_height}")
        if not (self.cell > 0 and self.cells_x >= 1 and self.cells_y >= 1):
            raise ValueError("cell must be > 0 and cells_x, cells_y >= 1")

    @property
    def origin(self) -> np.ndarray:
        """[m] the patch's corner of lowest x and y."""
        return np.array([self.start_x, -self.cells_y * self.cell / 2])

    @property
    def size(self) -> np.ndarray:
        """[m] the patch's extent along x and y."""
        return np.array([self.cells_x, self.cells_y]) * self.cell

    def peaks(self, rng: np.random.Generator) -> np.ndarray:
        """(cells_x, cells_y) peak heights U(0, max_height) [m]: one draw per cell, in the
        order the project's first bump field drew them (its fields reproduce)."""
        return rng.uniform(0.0, self.max_height, size=(self.cells_x, self.cells_y))

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """The (i, j) cell under a world point, or None off the patch."""
        i, j = np.floor((np.array([x, y]) - self.origin) / self.cell).astype(int)
        if 0 <= i < self.cells_x and 0 <= j < self.cells_y:
            return int(i), int(j)
        return None


@dataclass(frozen=True)
class BlockField(_BumpGrid):
    """Flat-topped square blocks (sharp edges), heights U(0, max_height) rounded to
    `height_classes` classes of max_height / height_classes (blocks of one class share a
    collision shape); a block rounded to 0 is no block. With max_height 0.1 m this is the
    project's first field (`bumps`, 5 mm classes), the same blocks for the same seed."""

    height_classes: int = 20

    @property
    def quantum(self) -> float:
        """[m] the height step between block classes."""
        return self.max_height / self.height_classes

    def generate(self, rng: np.random.Generator) -> np.ndarray:
        """(cells_x, cells_y) block tops [m], multiples of `quantum` in [0, max_height]."""
        return np.round(self.peaks(rng) / self.quantum) * self.quantum

    def height_at(self, heights: np.ndarray, x: float, y: float) -> float:
        cell = self.cell_of(x, y)
        return 0.0 if cell is None else float(heights[cell])


@dataclass(frozen=True)
class SmoothBumpField(_BumpGrid):
    """Smooth mounds: in each cell a raised-cosine bump
    z = h sin^2(pi u) sin^2(pi v), u, v in [0, 1] across the cell, of peak h ~ U(0, max_height)
    at the cell centre; z and its slope vanish on the cell borders, so the surface is smooth
    (continuous slope) everywhere and meets the flat ground around the patch without a step.
    Steepest slope pi h / cell (38 degrees for a 0.1 m bump in a 0.4 m cell). Built as a
    PyBullet heightfield sampled every `resolution` m, which `height_at` interpolates
    bilinearly (within about 3 mm of the triangles PyBullet collides with at 0.1 m)."""

    resolution: float = 0.04  # [m] heightfield sample spacing (cell / 10)

    @property
    def samples(self) -> tuple[int, int]:
        """Heightfield samples along x and y (both patch edges included)."""
        nx, ny = np.round(self.size / self.resolution).astype(int)
        return int(nx) + 1, int(ny) + 1

    def surface(self, peaks: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The analytic surface [m] at world points (x, y) (same shapes), for `peaks`."""
        local = (np.stack([x, y], axis=-1) - self.origin) / self.cell
        inside = np.all((local >= 0) & (local < [self.cells_x, self.cells_y]), axis=-1)
        index = np.where(inside[..., None], np.floor(local), 0).astype(int)
        u, v = np.moveaxis(local - index, -1, 0)
        z = peaks[index[..., 0], index[..., 1]] * np.sin(np.pi * u) ** 2 * np.sin(np.pi * v) ** 2
        return np.where(inside, z, 0.0)

    def generate(self, rng: np.random.Generator) -> np.ndarray:
        """(samples_x, samples_y) heightfield samples [m] in [0, max_height] on the grid
        origin + (i, j) * resolution."""
        peaks = self.peaks(rng)
        nx, ny = self.samples
        gx, gy = np.meshgrid(self.origin[0] + np.arange(nx) * self.resolution,
                             self.origin[1] + np.arange(ny) * self.resolution, indexing="ij")
        return self.surface(peaks, gx, gy)

    def height_at(self, heights: np.ndarray, x: float, y: float) -> float:
        gx, gy = (np.array([x, y]) - self.origin) / self.resolution
        nx, ny = heights.shape
        if not (0 <= gx <= nx - 1 and 0 <= gy <= ny - 1):
            return 0.0
        i, j = min(int(gx), nx - 2), min(int(gy), ny - 2)
        a, b = gx - i, gy - j
        return float((1 - a) * (1 - b) * heights[i, j] + a * (1 - b) * heights[i + 1, j]
                     + (1 - a) * b * heights[i, j + 1] + a * b * heights[i + 1, j + 1])


@dataclass(frozen=True)
class Stairs:
    """`count` steps up of `rise` [m] and `tread` [m], `width` [m] wide (centred on y = 0),
    from `start_x` ahead; the top step continues as a 20 m landing."""

    rise: float = 0.05  # [m] the paper's 0.05 m
    tread: float = 0.30  # [m]
    count: int = 12
    width: float = 8.0  # [m]
    start_x: float = PATCH_START_X  # [m]
    landing: float = 20.0  # [m] length of the top step

    @property
    def end_x(self) -> float:
        """[m] where the landing ends (the flat ground beyond is at z = 0)."""
        return self.start_x + (self.count - 1) * self.tread + self.landing

    def generate(self, rng: np.random.Generator) -> np.ndarray:
        return np.zeros(0)

    def height_at(self, heights: np.ndarray, x: float, y: float) -> float:
        if not (self.start_x <= x < self.end_x and abs(y) <= self.width / 2):
            return 0.0
        k = min(int((x - self.start_x) / self.tread), self.count - 1)
        return (k + 1) * self.rise


TerrainSpec = Flat | BlockField | SmoothBumpField | Stairs

#: Terrain name (EnvConfig.terrain) -> its geometry. `bumps` is the project's first field
#: (blocks U(0, 0.1) m, the paper's height range), its name kept so that configs, videos and
#: snapshots made with it keep their meaning; the graded ones are named by kind and top height.
TERRAIN_SPECS: dict[str, TerrainSpec] = {
    "flat": Flat(),
    "bumps": BlockField(0.10),
    "stairs": Stairs(),
    "blocks_2cm": BlockField(0.02),
    "blocks_5cm": BlockField(0.05),
    "smooth_bumps_2cm": SmoothBumpField(0.02),
    "smooth_bumps_5cm": SmoothBumpField(0.05),
    "smooth_bumps_10cm": SmoothBumpField(0.10),
}
