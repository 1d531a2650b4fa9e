"""The mutable simulation the interpreter builds command by command and `engine.loop.run`
advances. Configuration pieces are small dataclasses; per-atom data live in `ParticleState`;
the fixes (engine/fix.py protocol, built-in ones in engine/fixes.py) in deck order; the
engine's data carried between runs (pair-history store, wall histories, neighbour
bookkeeping) in `System.run_state` (engine/runstate.py), which only engine/* changes.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from pyliggghts.config.contact import ContactSpec
from pyliggghts.config.materials import MaterialTable
from pyliggghts.engine.fix import Fix
from pyliggghts.engine.runstate import RunState
from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.geometry.mesh import TriMesh


# `-mode fast` (the CLI sets it; the API reads it from the environment): fastmath pair and
# primitive-wall kernels, faster and no longer bit-identical to LIGGGHTS. Never the default.
MODE_VARIABLE = "PYLIGGGHTS_MODE"
MODES = ("exact", "fast")


def fast_mode() -> bool:
    """True when the contact kernels built now are the fastmath ones ($PYLIGGGHTS_MODE=fast)."""
    return os.environ.get(MODE_VARIABLE, "exact") == "fast"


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
    fixes: list[Fix] = field(default_factory=list)  # deck order: the order of every hook
    meshes: dict[str, TriMesh] = field(default_factory=dict)  # mesh fix ID → its (moving) triangles
    dt: float = 1e-8
    step: int = 0
    neighbor: NeighborSettings = field(default_factory=NeighborSettings)
    sort: SortSettings = field(default_factory=SortSettings)
    newton: bool = True  # LIGGGHTS default: newton pair on (granular shear history needs `newton off`)
    comm_vel: bool = False
    lost: str = "ignore"  # thermo_modify lost ignore|warn|error
    processors: tuple[int, int, int] = (0, 0, 0)  # `processors` grid under mpirun (0 = *)
    threads: int = 1  # engine threads (-threads N); results are bit-identical for any count
    run_state: RunState = field(default_factory=RunState)  # engine-private, carried across runs

    def group_bit(self, name: str) -> int:
        return self.groups[name]

    def group_mask(self, name: str) -> np.ndarray:
        """bool[n]: atoms in group `name`."""
        bit = self.groups[name]
        return (self.state.mask & np.int32(1 << bit)) != 0
