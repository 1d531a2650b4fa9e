"""The run loop: LIGGGHTS 3.8's step order around the contact kernels (spec §5, §11, §12).

    run(system, nsteps, pre=True, on_step=None) -> RunStats

Setup (every run unless `pre no` continues the previous one):
    save pair histories → wrap periodic coordinates → shrink-wrap the box → delete lost atoms →
    spatial sort → ghosts → full neighbour build (history restored for overlapping pairs) →
    zero f, τ → pair forces without history update → post-force fixes in deck order →
    on_step(step) (dumps/thermo of the setup step).
Step n:
    initial_integrate (nve/sphere fixes in order) → post_integrate (wall/reflect) →
    neighbour decision (forced on insertion event steps); on a rebuild: save histories →
    insertion fixes (pre_exchange) → wrap → shrink-wrap → lost atoms →
    sort (if due) → ghosts → build; otherwise refresh ghost copies →
    zero f, τ → pair forces → post-force fixes in deck order (gravity, wall/gran, freeze,
    viscous) → final_integrate → on_step(n).
So the dump at step n holds x(n), v(n) and the forces computed from x(n) and v(n − ½).

Fixes with a `pre_force(system, step, setup)` method (e.g. an interpreter's `fix adapt`) are
called after the neighbour build of the setup (setup=True) and after the neighbour decision of
every step, before the forces; one with `varies_radius = True` switches on the radius-aware
rebuild trigger of spec §17.2.

Insertion fixes (objects with `maybe_insert(step, state, domain)`, e.g. insert.InsertPack) get
`setup(domain, step)` at every setup and `maybe_insert` on every rebuild step; their INFO lines
go to `system.engine["on_message"](line)` when the interpreter sets it, else are collected in
`system.engine["messages"]`.

Engine-private data that must survive between runs (the neighbour list with its histories for
`run N pre no`, the tag-keyed history store, wall histories by tag, the initial box of `m`
boundaries) live in `system.engine["loop"]`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numba
import numpy as np

from pyliggghts.engine import fixes as fx
from pyliggghts.engine import threaded
from pyliggghts.engine.history import empty_store, restore_from_store, save_pair_history_by_atom
from pyliggghts.engine.integrate import inertia_factor, nve_sphere_final, nve_sphere_initial
from pyliggghts.engine.neighbor import (build_half_list, make_stencil, max_displacement_exceeds,
                                        neighbor_bin_grid, neighbor_cutoff, radius_aware_exceeds)
from pyliggghts.engine.periodic import fill_ghosts, find_ghosts, update_ghosts, wrap_positions
from pyliggghts.engine.sort import lost_atom_order, spatial_sort_order
from pyliggghts.engine.system import (FreezeFix, GravityFix, NveSphereFix, System,
                                      ViscousFix, WallGranFix, WallReflectFix)

# LAMMPS's shrink-wrap margin: a fraction of the initial box length on each side
_SHRINK_SMALL = 1.0e-4
# a neighbour bin grid larger than this means a runaway coordinate, not a real system
_MAX_BINS = 1 << 27


class RunError(Exception):
    """A run stopped by a blow-up (NaN, overlap beyond a radius, a jump of more than half the
    skin) or lost atoms under `thermo_modify lost error`. `atom_ids` are deck tags."""

    def __init__(self, step: int, message: str, atom_ids=()):
        self.step = int(step)
        self.message = message
        self.atom_ids = tuple(int(a) for a in atom_ids)
        ids = f" (atoms {', '.join(map(str, self.atom_ids))})" if self.atom_ids else ""
        super().__init__(f"step {self.step}: {message}{ids}")


@dataclass
class RunStats:
    """What the log's closing block reports for one `run`."""

    nsteps: int = 0
    natoms: int = 0
    # rebuilds since the last setup, as LIGGGHTS counts them: the setup build is not counted and
    # `pre no` runs keep counting from the run they continue
    neighbor_builds: int = 0
    dangerous_builds: int = 0
    timings: dict[str, float] = field(
        default_factory=lambda: {"pair": 0.0, "neigh": 0.0, "comm": 0.0, "output": 0.0, "other": 0.0})
    loop_time: float = 0.0  # the steps only, as LIGGGHTS's `Loop time` (setup excluded)
    setup_time: float = 0.0
    lost: list[tuple[int, tuple[int, ...]]] = field(default_factory=list)  # (step, tags) per loss
    n_neighbors: int = 0  # pairs in the half list at the end
    n_ghosts: int = 0

    @property
    def lost_count(self) -> int:
        return sum(len(tags) for _, tags in self.lost)

    @property
    def lost_tags(self) -> list[int]:
        return [t for _, tags in self.lost for t in tags]


