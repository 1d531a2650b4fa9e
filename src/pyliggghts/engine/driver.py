"""The compiled step driver: the quiet steps of a run in one numba call.

A step of engine/loop.py costs ~60-160 µs of Python around its kernels (one call into numba per
fix and phase). Between two steps Python must see (an output, restart or kinetic-energy sample
step, the end of the run) nothing but the kernels act, so `drive_steps` runs those steps in
one compiled call, in the loop's order and with the loop's kernels:

    initial_integrate (nve/sphere, deck order) → post_integrate (wall/reflect) → blow-up
    report → neighbour decision (`neigh_modify` delay/every/check, displacement trigger) →
    ghost refresh → zero f, τ → pair forces → post_force (gravity, wall/gran, freeze,
    viscous: deck order) → final_integrate → force check.

It stops early, mid-step, where the Python loop must take over (`status`):
    REBUILD  step integrated and a rebuild decided: the loop does the rebuild and the rest
    REPORT   the integration reported a non-finite or too-fast atom: the loop raises
    CHECK    step done through final_integrate, but the force check flagged an atom or a
             deep overlap: the loop runs its check (which raises or lets the run go on)
so the rebuild path, insertion, the errors and every output stay the Python loop's own.

Scenes it covers: a pair style, serial loops, and only the fixes listed above (plain
wall/gran primitives: no store_force, no wall temperature), plus fixes that act in
pre_exchange only and announce their forced rebuilds (insert/pack, insert/rate/region:
`Fix.next_reneighbor_step`; the driver stops before each event, the Python loop runs the event
step); any other fix hook (mesh walls, motion fixes, end_of_step fixes, a radius-changing
pre_force) keeps the whole run on the Python loop (`plan_driver` returns None). `PYLIGGGHTS_STEP_DRIVER=0` forces the
Python loop (for comparisons).

One compiled driver per combination of the pair model and the post_force sequence's kinds
(each wall's model code and geometry), not per deck: the fixes travel as a tuple of op tuples
whose kind (and a wall's model and geometry) are literal types; `apply_post_force` unrolls
the tuple at compile time. cache=True: the second process loads it.

Timings: the driver counts CPU cycles per phase (LLVM's readcyclecounter) and the loop
splits the call's measured wall time between pair, neigh, comm and the rest in those
proportions, so the log's breakdown stays true.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numba
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic, overload

from pyliggghts.engine.fix_kernels import add_gravity, add_viscous, freeze, nonfinite_scan, wall_reflect
from pyliggghts.engine.fixes import FreezeFix, GravityFix, NveSphereFix, ViscousFix, WallGranFix, WallReflectFix
from pyliggghts.engine.integrate import nve_sphere_final, nve_sphere_initial
from pyliggghts.engine.kernels import _type_keys, compute_pair_forces, compute_wall_forces
from pyliggghts.engine.neighbor import max_displacement_exceeds
from pyliggghts.engine.periodic import update_ghosts

JIT = dict(cache=True, error_model="numpy")

# how a call ended (counters[STATUS])
DONE, REBUILD, REPORT, CHECK = 0, 1, 2, 3
# counters: int64[4]
AGO, DANGEROUS, STEPS, STATUS = 0, 1, 2, 3
# cycles: int64[4]
C_PAIR, C_NEIGH, C_COMM, C_TOTAL = 0, 1, 2, 3
# post_force op kinds (literal first element of each op tuple)
GRAVITY, WALL, FREEZE, VISCOUS = 1, 2, 3, 4

# about this much work per call keeps Ctrl-C and the progress line responsive
CALL_SECONDS = 0.2


@intrinsic
def cycle_count(typingctx):
    """The CPU's cycle counter (llvm.readcyclecounter): cheap phase timing inside a kernel."""
    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])
    return types.int64(), codegen


def apply_post_force(ops, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque):
    """The post_force ops in tuple (deck) order; resolved at compile time (overload below)."""
    raise TypeError("only callable from numba-compiled code")


@overload(apply_post_force, prefer_literal=True, jit_options={"error_model": "numpy"})
def _apply_post_force(ops, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque):
    # one apply_op line per op, written out for this tuple's length: a recursive overload
    # compiled one nested function per level, each re-generating the wall kernels below it
    params = "ops, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque"
    lines = [f"    apply_op(ops[{k}], {params[5:]})" for k in range(len(ops))] or ["    pass"]
    namespace = {"apply_op": apply_op}
    exec(f"def impl({params}):\n" + "\n".join(lines) + "\n", namespace)
    return namespace["impl"]


