"""The engine's run state: everything engine/loop.py keeps between steps and between runs, in
one declared object (`System.run_state`).

Between runs it holds what the next run needs: the last neighbour list with the tags of its
atoms (the next setup turns it into the tag-keyed pair-history store, history.py), the wall
histories by tag, the box bookkeeping of shrink-wrapped boundaries and, after a clean end,
`valid` (a `run N pre no` may continue it exactly). `finish(state)` is that end of run; a
restart file written during a run stores `for_restart(state, in_run=True)`, a finished copy
without compiled kernels or callbacks, so the continued run matches the loop's own end of run.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from pyliggghts.engine.fix import Fix, FixHooks
from pyliggghts.engine.state import ParticleState


@dataclass(frozen=True)
class PerAtomOps:
    """The per-atom loops of a step, serial or threaded (engine/loop.py holds both sets; the
    threaded set is bit-identical to the serial one). Fix hooks call their loops through
    `run.ops`, so a fix module itself imports no numba code."""

    threaded: bool
    zero_forces: Callable | None  # None: slice assignment
    nve_initial: Callable
    nve_final: Callable
    add_gravity: Callable
    freeze: Callable
    add_viscous: Callable
    wall_reflect: Callable
    displacement_exceeds: Callable
    nonfinite_scan: Callable


@dataclass
class WallState:
    """One wall fix's kernel and contact histories during a run."""

    fix: Fix
    kernel: Any  # engine.kernels.WallKernel (None in a restart file)
    history: np.ndarray  # float64[len(atoms), history_size]: row q is atom atoms[q]'s contact
    in_group: np.ndarray  # uint8[n]
    materials: Any = None  # the table the kernel was built from
    atoms: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))  # visited atoms
    pending: tuple | None = None  # (tags, rows) of the previous run, restored at the first refresh

    def by_tag(self, tag: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(tags, history rows) of the visited atoms: what the next run or a restart needs
        (every other atom's history is zero)."""
        return tag[self.atoms].copy(), self.history.copy()


@dataclass
class RunState:
    """Per-run engine data, kept between runs for `pre no` and for history carry-over."""

    # kernels of the current laws (rebuilt when the law or the material table changes)
    pair_kernel: Any = None
    pair_token: Any = None
    walls: dict[str, WallState] = field(default_factory=dict)  # fix id -> wall, deck order
    previous_walls: dict[str, WallState] = field(default_factory=dict)  # the last run's, during setup
    # fix id -> engine.mesh_motion.MoverState: a move/mesh's clock and reference point, kept
    # across runs as long as the fix lives
    mesh_movers: dict[str, Any] = field(default_factory=dict)
    # mesh walls: each mesh's contact slots and lists (kept across runs), each wall's kernel
    mesh_contacts: dict[str, Any] = field(default_factory=dict)  # mesh id -> walls.mesh_fixes.MeshContactState
    mesh_kernels: dict[str, Any] = field(default_factory=dict)  # wall fix id -> (materials, MeshKernel)
    bin_grid: tuple | None = None  # (lo, hi, nbin, bininv) of the last neighbour build
    per_atom: dict[str, Any] = field(default_factory=dict)  # fix id -> per-atom fix data with follow(order)
    # the neighbour list and its pair histories
    cutneighmax: float = 0.0
    # LIGGGHTS's contact distance factor: pairs are listed (and their history kept) up to
    # this factor on R_i + R_j; only grows (a liquid-bridge model registers 1.1·maxSeparation)
    contact_distance_factor: float = 1.0
    # the ghosts' surface liquid content, by ghost slot, as last communicated (3.8 sends it at
    # the start of each step, not in the setup: a setup's ghosts see what their slot held)
    ghost_liquid: np.ndarray = field(default_factory=lambda: np.empty(0))
    first: np.ndarray | None = None
    neighbors: np.ndarray | None = None
    history: np.ndarray | None = None
    touch: np.ndarray | None = None
    ghost_owner: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    ghost_shift: np.ndarray = field(default_factory=lambda: np.empty((0, 3), np.int64))
    frozen: np.ndarray = field(default_factory=lambda: np.empty(0, np.uint8))
    xhold: np.ndarray | None = None
    rhold: np.ndarray | None = None  # radii at the last build (radius-aware trigger)
    box_hold: tuple | None = None
    ago: int = 0
    nextsort: int = 0
    box0: tuple | None = None  # initial box of shrink-wrapped (m) boundaries
    box_set: tuple | None = None  # the box this engine last wrote into the domain
    store: tuple | None = None  # pair-history store of the previous list (history.py; until restored)
    # what a finished run keeps (finish)
    list_tags: np.ndarray | None = None  # the tags of the kept list's atoms and ghosts
    list_nlocal: int = 0  # the owned atoms of the kept list
    wall_store: dict = field(default_factory=dict)  # fix id -> (tags, history)
    tags_end: np.ndarray | None = None
    valid: bool = False  # True after a run finished cleanly (a `pre no` run may continue it)
    # counters and the per-atom loops of this run
    builds: int = 0  # neighbour builds since the last setup
    dangerous: int = 0
    threads: int = 1  # numba threads of this run (system.threads, capped by numba's pool)
    chunk_plan: tuple | None = None  # the threaded pair kernel's plan for the current list
    ops: PerAtomOps | None = None
    # what the fix hooks read (engine/fix.py)
    hooks: FixHooks = field(default_factory=FixHooks)
    group_bits: dict[str, np.int32] = field(default_factory=dict)  # group name -> mask bit, this run
    in_setup: bool = False  # True while the setup runs (its forces do not advance histories)
    continuing: bool = False  # True during the post_neighbor of a `run N pre no` that keeps the list
    inertia: float = 0.4  # nve/sphere's I/(m·R²)
    drift_limit: float = 0.0  # (skin/2)²: a larger drift in one step stops the run
    report: np.ndarray = field(default_factory=lambda: np.full(2, -1, np.int64))  # nve's blow-up report
    owned: tuple | None = None  # the owned-atom views of this force evaluation (owned_arrays)
    clumps: Any = None  # the deck's fix multisphere (engine/multisphere.py), set by its setup
    # messages of the fixes (insertion INFO lines; a (screen, log) pair where the two differ):
    # to on_message when set, else kept here
    on_message: Callable[[str], None] | None = None
    messages: list[str] = field(default_factory=list)
    # compute stress/atom: the steps whose force evaluation tallies the per-atom pair virial,
    # and the last tally, (step, float64[n, 6])
    virial_due: Callable[[int], bool] | None = None
    pair_virial: tuple | None = None

    @property
    def nghost(self) -> int:
        return len(self.ghost_owner)

    def emit(self, lines) -> None:
        for line in lines:
            if self.on_message is not None:
                self.on_message(line)
            else:
                self.messages.append(line)

    def owned_arrays(self, state: ParticleState) -> tuple:
        """(x, v, omega, radius, rmass, type, f, torque) of the owned atoms, sliced once per
        force evaluation for all the fixes that need them (each slice costs ~0.3 µs)."""
        if self.owned is None:
            a = state.arrays
            n = state.n
            self.owned = tuple(a[k][:n] for k in ("x", "v", "omega", "radius", "rmass", "type", "f", "torque"))
        return self.owned

    def follow_order(self, order: np.ndarray, n_old: int) -> None:
        """The atoms were reordered (or selected): new atom k is old atom order[k]. The walls'
        visited atoms follow their atoms; deleted ones drop out."""
        for contacts in self.mesh_contacts.values():
            contacts.follow(order)
        for data in self.per_atom.values():
            data.follow(order)
        new_index = None
        for wall in self.walls.values():
            if not len(wall.atoms):
                continue
            if new_index is None:
                new_index = np.full(n_old, -1, np.int64)
                new_index[order] = np.arange(len(order))
            moved = new_index[wall.atoms]
            kept = moved >= 0
            wall.atoms, wall.history = moved[kept], wall.history[kept]

    def finish(self, state: ParticleState) -> None:
        """End of a run: keep what the next run needs, the list with the tags of its atoms (the
        next setup turns it into the tag-keyed history store, so no second copy of the history
        exists between runs) and the wall histories by tag; mark the run continuable."""
        if self.first is not None and self.pair_kernel is not None:
            self.list_tags = state.arrays["tag"][: state.n + self.nghost].copy()
            self.list_nlocal = state.n
            self.store = None
        self.wall_store = {fid: w.by_tag(state.tag) for fid, w in self.walls.items()}
        self.tags_end = state.tag.copy()
        self.valid = True

    def renumber_atoms(self, old_tags: np.ndarray, new_tags: np.ndarray) -> None:
        """Atoms were deleted and the rest got new IDs (old_tags[k] → new_tags[k]) between runs:
        wall histories follow their atoms; pair histories keep their old partner IDs, as
        LIGGGHTS's per-atom partner lists do (engine/history.renumber_owners)."""
        size = int(max(old_tags.max(initial=0), self.list_tags.max(initial=0) if self.list_tags is not None else 0))
        new_of_old = np.full(size + 1, -1, np.int64)
        new_of_old[old_tags] = new_tags
        if self.list_tags is not None and self.first is not None and self.pair_kernel is not None:
            from pyliggghts.engine.history import renumber_owners, save_pair_history  # numba

            store = save_pair_history(self.first, self.neighbors, self.history, self.touch, self.list_tags,
                                      self.list_nlocal, self.pair_kernel.history_signs)
            self.store = renumber_owners(store, new_of_old)
            self.list_tags = None
        elif self.store is not None and len(self.store) == 3:
            from pyliggghts.engine.history import renumber_owners

            self.store = renumber_owners(self.store, new_of_old)
        walls = {}
        for fid, (tags, rows) in self.wall_store.items():
            mapped = new_of_old[np.minimum(tags, size)]
            keep = (tags <= size) & (mapped >= 0)
            walls[fid] = (mapped[keep], rows[keep])
        self.wall_store = walls
        self.valid = False

    def for_restart(self, state: ParticleState, *, in_run: bool) -> RunState:
        """A copy for a restart file: no compiled kernels, callbacks or per-run scratch. Written
        during a run (`restart N`), the copy is finished as the loop's end of run would finish
        it, so that `run N pre no` continues it exactly; this state is not touched."""
        copy = dataclasses.replace(self, walls=dict(self.walls), previous_walls={},
                                   mesh_movers=dict(self.mesh_movers))
        if in_run:
            copy.finish(state)
        copy.walls = {fid: dataclasses.replace(w, kernel=None) for fid, w in copy.walls.items()}
        copy.mesh_kernels = {}
        return dataclasses.replace(copy, pair_kernel=None, pair_token=None, ops=None, chunk_plan=None,
                                   hooks=FixHooks(), group_bits={}, owned=None, on_message=None, messages=[],
                                   clumps=None, virial_due=None, pair_virial=None)