# ---- kernels (module functions so tests can substitute their own) -------------------------

def make_pair_kernel(spec, materials):
    from pyliggghts.engine.kernels import PairKernel

    return PairKernel(spec, materials)


def make_wall_kernel(fix: WallGranFix, materials):
    from pyliggghts.engine.kernels import WallKernel

    return WallKernel(fix.contact, materials, fix.geometry, fix.wall_type, fix.shear)


@dataclass
class _Wall:
    fix: WallGranFix
    kernel: Any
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
class _Engine:
    """Per-run engine data (kept between runs for `pre no` and for history carry-over)."""

    pair_kernel: Any = None
    pair_token: Any = None
    walls: list[_Wall] = field(default_factory=list)
    cutneighmax: float = 0.0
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
    list_tags: np.ndarray | None = None  # after a run: the tags of the kept list's atoms and ghosts
    list_nlocal: int = 0  # after a run: the owned atoms of the kept list
    wall_store: dict = field(default_factory=dict)  # fix id -> (tags, history)
    tags_end: np.ndarray | None = None
    valid: bool = False  # True after a run finished cleanly (a `pre no` run may continue it)
    builds: int = 0  # neighbour builds since the last setup
    threads: int = 1  # numba threads of this run (system.threads, capped by numba's pool)
    chunk_plan: tuple | None = None  # the threaded pair kernel's plan for the current list
    ops: Any = None  # _SERIAL or _THREADED: the per-atom loops of this run
    dangerous: int = 0

    @property
    def nghost(self) -> int:
        return len(self.ghost_owner)


