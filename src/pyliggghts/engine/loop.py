"""The run loop: LIGGGHTS 3.8's step order (LAMMPS's Verlet) around the contact kernels.

    run(system, nsteps, pre=True, on_step=None) -> RunStats

The fixes act through the hooks of engine/fix.py; at each point below every fix overriding
that hook is called, in deck order.

Setup (every run unless `pre no` continues the previous one):
    save pair histories → setup hooks (wall kernels, insertion INFO lines) → neighbour cutoff →
    wrap periodic coordinates → shrink-wrap the box → delete lost atoms → spatial sort →
    ghosts → full neighbour build (history restored for overlapping pairs) → post_neighbor →
    pre_force → zero f, τ → pair forces without history update → post_force →
    on_step(step) (dumps/thermo of the setup step).
Step n:
    initial_integrate (nve/sphere) → post_integrate (wall/reflect) → neighbour decision
    (forced by a fix's forces_reneighbor, e.g. an insertion event); on a rebuild: save
    histories → pre_exchange (insertion) → wrap → shrink-wrap → lost atoms → sort (if due) →
    ghosts → build → post_neighbor; otherwise refresh the ghost copies → pre_force (fix adapt;
    the ghosts take its changes) → zero f, τ → pair forces → post_force (gravity, wall/gran,
    freeze, viscous: their additions in deck order) → final_integrate → end_of_step
    (check/timestep/gran) → on_step(n).
So the dump at step n holds x(n), v(n) and the forces computed from x(n) and v(n − ½).
A fix with `varies_radius` (fix adapt) switches on the radius-aware rebuild trigger: a
rebuild when a radius changed by more than what the skin still allows.

Given `next_output`, the steps up to the next output or insertion event run in one compiled
call where engine/driver.py covers the scene (the same order and kernels, bit-identical);
a rebuild, an error check that fires, or an event step hands the step back to this loop.

Everything the loop keeps between steps and runs is `system.run_state` (engine/runstate.py):
the neighbour list with its histories for `run N pre no`, the tag-keyed history store, wall
histories by tag, the initial box of `m` boundaries. Messages of fixes (INFO lines) go to
`run_state.on_message(line)` when the interpreter sets it, else to `run_state.messages`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numba
import numpy as np

from pyliggghts.engine import fix_kernels as fx
from pyliggghts.engine.driver import CHECK, DONE, REBUILD, advance, last_quiet_step, plan_driver
from pyliggghts.engine.errors import RunError
from pyliggghts.engine import threaded
from pyliggghts.engine.fix import FixHooks
from pyliggghts.engine.history import empty_store, restore_from_store, save_pair_history_by_atom
from pyliggghts.engine.integrate import inertia_factor, nve_sphere_final, nve_sphere_initial
from pyliggghts.engine.neighbor import (build_half_list, make_stencil, max_displacement_exceeds,
                                        neighbor_bin_grid, neighbor_cutoff, radius_aware_exceeds)
from pyliggghts.engine.liquid import LIQUID_CONTENT, LIQUID_FLUX
from pyliggghts.engine.plan import contact_distance_factor, has_bridge
from pyliggghts.engine.periodic import fill_ghosts, find_ghosts, update_ghosts, wrap_positions
from pyliggghts.engine.runstate import PerAtomOps, RunState
from pyliggghts.engine.sort import lost_atom_order, spatial_sort_order
from pyliggghts.engine.state import group_flags
from pyliggghts.engine.system import System, fast_mode

# LAMMPS's shrink-wrap margin: a fraction of the initial box length on each side
_SHRINK_SMALL = 1.0e-4
# a neighbour bin grid larger than this means a runaway coordinate, not a real system
_MAX_BINS = 1 << 27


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
    if has_bridge(spec):  # numba kernels of the liquid bridges: only decks that use one
        from pyliggghts.engine.bridge_kernels import BridgePairKernel

        return BridgePairKernel(spec, materials)
    from pyliggghts.engine.kernels import PairKernel

    return PairKernel(spec, materials, fast=fast_mode())


def reattach_kernels(system: System) -> None:
    """Compiled kernels for a run state read from a restart file (which stores none)."""
    run_state = system.run_state
    if system.pair is not None and system.materials is not None:
        run_state.pair_kernel = make_pair_kernel(system.pair, system.materials)
        run_state.pair_token = (system.pair, id(system.materials), fast_mode())
    for wall in run_state.walls.values():
        wall.kernel = wall.fix.make_kernel(wall.materials or system.materials)


def run(system: System, nsteps: int, *, pre: bool = True,
        on_step: Callable[[int], None] | None = None,
        next_output: Callable[[int], int] | None = None) -> RunStats:
    """Advance `system` by `nsteps` steps in LIGGGHTS's order (module docstring).

    `on_step(step)` is called after setup (also for `pre no`, where LIGGGHTS still writes the
    first thermo line) and at the end of every step. `pre=False` continues the previous run's
    neighbour list, histories and forces exactly (bit-identical to one longer run); when there
    is no previous run, or the atoms changed since, a full setup is done instead.
    Raises RunError on a blow-up, before on_step of the failing step.
    `next_output(step)`: the first step after `step` at which on_step acts (writes, samples);
    when given, the steps before it may run in one compiled call (engine/driver.py), and
    on_step is then called only at the end of each such call.
    """
    t_start = time.perf_counter()
    stats = RunStats(nsteps=int(nsteps))
    timings = stats.timings
    if system.domain is None:
        raise RunError(system.step, "run before the simulation box was created")
    st = system.state
    run_state = system.run_state
    hooks = FixHooks.for_fixes(system.fixes)
    # `pre no` continues only what is still valid: same atoms, same fixes with run state (walls)
    continuing = (not pre and run_state.valid and run_state.tags_end is not None
                  and len(run_state.tags_end) == st.n and np.array_equal(run_state.tags_end, st.tag)
                  and [w.fix for w in run_state.walls.values()] == hooks.stateful)
    run_state.valid = False
    run_state.threads = _use_threads(system.threads)
    run_state.hooks = hooks
    run_state.group_bits = {name: np.int32(1 << bit) for name, bit in system.groups.items()}
    nb = system.neighbor
    run_state.inertia = inertia_factor(system.dimension)
    # skin 0 (3.8 runs it, rebuilding whenever an atom moved): no one-step drift limit
    run_state.drift_limit = (0.5 * nb.skin) * (0.5 * nb.skin) if nb.skin > 0.0 else math.inf
    run_state.in_setup = False  # _setup sets it for its own forces
    if continuing:
        if run_state.ops is None:  # read back from a restart file
            run_state.ops = _SERIAL
        _refresh_ghosts(system, run_state, full=True)
        run_state.continuing = True  # post_neighbor of the kept list, not of a new build
        _post_neighbor(system, run_state)
        run_state.continuing = False
    else:
        _setup(system, run_state, stats)
    _output(on_step, system.step, timings)
    # like LIGGGHTS's `Loop time` and its breakdown, the clock covers the steps only: setup
    # (kernel loading, the first build, the setup step's output) is in stats.setup_time
    t_loop = time.perf_counter()
    stats.setup_time = t_loop - t_start
    for key in timings:
        timings[key] = 0.0

    end = system.step + int(nsteps)
    drive = plan_driver(system, run_state, int(nsteps)) if next_output is not None else None
    while system.step < end:
        resume = None
        if drive is not None:
            stop = min(end, next_output(system.step), last_quiet_step(run_state, system.step))
            if stop > system.step:  # else this step is an event's: the Python loop runs it
                resume = advance(drive, system, run_state, drive.steps_for(stop - system.step),
                                 _trigger_sq(system, run_state), timings)
                if resume is None:  # no compiled driver for this scene at hand
                    drive = None
                elif resume == DONE:
                    _output(on_step, system.step, timings)
                    continue
        _python_step(system, run_state, stats, on_step, resume)

    _finish(system, run_state, stats)
    stats.loop_time = time.perf_counter() - t_loop
    timings["other"] = max(0.0, stats.loop_time - sum(v for k, v in timings.items() if k != "other"))
    return stats


def _python_step(system: System, run_state: RunState, stats: RunStats, on_step, resume: int | None) -> None:
    """One step in the documented order; `resume` (a driver STATUS) continues a step the
    compiled driver began: REPORT and REBUILD after its integration, CHECK after its
    final_integrate."""
    st = system.state
    nb = system.neighbor
    hooks = run_state.hooks
    timings = stats.timings
    report = run_state.report
    if resume is None:
        system.step += 1
        # initial integrate and post-integrate
        report[:] = -1
        for fix in hooks.initial_integrate:
            fix.initial_integrate(system, run_state)
        for fix in hooks.post_integrate:
            fix.post_integrate(system, run_state)
    step = system.step
    if resume != CHECK:
        if report[0] >= 0:
            raise RunError(step, "non-finite position or velocity", [st.tag[report[0]]])
        if report[1] >= 0:
            raise RunError(step, f"a particle moved more than half the neighbour skin "
                                 f"({0.5 * nb.skin:g}) in one step", [st.tag[report[1]]])
        rebuild = resume == REBUILD or _rebuild_due(system, run_state, step, timings)
        if rebuild:
            _reneighbor(system, run_state, stats, setup=False)
            run_state.builds += 1
            _post_neighbor(system, run_state)
        else:
            t0 = time.perf_counter()
            _refresh_ghosts(system, run_state, full=False)
            timings["comm"] += time.perf_counter() - t0
        _pre_force(system, run_state)
        _compute_forces(system, run_state, timings=timings)
        for fix in hooks.final_integrate:
            fix.final_integrate(system, run_state)
    _check_forces(system, run_state, step)
    for fix in hooks.end_of_step:
        fix.end_of_step(system, run_state)
    _output(on_step, step, timings)


def _rebuild_due(system: System, run_state: RunState, step: int, timings: dict) -> bool:
    """The neighbour decision: a fix's event (insertion) forces a rebuild before `ago` is
    counted; then `neigh_modify` delay/every/check and the displacement trigger."""
    t0 = time.perf_counter()
    hooks = run_state.hooks
    nb = system.neighbor
    st = system.state
    rebuild = any(fix.forces_reneighbor(step) for fix in hooks.reneighbor)
    if not rebuild:
        run_state.ago += 1
    if not rebuild and run_state.ago >= nb.delay and run_state.ago % nb.every == 0:
        if not nb.check:
            rebuild = True
        else:
            n = st.n
            x = st.arrays["x"]
            deltasq = _trigger_sq(system, run_state)
            if hooks.varies_radius:
                shrink = system.domain.shrink_wrapped
                delta = _box_trigger_delta(system, run_state) if shrink else math.sqrt(deltasq)
                rebuild = bool(radius_aware_exceeds(x, run_state.xhold, st.arrays["radius"], run_state.rhold,
                                                    n, delta, deltasq))
            else:
                rebuild = bool(run_state.ops.displacement_exceeds(x, run_state.xhold, n, deltasq))
            if rebuild and run_state.ago == max(nb.every, nb.delay):
                run_state.dangerous += 1
    timings["neigh"] += time.perf_counter() - t0
    return rebuild


def _trigger_sq(system: System, run_state: RunState) -> float:
    """The displacement trigger²: (skin/2)², less the box's motion for shrink-wrapped boxes."""
    if system.domain.shrink_wrapped:
        return _box_trigger_sq(system, run_state)
    skin = system.neighbor.skin
    return 0.25 * skin * skin