def apply_op(op, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque):
    """One post_force op, chosen by its literal kind at compile time (overload below)."""
    raise TypeError("only callable from numba-compiled code")


@overload(apply_op, prefer_literal=True, jit_options={"error_model": "numpy"})
def _apply_op(op, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque):
    if not isinstance(op.types[0], types.IntegerLiteral):
        return None  # numba's non-literal attempt: the literal one follows
    kind = op.types[0].literal_value
    if kind == GRAVITY:  # (kind, bit, gx, gy, gz)
        def impl(op, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque):
            add_gravity(f, rmass, mask, op[1], n, op[2], op[3], op[4])
    elif kind == WALL:
        # (kind, model, geometry, table, axis, position, R, c_b, c_c, v_wall, type, in_group, atoms,
        # history); table: the wall's coefficient tables, 0 for the pair's own (`c`), k for
        # wall_tables[k - 1] (tables travel once, not inside every op: a tuple of twenty
        # arrays per wall made the driver's compile minutes long)
        table = op.types[3].literal_value
        if table == 0:
            def impl(op, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque):
                compute_wall_forces(op[1], op[2], c, op[4], op[5], op[6], op[7], op[8], op[9], op[10],
                                    x, v, omega, radius, rmass, type_, op[11], n, op[12], op[13], dt, update_history,
                                    f, torque)
        else:
            k = table - 1  # a closure constant: wall_tables[k] is a static index into the tuple

            def impl(op, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque):
                compute_wall_forces(op[1], op[2], wall_tables[k], op[4], op[5], op[6], op[7], op[8],
                                    op[9], op[10], x, v, omega, radius, rmass, type_, op[11], n, op[12], op[13],
                                    dt, update_history, f, torque)
    elif kind == FREEZE:  # (kind, bit)
        def impl(op, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque):
            freeze(f, torque, mask, op[1], n)
    elif kind == VISCOUS:  # (kind, bit, gamma)
        def impl(op, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt, update_history, f, torque):
            add_viscous(f, v, mask, op[1], n, op[2])
    else:
        raise numba.errors.TypingError(f"unknown post_force op kind {kind}")
    return impl