def run(system: System, nsteps: int, *, pre: bool = True,
        on_step: Callable[[int], None] | None = None) -> RunStats:
    """Advance `system` by `nsteps` steps in LIGGGHTS's order (module docstring).

    `on_step(step)` is called after setup (also for `pre no`, where LIGGGHTS still writes the
    first thermo line) and at the end of every step. `pre=False` continues the previous run's
    neighbour list, histories and forces exactly (bit-identical to one longer run); when there
    is no previous run, or the atoms changed since, a full setup is done instead.
    Raises RunError on a blow-up, before on_step of the failing step.
    """
    t_start = time.perf_counter()
    stats = RunStats(nsteps=int(nsteps))
    timings = stats.timings
    if system.domain is None:
        raise RunError(system.step, "run before the simulation box was created")
    st = system.state
    eng: _Engine | None = system.engine.get("loop")
    continuing = (not pre and eng is not None and eng.valid and eng.tags_end is not None
                  and len(eng.tags_end) == st.n and np.array_equal(eng.tags_end, st.tag))
    if eng is None:
        eng = _Engine()
        system.engine["loop"] = eng
    eng.valid = False
    eng.threads = _use_threads(system.threads)
    plan = _FixPlan(system)
    # `pre no` continues only what is still valid: same atoms, same wall fixes
    continuing = continuing and [w.fix for w in eng.walls] == [
        fix for kind, fix, _ in plan.post_force if kind == "wall"]
    if continuing:
        if eng.ops is None:  # read back from a restart file
            eng.ops = _SERIAL
        _refresh_ghosts(system, eng, full=True)
        plan.refresh_groups(system, eng)
    else:
        _setup(system, eng, plan, stats)
    _output(on_step, system.step, timings)
    # like LIGGGHTS's `Loop time` and its breakdown, the clock covers the steps only: setup
    # (kernel loading, the first build, the setup step's output) is in stats.setup_time
    t_loop = time.perf_counter()
    stats.setup_time = t_loop - t_start
    for key in timings:
        timings[key] = 0.0

    nb = system.neighbor
    boxcheck = system.domain.shrink_wrapped
    triggersq = 0.25 * nb.skin * nb.skin
    dt = system.dt
    inertia = inertia_factor(system.dimension)
    drift_limit = (0.5 * nb.skin) * (0.5 * nb.skin)
    report = np.empty(2, np.int64)
    ops = eng.ops
    for _ in range(int(nsteps)):
        system.step += 1
        step = system.step
        n = st.n
        a = st.arrays
        # initial integrate and post-integrate
        report[:] = -1
        for fix_bit in plan.integrate:
            ops.nve_initial(a["x"], a["v"], a["omega"], a["f"], a["torque"], a["radius"],
                               a["rmass"], a["mask"], fix_bit, n, dt, inertia, drift_limit, report)
        for fix_bit, axis, side_hi, coord in plan.reflect:
            fx.wall_reflect(a["x"], a["v"], a["mask"], fix_bit, n, axis, side_hi, coord)
        if report[0] >= 0:
            raise RunError(step, "non-finite position or velocity", [st.tag[report[0]]])
        if report[1] >= 0:
            raise RunError(step, f"a particle moved more than half the neighbour skin "
                                 f"({0.5 * nb.skin:g}) in one step", [st.tag[report[1]]])
        # neighbour decision: an insertion event forces a rebuild before `ago` is counted
        t0 = time.perf_counter()
        rebuild = any(f.is_event(step) for f in plan.inserters)
        if not rebuild:
            eng.ago += 1
        if not rebuild and eng.ago >= nb.delay and eng.ago % nb.every == 0:
            if not nb.check:
                rebuild = True
            else:
                deltasq = triggersq
                if boxcheck:
                    deltasq = _box_trigger_sq(system, eng)
                if plan.varies_radius:
                    delta = math.sqrt(deltasq) if not boxcheck else _box_trigger_delta(system, eng)
                    rebuild = bool(radius_aware_exceeds(a["x"], eng.xhold, a["radius"], eng.rhold, n,
                                                        delta, deltasq))
                else:
                    rebuild = bool(ops.displacement_exceeds(a["x"], eng.xhold, n, deltasq))
                if rebuild and eng.ago == max(nb.every, nb.delay):
                    eng.dangerous += 1
        timings["neigh"] += time.perf_counter() - t0
        if rebuild:
            _reneighbor(system, eng, stats, setup=False, inserters=plan.inserters)
            eng.builds += 1
            plan.refresh_groups(system, eng)
            ops = eng.ops
        else:
            t0 = time.perf_counter()
            _refresh_ghosts(system, eng, full=False)
            timings["comm"] += time.perf_counter() - t0
        _pre_force(system, eng, plan, step, setup=False)
        _compute_forces(system, eng, plan, update_history=True, timings=timings)
        n = st.n
        a = st.arrays
        for fix_bit in plan.integrate:
            ops.nve_final(a["v"], a["omega"], a["f"], a["torque"], a["radius"], a["rmass"],
                             a["mask"], fix_bit, n, dt, inertia)
        _check_forces(system, eng, step)
        _output(on_step, step, timings)

    _finish(system, eng, stats)
    stats.loop_time = time.perf_counter() - t_loop
    timings["other"] = max(0.0, stats.loop_time - sum(v for k, v in timings.items() if k != "other"))
    return stats


@dataclass(frozen=True)
class _PerAtomOps:
    """The per-atom loops of a step; the threaded set is bit-identical to the serial one."""

    threaded: bool
    zero_forces: Callable | None
    nve_initial: Callable
    nve_final: Callable
    add_gravity: Callable
    displacement_exceeds: Callable
    nonfinite_scan: Callable


_SERIAL = _PerAtomOps(False, None, nve_sphere_initial, nve_sphere_final, fx.add_gravity,
                      max_displacement_exceeds, fx.nonfinite_scan)
_THREADED = _PerAtomOps(True, threaded.zero_forces, threaded.nve_sphere_initial, threaded.nve_sphere_final,
                        threaded.add_gravity, threaded.max_displacement_exceeds, threaded.nonfinite_scan)


# fewer owned atoms than this run serially even with -threads N (same results either way)
THREADED_MIN_ATOMS = 8000


def _use_threads(requested: int) -> int:
    """Set numba's thread count for this run: `requested`, capped by numba's pool size."""
    threads = max(1, min(int(requested), numba.config.NUMBA_NUM_THREADS))
    if threads > 1:
        numba.set_num_threads(threads)
    return threads


# ---- fixes ------------------------------------------------------------------------------

_ENGINE_FIXES = (NveSphereFix, WallReflectFix, GravityFix, WallGranFix, FreezeFix, ViscousFix)