_SERIAL = PerAtomOps(False, None, nve_sphere_initial, nve_sphere_final, fx.add_gravity, fx.freeze,
                     fx.add_viscous, fx.wall_reflect, max_displacement_exceeds, fx.nonfinite_scan)
_THREADED = PerAtomOps(True, threaded.zero_forces, threaded.nve_sphere_initial, threaded.nve_sphere_final,
                       threaded.add_gravity, fx.freeze, fx.add_viscous, fx.wall_reflect,
                       threaded.max_displacement_exceeds, threaded.nonfinite_scan)


# fewer owned atoms than this run serially even with -threads N (same results either way)
THREADED_MIN_ATOMS = 8000


def _use_threads(requested: int) -> int:
    """Set numba's thread count for this run: `requested`, capped by numba's pool size."""
    threads = max(1, min(int(requested), numba.config.NUMBA_NUM_THREADS))
    if threads > 1:
        numba.set_num_threads(threads)
    return threads


# ---- setup and reneighbouring -------------------------------------------------------------

def _setup(system: System, run_state: RunState, stats: RunStats) -> None:
    st = system.state
    dom = system.domain
    hooks = run_state.hooks
    run_state.in_setup = True
    # kernels: rebuilt when the law or the material table changed
    if system.pair is not None:
        token = (system.pair, id(system.materials), fast_mode())
        if run_state.pair_token != token:
            run_state.pair_kernel = make_pair_kernel(system.pair, system.materials)
            run_state.pair_token = token
            if getattr(run_state.pair_kernel, "fast", False):
                run_state.emit(["pyliggghts: -mode fast: fastmath contact kernels (results differ from "
                                "the exact mode and from LIGGGHTS in the last digits)"])
    else:
        run_state.pair_kernel, run_state.pair_token = None, None
    if system.pair is not None:
        run_state.contact_distance_factor = max(run_state.contact_distance_factor,
                                                contact_distance_factor(system.pair, system.materials))
    hsize = run_state.pair_kernel.history_size if run_state.pair_kernel is not None else 0
    # 1. save the histories of the previous run (keyed by tags, so changes between runs are harmless)
    if run_state.list_tags is not None and run_state.first is not None:
        run_state.store = save_pair_history_by_atom(run_state.first, run_state.neighbors, run_state.history,
                                                    run_state.touch, run_state.list_tags, run_state.list_nlocal)
    run_state.list_tags = None
    if run_state.store is None or run_state.store[2].shape[1] != hsize:
        run_state.store = empty_store(hsize)
    # the box of shrink-wrapped boundaries grows from the box the deck made
    if run_state.box0 is None or run_state.box_set is None or not (
            np.array_equal(run_state.box_set[0], dom.lo) and np.array_equal(run_state.box_set[1], dom.hi)):
        run_state.box0 = (np.array(dom.lo, float), np.array(dom.hi, float))
    # the fixes' setup: the walls of this run are those the setup hooks create
    run_state.previous_walls, run_state.walls = run_state.walls, {}
    run_state.per_atom = {}  # the fixes of this run register their per-atom data again
    for fix in hooks.setup:
        fix.setup(system, run_state)
    run_state.previous_walls = {}
    # neighbour cutoff from the current radii and the particles fixes will insert (LIGGGHTS's init)
    nb = system.neighbor
    run_state.cutneighmax = neighbor_cutoff(st.radius, st.type, system.n_types, nb.skin, hooks.templates,
                                            run_state.contact_distance_factor)
    if st.n and not np.isfinite(st.x).all():
        bad = np.nonzero(~np.isfinite(st.x).all(axis=1))[0]
        raise RunError(system.step, "non-finite position", st.tag[bad[:10]])
    run_state.first = None  # the history of the previous list is already in run_state.store
    _reneighbor(system, run_state, stats, setup=True)
    run_state.builds = run_state.dangerous = 0
    _post_neighbor(system, run_state)
    _pre_force(system, run_state)
    _compute_forces(system, run_state, timings=stats.timings)
    _check_forces(system, run_state, system.step)
    run_state.in_setup = False