@njit(**JIT)
def drive_steps(model, c, wall_tables, post_force_ops, nve_bits, reflect_bits, reflect_axes, reflect_hi,
                reflect_coords, nsteps,
                x, v, omega, f, torque, radius, rmass, type_, mask, frozen, n,
                ghost_owner, ghost_shift, box_lo, box_hi, first, neighbors, history, touch, overlap_pair,
                xhold, dt, update_history, inertia, drift_limit, report, delay, every, check, trigger_sq,
                counters, cycles):
    """Up to `nsteps` steps of engine/loop.py's order (module docstring) for `n` owned atoms.

    nve_bits: int32[k] (the nve/sphere fixes' group bits, deck order); the wall/reflect faces
    in deck order: reflect_bits int32[m] (group), reflect_axes int64[m], reflect_hi uint8[m]
    (1: a high face), reflect_coords float64[m]; post_force_ops: the tuple of op tuples
    (apply_op); update_history: True (a bool argument, not a constant, so that the kernels it calls
    have the types of the loop's own calls and their cached code serves both).
    counters (int64[4]): AGO and DANGEROUS in and out, STEPS (whole steps done) and STATUS
    out; cycles (int64[4]) accumulate the pair, neigh, comm and total cycle counts.
    """
    t_start = cycle_count()
    counters[STATUS] = DONE
    ago = counters[AGO]
    done = 0
    while done < nsteps:
        report[0] = -1
        report[1] = -1
        for b in range(nve_bits.shape[0]):
            nve_sphere_initial(x, v, omega, f, torque, radius, rmass, mask, nve_bits[b], n, dt, inertia,
                               drift_limit, report)
        for r in range(reflect_bits.shape[0]):
            wall_reflect(x, v, mask, reflect_bits[r], n, reflect_axes[r], reflect_hi[r] != 0, reflect_coords[r])
        if report[0] >= 0 or report[1] >= 0:
            counters[STATUS] = REPORT
            break
        t0 = cycle_count()
        ago += 1
        rebuild = False
        if ago >= delay and ago % every == 0:
            if not check:
                rebuild = True
            else:  # only a checked build counts as dangerous (as the Python loop, and 3.8)
                rebuild = max_displacement_exceeds(x, xhold, n, trigger_sq)
                if rebuild and ago == max(every, delay):
                    counters[DANGEROUS] += 1
        t1 = cycle_count()
        cycles[C_NEIGH] += t1 - t0
        if rebuild:
            counters[STATUS] = REBUILD
            break
        if ghost_owner.shape[0]:
            update_ghosts(x, v, omega, n, ghost_owner, ghost_shift, box_lo, box_hi)
        t2 = cycle_count()
        cycles[C_COMM] += t2 - t1
        for i in range(n):
            for k in range(3):
                f[i, k] = 0.0
                torque[i, k] = 0.0
        overlap_pair[0] = -1
        overlap_pair[1] = -1
        t3 = cycle_count()
        compute_pair_forces(model, c, x, v, omega, radius, rmass, type_, frozen, n, first, neighbors,
                            history, touch, dt, update_history, f, torque, overlap_pair)
        cycles[C_PAIR] += cycle_count() - t3
        apply_post_force(post_force_ops, c, wall_tables, x, v, omega, radius, rmass, type_, mask, n, dt,
                         update_history, f, torque)
        for b in range(nve_bits.shape[0]):
            nve_sphere_final(v, omega, f, torque, radius, rmass, mask, nve_bits[b], n, dt, inertia)
        done += 1
        if overlap_pair[0] >= 0 or nonfinite_scan(f, torque, n) >= 0:
            counters[STATUS] = CHECK
            break
    counters[AGO] = ago
    counters[STEPS] = done
    cycles[C_TOTAL] += cycle_count() - t_start


# ---- Python side ----------------------------------------------------------------------------

# `PYLIGGGHTS_STEP_DRIVER`: "auto" (default): the driver when its compiled code is at hand (this
# process, or numba's disk cache) or the run is long enough to repay a first compile (a few
# seconds, about what the pair and wall kernels take themselves); "1": always; "0": never
AUTO_MIN_STEPS = 10000


def driver_mode() -> str:
    value = os.environ.get("PYLIGGGHTS_STEP_DRIVER", "auto").strip().lower()
    return {"0": "never", "off": "never", "no": "never", "1": "always", "on": "always", "yes": "always"}.get(
        value, "auto")


_POST_FORCE = (GravityFix, WallGranFix, FreezeFix, ViscousFix)


def covers(system, run_state) -> bool:
    """True when every fix hook of this run is one the driver runs (module docstring)."""
    hooks = run_state.hooks
    if run_state.pair_kernel is None or run_state.threads > 1 or run_state.clumps is not None:
        return False
    # pre_exchange (insertion) acts on rebuild steps only, which the Python loop does; a
    # forced rebuild (an insertion event) must be known ahead (next_reneighbor_step)
    if hooks.pre_force or hooks.end_of_step or hooks.exclusions or hooks.varies_radius:
        return False
    if any(type(fix) is not NveSphereFix for fix in hooks.initial_integrate + hooks.final_integrate):
        return False
    if any(type(fix) is not WallReflectFix for fix in hooks.post_integrate):
        return False
    for fix in hooks.post_force:
        if type(fix) not in _POST_FORCE:
            return False
        if type(fix) is WallGranFix and (fix.force_store is not None or fix.temperature is not None):
            return False
    # post_neighbor: only wall/gran's candidate lists, redone by the loop at each rebuild
    return all(type(fix) is WallGranFix for fix in hooks.post_neighbor)