class _FixPlan:
    """The deck's fixes sorted into integrate / post-integrate / post-force calls."""

    def __init__(self, system: System):
        self.integrate: list[np.int32] = []
        self.reflect: list[tuple] = []
        self.post_force: list[tuple] = []  # (kind, fix, extra)
        self.freeze_bits: list[int] = []
        self.inserters: list[Any] = []  # insertion fixes, in deck order
        self.pre_force: list[Any] = []  # fixes acting before the forces (fix adapt), deck order
        self.varies_radius = False
        for fix in system.fixes:
            if hasattr(fix, "pre_force"):
                self.pre_force.append(fix)
                self.varies_radius |= bool(getattr(fix, "varies_radius", False))
            if hasattr(fix, "maybe_insert"):
                self.inserters.append(fix)
            if not isinstance(fix, _ENGINE_FIXES):
                continue  # InertFix and fixes of other modules (output, ...) do nothing here
            bit = np.int32(1 << system.group_bit(fix.group))
            if isinstance(fix, NveSphereFix):
                self.integrate.append(bit)
            elif isinstance(fix, WallReflectFix):
                for axis, side, coord in fix.faces:
                    self.reflect.append((bit, int(axis), side == "hi", float(coord)))
            elif isinstance(fix, GravityFix):
                self.post_force.append(("gravity", fix, (bit, *fx.gravity_acceleration(fix.magnitude, fix.direction))))
            elif isinstance(fix, WallGranFix):
                self.post_force.append(("wall", fix, bit))
            elif isinstance(fix, FreezeFix):
                self.freeze_bits.append(system.group_bit(fix.group))
                self.post_force.append(("freeze", fix, bit))
            elif isinstance(fix, ViscousFix):
                self.post_force.append(("viscous", fix, (bit, float(fix.gamma))))

    def refresh_groups(self, system: System, eng: _Engine) -> None:
        mask = system.state.mask
        for wall in eng.walls:
            wall.in_group = fx.group_flags(mask, [system.group_bit(wall.fix.group)])
            _carry_wall_history(system, wall, _wall_candidates(system, self, wall))


# a candidate list must hold every atom that can reach the wall before the next rebuild; the
# skin bounds that travel (≤ skin/2 from the last build, so ≤ skin from any later position)
_CANDIDATE_MARGIN = 1.1


def _wall_candidates(system: System, plan: _FixPlan, wall: _Wall) -> np.ndarray:
    """int64 indices of the atoms a plane wall's kernel must visit until the next rebuild.

    With `neigh_modify delay 0 every 1 check yes` and fixed radii no atom moves more than half
    the skin between builds, so only the group's atoms within 1.1 skin of the plane can touch it;
    the others get their (zero) history written here once instead of on every step, which is
    what the full loop would write. Otherwise (or for cylinders) every atom is visited."""
    st = system.state
    n = st.n
    nb = system.neighbor
    geometry = wall.fix.geometry
    exact_bound = (nb.check and nb.every == 1 and nb.delay == 0 and not plan.pre_force
                   and geometry[0].endswith("plane"))
    if not exact_bound or n == 0:
        return np.arange(n, dtype=np.int64)
    axis = "xyz".index(geometry[0][0])
    position = float(geometry[1])
    gap = np.abs(st.x[:, axis] - position) - st.radius
    near = (gap <= _CANDIDATE_MARGIN * nb.skin) & (wall.in_group[:n] != 0)
    return np.flatnonzero(near).astype(np.int64)


def _carry_wall_history(system: System, wall: _Wall, atoms: np.ndarray) -> None:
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


# ---- setup and reneighbouring -------------------------------------------------------------

