"""`lattice` and the lattice loop of `create_atoms box|region` (LAMMPS semantics).

A lattice point is ((i + b_x)·a, (j + b_y)·a, (k + b_z)·a) + a·origin for unit-cell
indices i, j, k and basis vector b; with the default orientation LAMMPS's rotation is
the identity, so this is the coordinate it computes. Points are generated k outer, j, i,
basis innermost, which is the order atoms are created in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

BASIS = {
    "sc": ((0.0, 0.0, 0.0),),
    "bcc": ((0.0, 0.0, 0.0), (0.5, 0.5, 0.5)),
    "fcc": ((0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 0.0, 0.5), (0.0, 0.5, 0.5)),
    "diamond": ((0.0, 0.0, 0.0), (0.0, 0.5, 0.5), (0.5, 0.0, 0.5), (0.5, 0.5, 0.0),
                (0.25, 0.25, 0.25), (0.25, 0.75, 0.75), (0.75, 0.25, 0.75), (0.75, 0.75, 0.25)),
}


@dataclass(frozen=True)
class Lattice:
    style: str
    scale: float  # lattice constant (non-lj units)
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def spacing(self) -> tuple[float, float, float]:
        return (self.scale, self.scale, self.scale)

    def points(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """All lattice points whose cell indices cover the box [lo, hi] (generation order)."""
        a = self.scale
        ilo = [int(math.trunc(lo[d] / a)) - 1 for d in range(3)]
        ihi = [int(math.trunc(hi[d] / a)) + 1 for d in range(3)]
        for d in range(3):
            if lo[d] / a < 0.0:
                ilo[d] -= 1
            if hi[d] / a < 0.0:
                ihi[d] -= 1
        out = []
        basis = BASIS[self.style]
        for k in range(ilo[2], ihi[2] + 1):
            for j in range(ilo[1], ihi[1] + 1):
                for i in range(ilo[0], ihi[0] + 1):
                    for b in basis:
                        out.append(((i + b[0]) * a + a * self.origin[0],
                                    (j + b[1]) * a + a * self.origin[1],
                                    (k + b[2]) * a + a * self.origin[2]))
        return np.array(out, dtype=np.float64).reshape(-1, 3)


def inside_box(x: np.ndarray, lo: np.ndarray, hi: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """LAMMPS's sub-domain test for created atoms: lo ≤ x < hi, with the periodic faces moved
    in by a relative 1e-6 (lo down by ε, hi down by 2ε) so that a point on a periodic face is
    created once."""
    lo = np.array(lo, dtype=np.float64)
    hi = np.array(hi, dtype=np.float64)
    eps = (hi - lo) * 1.0e-6
    lo = np.where(periodic, lo - eps, lo)
    hi = np.where(periodic, hi - 2.0 * eps, hi)
    return np.all((x >= lo) & (x < hi), axis=-1)
