"""The engine's built-in fixes, one class per style, each overriding the hooks it acts in
(engine/fix.py has the protocol and the step order). The per-atom loops come from `run.ops`
(serial or threaded, engine/fix_kernels.py and engine/threaded.py), so importing this module
imports no numba code (the interpreter builds these objects without compiling anything); a
group's mask bit is `run.group_bits[group]` (an np.int32 made once per run: making one
costs ~1 µs).

Configuration fields are frozen: a fix compares equal to the same command given again (a
`run N pre no` continues the wall histories only while the wall fixes are equal).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np

from pyliggghts.config.contact import ContactSpec
from pyliggghts.engine.fix import Fix
from pyliggghts.engine.runstate import WallState
from pyliggghts.engine.state import group_flags


@dataclass(frozen=True)
class NveSphereFix(Fix):
    """fix nve/sphere: velocity Verlet of translation and rotation (engine/integrate.py)."""

    style: ClassVar[str] = "nve/sphere"

    id: str
    group: str

    def initial_integrate(self, system, run) -> None:
        st = system.state
        a = st.arrays
        run.ops.nve_initial(a["x"], a["v"], a["omega"], a["f"], a["torque"], a["radius"], a["rmass"],
                            a["mask"], run.group_bits[self.group], st.n, system.dt, run.inertia,
                            run.drift_limit, run.report)

    def final_integrate(self, system, run) -> None:
        st = system.state
        a = st.arrays
        run.ops.nve_final(a["v"], a["omega"], a["f"], a["torque"], a["radius"], a["rmass"], a["mask"],
                          run.group_bits[self.group], st.n, system.dt, run.inertia)


def gravity_acceleration(magnitude: float, direction) -> tuple[float, float, float]:
    """g·ĝ_k with ĝ = dir/|dir|, |dir| = √((dx·dx + dy·dy) + dz·dz)."""
    dx, dy, dz = (float(c) for c in direction)
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    return (magnitude * (dx / length), magnitude * (dy / length), magnitude * (dz / length))


@dataclass(frozen=True)
class GravityFix(Fix):
    """Adds m·(g·ĝ) to every atom of the group, ĝ = direction/|direction|."""

    style: ClassVar[str] = "gravity"

    id: str
    group: str
    magnitude: float
    direction: tuple[float, float, float]

    @cached_property
    def acceleration(self) -> tuple[float, float, float]:
        return gravity_acceleration(self.magnitude, self.direction)

    def post_force(self, system, run) -> None:
        st = system.state
        a = st.arrays
        gx, gy, gz = self.acceleration
        # clump members are left alone: fix multisphere gives their body M·g
        mask = a["mask"] if run.clumps is None else run.clumps.free_mask_rows  # refreshed at each build
        run.ops.add_gravity(a["f"], a["rmass"], mask, run.group_bits[self.group], st.n, gx, gy, gz)


# a candidate list must hold every atom that can reach the wall before the next rebuild; the
# skin bounds that travel (≤ skin/2 from the last build, so ≤ skin from any later position)
_CANDIDATE_MARGIN = 1.1


def _fast_mode() -> bool:
    from pyliggghts.engine.system import fast_mode

    return fast_mode()


@dataclass(frozen=True)
class WallGranFix(Fix):
    """A primitive granular wall with its own contact law (engine/kernels.WallKernel).

    geometry: ("xplane"|"yplane"|"zplane", position) or
              ("xcylinder"|"ycylinder"|"zcylinder", radius, c1, c2)
    wall_type: 0-based material type of the wall; shear: None or (axis 0..2, velocity);
    temperature: None or the wall's fixed temperature (its heat goes to fix heat/gran's heatFlux,
    engine/heat.py); force_store: with `store_force yes`, the property/atom fix force_<ID> that
    receives each atom's force from this wall. Its run state (kernel, per-atom contact
    histories) is `run.walls[id]`.
    """

    style: ClassVar[str] = "wall/gran"

    id: str
    group: str
    contact: ContactSpec
    geometry: tuple
    wall_type: int
    shear: tuple[int, float] | None = None
    temperature: float | None = None
    force_store: Fix | None = None

    carries_state = True

    def companions(self) -> list[Fix]:
        return [] if self.force_store is None else [self.force_store]

    def make_kernel(self, materials):
        from pyliggghts.engine.kernels import WallKernel  # numba: only when a run needs it

        return WallKernel(self.contact, materials, self.geometry, self.wall_type, self.shear, fast=_fast_mode())

    def setup(self, system, run) -> None:
        """The kernel (kept from the last run for the same wall and material table) and the
        histories of the last run, matched to the atoms by tag at the first post_neighbor."""
        old = run.previous_walls.get(self.id)
        reuse = old is not None and old.fix == self and old.materials is system.materials
        kernel = old.kernel if reuse else self.make_kernel(system.materials)
        if reuse and getattr(kernel, "fast", False) != _fast_mode():  # the mode changed between runs
            kernel = self.make_kernel(system.materials)
        wall = WallState(self, kernel, np.zeros((0, kernel.history_size)), np.zeros(system.state.n, np.uint8),
                         system.materials)
        saved = run.wall_store.get(self.id)
        if saved is not None and saved[1].shape[1] == kernel.history_size and len(saved[0]):
            wall.pending = saved
        run.walls[self.id] = wall

    def post_neighbor(self, system, run) -> None:
        wall = run.walls[self.id]
        wall.in_group = group_flags(system.state.mask, [system.group_bit(self.group)])
        _carry_wall_history(system, wall, _wall_candidates(system, run, wall))

    def post_force(self, system, run) -> None:
        wall = run.walls[self.id]
        n = system.state.n
        x, v, omega, radius, rmass, type_, f, torque = run.owned_arrays(system.state)
        before = f[:n].copy() if self.force_store is not None else None
        wall.kernel.compute(x, v, omega, radius, rmass, type_, wall.in_group, n, wall.history, system.dt,
                            not run.in_setup, f, torque, atoms=wall.atoms, threaded=run.ops.threaded)
        if before is not None:
            # one contact per atom: 3.8's sum from zero of f − f_before over the contact is this
            np.subtract(f[:n], before, out=self.force_store.values(system.state))
        if self.temperature is not None:
            from pyliggghts.engine.heat import add_wall_heat

            add_wall_heat(self, system, run, wall)


def _wall_candidates(system, run, wall: WallState) -> np.ndarray:
    """int64 indices of the atoms a plane wall's kernel must visit until the next rebuild.

    With `neigh_modify delay 0 every 1 check yes` and fixed radii no atom moves more than half
    the skin between builds, so only the group's atoms within 1.1 skin of the plane can touch it;
    the others get their (zero) history written here once instead of on every step, which is
    what the full loop would write. Otherwise (or for cylinders) every atom is visited."""
    st = system.state
    n = st.n
    nb = system.neighbor
    geometry = wall.fix.geometry
    exact_bound = (nb.check and nb.every == 1 and nb.delay == 0 and not run.hooks.pre_force
                   and geometry[0].endswith("plane"))
    if not exact_bound or n == 0:
        return np.arange(n, dtype=np.int64)
    axis = "xyz".index(geometry[0][0])
    position = float(geometry[1])
    gap = np.abs(st.x[:, axis] - position) - st.radius
    near = (gap <= _CANDIDATE_MARGIN * nb.skin) & (wall.in_group[:n] != 0)
    return np.flatnonzero(near).astype(np.int64)


def _carry_wall_history(system, wall: WallState, atoms: np.ndarray) -> None:
    """Make `atoms` the wall's visited atoms, each keeping its history row (a newly listed
    atom starts from zero, or from the previous run's row of its tag). An atom dropped from
    the list cannot be touching the wall (it is beyond the candidate margin), so its row was
    zero: keeping rows only for visited atoms saves a per-atom array per wall."""
    n = system.state.n
    history = np.zeros((len(atoms), wall.history.shape[1]))
    if len(wall.atoms):
        slot = np.full(n, -1, np.int64)
        slot[wall.atoms] = np.arange(len(wall.atoms))
        source = slot[atoms]
        kept = source >= 0
        history[kept] = wall.history[source[kept]]
    if wall.pending is not None:
        tags, rows = wall.pending
        wall.pending = None
        mine = system.state.tag[atoms]
        sorter = np.argsort(tags, kind="stable")
        pos = np.minimum(np.searchsorted(tags, mine, sorter=sorter), len(tags) - 1)
        idx = sorter[pos]
        hit = tags[idx] == mine
        history[hit] = rows[idx[hit]]
    wall.atoms, wall.history = atoms, history


@dataclass(frozen=True)
class FreezeFix(Fix):
    """Zeroes force, torque (and so velocity) of the group; m_eff uses the partner's mass."""

    style: ClassVar[str] = "freeze"

    id: str
    group: str

    freezes = True

    def post_force(self, system, run) -> None:
        st = system.state
        a = st.arrays
        run.ops.freeze(a["f"], a["torque"], a["mask"], run.group_bits[self.group], st.n)


@dataclass(frozen=True)
class ViscousFix(Fix):
    """Adds −gamma·v to the force of each atom in the group."""

    style: ClassVar[str] = "viscous"

    id: str
    group: str
    gamma: float

    def post_force(self, system, run) -> None:
        st = system.state
        a = st.arrays
        run.ops.add_viscous(a["f"], a["v"], a["mask"], run.group_bits[self.group], st.n, float(self.gamma))


@dataclass(frozen=True)
class WallReflectFix(Fix):
    """Reflects atoms crossing box faces: faces = ((axis, 'lo'|'hi', position), ...)."""

    style: ClassVar[str] = "wall/reflect"

    id: str
    group: str
    faces: tuple[tuple[int, str, float], ...]

    def post_integrate(self, system, run) -> None:
        st = system.state
        a = st.arrays
        bit = run.group_bits[self.group]
        for axis, side, coord in self.faces:
            run.ops.wall_reflect(a["x"], a["v"], a["mask"], bit, st.n, int(axis), side == "hi", float(coord))


@dataclass(frozen=True)
class InertFix(Fix):
    """A fix the run loop does not act on (property/global, particle templates and
    distributions, ...): it only holds its command's words."""

    id: str
    group: str
    style: str
    args: tuple[str, ...] = ()