def _setup(system: System, eng: _Engine, plan: _FixPlan, stats: RunStats) -> None:
    st = system.state
    dom = system.domain
    # kernels: rebuilt when the law or the material table changed
    if system.pair is not None:
        token = (system.pair, id(system.materials))
        if eng.pair_token != token:
            eng.pair_kernel = make_pair_kernel(system.pair, system.materials)
            eng.pair_token = token
    else:
        eng.pair_kernel, eng.pair_token = None, None
    hsize = eng.pair_kernel.history_size if eng.pair_kernel is not None else 0
    # 1. save the histories of the previous run (keyed by tags, so changes between runs are harmless)
    if eng.list_tags is not None and eng.first is not None:
        eng.store = save_pair_history_by_atom(eng.first, eng.neighbors, eng.history, eng.touch,
                                              eng.list_tags, eng.list_nlocal)
    eng.list_tags = None
    if eng.store is None or eng.store[2].shape[1] != hsize:
        eng.store = empty_store(hsize)
    # wall kernels and their per-atom histories, matched to the atoms by tag
    old_walls = {w.fix.id: w for w in eng.walls}
    eng.walls = []
    for kind, fix, _ in plan.post_force:
        if kind != "wall":
            continue
        old = old_walls.get(fix.id)
        reuse = old is not None and old.fix == fix and old.materials is system.materials
        kernel = old.kernel if reuse else make_wall_kernel(fix, system.materials)
        wall = _Wall(fix, kernel, np.zeros((0, kernel.history_size)), np.zeros(st.n, np.uint8),
                     system.materials)
        saved = eng.wall_store.get(fix.id)
        if saved is not None and saved[1].shape[1] == kernel.history_size and len(saved[0]):
            wall.pending = saved  # matched by tag to the visited atoms at the first refresh
        eng.walls.append(wall)
    # the box of shrink-wrapped boundaries grows from the box the deck made
    if eng.box0 is None or eng.box_set is None or not (
            np.array_equal(eng.box_set[0], dom.lo) and np.array_equal(eng.box_set[1], dom.hi)):
        eng.box0 = (np.array(dom.lo, float), np.array(dom.hi, float))
    for fix in plan.inserters:
        if hasattr(fix, "setup"):
            _emit(system, fix.setup(dom, system.step) or [])
    # neighbour cutoff from the current radii and the insertion templates (LIGGGHTS's init)
    nb = system.neighbor
    templates = [(t.type, t.max_radius) for f in plan.inserters
                 for t in getattr(getattr(f, "distribution", None), "templates", ())]
    eng.cutneighmax = neighbor_cutoff(st.radius, st.type, system.n_types, nb.skin, templates)
    if st.n and not np.isfinite(st.x).all():
        bad = np.nonzero(~np.isfinite(st.x).all(axis=1))[0]
        raise RunError(system.step, "non-finite position", st.tag[bad[:10]])
    eng.first = None  # the history of the previous list is already in eng.store
    _reneighbor(system, eng, stats, setup=True)
    eng.builds = eng.dangerous = 0
    plan.refresh_groups(system, eng)
    _pre_force(system, eng, plan, system.step, setup=True)
    _compute_forces(system, eng, plan, update_history=False, timings=stats.timings)
    _check_forces(system, eng, system.step)


def _apply_order(system: System, eng: _Engine, order: np.ndarray) -> None:
    """Reorder (or select) the atoms and every per-atom engine array with them."""
    n_old = system.state.n
    system.state.take(order)
    new_index = None
    for wall in eng.walls:  # the visited atoms follow their atoms; deleted ones drop out
        if not len(wall.atoms):
            continue
        if new_index is None:
            new_index = np.full(n_old, -1, np.int64)
            new_index[order] = np.arange(len(order))
        moved = new_index[wall.atoms]
        kept = moved >= 0
        wall.atoms, wall.history = moved[kept], wall.history[kept]


def _emit(system: System, lines) -> None:
    sink = system.engine.get("on_message")
    for line in lines:
        if sink is not None:
            sink(line)
        else:
            system.engine.setdefault("messages", []).append(line)