@dataclass
class StepDriver:
    """The driver of one run: the fixed parts of its arguments and its compiled entry points."""

    nve_bits: np.ndarray
    reflect_bits: np.ndarray
    reflect_axes: np.ndarray
    reflect_hi: np.ndarray
    reflect_coords: np.ndarray
    counters: np.ndarray
    cycles: np.ndarray
    table_slots: dict  # wall fix id → 0 (the pair's tables) or k (wall_tables[k - 1])
    wall_tables: tuple
    may_compile: bool  # False: only a driver already compiled (this process or the disk cache)
    mode: str  # driver_mode() of this run
    step_seconds: float = 0.0  # the last call's wall time per step (sizes the next call)
    entries: dict = field(default_factory=dict)

    def steps_for(self, remaining: int) -> int:
        """Steps for the next call: all that remain, up to ~CALL_SECONDS of work."""
        if self.step_seconds <= 0.0:
            return min(remaining, 10)
        return max(1, min(remaining, int(CALL_SECONDS / self.step_seconds)))


def last_quiet_step(run_state, step: int) -> int:
    """The last step the driver may run after `step`: the one before the next step at which
    a fix may force a rebuild (an insertion event), or a step far away."""
    last = step + (1 << 62)
    for fix in run_state.hooks.reneighbor:
        event = fix.next_reneighbor_step(step + 1)
        if event is not None:
            last = min(last, event - 1)
    return last


def plan_driver(system, run_state, nsteps: int) -> StepDriver | None:
    """The driver for this run of `nsteps` steps, or None when the Python loop must run it
    (module docstring, driver_mode)."""
    mode = driver_mode()
    if mode == "never" or not covers(system, run_state):
        return None
    hooks = run_state.hooks
    bits = run_state.group_bits
    slots, tables = wall_table_slots(run_state)
    faces = [(bits[fix.group], int(axis), side == "hi", float(coord))
             for fix in hooks.post_integrate for axis, side, coord in fix.faces]
    return StepDriver(
        nve_bits=np.array([bits[fix.group] for fix in hooks.initial_integrate], np.int32),
        reflect_bits=np.array([f[0] for f in faces], np.int32),
        reflect_axes=np.array([f[1] for f in faces], np.int64),
        reflect_hi=np.array([f[2] for f in faces], np.uint8),
        reflect_coords=np.array([f[3] for f in faces], np.float64),
        counters=np.zeros(4, np.int64), cycles=np.zeros(4, np.int64), table_slots=slots, wall_tables=tables,
        may_compile=mode == "always" or nsteps >= AUTO_MIN_STEPS, mode=mode)


def _same_tables(a, b) -> bool:
    return all(np.array_equal(p, q) for p, q in zip(a, b))


def _table_slot(coefficients, pair_tables, tables: list) -> int:
    """0 when a wall's tables are the pair's, else k for tables[k - 1] (appended if new)."""
    if _same_tables(coefficients, pair_tables):
        return 0
    for k, known in enumerate(tables):
        if _same_tables(coefficients, known):
            return k + 1
    tables.append(coefficients)
    return len(tables)


def wall_table_slots(run_state) -> tuple[dict, tuple]:
    """(wall fix id → its table slot (_table_slot), the tables other than the pair's)."""
    tables = []
    pair_tables = run_state.pair_kernel.coefficients
    slots = {fix.id: _table_slot(run_state.walls[fix.id].kernel.coefficients, pair_tables, tables)
             for fix in run_state.hooks.post_force if type(fix) is WallGranFix}
    return slots, tuple(tables)


def post_force_ops(driver: StepDriver, run_state) -> tuple:
    """The post_force fixes as op tuples (apply_op) in deck order, with the current arrays."""
    ops = []
    bits = run_state.group_bits
    for fix in run_state.hooks.post_force:
        kind = type(fix)
        if kind is GravityFix:
            ops.append((GRAVITY, bits[fix.group], *fix.acceleration))
        elif kind is WallGranFix:
            wall = run_state.walls[fix.id]
            k = wall.kernel
            ops.append((WALL, k.plan.code, k.geometry_kind, driver.table_slots[fix.id],
                        *k._fixed[1:], wall.in_group, wall.atoms, wall.history))
        elif kind is FreezeFix:
            ops.append((FREEZE, bits[fix.group]))
        else:
            ops.append((VISCOUS, bits[fix.group], float(fix.gamma)))
    return tuple(ops)


def _op_type(op: tuple):
    """numba type of an op tuple: the kind (and a wall's model code and geometry) literal."""
    nlit = 4 if op[0] == WALL else 1
    return types.Tuple([types.literal(int(a)) for a in op[:nlit]] + [numba.typeof(a) for a in op[nlit:]])


