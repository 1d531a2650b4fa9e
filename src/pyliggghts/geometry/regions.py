"""Geometric regions (`region ID block|cylinder|sphere|mesh/tet ... [side in|out] [units box|lattice]`).

LIGGGHTS 3.8 defaults to `units box` (LAMMPS: lattice). A point on the surface counts as
inside, as in LAMMPS's `Region::match` (`<=` comparisons). Bounds may be `INF`/`EDGE`,
which mean the box bounds (or ±1e20 before a box exists).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pyliggghts.geometry.tet_mesh import TetMesh

BIG = 1.0e20


@dataclass(frozen=True)
class Block:
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    def inside(self, x: np.ndarray) -> np.ndarray:
        lo, hi = np.asarray(self.lo), np.asarray(self.hi)
        return np.all((x >= lo) & (x <= hi), axis=-1)

    def extent(self):
        return np.asarray(self.lo, float), np.asarray(self.hi, float)


@dataclass(frozen=True)
class Cylinder:
    """Axis 0..2; (c1, c2) the centre in the two other axes (in x, y, z order)."""

    axis: int
    c1: float
    c2: float
    radius: float
    lo: float
    hi: float

    def inside(self, x: np.ndarray) -> np.ndarray:
        a, b = [k for k in range(3) if k != self.axis]
        d1 = x[..., a] - self.c1
        d2 = x[..., b] - self.c2
        r = np.sqrt(d1 * d1 + d2 * d2)
        along = x[..., self.axis]
        return (r <= self.radius) & (along >= self.lo) & (along <= self.hi)

    def extent(self):
        lo = np.empty(3)
        hi = np.empty(3)
        a, b = [k for k in range(3) if k != self.axis]
        lo[a], hi[a] = self.c1 - self.radius, self.c1 + self.radius
        lo[b], hi[b] = self.c2 - self.radius, self.c2 + self.radius
        lo[self.axis], hi[self.axis] = self.lo, self.hi
        return lo, hi


@dataclass(frozen=True)
class Sphere:
    centre: tuple[float, float, float]
    radius: float

    def inside(self, x: np.ndarray) -> np.ndarray:
        d = x - np.asarray(self.centre)
        r = np.sqrt((d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]) + d[..., 2] * d[..., 2])
        return r <= self.radius

    def extent(self):
        c = np.asarray(self.centre, float)
        return c - self.radius, c + self.radius


@dataclass(frozen=True)
class Region:
    """A named shape with its side: `contains` is the shape's inside, or its complement."""

    id: str
    shape: Block | Cylinder | Sphere | TetMesh
    side_in: bool = True

    def contains(self, x: np.ndarray) -> np.ndarray:
        """bool[n] for points x: float64[n, 3]."""
        inside = self.shape.inside(np.asarray(x, dtype=np.float64).reshape(-1, 3))
        return inside if self.side_in else ~inside

    def extent(self):
        """Bounding box (lo, hi) of the region's inside (used by create_box, create_atoms)."""
        return self.shape.extent()

    @property
    def is_block(self) -> bool:
        return isinstance(self.shape, Block)
