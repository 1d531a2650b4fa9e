"""Spatial domain decomposition of a run (`mpirun -np P pyliggghts`, or P sub-domains in one
process over engine/comm.ThreadTransport), with dumps bit-identical to the one-process run.

How the trajectory stays the serial one:
- every owned atom carries its serial key, its position in the one-process atom order; the
  lost-atom deletion and the spatial sort renumber the keys exactly as they reorder the serial
  atoms (from the lost atoms, and from every atom's sort bin, gathered over the ranks);
- periodic images get key N + g, g their index in the serial image list (rebuilt on every
  rank from the atoms in the periodic slabs, gathered);
- a rank's pair list is built on its owned atoms and ghosts in key order, with bins on the
  global box: it is the serial list restricted to these atoms; only pairs with an owned atom
  are kept, so each owned atom gets its contributions in the serial order (ghost forces are
  discarded: newton off, no reverse communication);
- pair histories travel as the serial per-atom partner rows (history.save_pair_history): an
  atom changing rank takes its row, a ghost brings its row to the restore;
- global output (dumps, thermo) is written by rank 0 from the owned atoms of all ranks
  gathered in key order, so it is the serial state itself.

Step order (as engine/loop.py): initial_integrate → post_integrate → rebuild decision (each
rank's displacement check, reduced with MAX over the ranks) → on a rebuild: save the owned
atoms' history rows → wrap → shrink-wrap (global extents) → lost atoms (global keys) → sort
(if due) → exchange (atoms that left the sub-domain, with their history rows and wall
histories) → borders (ghosts and periodic images, with their rows) → build, restore;
otherwise forward communication of x, v, ω of the ghosts → forces → post_force →
final_integrate → end_of_step → output. Between runs every rank holds the whole serial state
again (gathered at the end of each run), so the deck's commands run unchanged on every rank.

Insertion events and fix adapt's steps run their fixes on the whole state, gathered on every
rank (one random stream, any variable), and each rank keeps its own atoms' results. Decks
outside what this covers (insert/stream, multisphere, meshes, most fixes, `run N pre no`)
stop with a "not supported under mpirun yet" error before the first step.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from pyliggghts.engine import fixes as builtin
from pyliggghts.engine.comm import CommAborted
from pyliggghts.engine.decompose_kernels import first_outside_dim, keys_after_loss
from pyliggghts.engine.errors import RunError
from pyliggghts.engine.fix import FixHooks
from pyliggghts.engine.history import empty_store, restore_pair_history, save_pair_history
from pyliggghts.engine.integrate import inertia_factor
from pyliggghts.engine.loop import _MAX_BINS, _SERIAL, RunStats, make_pair_kernel
from pyliggghts.engine.neighbor import (build_half_list, make_stencil, neighbor_bin_grid, neighbor_cutoff,
                                        radius_aware_exceeds)
from pyliggghts.engine.periodic import find_ghosts, wrap_positions
from pyliggghts.engine.sort import lost_atom_order, sort_bin_grid, spatial_sort_order
from pyliggghts.engine.state import ParticleState, group_flags

_SHRINK_SMALL = 1.0e-4  # as engine/loop.py
# ghosts are taken a little beyond the neighbour cutoff: an extra ghost changes nothing, a
# missing one would
_GHOST_MARGIN = 1.01

# the fixes a decomposed run carries out (each acts on owned atoms only, or holds no state)
SUPPORTED_FIXES = (builtin.NveSphereFix, builtin.GravityFix, builtin.WallGranFix, builtin.FreezeFix,
                   builtin.ViscousFix, builtin.WallReflectFix, builtin.InertFix)


class NotDecomposable(RunError):
    """A deck feature the decomposition does not carry yet (raised before the first step)."""


# ---- the brick of sub-domains ---------------------------------------------------------------

def factor_grid(nprocs: int, lengths, dimension: int = 3, fixed=(0, 0, 0)) -> tuple[int, int, int]:
    """LAMMPS's default processor grid: of all Px·Py·Pz = nprocs (Pz = 1 in 2d; a nonzero
    `fixed[k]` from `processors` pins P_k) the one with the least sub-domain surface
    Lx·Ly/(Px·Py) + Ly·Lz/(Py·Pz) + Lx·Lz/(Px·Pz); the first found on a tie (Px, then Py, rising)."""
    lx, ly, lz = (float(v) for v in lengths)
    best, best_area = None, math.inf
    for px in range(1, nprocs + 1):
        if nprocs % px or (fixed[0] and px != fixed[0]):
            continue
        for py in range(1, nprocs // px + 1):
            if (nprocs // px) % py or (fixed[1] and py != fixed[1]):
                continue
            pz = nprocs // px // py
            if (fixed[2] and pz != fixed[2]) or (dimension == 2 and pz != 1):
                continue
            area = lx * ly / (px * py) + ly * lz / (py * pz) + lx * lz / (px * pz)
            if area < best_area:
                best, best_area = (px, py, pz), area
    if best is None:
        raise ValueError(f"no processor grid of {nprocs} ranks fits processors "
                         f"{' '.join(str(p) if p else '*' for p in fixed)}")
    return best


@dataclass
class Brick:
    """Sub-domains as a Px×Py×Pz brick; rank = (iz·Py + iy)·Px + ix. Cuts are fractions of the
    current box per axis (interior ones, rising), so a shrink-wrapped box moves them along."""

    grid: tuple[int, int, int]
    fractions: tuple[np.ndarray, np.ndarray, np.ndarray]

    @classmethod
    def uniform(cls, grid) -> Brick:
        return cls(tuple(grid), tuple(np.arange(1, p) / p for p in grid))

    def coords(self, rank: int) -> tuple[int, int, int]:
        px, py, _ = self.grid
        return rank % px, (rank // px) % py, rank // (px * py)

    def cuts(self, lo, hi, k: int) -> np.ndarray:
        return lo[k] + self.fractions[k] * (hi[k] - lo[k])

    def sub_box(self, rank: int, lo, hi) -> tuple[np.ndarray, np.ndarray]:
        c = self.coords(rank)
        sublo = np.array(lo, float)
        subhi = np.array(hi, float)
        for k in range(3):
            cuts = self.cuts(lo, hi, k)
            if c[k] > 0:
                sublo[k] = cuts[c[k] - 1]
            if c[k] < self.grid[k] - 1:
                subhi[k] = cuts[c[k]]
        return sublo, subhi

    def rank_of(self, x: np.ndarray, lo, hi) -> np.ndarray:
        """int64[n]: the sub-domain holding each position (x ≥ a cut lies above it)."""
        idx = [np.searchsorted(self.cuts(lo, hi, k), x[:, k], side="right") for k in range(3)]
        px, py, _ = self.grid
        return ((idx[2] * py + idx[1]) * px + idx[0]).astype(np.int64)


# ---- pair-history rows keyed by tag ---------------------------------------------------------

@dataclass
class Rows:
    """Per-atom partner rows of the pair-history store (history.save_pair_history) for a set
    of atoms: row q belongs to tags[q] (rising, unique) and holds partner[start[q]:start[q+1]]."""

    tags: np.ndarray
    start: np.ndarray
    partner: np.ndarray
    values: np.ndarray

    @classmethod
    def empty(cls, size: int) -> Rows:
        return cls(np.empty(0, np.int64), np.zeros(1, np.int64), np.empty(0, np.int64), np.empty((0, size)))

    @classmethod
    def from_store(cls, row_start, partner, values, tags) -> Rows:
        """The nonempty rows of `tags` from a tag-keyed store."""
        tags = np.unique(np.asarray(tags, np.int64))
        tags = tags[tags < len(row_start) - 1]
        lo, hi = row_start[tags], row_start[tags + 1]
        keep = hi > lo
        return _gather_rows(tags[keep], lo[keep], hi[keep], partner, values)

    def select(self, tags) -> Rows:
        pos = _hits(self.tags, tags)
        return _gather_rows(self.tags[pos], self.start[pos], self.start[pos + 1], self.partner, self.values)

    def drop(self, tags) -> Rows:
        keep = np.ones(len(self.tags), bool)
        keep[_hits(self.tags, tags)] = False
        pos = np.flatnonzero(keep)
        return _gather_rows(self.tags[pos], self.start[pos], self.start[pos + 1], self.partner, self.values)

    @staticmethod
    def merge(parts: list[Rows], size: int) -> Rows:
        """One row per tag (the first part holding a tag wins: copies of a row are equal)."""
        parts = [p for p in parts if len(p.tags)]
        if not parts:
            return Rows.empty(size)
        tags = np.concatenate([p.tags for p in parts])
        src = np.concatenate([np.full(len(p.tags), k) for k, p in enumerate(parts)])
        row = np.concatenate([np.arange(len(p.tags)) for p in parts])
        utags, first = np.unique(tags, return_index=True)
        lo = np.empty(len(utags), np.int64)
        hi = np.empty(len(utags), np.int64)
        offsets = np.cumsum([0] + [len(p.partner) for p in parts])
        for q, f in enumerate(first):
            p = parts[src[f]]
            lo[q] = offsets[src[f]] + p.start[row[f]]
            hi[q] = offsets[src[f]] + p.start[row[f] + 1]
        partner = np.concatenate([p.partner for p in parts])
        values = np.concatenate([p.values for p in parts])
        return _gather_rows(utags, lo, hi, partner, values)

    def to_store(self, max_tag: int) -> tuple:
        """The tag-keyed store (row_start: int64[max_tag + 2], partner, values)."""
        counts = np.zeros(max_tag + 2, np.int64)
        inside = self.tags <= max_tag
        counts[self.tags[inside] + 1] = np.diff(self.start)[inside]
        row_start = np.cumsum(counts)
        if inside.all():
            return row_start, self.partner, self.values
        sub = _gather_rows(self.tags[inside], self.start[:-1][inside], self.start[1:][inside], self.partner,
                           self.values)
        return row_start, sub.partner, sub.values


def _hits(sorted_tags: np.ndarray, tags) -> np.ndarray:
    tags = np.asarray(tags, np.int64)
    if not len(sorted_tags) or not len(tags):
        return np.empty(0, np.int64)
    pos = np.minimum(np.searchsorted(sorted_tags, tags), len(sorted_tags) - 1)
    return np.unique(pos[sorted_tags[pos] == tags])


def _gather_rows(tags, lo, hi, partner, values) -> Rows:
    counts = (hi - lo).astype(np.int64)
    start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    idx = np.repeat(lo - start[:-1], counts) + np.arange(start[-1])
    return Rows(np.asarray(tags, np.int64), start, partner[idx], values[idx])


# ---- the decomposed run -----------------------------------------------------------------------

@dataclass
class SubDomain:
    """One rank's atoms between two rebuilds: the owned atoms (keys rising) at 0..n-1 of the
    ParticleState, the ghosts after them, and the view in which the pair kernel sees them."""

    natoms: int = 0  # atoms in the whole system (the serial N)
    keys: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))  # owned atoms' serial keys
    ghost_keys: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    ghost_source: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))  # owner key of each ghost
    rows: Rows | None = None  # pair-history rows of the owned atoms (at a rebuild)
    # forward communication: to rank d, the local atoms send_atoms[d] shifted by send_shift[d]
    send_atoms: list = field(default_factory=list)
    send_shift: list = field(default_factory=list)
    n_images: int = 0  # periodic images in the whole system
    view: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))  # local index of each view slot
    n_real: int = 0  # view slots of real atoms (owned or ghost): keys < natoms
    owned_view: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))  # view slots of owned atoms
    radius: np.ndarray | None = None  # the view's constant columns since the build
    rmass: np.ndarray | None = None
    type_: np.ndarray | None = None
    frozen: np.ndarray | None = None
    tag: np.ndarray | None = None
    comm_bytes: int = 0  # forward-communication payload sent by this rank in this run
    comm_seconds: float = 0.0


class DecomposedRun:
    """The engine's run (interp's `engine_run`) over `transport`'s ranks; `grid`: a fixed
    processor grid (the deck's `processors` otherwise, else LAMMPS's default); `fractions`: cut
    fractions per axis (uneven cuts for tests; default uniform)."""

    def __init__(self, transport, grid=None, fractions=None):
        self.transport = transport
        self.grid = grid
        self.fractions = fractions
        self.brick: Brick | None = None
        self.sub = SubDomain()
        self.last_comm = (0.0, 0)  # (seconds, bytes) of forward communication in the last run

    @property
    def rank(self) -> int:
        return self.transport.rank

    @property
    def quiet(self) -> bool:
        """Ranks above 0 write no output (rank 0 writes the gathered serial state)."""
        return self.transport.rank > 0

    def __call__(self, system, nsteps: int, *, pre: bool = True, on_step=None) -> RunStats:
        refuse_unsupported(system, pre)  # every rank alike, before any communication
        try:
            return self._run(system, nsteps, pre, on_step)
        except CommAborted:
            raise
        except BaseException as exc:
            # one rank failed (a blow-up seen by its atoms only): say so, then stop them all
            print(f"pyliggghts rank {self.rank}: run stopped at step {system.step}: {exc}", file=sys.stderr,
                  flush=True)
            self.transport.abort()
            raise

    # ---- the run -------------------------------------------------------------------------
    def _run(self, system, nsteps, pre, on_step) -> RunStats:
        t_start = time.perf_counter()
        stats = RunStats(nsteps=int(nsteps))
        timings = stats.timings
        st = system.state
        run_state = system.run_state
        hooks = FixHooks.for_fixes(system.fixes)
        run_state.valid = False
        run_state.threads = 1
        run_state.hooks = hooks
        run_state.group_bits = {name: np.int32(1 << bit) for name, bit in system.groups.items()}
        run_state.inertia = inertia_factor(system.dimension)
        nb = system.neighbor
        run_state.drift_limit = (0.5 * nb.skin) * (0.5 * nb.skin) if nb.skin > 0.0 else math.inf
        run_state.in_setup = False
        run_state.ops = _SERIAL
        self.sub = SubDomain()
        self._setup(system, run_state, stats)
        self._output(system, on_step, timings)
        t_loop = time.perf_counter()
        stats.setup_time = t_loop - t_start
        for key in timings:
            timings[key] = 0.0
        self.sub.comm_seconds, self.sub.comm_bytes = 0.0, 0
        triggersq = 0.25 * nb.skin * nb.skin
        report = run_state.report
        lost_events = len(stats.lost)
        for _ in range(int(nsteps)):
            system.step += 1
            step = system.step
            report[:] = -1
            for fix in hooks.initial_integrate:
                fix.initial_integrate(system, run_state)
            for fix in hooks.post_integrate:
                fix.post_integrate(system, run_state)
            if report[0] >= 0:
                raise RunError(step, "non-finite position or velocity", [st.tag[report[0]]])
            if report[1] >= 0:
                raise RunError(step, f"a particle moved more than half the neighbour skin "
                                     f"({0.5 * nb.skin:g}) in one step", [st.tag[report[1]]])
            t0 = time.perf_counter()
            # a fix's event (insertion) forces a rebuild before `ago` is counted
            forced = any(fix.forces_reneighbor(step) for fix in hooks.reneighbor)
            if not forced:
                run_state.ago += 1
            decide = not forced and run_state.ago >= nb.delay and run_state.ago % nb.every == 0
            mine = False
            if decide and nb.check:
                deltasq = triggersq
                boxcheck = system.domain.shrink_wrapped
                if boxcheck:
                    deltasq = _box_trigger_sq(system, run_state)
                if hooks.varies_radius:
                    delta = math.sqrt(deltasq) if not boxcheck else _box_trigger_delta(system, run_state)
                    mine = bool(radius_aware_exceeds(st.arrays["x"], run_state.xhold, st.arrays["radius"],
                                                     run_state.rhold, st.n, delta, deltasq))
                else:
                    mine = bool(run_state.ops.displacement_exceeds(st.arrays["x"], run_state.xhold, st.n,
                                                                   deltasq))
            # one collective a step: the rebuild decision (MAX over the ranks), rank 0's word
            # on whether this step writes output, and the ghosts' forward communication (used
            # unless the step rebuilds)
            t1 = time.perf_counter()
            due0 = self._output_due(on_step, step)
            got = self.transport.alltoall([(mine, due0, buf) for buf in self._forward_parcels(system)])
            self.sub.comm_seconds += time.perf_counter() - t1
            rebuild = forced or (decide and (not nb.check or any(g[0] for g in got)))
            output_due = got[0][1]
            if decide and nb.check and rebuild and run_state.ago == max(nb.every, nb.delay):
                run_state.dangerous += 1
            timings["neigh"] += time.perf_counter() - t0
            if rebuild:
                self._reneighbor(system, run_state, stats, insert=forced)
                run_state.builds += 1
                self._post_neighbor(system, run_state)
            else:
                t0 = time.perf_counter()
                self._unpack_forward(system, [g[2] for g in got])
                timings["comm"] += time.perf_counter() - t0
            self._pre_force(system, run_state)
            self._forces(system, run_state, timings)
            for fix in hooks.final_integrate:
                fix.final_integrate(system, run_state)
            self._check_forces(system, run_state, step)
            for fix in hooks.end_of_step:
                fix.end_of_step(system, run_state)
            self._output(system, on_step, timings, due=output_due or len(stats.lost) != lost_events)
            lost_events = len(stats.lost)
        self._finish(system, run_state, stats)
        stats.loop_time = time.perf_counter() - t_loop
        timings["other"] = max(0.0, stats.loop_time - sum(v for k, v in timings.items() if k != "other"))
        self.last_comm = (self.sub.comm_seconds, self.sub.comm_bytes)
        return stats

    def _setup(self, system, run_state, stats) -> None:
        """The serial setup on the whole state every rank holds (kernels, fix setups, wrap,
        shrink-wrap, lost atoms, sort), then each rank keeps its sub-domain's atoms."""
        st = system.state
        dom = system.domain
        hooks = run_state.hooks
        run_state.in_setup = True
        if system.pair is not None:
            token = (system.pair, id(system.materials))
            if run_state.pair_token != token:
                run_state.pair_kernel = make_pair_kernel(system.pair, system.materials)
                run_state.pair_token = token
        else:
            run_state.pair_kernel, run_state.pair_token = None, None
        hsize = run_state.pair_kernel.history_size if run_state.pair_kernel is not None else 0
        signs = run_state.pair_kernel.history_signs if run_state.pair_kernel is not None else np.ones(hsize)
        if run_state.list_tags is not None and run_state.first is not None:
            run_state.store = save_pair_history(run_state.first, run_state.neighbors, run_state.history,
                                                run_state.touch, run_state.list_tags, run_state.list_nlocal, signs)
        run_state.list_tags = None
        if run_state.store is None or len(run_state.store) != 3 or run_state.store[2].shape[1] != hsize:
            run_state.store = empty_store(hsize)
        if run_state.box0 is None or run_state.box_set is None or not (
                np.array_equal(run_state.box_set[0], dom.lo) and np.array_equal(run_state.box_set[1], dom.hi)):
            run_state.box0 = (np.array(dom.lo, float), np.array(dom.hi, float))
        run_state.previous_walls, run_state.walls = run_state.walls, {}
        run_state.per_atom = {}
        for fix in hooks.setup:
            fix.setup(system, run_state)
        run_state.previous_walls = {}
        nb = system.neighbor
        run_state.cutneighmax = neighbor_cutoff(st.radius, st.type, system.n_types, nb.skin, hooks.templates)
        if st.n and not np.isfinite(st.x).all():
            bad = np.nonzero(~np.isfinite(st.x).all(axis=1))[0]
            raise RunError(system.step, "non-finite position", st.tag[bad[:10]])
        run_state.first = None
        # the serial reneighbouring's ordering steps on the whole state
        a = st.arrays
        periodic = np.array(dom.periodic, dtype=np.bool_)
        if periodic.any():
            wrap_positions(a["x"], a["image"], st.n, dom.lo.astype(float), dom.hi.astype(float), periodic)
        if dom.shrink_wrapped:
            xmin, xmax = (st.x.min(axis=0), st.x.max(axis=0)) if st.n else (None, None)
            _shrink_wrap(system, run_state, xmin, xmax)
        lo = np.ascontiguousarray(dom.lo, dtype=float)
        hi = np.ascontiguousarray(dom.hi, dtype=float)
        order, lost = lost_atom_order(a["x"], st.n, lo, hi)
        if len(lost):
            tags = tuple(int(t) for t in st.tag[lost])
            stats.lost.append((system.step, tags))
            n0 = st.n
            _apply_order(system, run_state, order)
            if system.lost == "error":
                raise RunError(system.step, f"Lost atoms: original {n0} current {st.n}", tags)
        srt = system.sort
        if srt.every > 0:
            binsize = srt.binsize if srt.binsize > 0.0 else 0.5 * run_state.cutneighmax
            if binsize > 0.0 and st.n:
                order = spatial_sort_order(st.arrays["x"], st.n, lo, hi, binsize, system.dimension)
                if len(order):
                    _apply_order(system, run_state, order)
            run_state.nextsort = (system.step // srt.every) * srt.every + srt.every
        # this rank's atoms
        self.brick = self._make_brick(system)
        sub = self.sub
        sub.natoms = st.n
        st_store = run_state.store
        rows = Rows.from_store(*st_store, st.tag) if hsize and len(st_store[1]) else Rows.empty(hsize)
        mine = np.flatnonzero(self.brick.rank_of(st.x, lo, hi) == self.rank)
        _apply_order(system, run_state, mine)
        sub.keys = mine.astype(np.int64)
        sub.rows = rows.select(st.tag) if len(rows.tags) else Rows.empty(hsize)
        run_state.store = None
        self._borders(system, run_state, stats)
        self._build(system, run_state, stats)
        run_state.builds = run_state.dangerous = 0
        self._post_neighbor(system, run_state)
        self._pre_force(system, run_state)
        self._forces(system, run_state, stats.timings)
        self._check_forces(system, run_state, system.step)
        run_state.in_setup = False

    def _make_brick(self, system) -> Brick:
        size = self.transport.size
        if self.grid is not None:
            grid = tuple(self.grid)
        else:
            fixed = tuple(system.processors)
            grid = factor_grid(size, system.domain.hi - system.domain.lo, system.dimension, fixed)
        if grid[0] * grid[1] * grid[2] != size:
            raise NotDecomposable(system.step, f"processor grid {grid} does not match {size} ranks")
        if self.fractions is not None:
            return Brick(grid, tuple(np.asarray(f, float) for f in self.fractions))
        return Brick.uniform(grid)

    def _pre_force(self, system, run_state) -> None:
        """Fixes between the neighbour decision and the forces (fix adapt). On the steps one
        acts, every rank runs them on the gathered state (their variables may read any atom),
        keeps its owned atoms' new values and its ghosts' from their owners, as the serial
        loop's ghost refresh does."""
        fixes = run_state.hooks.pre_force
        if not fixes or not any(_acts_now(fix, system, run_state) for fix in fixes):
            return
        sub = self.sub
        local = system.state
        full = self._gather(system, root_only=False)
        system.state = full
        try:
            for fix in fixes:
                fix.pre_force(system, run_state)
        finally:
            system.state = local
        n = local.n
        ng = len(sub.ghost_keys)
        a = local.arrays
        for k, v in a.items():
            v[:n] = full.arrays[k][sub.keys]
        src = sub.ghost_source
        for k in ("radius", "rmass"):
            a[k][n: n + ng] = full.arrays[k][src]
        view = sub.view
        sub.radius = np.ascontiguousarray(a["radius"][view])
        sub.rmass = np.ascontiguousarray(a["rmass"][view])
        run_state.owned = None

    def _post_neighbor(self, system, run_state) -> None:
        for fix in run_state.hooks.post_neighbor:
            fix.post_neighbor(system, run_state)

    # ---- reneighbouring ------------------------------------------------------------------
    def _reneighbor(self, system, run_state, stats, *, insert: bool) -> None:
        st = system.state
        dom = system.domain
        sub = self.sub
        t0 = time.perf_counter()
        sub.rows = self._owned_rows(system, run_state)
        run_state.first = run_state.neighbors = run_state.history = run_state.touch = None
        if insert and run_state.hooks.pre_exchange:
            self._insert(system, run_state)
        a = st.arrays
        periodic = np.array(dom.periodic, dtype=np.bool_)
        if periodic.any():
            wrap_positions(a["x"], a["image"], st.n, dom.lo.astype(float), dom.hi.astype(float), periodic)
        if dom.shrink_wrapped:
            ext = self.transport.allgather((st.x.min(axis=0), st.x.max(axis=0)) if st.n else None)
            ext = [e for e in ext if e is not None]
            xmin = np.min([e[0] for e in ext], axis=0) if ext else None
            xmax = np.max([e[1] for e in ext], axis=0) if ext else None
            _shrink_wrap(system, run_state, xmin, xmax)
        lo = np.ascontiguousarray(dom.lo, dtype=float)
        hi = np.ascontiguousarray(dom.hi, dtype=float)
        self._lose_atoms(system, run_state, stats, lo, hi)
        srt = system.sort
        if srt.every > 0 and system.step >= run_state.nextsort:
            binsize = srt.binsize if srt.binsize > 0.0 else 0.5 * run_state.cutneighmax
            if binsize > 0.0 and sub.natoms:
                self._sort_keys(system, run_state, lo, hi, binsize)
            run_state.nextsort = (system.step // srt.every) * srt.every + srt.every
        self._exchange(system, run_state, lo, hi)
        stats.timings["comm"] += time.perf_counter() - t0
        self._borders(system, run_state, stats)
        self._build(system, run_state, stats)

    def _insert(self, system, run_state) -> None:
        """pre_exchange on an event step (insertion): every rank runs the fixes on the whole
        state, gathered, so one random stream draws the serial candidates against all atoms;
        each rank keeps the new atoms (keys N, N+1, ...) that fall in its sub-domain."""
        sub = self.sub
        local = system.state
        full = self._gather(system, root_only=False)
        system.state = full
        try:
            for fix in run_state.hooks.pre_exchange:
                fix.pre_exchange(system, run_state)
        finally:
            system.state = local
        added = full.n - sub.natoms
        if added <= 0:
            return
        dom = system.domain
        new = np.arange(sub.natoms, full.n)
        mine = new[self.brick.rank_of(full.x[sub.natoms:], dom.lo, dom.hi) == self.rank]
        if len(mine):
            start = local.n
            local.reserve(start + len(mine))
            for k, v in local.arrays.items():
                v[start: start + len(mine)] = full.arrays[k][mine]
            local.n += len(mine)
            sub.keys = np.concatenate([sub.keys, mine.astype(np.int64)])
        sub.natoms = full.n

    def _owned_rows(self, system, run_state) -> Rows:
        """The owned atoms' partner rows of the current list (complete: every pair of an owned
        atom is in this rank's list)."""
        kernel = run_state.pair_kernel
        hsize = kernel.history_size if kernel is not None else 0
        if run_state.first is None or kernel is None or not hsize:
            return Rows.empty(hsize)
        sub = self.sub
        store = save_pair_history(run_state.first, run_state.neighbors, run_state.history, run_state.touch,
                                  sub.tag, sub.n_real, kernel.history_signs)
        return Rows.from_store(*store, system.state.tag)

    def _lose_atoms(self, system, run_state, stats, lo, hi) -> None:
        """Atoms outside the box leave the run; the keys of the rest become the serial order's
        after its deletion (copy-last-into-hole, replayed on the keys of all ranks)."""
        st = system.state
        sub = self.sub
        dim = first_outside_dim(st.arrays["x"], st.n, lo, hi)
        out = np.flatnonzero(dim >= 0)
        gathered = self.transport.allgather((sub.keys[out], dim[out], st.tag[out].copy()))
        lost_key = np.concatenate([g[0] for g in gathered])
        if not len(lost_key):
            return
        lost_dim = np.concatenate([g[1] for g in gathered])
        lost_tag = np.concatenate([g[2] for g in gathered])
        new_key, removed = keys_after_loss(sub.natoms, lost_key, lost_dim)
        tag_of = dict(zip(lost_key.tolist(), lost_tag.tolist()))
        tags = tuple(int(tag_of[k]) for k in removed.tolist())
        stats.lost.append((system.step, tags))
        n0 = sub.natoms
        keep = np.flatnonzero(dim < 0)
        _apply_order(system, run_state, keep)
        sub.keys = new_key[sub.keys[keep]]
        sub.natoms -= len(lost_key)
        self._order_by_key(system, run_state)
        if system.lost == "error":
            raise RunError(system.step, f"Lost atoms: original {n0} current {sub.natoms}", tags)

    def _sort_keys(self, system, run_state, lo, hi, binsize) -> None:
        """The serial spatial sort on the keys: stable by sort bin, from every atom's bin."""
        st = system.state
        sub = self.sub
        nbin, bininv = sort_bin_grid(lo, hi, binsize, system.dimension)
        if nbin[0] * nbin[1] * nbin[2] == 1:
            return
        x = st.x
        idx = [np.clip(((x[:, k] - lo[k]) * bininv[k]).astype(np.int64), 0, nbin[k] - 1) for k in range(3)]
        linear = (idx[2] * nbin[1] + idx[1]) * nbin[0] + idx[0]
        gathered = self.transport.allgather((sub.keys, linear))
        bins = np.empty(sub.natoms, np.int64)
        for keys, lin in gathered:
            bins[keys] = lin
        order = np.argsort(bins, kind="stable")
        new_key = np.empty(sub.natoms, np.int64)
        new_key[order] = np.arange(sub.natoms)
        sub.keys = new_key[sub.keys]
        self._order_by_key(system, run_state)

    def _order_by_key(self, system, run_state) -> None:
        order = np.argsort(self.sub.keys, kind="stable")
        if not np.array_equal(order, np.arange(len(order))):
            _apply_order(system, run_state, order)
            self.sub.keys = self.sub.keys[order]

    def _exchange(self, system, run_state, lo, hi) -> None:
        """Atoms outside this rank's sub-domain go to the rank holding them, with every per-atom
        array, their pair-history rows and their wall histories."""
        st = system.state
        sub = self.sub
        size = self.transport.size
        dest = self.brick.rank_of(st.x, lo, hi) if st.n else np.empty(0, np.int64)
        leaving = dest != self.rank
        parcels = [None] * size
        for d in np.unique(dest[leaving]).tolist():
            idx = np.flatnonzero(dest == d)
            tags = st.tag[idx].copy()
            walls = {fid: _wall_rows(w, idx, st.tag) for fid, w in run_state.walls.items()}
            parcels[d] = (sub.keys[idx], {k: v[: st.n][idx].copy() for k, v in st.arrays.items()},
                          sub.rows.select(tags), walls)
        received = self.transport.alltoall(parcels)
        keep = np.flatnonzero(~leaving)
        if leaving.any():
            sub.rows = sub.rows.drop(st.tag[leaving])
            _apply_order(system, run_state, keep)
            sub.keys = sub.keys[keep]
        arrivals = [p for p in received if p is not None]
        if arrivals:
            count = sum(len(p[0]) for p in arrivals)
            st.reserve(st.n + count)
            for p in arrivals:
                m = len(p[0])
                for k, v in p[1].items():
                    st.arrays[k][st.n: st.n + m] = v
                st.n += m
            sub.keys = np.concatenate([sub.keys] + [p[0] for p in arrivals])
            hsize = sub.rows.values.shape[1]
            sub.rows = Rows.merge([sub.rows] + [p[2] for p in arrivals], hsize)
            for fid, wall in run_state.walls.items():
                parts = [p[3][fid] for p in arrivals if p[3].get(fid) is not None]
                if wall.pending is not None:
                    parts.insert(0, wall.pending)
                if parts:
                    wall.pending = (np.concatenate([t for t, _ in parts]), np.concatenate([r for _, r in parts]))
        self._order_by_key(system, run_state)

    def _borders(self, system, run_state, stats) -> None:
        """Ghosts: the periodic images of the serial image list and the atoms of other ranks
        within the neighbour cutoff of this sub-domain, each with its key (and, for real atoms,
        its pair-history rows for the restore)."""
        st = system.state
        dom = system.domain
        sub = self.sub
        size = self.transport.size
        lo = np.ascontiguousarray(dom.lo, dtype=float)
        hi = np.ascontiguousarray(dom.hi, dtype=float)
        n = st.n
        x = st.x
        periodic = np.array(dom.periodic, dtype=np.bool_)
        # the serial image list from the atoms in the periodic slabs (every rank alike)
        img_owner = np.empty(0, np.int64)
        img_shift = np.empty((0, 3), np.int64)
        sub.n_images = 0
        if periodic.any():
            half_slab = 0.5 * run_state.cutneighmax + 0.5 * system.neighbor.skin
            r = st.radius
            near = np.zeros(n, bool)
            for k in np.flatnonzero(periodic):
                near |= (x[:, k] <= (lo[k] + half_slab) + r) | (x[:, k] >= (hi[k] - half_slab) - r)
            cand = np.flatnonzero(near)
            gathered = self.transport.allgather((sub.keys[cand], x[cand].copy(), r[cand].copy()))
            ckeys = np.concatenate([g[0] for g in gathered])
            order = np.argsort(ckeys)
            ckeys = ckeys[order]
            cx = np.ascontiguousarray(np.concatenate([g[1] for g in gathered])[order])
            cr = np.ascontiguousarray(np.concatenate([g[2] for g in gathered])[order])
            owner, shift = find_ghosts(cx, cr, len(ckeys), lo, hi, periodic, half_slab)
            sub.n_images = len(owner)
            owner_key = ckeys[owner]
            local = np.searchsorted(sub.keys, owner_key)
            local = np.minimum(local, max(n - 1, 0))
            mine = (n > 0) & (sub.keys[local] == owner_key) if n else np.zeros(len(owner), bool)
            img_index = np.flatnonzero(mine)
            img_owner = local[img_index]
            img_shift = shift[img_index]
        else:
            img_index = np.empty(0, np.int64)
        # entities this rank can send: its atoms, then its atoms' images
        ent_local = np.concatenate([np.arange(n, dtype=np.int64), img_owner])
        ent_shift = np.concatenate([np.zeros((n, 3), np.int64), img_shift.reshape(-1, 3)])
        ent_key = np.concatenate([sub.keys, sub.natoms + img_index])
        length = hi - lo
        pos = x[ent_local].copy() if len(ent_local) else np.empty((0, 3))
        for k in range(3):
            s = ent_shift[:, k] != 0
            pos[s, k] = pos[s, k] + ent_shift[s, k] * length[k]
        # the serial list holds any pair within (R_i + R_j) + skin its stencil reaches: radii
        # grown since the setup (fix adapt) can reach beyond the setup's cutoff
        rmax = max(self.transport.allgather(float(st.radius.max()) if n else 0.0))
        cut = _GHOST_MARGIN * max(run_state.cutneighmax, 2.0 * rmax + system.neighbor.skin)
        parcels = []
        sub.send_atoms, sub.send_shift = [], []
        a = st.arrays
        for d in range(size):
            blo, bhi = self.brick.sub_box(d, lo, hi)
            inside = np.all((pos >= blo - cut) & (pos <= bhi + cut), axis=1)
            if d == self.rank:
                inside[:n] = False  # own atoms are not ghosts of themselves
            pick = np.flatnonzero(inside)
            sub.send_atoms.append(ent_local[pick])
            sub.send_shift.append(ent_shift[pick])
            if not len(pick):
                parcels.append(None)
                continue
            o = ent_local[pick]
            real = pick < n
            parcels.append((ent_key[pick], pos[pick], a["v"][o].copy(), a["omega"][o].copy(), a["radius"][o].copy(),
                            a["rmass"][o].copy(), a["type"][o].copy(), a["tag"][o].copy(), a["mask"][o].copy(),
                            sub.rows.select(a["tag"][o[real]]), sub.keys[o]))
        received = [p for p in self.transport.alltoall(parcels) if p is not None]
        ng = sum(len(p[0]) for p in received)
        st.reserve(n + ng)
        a = st.arrays
        g = n
        for p in received:
            m = len(p[0])
            sl = slice(g, g + m)
            a["x"][sl], a["v"][sl], a["omega"][sl] = p[1], p[2], p[3]
            a["radius"][sl], a["rmass"][sl], a["type"][sl], a["tag"][sl], a["mask"][sl] = p[4], p[5], p[6], p[7], p[8]
            g += m
        sub.ghost_keys = np.concatenate([p[0] for p in received]) if received else np.empty(0, np.int64)
        sub.ghost_source = np.concatenate([p[10] for p in received]) if received else np.empty(0, np.int64)
        hsize = sub.rows.values.shape[1]
        self._ghost_rows = Rows.merge([p[9] for p in received], hsize)
        run_state.ghost_owner = np.full(ng, -1, np.int64)
        run_state.ghost_shift = np.zeros((ng, 3), np.int64)
        frozen = np.zeros(n + ng, np.uint8)
        if run_state.hooks.frozen_groups:
            frozen[:] = group_flags(a["mask"][: n + ng], [system.group_bit(gr) for gr in run_state.hooks.frozen_groups])
        run_state.frozen = frozen
        run_state.box_hold = (lo.copy(), hi.copy())

    def _build(self, system, run_state, stats) -> None:
        """The serial list restricted to this rank's atoms: built on the view (owned atoms and
        ghosts in key order), kept where a pair has an owned atom; histories restored from the
        rows of the owned atoms and the real ghosts."""
        t0 = time.perf_counter()
        st = system.state
        sub = self.sub
        n = st.n
        ng = len(sub.ghost_keys)
        a = st.arrays
        keys = np.concatenate([sub.keys, sub.ghost_keys])
        view = np.argsort(keys, kind="stable")
        sub.view = view
        sub.n_real = int(np.count_nonzero(keys < sub.natoms))
        sub.owned_view = np.flatnonzero(view < n)
        sub.radius = np.ascontiguousarray(a["radius"][view])
        sub.rmass = np.ascontiguousarray(a["rmass"][view])
        sub.type_ = np.ascontiguousarray(a["type"][view])
        sub.tag = np.ascontiguousarray(a["tag"][view])
        sub.frozen = np.ascontiguousarray(run_state.frozen[view])
        lo, hi = run_state.box_hold
        nb = system.neighbor
        binsize = nb.binsize if nb.binsize > 0.0 else 0.5 * run_state.cutneighmax
        nbin, width, bininv = neighbor_bin_grid(lo, hi, binsize, system.dimension)
        run_state.bin_grid = (np.array(lo, float), np.array(hi, float), nbin, bininv)
        stencil = make_stencil(width, run_state.cutneighmax, system.dimension)
        xv = np.ascontiguousarray(a["x"][view])
        first, neighbors, nbins = build_half_list(xv, sub.radius, sub.n_real, n + ng, lo, hi, nbin, bininv,
                                                  stencil, nb.skin, _MAX_BINS)
        if nbins < 0:
            raise RunError(system.step, "too many neighbour bins: a particle is far outside the box",
                           [st.tag[0]] if n else [])
        owned = np.zeros(n + ng, bool)
        owned[sub.owned_view] = True
        row = np.repeat(np.arange(sub.n_real), np.diff(first))
        keep = owned[row] | owned[neighbors]
        neighbors = np.ascontiguousarray(neighbors[keep])
        first = np.concatenate([[0], np.cumsum(np.bincount(row[keep], minlength=sub.n_real))]).astype(np.int64)
        kernel = run_state.pair_kernel
        hsize = kernel.history_size if kernel is not None else 0
        history = np.zeros((len(neighbors), hsize))
        touch = np.zeros(len(neighbors), np.uint8)
        rows = Rows.merge([sub.rows, self._ghost_rows], hsize)
        if hsize and len(rows.tags):
            row_start, partner, values = rows.to_store(int(sub.tag.max(initial=0)))
            restore_pair_history(first, neighbors, xv, sub.radius, sub.tag, sub.n_real, row_start, partner,
                                 values, history, touch)
        sub.rows = None
        self._ghost_rows = None
        run_state.first, run_state.neighbors, run_state.history, run_state.touch = first, neighbors, history, touch
        run_state.chunk_plan = None
        run_state.xhold = np.array(a["x"][:n])
        run_state.rhold = np.array(a["radius"][:n])
        run_state.ago = 0
        stats.timings["neigh"] += time.perf_counter() - t0

    # ---- every step ------------------------------------------------------------------------
    def _forward_parcels(self, system) -> list:
        """Per rank d: x (images shifted), v, ω of the atoms d holds as ghosts, float64[m, 9]
        in the order of the borders (None when d holds none of them)."""
        st = system.state
        sub = self.sub
        a = st.arrays
        lo, hi = system.run_state.box_hold
        length = hi - lo
        parcels = []
        for atoms, shift in zip(sub.send_atoms, sub.send_shift):
            if not len(atoms):
                parcels.append(None)
                continue
            xs = a["x"][atoms].copy()
            for k in range(3):
                s = shift[:, k] != 0
                if s.any():
                    xs[s, k] = xs[s, k] + shift[s, k] * length[k]
            buf = np.concatenate([xs, a["v"][atoms], a["omega"][atoms]], axis=1)
            sub.comm_bytes += buf.nbytes
            parcels.append(buf)
        return parcels

    def _unpack_forward(self, system, received) -> None:
        st = system.state
        a = st.arrays
        received = [p for p in received if p is not None]
        n = st.n
        g = n
        for buf in received:
            m = len(buf)
            a["x"][g: g + m] = buf[:, 0:3]
            a["v"][g: g + m] = buf[:, 3:6]
            a["omega"][g: g + m] = buf[:, 6:9]
            g += m

    def _forces(self, system, run_state, timings) -> None:
        st = system.state
        n = st.n
        a = st.arrays
        a["f"][:n] = 0.0
        a["torque"][:n] = 0.0
        kernel = run_state.pair_kernel
        sub = self.sub
        if kernel is not None:
            t0 = time.perf_counter()
            view = sub.view
            nv = len(view)
            fv = np.zeros((nv, 3))
            tv = np.zeros((nv, 3))
            kernel.compute(np.ascontiguousarray(a["x"][view]), np.ascontiguousarray(a["v"][view]),
                           np.ascontiguousarray(a["omega"][view]), sub.radius, sub.rmass, sub.type_, sub.frozen,
                           sub.n_real, run_state.first, run_state.neighbors, run_state.history, run_state.touch,
                           system.dt, not run_state.in_setup, fv, tv)
            a["f"][view[sub.owned_view]] = fv[sub.owned_view]
            a["torque"][view[sub.owned_view]] = tv[sub.owned_view]
            timings["pair"] += time.perf_counter() - t0
        run_state.owned = None
        for fix in run_state.hooks.post_force:
            fix.post_force(system, run_state)

    def _check_forces(self, system, run_state, step) -> None:
        st = system.state
        a = st.arrays
        bad = run_state.ops.nonfinite_scan(a["f"], a["torque"], st.n)
        if bad >= 0:
            raise RunError(step, "non-finite force or torque", [st.tag[bad]])
        kernel = run_state.pair_kernel
        if kernel is not None and kernel.overlap_pair[0] >= 0:
            i, j = kernel.overlap_pair
            raise RunError(step, "overlap larger than the smaller particle radius", self.sub.tag[[i, j]])

    def _output_due(self, on_step, step: int) -> bool:
        """Rank 0's answer (the others' is ignored): does on_step(step) write or sample?"""
        if self.rank != 0 or on_step is None:
            return False
        due = getattr(on_step, "output_due", None)
        return due is None or bool(due(step))

    def _output(self, system, on_step, timings, due: bool = True) -> None:
        """Rank 0 calls the interpreter's output with the whole state gathered in key order, at
        the steps where it has something to do (rank 0 decides: its interpreter writes)."""
        if not due:
            return
        t0 = time.perf_counter()
        full = self._gather(system, root_only=True)
        if self.rank == 0 and on_step is not None:
            local = system.state
            run_state = system.run_state
            kept = run_state.first, run_state.neighbors, run_state.ghost_owner
            # the output sees the serial state; nothing may read this rank's list against it
            system.state = full
            run_state.first = run_state.neighbors = None
            run_state.ghost_owner = np.empty(0, np.int64)
            try:
                on_step(system.step)
            finally:
                system.state = local
                run_state.first, run_state.neighbors, run_state.ghost_owner = kept
        timings["output"] += time.perf_counter() - t0

    def _gather(self, system, *, root_only: bool) -> ParticleState | None:
        st = system.state
        n = st.n
        mine = (self.sub.keys.copy(), {k: v[:n].copy() for k, v in st.arrays.items()})  # senders keep going
        parts = self.transport.allgather(mine) if not root_only else _gather_root(self.transport, mine)
        if parts is None:
            return None
        keys = np.concatenate([p[0] for p in parts])
        order = np.argsort(keys, kind="stable")
        arrays = {k: np.ascontiguousarray(np.concatenate([p[1][k] for p in parts])[order]) for k in st.arrays}
        return ParticleState(n=len(keys), arrays=arrays, defaults=st.defaults)

    def _finish(self, system, run_state, stats) -> None:
        """Every rank gets the whole serial state back, with the pair-history store and wall
        histories by tag: the deck's next commands, and the next run's setup, see what the
        one-process run would."""
        sub = self.sub
        rows = self._owned_rows(system, run_state)
        st = system.state
        walls = {fid: w.by_tag(st.tag) for fid, w in run_state.walls.items()}
        parts = self.transport.allgather((rows, walls, len(run_state.neighbors) if run_state.neighbors is not None
                                          else 0, (sub.comm_seconds, sub.comm_bytes)))
        full = self._gather(system, root_only=False)
        st.n = 0
        st.arrays = full.arrays
        st.n = full.n
        hsize = rows.values.shape[1]
        merged = Rows.merge([p[0] for p in parts], hsize)
        run_state.store = merged.to_store(int(st.tag.max(initial=0))) if st.n else empty_store(hsize)
        run_state.list_tags = None
        run_state.first = run_state.neighbors = run_state.history = run_state.touch = None
        run_state.ghost_owner = np.empty(0, np.int64)
        run_state.ghost_shift = np.empty((0, 3), np.int64)
        run_state.frozen = np.zeros(st.n, np.uint8)
        run_state.wall_store = {}
        for fid in run_state.walls:
            tags = np.concatenate([p[1][fid][0] for p in parts])
            hist = np.concatenate([p[1][fid][1] for p in parts])
            run_state.wall_store[fid] = (tags, hist)
            run_state.walls[fid].atoms = np.empty(0, np.int64)
            run_state.walls[fid].history = hist[:0]
        run_state.tags_end = st.tag.copy()
        run_state.valid = False
        stats.natoms = st.n
        stats.neighbor_builds = run_state.builds
        stats.dangerous_builds = run_state.dangerous
        stats.n_neighbors = int(sum(p[2] for p in parts))
        stats.n_ghosts = sub.n_images
        sub.view = np.empty(0, np.int64)
        if stats.nsteps and self.transport.size > 1:  # the cost of the decomposition, for the log
            seconds = max(p[3][0] for p in parts) / stats.nsteps
            nbytes = sum(p[3][1] for p in parts) / stats.nsteps
            run_state.emit([f"pyliggghts: {self.transport.size} ranks, grid {' '.join(map(str, self.brick.grid))}: "
                            f"step communication {seconds:.3g} s/step (slowest rank), forward "
                            f"{nbytes / 1024.0:.4g} KiB/step (all ranks)"])


def _gather_root(transport, obj):
    parts = transport.allgather(obj)
    return parts if transport.rank == 0 else None


def _wall_rows(wall, idx: np.ndarray, tag: np.ndarray):
    """(tags, rows) of the wall histories of local atoms `idx` (those the wall visits)."""
    if not len(wall.atoms):
        return None
    hit = np.isin(wall.atoms, idx)
    if not hit.any():
        return None
    return tag[wall.atoms[hit]].copy(), wall.history[hit].copy()


def _apply_order(system, run_state, order) -> None:
    n_old = system.state.n
    system.state.take(np.asarray(order, np.int64))
    run_state.follow_order(np.asarray(order, np.int64), n_old)


def _shrink_wrap(system, run_state, xmin, xmax) -> None:
    """engine/loop.py's shrink-wrap from the extents of all atoms (reduced over the ranks)."""
    dom = system.domain
    lo0, hi0 = run_state.box0
    small = _SHRINK_SMALL * (hi0 - lo0)
    lo = np.array(dom.lo, float)
    hi = np.array(dom.hi, float)
    if xmin is not None:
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


def _box_trigger_sq(system, run_state) -> float:
    delta = _box_trigger_delta(system, run_state)
    return delta * delta


def _box_trigger_delta(system, run_state) -> float:
    """As engine/loop.py: δ = 0.5·(skin − (|Δlo| + |Δhi|)) since the last build."""
    lo_hold, hi_hold = run_state.box_hold
    dlo = np.asarray(system.domain.lo, float) - lo_hold
    dhi = np.asarray(system.domain.hi, float) - hi_hold
    d1 = math.sqrt(dlo[0] * dlo[0] + dlo[1] * dlo[1] + dlo[2] * dlo[2])
    d2 = math.sqrt(dhi[0] * dhi[0] + dhi[1] * dhi[1] + dhi[2] * dhi[2])
    return 0.5 * (system.neighbor.skin - (d1 + d2))


def _acts_now(fix, system, run_state) -> bool:
    """Whether a pre_force fix acts this step: fix adapt at every setup and on multiples of
    its N (N = 0: setup only)."""
    every = getattr(fix, "every", None)
    if every is None:
        return True
    return run_state.in_setup or (every != 0 and system.step % every == 0)


# insertion fixes (insert/): the decomposed run calls their pre_exchange on the gathered state
_INSERTION = ("insert/pack", "insert/rate/region")


def refuse_unsupported(system, pre: bool) -> None:
    """Stop before the first step on what a decomposed run does not carry yet."""
    def refuse(what: str):
        raise NotDecomposable(system.step, f"{what} is not supported under mpirun yet (run it on one process)")

    for fix in system.fixes:
        if getattr(fix, "style", None) in _INSERTION and not getattr(getattr(fix, "distribution", None),
                                                                    "has_clumps", False):
            continue
        if type(fix).__name__ == "FixAdapt":  # interp's fix adapt: run on the gathered state
            continue
        if not isinstance(fix, SUPPORTED_FIXES):
            refuse(f"fix {getattr(fix, 'style', type(fix).__name__)} ({fix.id})")
        if isinstance(fix, builtin.WallGranFix) and (fix.temperature is not None or fix.force_store is not None):
            refuse(f"fix wall/gran {fix.id} with temperature or store_force")
        if isinstance(fix, builtin.InertFix) and fix.style not in _INERT_OK:
            refuse(f"fix {fix.style} ({fix.id})")
    if not pre:
        refuse("run ... pre no")
    if system.meshes:
        refuse("a mesh")
    if system.dimension != 3:
        refuse("dimension 2")


# fixes without run-time action that a decomposed run may carry (they only hold deck words)
_INERT_OK = ("property/global", "particletemplate/sphere", "particledistribution/discrete",
             "particledistribution/discrete/massbased", "particledistribution/discrete/numberbased")