def _literal_key(ops: tuple) -> tuple:
    return tuple(op[:4] if op[0] == WALL else op[:1] for op in ops)


def _cached(signature) -> bool:
    """Load drive_steps for `signature` from numba's disk cache; False when it is not there."""
    try:
        result = drive_steps._cache.load_overload(signature, drive_steps.targetctx)
    except AttributeError:  # pragma: no cover - a numba without these internals
        return False
    if result is None:
        return False
    drive_steps.add_overload(result)
    return True


def entry_point(driver: StepDriver, model: int, args: tuple):
    """The compiled drive_steps for this pair model, these ops and argument types (loaded from
    the disk cache when there), or None when it would need a compile the driver may not do.
    args = (c, wall_tables, ops, ...) after the model literal."""
    ops = args[2]
    key = (model, _literal_key(ops), _type_keys(args))
    entry = driver.entries.get(key)
    if entry is None:
        signature = ((types.literal(model), numba.typeof(args[0]), numba.typeof(args[1]),
                      types.Tuple([_op_type(op) for op in ops])) + tuple(numba.typeof(a) for a in args[3:]))
        if signature not in drive_steps.overloads and not _cached(signature):
            if not driver.may_compile:
                return None
            try:
                drive_steps.compile(signature)
            except numba.errors.TypingError:
                if driver.mode == "always":
                    raise
                return None  # a scene the driver cannot type: the Python loop runs it
        entry = drive_steps.overloads[signature].entry_point
        driver.entries[key] = entry
    return entry


def advance(driver: StepDriver, system, run_state, nsteps: int, trigger_sq: float,
            timings: dict) -> int | None:
    """Run up to `nsteps` steps in one compiled call; returns its STATUS (None: no compiled
    driver at hand and none may be compiled; nothing was done). system.step is then
    the last whole step (DONE, CHECK) or the step in progress (REBUILD, REPORT); the run
    state's counters and the pair/neigh/comm timings are brought up to date. trigger_sq: the
    displacement trigger² (constant between rebuilds: the box moves only at a rebuild)."""
    st = system.state
    a = st.arrays
    n = st.n
    ntotal = n + run_state.nghost
    kernel = run_state.pair_kernel
    lo, hi = run_state.box_hold
    counters, cycles = driver.counters, driver.cycles
    counters[AGO] = run_state.ago
    counters[DANGEROUS] = run_state.dangerous
    before = cycles.copy()
    nb = system.neighbor
    args = (kernel.coefficients, driver.wall_tables, post_force_ops(driver, run_state), driver.nve_bits,
            driver.reflect_bits, driver.reflect_axes, driver.reflect_hi, driver.reflect_coords, int(nsteps),
            a["x"][:ntotal], a["v"][:ntotal], a["omega"][:ntotal], a["f"][:ntotal], a["torque"][:ntotal],
            a["radius"][:ntotal], a["rmass"][:ntotal], a["type"][:ntotal], a["mask"][:ntotal],
            run_state.frozen, int(n), run_state.ghost_owner, run_state.ghost_shift,
            np.ascontiguousarray(lo), np.ascontiguousarray(hi), run_state.first, run_state.neighbors,
            run_state.history, run_state.touch, kernel.overlap_pair, run_state.xhold, float(system.dt),
            True, float(run_state.inertia), float(run_state.drift_limit), run_state.report, int(nb.delay),
            int(nb.every), bool(nb.check), float(trigger_sq), counters, cycles)
    entry = entry_point(driver, kernel.plan.code, args)
    if entry is None:
        return None
    t0 = time.perf_counter()
    entry(kernel.plan.code, *args)
    wall = time.perf_counter() - t0
    spent = cycles - before
    if spent[C_TOTAL] > 0:
        share = wall / spent[C_TOTAL]
        timings["pair"] += share * spent[C_PAIR]
        timings["neigh"] += share * spent[C_NEIGH]
        timings["comm"] += share * spent[C_COMM]
    status = int(counters[STATUS])
    done = int(counters[STEPS])
    run_state.ago = int(counters[AGO])
    run_state.dangerous = int(counters[DANGEROUS])
    system.step += done + (1 if status in (REBUILD, REPORT) else 0)
    if done:
        driver.step_seconds = wall / done
    return status
