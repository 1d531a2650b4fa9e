"""The mutable simulation the interpreter builds command by command and `engine.loop.run`
advances. Configuration pieces are small frozen dataclasses; per-atom data live in
`ParticleState`; engine-private data carried between runs (pair-history store, wall
histories, neighbour bookkeeping) live in `System.engine` and belong to engine/*.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pyliggghts.config.contact import ContactSpec
from pyliggghts.config.materials import MaterialTable
from pyliggghts.engine.state import Domain, ParticleState


@dataclass
class NeighborSettings:
    """`neighbor SKIN bin` and `neigh_modify` (LIGGGHTS defaults: delay 10 every 1 check yes)."""

    skin: float = 0.001
    delay: int = 10
    every: int = 1
    check: bool = True
    binsize: float = 0.0  # 0 = half the neighbour cutoff
    one: int = 2000
    page: int = 100000


@dataclass
class SortSettings:
    """`atom_modify sort EVERY BINSIZE` (default every 1000 steps, bins of half the cutoff)."""

    every: int = 1000
    binsize: float = 0.0


# ---- fixes, in deck order (System.fixes) ------------------------------------------------
# `group` is the group name; `System.group_bit(name)` gives its mask bit.


@dataclass(frozen=True)
class NveSphereFix:
    id: str
    group: str


@dataclass(frozen=True)
class GravityFix:
    """Adds m·(g·ĝ) to every atom of the group, ĝ = direction/|direction|."""

    id: str
    group: str
    magnitude: float
    direction: tuple[float, float, float]


@dataclass(frozen=True)
class WallGranFix:
    """A primitive granular wall with its own contact law (spec §0.2, §10).

    geometry: ("xplane"|"yplane"|"zplane", position) or
              ("xcylinder"|"ycylinder"|"zcylinder", radius, c1, c2)
    wall_type: 0-based material type of the wall; shear: None or (axis 0..2, velocity).
    """

    id: str
    group: str
    contact: ContactSpec
    geometry: tuple
    wall_type: int
    shear: tuple[int, float] | None = None


@dataclass(frozen=True)
class FreezeFix:
    """Zeroes force, torque (and so velocity) of the group; m_eff uses the partner's mass."""

    id: str
    group: str


@dataclass(frozen=True)
class ViscousFix:
    """Adds −gamma·v to the force of each atom in the group."""

    id: str
    group: str
    gamma: float


@dataclass(frozen=True)
class WallReflectFix:
    """Reflects atoms crossing box faces: faces = ((axis, 'lo'|'hi', position), ...)."""

    id: str
    group: str
    faces: tuple[tuple[int, str, float], ...]


@dataclass(frozen=True)
class InertFix:
    """A fix the engine loop does not act on (property/global, check/timestep/gran, ...)."""

    id: str
    group: str
    style: str
    args: tuple[str, ...] = ()


@dataclass
class System:
    """Everything a deck has set up so far."""

    units: str = "lj"
    dimension: int = 3
    atom_style: str | None = None
    state: ParticleState = field(default_factory=ParticleState)
    domain: Domain | None = None
    n_types: int = 0
    groups: dict[str, int] = field(default_factory=lambda: {"all": 0})  # name → bit index
    pair: ContactSpec | None = None
    materials: MaterialTable | None = None
    fixes: list[Any] = field(default_factory=list)
    dt: float = 1e-8
    step: int = 0
    neighbor: NeighborSettings = field(default_factory=NeighborSettings)
    sort: SortSettings = field(default_factory=SortSettings)
    newton: bool = True  # LIGGGHTS default: newton pair on (granular shear history needs `newton off`)
    comm_vel: bool = False
    lost: str = "ignore"  # thermo_modify lost ignore|warn|error
    threads: int = 1  # engine threads (-threads N); results are bit-identical for any count
    engine: dict[str, Any] = field(default_factory=dict)  # engine-private, carried across runs

    def group_bit(self, name: str) -> int:
        return self.groups[name]

    def group_mask(self, name: str) -> np.ndarray:
        """bool[n]: atoms in group `name`."""
        bit = self.groups[name]
        return (self.state.mask & np.int32(1 << bit)) != 0