def _apply_order(system: System, run_state: RunState, order: np.ndarray) -> None:
    """Reorder (or select) the atoms and every per-atom engine array with them."""
    n_old = system.state.n
    system.state.take(order)
    run_state.follow_order(order, n_old)


def _post_neighbor(system: System, run_state: RunState) -> None:
    for fix in run_state.hooks.post_neighbor:
        fix.post_neighbor(system, run_state)


def _reneighbor(system: System, run_state: RunState, stats: RunStats, *, setup: bool) -> None:
    st = system.state
    dom = system.domain
    t0 = time.perf_counter()
    # save the histories of touching pairs, keyed by tags
    if run_state.first is not None:
        a = st.arrays
        ntotal = st.n + run_state.nghost
        # the by-atom store indexes the old list in place (no copy of the histories); nothing
        # may write into the old list until the new one is restored from it
        run_state.store = save_pair_history_by_atom(run_state.first, run_state.neighbors, run_state.history,
                                                    run_state.touch, a["tag"][:ntotal], st.n)
    run_state.first = run_state.neighbors = run_state.history = run_state.touch = run_state.chunk_plan = None
    t1 = time.perf_counter()
    stats.timings["neigh"] += t1 - t0
    # pre_exchange (insertion: new atoms are appended; the ghost slots are rebuilt below)
    if not setup:
        for fix in run_state.hooks.pre_exchange:
            fix.pre_exchange(system, run_state)
    t1 = time.perf_counter()
    a = st.arrays
    periodic = np.array(dom.periodic, dtype=np.bool_)
    if periodic.any():
        wrap_positions(a["x"], a["image"], st.n, dom.lo.astype(float), dom.hi.astype(float), periodic)
    if dom.shrink_wrapped:
        _shrink_wrap(system, run_state)
    lo = np.ascontiguousarray(dom.lo, dtype=float)
    hi = np.ascontiguousarray(dom.hi, dtype=float)
    # lost atoms
    order, lost = lost_atom_order(a["x"], st.n, lo, hi)
    if len(lost):
        tags = tuple(int(t) for t in st.tag[lost])
        stats.lost.append((system.step, tags))
        n0 = st.n
        _apply_order(system, run_state, order)
        if system.lost == "error":
            raise RunError(system.step, f"Lost atoms: original {n0} current {st.n}", tags)
    # spatial sort: at every setup, during a run at the first rebuild at/after nextsort
    srt = system.sort
    if srt.every > 0 and (setup or system.step >= run_state.nextsort):
        binsize = srt.binsize if srt.binsize > 0.0 else 0.5 * run_state.cutneighmax
        if binsize > 0.0 and st.n:
            order = spatial_sort_order(st.arrays["x"], st.n, lo, hi, binsize, system.dimension)
            if len(order):
                _apply_order(system, run_state, order)
        run_state.nextsort = (system.step // srt.every) * srt.every + srt.every
    # ghosts
    n = st.n
    run_state.frozen = np.zeros(n, np.uint8)
    frozen_groups = run_state.hooks.frozen_groups
    if frozen_groups:
        run_state.frozen = group_flags(st.mask, [system.group_bit(g) for g in frozen_groups])
    if periodic.any():
        half_slab = 0.5 * run_state.cutneighmax + 0.5 * system.neighbor.skin
        owner, shift = find_ghosts(st.arrays["x"], st.arrays["radius"], n, lo, hi, periodic, half_slab)
    else:
        owner, shift = np.empty(0, np.int64), np.empty((0, 3), np.int64)
    run_state.ghost_owner, run_state.ghost_shift = owner, shift
    ntotal = n + len(owner)
    st.reserve(ntotal)
    frozen = np.zeros(ntotal, np.uint8)
    frozen[:n] = run_state.frozen
    run_state.frozen = frozen
    a = st.arrays
    fill_ghosts(a["x"], a["v"], a["omega"], a["radius"], a["rmass"], a["type"], a["tag"], run_state.frozen,
                n, owner, shift, lo, hi)
    t2 = time.perf_counter()
    stats.timings["comm"] += t2 - t1
    # the list, with histories restored for overlapping pairs
    nb = system.neighbor
    binsize = nb.binsize if nb.binsize > 0.0 else 0.5 * run_state.cutneighmax
    nbin, width, bininv = neighbor_bin_grid(lo, hi, binsize, system.dimension)
    run_state.bin_grid = (np.array(lo, float), np.array(hi, float), nbin, bininv)
    stencil = make_stencil(width, run_state.cutneighmax, system.dimension)
    x_all = a["x"][:ntotal]
    first, neighbors, nbins = build_half_list(x_all, a["radius"][:ntotal], n, ntotal, lo, hi, nbin,
                                              bininv, stencil, nb.skin, _MAX_BINS,
                                              run_state.contact_distance_factor)
    if nbins < 0:
        far = np.argmax(np.abs(st.x - 0.5 * (lo + hi)).max(axis=1)) if n else 0
        raise RunError(system.step, "too many neighbour bins: a particle is far outside the box",
                       [st.tag[far]] if n else [])
    for fix in run_state.hooks.exclusions:  # pairs a fix keeps out of the list (inside one clump)
        first, neighbors = fix.exclude_pairs(system, run_state, first, neighbors, n)
    if run_state.store is None:  # the previous build failed part-way
        run_state.store = empty_store(run_state.pair_kernel.history_size if run_state.pair_kernel is not None else 0)
    hsize = run_state.store[2].shape[1]
    history = np.zeros((len(neighbors), hsize))
    touch = np.zeros(len(neighbors), np.uint8)
    restore_from_store(first, neighbors, x_all, a["radius"][:ntotal], a["tag"][:ntotal], n,
                       run_state.store, history, touch,
                       run_state.pair_kernel.history_signs if run_state.pair_kernel is not None else np.ones(hsize),
                       run_state.contact_distance_factor)
    run_state.store = None  # releases the old list
    run_state.first, run_state.neighbors, run_state.history, run_state.touch = first, neighbors, history, touch
    # threads only pay off with enough atoms: every parallel loop costs a start-up, and on a
    # busy machine a descheduled thread stalls each one (milliseconds a step on small decks)
    threaded_now = (run_state.threads > 1 and n >= THREADED_MIN_ATOMS
                    and not getattr(run_state.pair_kernel, "bridge", False))  # bridges: serial pair loop
    ops = _THREADED if threaded_now else _SERIAL
    if run_state.threads > 1 and (setup or ops is not run_state.ops):  # say whether -threads N is in effect
        run_state.emit([f"pyliggghts: {run_state.threads} threads for {n} atoms" if threaded_now else
                        f"pyliggghts: {n} atoms < {THREADED_MIN_ATOMS}: serial loops despite -threads "
                        f"{run_state.threads} (same results)"])
    run_state.ops = ops
    run_state.chunk_plan = None
    if threaded_now and run_state.pair_kernel is not None:
        run_state.chunk_plan = run_state.pair_kernel.plan_threads(first, neighbors, n, run_state.threads)
    run_state.xhold = np.array(a["x"][:n])
    run_state.rhold = np.array(a["radius"][:n])
    run_state.box_hold = (lo.copy(), hi.copy())
    run_state.ago = 0
    stats.timings["neigh"] += time.perf_counter() - t2


def _shrink_wrap(system: System, run_state: RunState) -> None:
    """Box of `s`/`m` boundaries from the extents of the atoms and the mesh nodes ± 1e-4 of the
    initial box length; an `m` bound never moves inside the initial box."""
    dom = system.domain
    st = system.state
    lo0, hi0 = run_state.box0
    small = _SHRINK_SMALL * (hi0 - lo0)
    lo = np.array(dom.lo, float)
    hi = np.array(dom.hi, float)
    # the extent of the atoms and of every mesh's nodes (3.8's FixMesh::box_extent)
    extents = [(st.x[:st.n].min(axis=0), st.x[:st.n].max(axis=0))] if st.n else []
    extents += [(m.nodes.min(axis=(0, 1)), m.nodes.max(axis=(0, 1))) for m in system.meshes.values() if m.n]
    if extents:
        xmin = np.min([e[0] for e in extents], axis=0)
        xmax = np.max([e[1] for e in extents], axis=0)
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
    run_state.box_set = (lo.copy(), hi.copy())


def _box_trigger_sq(system: System, run_state: RunState) -> float:
    """Trigger² when the box can change: δ = 0.5·(skin − (|Δlo| + |Δhi|)) since the last build."""
    delta = _box_trigger_delta(system, run_state)
    return delta * delta


def _box_trigger_delta(system: System, run_state: RunState) -> float:
    lo_hold, hi_hold = run_state.box_hold
    dlo = np.asarray(system.domain.lo, float) - lo_hold
    dhi = np.asarray(system.domain.hi, float) - hi_hold
    d1 = math.sqrt(dlo[0] * dlo[0] + dlo[1] * dlo[1] + dlo[2] * dlo[2])
    d2 = math.sqrt(dhi[0] * dhi[0] + dhi[1] * dhi[1] + dhi[2] * dhi[2])
    return 0.5 * (system.neighbor.skin - (d1 + d2))


def _pre_force(system: System, run_state: RunState) -> None:
    """Fixes acting between the neighbour decision and the forces; ghosts take their changes."""
    fixes = run_state.hooks.pre_force
    if not fixes:
        return
    for fix in fixes:
        fix.pre_force(system, run_state)
    _refresh_ghosts(system, run_state, full=True)


def _refresh_ghosts(system: System, run_state: RunState, *, full: bool) -> None:
    if not run_state.nghost:
        return
    st = system.state
    a = st.arrays
    lo = np.ascontiguousarray(run_state.box_hold[0])
    hi = np.ascontiguousarray(run_state.box_hold[1])
    if full:
        st.reserve(st.n + run_state.nghost)
        a = st.arrays
        fill_ghosts(a["x"], a["v"], a["omega"], a["radius"], a["rmass"], a["type"], a["tag"],
                    run_state.frozen, st.n, run_state.ghost_owner, run_state.ghost_shift, lo, hi)
    else:
        update_ghosts(a["x"], a["v"], a["omega"], st.n, run_state.ghost_owner, run_state.ghost_shift, lo, hi)


# ---- forces -------------------------------------------------------------------------------

def _compute_forces(system: System, run_state: RunState, *, timings: dict) -> None:
    """Zero f and τ, the pair forces, then the post_force hooks in deck order (in the setup
    the histories are used but not advanced)."""
    st = system.state
    n = st.n
    ntotal = n + run_state.nghost
    a = st.arrays
    f = a["f"][:ntotal]
    torque = a["torque"][:ntotal]
    ops = run_state.ops
    if ops.zero_forces is not None:
        ops.zero_forces(f, torque, n)
    else:
        f[:n] = 0.0
        torque[:n] = 0.0
    if run_state.pair_kernel is not None:
        t0 = time.perf_counter()
        # the kernel only sets touch flags: a pair that touched once since the last rebuild stays
        # flagged (and its history is saved) even after it separated, as in LIGGGHTS (resetting
        # the flag on separation breaks the 250-sphere demo deck at step 9755)
        args = (a["x"][:ntotal], a["v"][:ntotal], a["omega"][:ntotal], a["radius"][:ntotal],
                a["rmass"][:ntotal], a["type"][:ntotal], run_state.frozen, n, run_state.first,
                run_state.neighbors, run_state.history, run_state.touch, system.dt, not run_state.in_setup,
                f, torque)
        if run_state.virial_due is not None and run_state.virial_due(system.step):
            _tally_pair_virial(system, run_state, args)
        if getattr(run_state.pair_kernel, "bridge", False):
            liquid = _ghosted(a[LIQUID_CONTENT], n, run_state)
            if run_state.in_setup:  # no communication yet: each ghost slot keeps its last value
                stale = run_state.ghost_liquid[: run_state.nghost]
                liquid[n:] = 0.0
                liquid[n:n + len(stale)] = stale
            run_state.pair_kernel.compute_bridge(*args, liquid, a[LIQUID_FLUX], run_state.contact_distance_factor)
            if not run_state.in_setup:
                run_state.ghost_liquid = liquid[n:].copy()
            if run_state.nghost:  # the model's limit may have lowered owned contents
                a[LIQUID_CONTENT][:n] = liquid[:n]
        elif run_state.chunk_plan is not None:  # same additions in the same order: bit-identical
            run_state.pair_kernel.compute_threaded(*args, run_state.chunk_plan)
        else:
            run_state.pair_kernel.compute(*args)
        timings["pair"] += time.perf_counter() - t0
    run_state.owned = None  # sliced again for this evaluation's fixes (owned_arrays)
    for fix in run_state.hooks.post_force:
        fix.post_force(system, run_state)


def _ghosted(values: np.ndarray, n: int, run_state: RunState) -> np.ndarray:
    """A per-atom property for the owned atoms and their ghosts (which carry their owner's)."""
    if run_state.nghost:
        return np.concatenate([values[:n], values[run_state.ghost_owner]])
    return values[:n]


def _tally_pair_virial(system: System, run_state: RunState, args: tuple) -> None:
    """The per-atom pair virial of the evaluation about to run (same inputs, before they
    change), kept with its step for compute stress/atom."""
    from pyliggghts.engine.contact_pass import pair_virial

    run_state.pair_virial = (system.step, pair_virial(run_state.pair_kernel, args[:7], args[7], args[8], args[9],
                                                      args[10], args[12], args[13]))


def _check_forces(system: System, run_state: RunState, step: int) -> None:
    st = system.state
    a = st.arrays
    ntotal = st.n + run_state.nghost
    if run_state.pair_kernel is not None:
        # the pair kernel found the first deep overlap while computing r² (same test, same order)
        out = (run_state.ops.nonfinite_scan(a["f"], a["torque"], st.n), *run_state.pair_kernel.overlap_pair)
    else:
        out = fx.blowup_scan(a["x"][:ntotal], a["f"], a["torque"], a["radius"][:ntotal], st.n,
                             run_state.first, run_state.neighbors)
    if out[0] >= 0:
        raise RunError(step, "non-finite force or torque", [st.tag[out[0]]])
    if out[1] >= 0:
        pair = _deep_overlap_outside_prescribed(system, run_state, (out[1], out[2]))
        if pair is not None:
            raise RunError(step, "overlap larger than the smaller particle radius", a["tag"][list(pair)])


def _deep_overlap_outside_prescribed(system: System, run_state: RunState, pair):
    """The first deeply overlapping pair none of whose atoms has its motion prescribed by a fix,
    or None. Such an overlap is made by the prescription (a stream inserting into the path of
    an atom), not by the integration blowing up; LIGGGHTS carries on, and so does the run."""
    st = system.state
    masks = [m for m in (fix.prescribed_atoms(system) for fix in system.fixes) if m is not None]
    if not masks:
        return pair
    skip = np.logical_or.reduce(masks)
    owner = run_state.ghost_owner
    if not (skip[pair[0]] or skip[pair[1] if pair[1] < st.n else owner[pair[1] - st.n]]):
        return pair
    a = st.arrays
    ntotal = st.n + run_state.nghost
    found = fx.deep_overlap_scan(a["x"][:ntotal], a["radius"][:ntotal], st.n, run_state.first,
                                 run_state.neighbors, owner, skip)
    return None if found[0] < 0 else (found[0], found[1])


def _output(on_step, step: int, timings: dict) -> None:
    if on_step is None:
        return
    t0 = time.perf_counter()
    on_step(step)
    timings["output"] += time.perf_counter() - t0


def _finish(system: System, run_state: RunState, stats: RunStats) -> None:
    """The run state's end of run (RunState.finish), then the counters of the log's summary."""
    run_state.finish(system.state)
    stats.natoms = system.state.n
    stats.neighbor_builds = run_state.builds
    stats.dangerous_builds = run_state.dangerous
    stats.n_neighbors = len(run_state.neighbors) if run_state.neighbors is not None else 0
    stats.n_ghosts = run_state.nghost