def _reneighbor(system: System, eng: _Engine, stats: RunStats, *, setup: bool, inserters=()) -> None:
    st = system.state
    dom = system.domain
    t0 = time.perf_counter()
    # save the histories of touching pairs, keyed by tags
    if eng.first is not None:
        a = st.arrays
        ntotal = st.n + eng.nghost
        # the by-atom store indexes the old list in place (no copy of the histories); nothing
        # may write into the old list until the new one is restored from it
        eng.store = save_pair_history_by_atom(eng.first, eng.neighbors, eng.history, eng.touch,
                                              a["tag"][:ntotal], st.n)
    eng.first = eng.neighbors = eng.history = eng.touch = eng.chunk_plan = None
    t1 = time.perf_counter()
    stats.timings["neigh"] += t1 - t0
    # pre_exchange: insertion (new atoms are appended; the ghost slots are rebuilt below)
    for fix in inserters:
        report = fix.maybe_insert(system.step, st, dom)
        if report is not None:
            _emit(system, report.lines)
    t1 = time.perf_counter()
    a = st.arrays
    periodic = np.array(dom.periodic, dtype=np.bool_)
    if periodic.any():
        wrap_positions(a["x"], a["image"], st.n, dom.lo.astype(float), dom.hi.astype(float), periodic)
    if dom.shrink_wrapped:
        _shrink_wrap(system, eng)
    lo = np.ascontiguousarray(dom.lo, dtype=float)
    hi = np.ascontiguousarray(dom.hi, dtype=float)
    # lost atoms
    order, lost = lost_atom_order(a["x"], st.n, lo, hi)
    if len(lost):
        tags = tuple(int(t) for t in st.tag[lost])
        stats.lost.append((system.step, tags))
        n0 = st.n
        _apply_order(system, eng, order)
        if system.lost == "error":
            raise RunError(system.step, f"Lost atoms: original {n0} current {st.n}", tags)
    # spatial sort: at every setup, during a run at the first rebuild at/after nextsort
    srt = system.sort
    if srt.every > 0 and (setup or system.step >= eng.nextsort):
        binsize = srt.binsize if srt.binsize > 0.0 else 0.5 * eng.cutneighmax
        if binsize > 0.0 and st.n:
            order = spatial_sort_order(st.arrays["x"], st.n, lo, hi, binsize, system.dimension)
            if len(order):
                _apply_order(system, eng, order)
        eng.nextsort = (system.step // srt.every) * srt.every + srt.every
    # ghosts
    n = st.n
    eng.frozen = np.zeros(n, np.uint8)
    freeze_bits = [system.group_bit(f.group) for f in system.fixes if isinstance(f, FreezeFix)]
    if freeze_bits:
        eng.frozen = fx.group_flags(st.mask, freeze_bits)
    if periodic.any():
        half_slab = 0.5 * eng.cutneighmax + 0.5 * system.neighbor.skin
        owner, shift = find_ghosts(st.arrays["x"], st.arrays["radius"], n, lo, hi, periodic, half_slab)
    else:
        owner, shift = np.empty(0, np.int64), np.empty((0, 3), np.int64)
    eng.ghost_owner, eng.ghost_shift = owner, shift
    ntotal = n + len(owner)
    st.reserve(ntotal)
    frozen = np.zeros(ntotal, np.uint8)
    frozen[:n] = eng.frozen
    eng.frozen = frozen
    a = st.arrays
    fill_ghosts(a["x"], a["v"], a["omega"], a["radius"], a["rmass"], a["type"], a["tag"], eng.frozen,
                n, owner, shift, lo, hi)
    t2 = time.perf_counter()
    stats.timings["comm"] += t2 - t1
    # the list, with histories restored for overlapping pairs
    nb = system.neighbor
    binsize = nb.binsize if nb.binsize > 0.0 else 0.5 * eng.cutneighmax
    nbin, width, bininv = neighbor_bin_grid(lo, hi, binsize, system.dimension)
    stencil = make_stencil(width, eng.cutneighmax, system.dimension)
    x_all = a["x"][:ntotal]
    first, neighbors, nbins = build_half_list(x_all, a["radius"][:ntotal], n, ntotal, lo, hi, nbin,
                                              bininv, stencil, nb.skin, _MAX_BINS)
    if nbins < 0:
        far = np.argmax(np.abs(st.x - 0.5 * (lo + hi)).max(axis=1)) if n else 0
        raise RunError(system.step, "too many neighbour bins: a particle is far outside the box",
                       [st.tag[far]] if n else [])
    if eng.store is None:  # the previous build failed part-way
        eng.store = empty_store(eng.pair_kernel.history_size if eng.pair_kernel is not None else 0)
    hsize = eng.store[2].shape[1]
    history = np.zeros((len(neighbors), hsize))
    touch = np.zeros(len(neighbors), np.uint8)
    restore_from_store(first, neighbors, x_all, a["radius"][:ntotal], a["tag"][:ntotal], n,
                       eng.store, history, touch,
                       eng.pair_kernel.history_signs if eng.pair_kernel is not None else np.ones(hsize))
    eng.store = None  # releases the old list
    eng.first, eng.neighbors, eng.history, eng.touch = first, neighbors, history, touch
    # threads only pay off with enough atoms: every parallel loop costs a start-up, and on a
    # busy machine a descheduled thread stalls each one (milliseconds a step on small decks)
    threaded_now = eng.threads > 1 and n >= THREADED_MIN_ATOMS
    ops = _THREADED if threaded_now else _SERIAL
    if eng.threads > 1 and (setup or ops is not eng.ops):  # say whether -threads N is in effect
        _emit(system, [f"pyliggghts: {eng.threads} threads for {n} atoms" if threaded_now else
                       f"pyliggghts: {n} atoms < {THREADED_MIN_ATOMS}: serial loops despite -threads "
                       f"{eng.threads} (same results)"])
    eng.ops = ops
    eng.chunk_plan = None
    if threaded_now and eng.pair_kernel is not None:
        eng.chunk_plan = eng.pair_kernel.plan_threads(first, neighbors, n, eng.threads)
    eng.xhold = np.array(a["x"][:n])
    eng.rhold = np.array(a["radius"][:n])
    eng.box_hold = (lo.copy(), hi.copy())
    eng.ago = 0
    stats.timings["neigh"] += time.perf_counter() - t2


def _shrink_wrap(system: System, eng: _Engine) -> None:
    """Box of `s`/`m` boundaries from the atom extents ± 1e-4 of the initial box length; an `m`
    bound never moves inside the initial box."""
    dom = system.domain
    st = system.state
    lo0, hi0 = eng.box0
    small = _SHRINK_SMALL * (hi0 - lo0)
    lo = np.array(dom.lo, float)
    hi = np.array(dom.hi, float)
    if st.n:
        xmin = st.x.min(axis=0)
        xmax = st.x.max(axis=0)
        for k, (blo, bhi) in enumerate(dom.boundary):
            if blo == "p":
                continue
            if blo == "s":
                lo[k] = xmin[k] - small[k]
            elif blo == "m":
                lo[k] = min(xmin[k] - small[k], lo0[k])
            if bhi == "s":
                hi[k] = xmax[k] + small[k]
            elif bhi == "m":
                hi[k] = max(xmax[k] + small[k], hi0[k])
    dom.lo, dom.hi = lo, hi
    eng.box_set = (lo.copy(), hi.copy())


def _box_trigger_sq(system: System, eng: _Engine) -> float:
    """Trigger² when the box can change: δ = 0.5·(skin − (|Δlo| + |Δhi|)) since the last build."""
    delta = _box_trigger_delta(system, eng)
    return delta * delta


def _box_trigger_delta(system: System, eng: _Engine) -> float:
    lo_hold, hi_hold = eng.box_hold
    dlo = np.asarray(system.domain.lo, float) - lo_hold
    dhi = np.asarray(system.domain.hi, float) - hi_hold
    d1 = math.sqrt(dlo[0] * dlo[0] + dlo[1] * dlo[1] + dlo[2] * dlo[2])
    d2 = math.sqrt(dhi[0] * dhi[0] + dhi[1] * dhi[1] + dhi[2] * dhi[2])
    return 0.5 * (system.neighbor.skin - (d1 + d2))


def _pre_force(system: System, eng: _Engine, plan: _FixPlan, step: int, *, setup: bool) -> None:
    """Fixes acting between the neighbour decision and the forces; ghosts take their changes."""
    if not plan.pre_force:
        return
    for fix in plan.pre_force:
        fix.pre_force(system, step, setup)
    _refresh_ghosts(system, eng, full=True)


def _refresh_ghosts(system: System, eng: _Engine, *, full: bool) -> None:
    if not eng.nghost:
        return
    st = system.state
    a = st.arrays
    lo = np.ascontiguousarray(eng.box_hold[0])
    hi = np.ascontiguousarray(eng.box_hold[1])
    if full:
        st.reserve(st.n + eng.nghost)
        a = st.arrays
        fill_ghosts(a["x"], a["v"], a["omega"], a["radius"], a["rmass"], a["type"], a["tag"],
                    eng.frozen, st.n, eng.ghost_owner, eng.ghost_shift, lo, hi)
    else:
        update_ghosts(a["x"], a["v"], a["omega"], st.n, eng.ghost_owner, eng.ghost_shift, lo, hi)


# ---- forces -------------------------------------------------------------------------------

def _compute_forces(system: System, eng: _Engine, plan: _FixPlan, *, update_history: bool,
                    timings: dict) -> None:
    st = system.state
    n = st.n
    ntotal = n + eng.nghost
    a = st.arrays
    f = a["f"][:ntotal]
    torque = a["torque"][:ntotal]
    ops = eng.ops if eng.ops is not None else _SERIAL
    if ops.zero_forces is not None:
        ops.zero_forces(f, torque, n)
    else:
        f[:n] = 0.0
        torque[:n] = 0.0
    dt = system.dt
    if eng.pair_kernel is not None:
        t0 = time.perf_counter()
        # the kernel only sets touch flags: a pair that touched once since the last rebuild stays
        # flagged (and its history is saved) even after it separated, as in LIGGGHTS (resetting
        # the flag on separation breaks the 250-sphere demo deck at step 9755)
        args = (a["x"][:ntotal], a["v"][:ntotal], a["omega"][:ntotal], a["radius"][:ntotal],
                a["rmass"][:ntotal], a["type"][:ntotal], eng.frozen, n, eng.first, eng.neighbors,
                eng.history, eng.touch, dt, update_history, f, torque)
        if eng.chunk_plan is not None:  # same additions in the same order: bit-identical
            eng.pair_kernel.compute_threaded(*args, eng.chunk_plan)
        else:
            eng.pair_kernel.compute(*args)
        timings["pair"] += time.perf_counter() - t0
    walls = iter(eng.walls)
    if eng.walls:  # the owned-atom views, sliced once for all walls (each slice costs ~0.3 µs)
        owned = tuple(a[k][:n] for k in ("x", "v", "omega", "radius", "rmass", "type"))
        f_owned, torque_owned = a["f"][:n], a["torque"][:n]
    for kind, fix, extra in plan.post_force:
        if kind == "gravity":
            bit, gx, gy, gz = extra
            ops.add_gravity(a["f"], a["rmass"], a["mask"], bit, n, gx, gy, gz)
        elif kind == "wall":
            wall = next(walls)
            wall.kernel.compute(*owned, wall.in_group, n, wall.history, dt, update_history,
                                f_owned, torque_owned, atoms=wall.atoms, threaded=ops.threaded)
        elif kind == "freeze":
            fx.freeze(a["f"], a["torque"], a["mask"], extra, n)
        elif kind == "viscous":
            bit, gamma = extra
            fx.add_viscous(a["f"], a["v"], a["mask"], bit, n, gamma)


def _check_forces(system: System, eng: _Engine, step: int) -> None:
    st = system.state
    a = st.arrays
    ntotal = st.n + eng.nghost
    if eng.pair_kernel is not None:
        # the pair kernel found the first deep overlap while computing r² (same test, same order)
        ops = eng.ops if eng.ops is not None else _SERIAL
        out = (ops.nonfinite_scan(a["f"], a["torque"], st.n), *eng.pair_kernel.overlap_pair)
    else:
        out = fx.blowup_scan(a["x"][:ntotal], a["f"], a["torque"], a["radius"][:ntotal], st.n,
                             eng.first, eng.neighbors)
    if out[0] >= 0:
        raise RunError(step, "non-finite force or torque", [st.tag[out[0]]])
    if out[1] >= 0:
        tags = a["tag"][[out[1], out[2]]]
        raise RunError(step, "overlap larger than the smaller particle radius", tags)


def _output(on_step, step: int, timings: dict) -> None:
    if on_step is None:
        return
    t0 = time.perf_counter()
    on_step(step)
    timings["output"] += time.perf_counter() - t0


def _finish(system: System, eng: _Engine, stats: RunStats) -> None:
    """Keep what the next run needs: the list with the tags of its atoms (the next setup turns
    it into the tag-keyed history store, so no second copy of the history exists at the end
    of a run) and the wall histories by tag."""
    st = system.state
    if eng.first is not None and eng.pair_kernel is not None:
        eng.list_tags = st.arrays["tag"][: st.n + eng.nghost].copy()
        eng.list_nlocal = st.n
        eng.store = None
    tags = st.tag.copy()
    eng.wall_store = {w.fix.id: w.by_tag(st.tag) for w in eng.walls}
    eng.tags_end = tags
    eng.valid = True
    stats.natoms = st.n
    stats.neighbor_builds = eng.builds
    stats.dangerous_builds = eng.dangerous
    stats.n_neighbors = len(eng.neighbors) if eng.neighbors is not None else 0
    stats.n_ghosts = eng.nghost
