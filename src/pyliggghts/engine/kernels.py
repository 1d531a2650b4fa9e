"""Pair and wall granular force kernels.

One module-level numba function per loop (pairs, walls), specialised on one literal: the
packed model code of engine/plan.py (each family's declared sub-model and the on/off options),
plus the wall geometry kind for walls. The per-contact physics is chosen by the `@overload`
selector `contact_response`, generated from the declarations of physics/models: it decodes the
literal at compile time, asks each chosen sub-model for its step (`SubModel.step(options,
wall)`: a function with its options bound as constants) and returns an implementation that
calls only those steps. Families that are off are constants False there, so numba prunes their
branches before typing: a hertz-only kernel neither types nor compiles any rolling, cohesion or
viscous code. A literal no module declares is a numba TypingError at compile time (`decode`
raises), never another model. (A plain `if model == 2` on a literal argument is NOT pruned by
numba 0.68: its branch pruner resolves literal arguments only against None; closure constants
of an overload's implementation are.)

Disk cache: every top-level kernel is `cache=True`. numba keys a cached specialisation by this
file's source stamp and the signature, i.e. the literal code (so the declared idents, which are
never reused) and the argument types (ContactCoefficients is a named tuple with one field per
declared coefficient, so declaring a new table changes the key). The compiled code of the
steps is part of the cached kernel: a second process loads it without typing or compiling any
law. The cache does not see edits inside a physics module (that file is not this one): after
changing a law, touch this file or clear the cache. The Python wrappers compile (or load) a
specialisation once and then call its entry point directly: calling the dispatcher with plain
ints would retry a non-literal compile on every call (~12 ms).

Inside the loops, per-contact functions get only scalars and tuples (type-pair parameters,
history values): arrays passed to a non-inlined function cost atomic reference-count
updates on every contact (a shared per-contact helper that took the arrays made the pair
loop 6-8x slower). So the serial and the threaded loops spell out the same few array reads
and writes around the shared scalar functions (`pair_response`, `wall_gap`, `wall_response`);
one source cannot serve both either: numba's disk cache keys a function by its byte code,
not by its `parallel` flag.
The history row's reads and writes (`read_history`, `write_history`) are inline overloads, so
no array reaches a call at all: the optimised LLVM of the serial and threaded loops has no
NRT_incref/NRT_decref inside the loop (only at entry and exit) for every model combination.

Fast mode: `fast_kernels()` holds fastmath twins of the four loops (physics/jit.py
`fast_twin`), used by PairKernel/WallKernel(fast=True) only; `contact_response_fast` is the
selector they call. The exact code sets fastmath=False explicitly and is never reached from a
twin.

Per contact the sub-models run in LIGGGHTS's order surface → normal → cohesion →
tangential → rolling, into per-contact accumulators:
ΔF = ((0 + normal) + cohesion) + tangential, Δτ_i = (0 + tangential) − rolling,
Δτ_j = (0 + tangential) + rolling. The history of a contact travels as one tuple per family
(HISTORY_ORDER), each the sub-model's own columns.
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np
from numba import literally, njit, prange, types
from numba.extending import overload

from pyliggghts.config.contact import ContactSpec
from pyliggghts.config.materials import MaterialTable
from pyliggghts.engine import threaded as _threaded  # noqa: F401  (chooses the threading layer)
from pyliggghts.engine.plan import (
    AXES,
    COEFFICIENT_FIELDS,
    CYLINDER,
    PLANE,
    SPINNING_CYLINDER,
    KernelPlan,
    TypePairParameters,
    contact_coefficients,
    decode,
    make_plan,
)
from pyliggghts.physics.geometry import (
    contact_point_velocity,
    cylinder_wall_gap,
    normal_velocity,
    pair_effective_mass,
    pair_effective_radius,
    pair_rotation_term,
    plane_wall_gap,
    wall_rotation_term,
)
from pyliggghts.physics.jit import compile_physics, fast_twin, register_fast_stub
from pyliggghts.physics.tangential import tangential_torque

JIT = dict(cache=True, error_model="numpy", fastmath=False)  # explicit: physics/jit.py says why
EXACT_OPTIONS = {"error_model": "numpy", "fastmath": False}
FAST_OPTIONS = {"error_model": "numpy", "fastmath": True}
compile_physics()  # the sub-models' laws become numba dispatchers from here on


def _type_pair_reader():
    """`type_pair_parameters(c, ti, tj)`: the TypePairParameters of types (ti, tj), one read per
    declared coefficient (generated from COEFFICIENT_FIELDS). Inlined into the loops on purpose:
    handing the table arrays to a per-contact function costs atomic reference-count updates on
    every contact; scalars by value cost nothing, and LLVM drops the loads a model does not use."""
    reads = ", ".join(f"c.{name}" if is_scalar else f"c.{name}[ti, tj]"
                      for name, is_scalar in COEFFICIENT_FIELDS.items())
    namespace = {"TypePairParameters": TypePairParameters}
    exec(f"def type_pair_parameters(c, ti, tj):\n    return TypePairParameters({reads})\n", namespace)
    return njit(inline="always")(namespace["type_pair_parameters"])


type_pair_parameters = _type_pair_reader()


def _literal(value_type):
    """The Python value of a numba literal argument type (the model code, the wall flag)."""
    if not isinstance(value_type, types.Literal):
        raise numba.errors.TypingError("contact kernels need a literal model code")
    return value_type.literal_value


def _decoded(code: int):
    try:
        return decode(code)
    except KeyError as exc:
        raise numba.errors.TypingError(f"unknown contact model code {code}: {exc.args[0]}") from None


@functools.lru_cache(maxsize=None)
def _step(model, options: tuple, wall: bool, fast: bool = False):
    """The compiled step of one declared sub-model for these option values (shared by the pair,
    wall and threaded kernels that use it); `fast`: its fastmath twin."""
    compile_physics()  # a physics module imported after this one
    step = model.step(dict(options), wall)
    return fast_twin(step) if fast else step


@functools.lru_cache(maxsize=None)
def _column_reader(size: int):
    """read(history, row, first) → the tuple history[row, first:first + size]."""
    if size == 0:
        @njit(inline="always")
        def read(history, row, first):
            return ()
        return read
    head = _column_reader(size - 1)
    last = size - 1

    @njit(inline="always")
    def read(history, row, first):
        return head(history, row, first) + (history[row, first + last],)
    return read


@functools.lru_cache(maxsize=None)
def _column_writer(size: int):
    """write(history, row, first, values): history[row, first:first + size] = values."""
    if size == 0:
        @njit(inline="always")
        def write(history, row, first, values):
            pass
        return write

    @njit(inline="always")
    def write(history, row, first, values):
        for a in range(size):
            history[row, first + a] = values[a]
    return write


def _layout(code: int):
    """(first column, size) of each family (HISTORY_ORDER) in the history rows of `code`."""
    models, _ = _decoded(code)
    out, offset = [], 0
    for model in models.values():
        out.append((offset, model.history_size))
        offset += model.history_size
    return out


def read_history(model, history, row):
    """The history of contact `row` as one tuple per family (HISTORY_ORDER), for the literal
    model code (resolved at compile time by the overload below)."""
    raise TypeError("only callable from numba-compiled code (resolved by the @overload below)")


@overload(read_history, prefer_literal=True, inline="always")  # no array handed to a call
def _read_history(model, history, row):
    (o_s, n_s), (o_n, n_n), (o_c, n_c), (o_t, n_t), (o_r, n_r) = _layout(_literal(model))
    rs, rn, rc, rt, rr = (_column_reader(n) for n in (n_s, n_n, n_c, n_t, n_r))

    def impl(model, history, row):
        return (rs(history, row, o_s), rn(history, row, o_n), rc(history, row, o_c),
                rt(history, row, o_t), rr(history, row, o_r))
    return impl


def write_history(model, history, row, values):
    """Store the per-family history tuples `values` of contact `row` (the inverse of read_history)."""
    raise TypeError("only callable from numba-compiled code (resolved by the @overload below)")


@overload(write_history, prefer_literal=True, inline="always")
def _write_history(model, history, row, values):
    (o_s, n_s), (o_n, n_n), (o_c, n_c), (o_t, n_t), (o_r, n_r) = _layout(_literal(model))
    ws, wn, wc, wt, wr = (_column_writer(n) for n in (n_s, n_n, n_c, n_t, n_r))

    def impl(model, history, row, values):
        ws(history, row, o_s, values[0])
        wn(history, row, o_n, values[1])
        wc(history, row, o_c, values[2])
        wt(history, row, o_t, values[3])
        wr(history, row, o_r, values[4])
    return impl


def contact_response(model, wall, p, normal, overlap, r, r_eff, m_eff,
                     radius_i, radius_j, mass_i, mass_j, contact_radius_i, contact_radius_j,
                     v_n, vtr, omega_rel, history, dt, update_history):
    """Force on i, torques on i and j (the force on j is −ΔF) and the new history of one
    contact: (ΔF, Δτ_i, Δτ_j, history').

    `model` (the packed model code) and `wall` are literal ints; the overload below turns them
    into the chosen sub-models' steps, so the sub-models a scene does not use are never typed.
    `wall` = 1 selects the wall forms (cdt, cohesion areas, I_r; R* = radius_i, m* = mass_i,
    the j-side values are then ignored). The history comes in and goes out as tuples (passing
    the history array itself would cost two atomic reference-count updates per contact); a
    sub-model advances its own columns when `update_history` (and returns them unchanged
    otherwise, unless its law says so: hooke/hysteresis tracks the maximum overlap always).
    """
    raise TypeError("only callable from numba-compiled code (resolved by the @overload below)")


def contact_response_fast(model, wall, p, normal, overlap, r, r_eff, m_eff,
                          radius_i, radius_j, mass_i, mass_j, contact_radius_i, contact_radius_j,
                          v_n, vtr, omega_rel, history, dt, update_history):
    """contact_response compiled with fastmath (the `-mode fast` kernels): the same steps'
    fastmath twins; not bit-identical to it."""
    raise TypeError("only callable from numba-compiled code (resolved by the @overload below)")


def _contact_response_typer(fast: bool):
    """The overload of contact_response (fast=False) or of contact_response_fast (True)."""
    def typer(model, wall, p, normal, overlap, r, r_eff, m_eff,
              radius_i, radius_j, mass_i, mass_j, contact_radius_i, contact_radius_j,
              v_n, vtr, omega_rel, history, dt, update_history):
        torque_of = fast_twin(tangential_torque) if fast else tangential_torque
        return _contact_response(_literal(model), bool(_literal(wall)), fast, torque_of)
    return typer


def _contact_response(code: int, WALL: bool, fast: bool, tangential_torque):
    models, options = _decoded(code)

    def step(family):
        chosen = models[family]
        if chosen.is_off:
            return None
        return _step(chosen, tuple((k, options[k]) for k in chosen.options), WALL, fast)

    NORMAL = step("normal")
    COHESION = step("cohesion")
    TANGENTIAL = step("tangential")
    ROLLING = step("rolling")
    HAS_COHESION = COHESION is not None
    HAS_TANGENTIAL = TANGENTIAL is not None
    HAS_ROLLING = ROLLING is not None

    def impl(model, wall, p, normal, overlap, r, r_eff, m_eff,
             radius_i, radius_j, mass_i, mass_j, contact_radius_i, contact_radius_j,
             v_n, vtr, omega_rel, history, dt, update_history):
        h_surface, h_normal, h_cohesion, h_tangential, h_rolling = history
        f_n, k_n, k_t, gamma_n, gamma_t, h_normal = NORMAL(p, r_eff, m_eff, overlap, v_n, h_normal,
                                                           update_history)
        df_x = 0.0 + f_n * normal[0]
        df_y = 0.0 + f_n * normal[1]
        df_z = 0.0 + f_n * normal[2]

        if HAS_COHESION:
            f_coh, f_n = COHESION(p, f_n, r, radius_i, radius_j)
            df_x += f_coh * normal[0]
            df_y += f_coh * normal[1]
            df_z += f_coh * normal[2]

        dti_x = 0.0
        dti_y = 0.0
        dti_z = 0.0
        dtj_x = 0.0
        dtj_y = 0.0
        dtj_z = 0.0
        if HAS_TANGENTIAL:
            f_t, h_tangential = TANGENTIAL(p, normal, vtr, k_t, gamma_t, f_n, h_tangential, dt, update_history)
            t = tangential_torque(normal, f_t)
            dti_x += -contact_radius_i * t[0]
            dti_y += -contact_radius_i * t[1]
            dti_z += -contact_radius_i * t[2]
            if not WALL:
                dtj_x += -contact_radius_j * t[0]
                dtj_y += -contact_radius_j * t[1]
                dtj_z += -contact_radius_j * t[2]
            df_x += f_t[0]
            df_y += f_t[1]
            df_z += f_t[2]

        if HAS_ROLLING:
            tr, h_rolling = ROLLING(p, normal, omega_rel, k_n, k_t, f_n, overlap, r_eff, radius_i, mass_i,
                                    radius_j, mass_j, h_rolling, dt, update_history)
            dti_x -= tr[0]
            dti_y -= tr[1]
            dti_z -= tr[2]
            dtj_x += tr[0]
            dtj_y += tr[1]
            dtj_z += tr[2]
        return ((df_x, df_y, df_z), (dti_x, dti_y, dti_z), (dtj_x, dtj_y, dtj_z),
                (h_surface, h_normal, h_cohesion, h_tangential, h_rolling))

    return impl


overload(contact_response, prefer_literal=True, jit_options=EXACT_OPTIONS)(_contact_response_typer(False))
overload(contact_response_fast, prefer_literal=True, jit_options=FAST_OPTIONS)(_contact_response_typer(True))
register_fast_stub(contact_response, contact_response_fast)


@njit(inline="always")
def pair_response(model, p, d, rsq, radius_i, radius_j, mass_i, mass_j,
                  frozen_i, frozen_j, v_rel, omega_i, omega_j, history, dt, update_history):
    """One touching pair: (ΔF, Δτ_i, Δτ_j, history') from d = x_i − x_j, r² = |d|² and the two
    spheres' scalars. Scalars and tuples only — an array argument would cost atomic
    reference counts per contact; the serial and the threaded pair loops both call this, so
    they do the same arithmetic."""
    r = math.sqrt(rsq)
    rinv = 1.0 / r
    normal = (d[0] * rinv, d[1] * rinv, d[2] * rinv)
    overlap = (radius_i + radius_j) - r
    m_eff = pair_effective_mass(mass_i, mass_j, frozen_i, frozen_j)
    r_eff = pair_effective_radius(radius_i, radius_j)
    v_n = normal_velocity(v_rel, normal)
    contact_radius_i = radius_i - 0.5 * overlap
    contact_radius_j = radius_j - 0.5 * overlap
    w = pair_rotation_term(contact_radius_i, omega_i, contact_radius_j, omega_j, rinv)
    vtr = contact_point_velocity(v_rel, normal, v_n, d, w)
    omega_rel = (omega_i[0] - omega_j[0], omega_i[1] - omega_j[1], omega_i[2] - omega_j[2])
    return contact_response(
        model, 0,
        p, normal, overlap, r, r_eff, m_eff,
        radius_i, radius_j, mass_i, mass_j, contact_radius_i, contact_radius_j,
        v_n, vtr, omega_rel, history, dt, update_history)


@njit(**JIT)
def compute_pair_forces(model, c,
                        x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                        history, touch, dt, update_history, f, torque, overlap_pair):
    """Granular pair forces over a half CSR neighbour list (newton off).

    x, v, omega, f, torque: float64[ntotal, 3]; radius, rmass: float64[ntotal];
    type_: int32[ntotal]; frozen: uint8[ntotal]; first: int[nlocal + 1]; neighbors: int[m];
    history: float64[m, history_size]; touch: uint8[m] (set to 1 on overlap).
    Forces on ghost partners (j ≥ nlocal) are discarded.
    overlap_pair: int64[2], (−1, −1) on entry; receives the first pair in list order whose
    overlap (R_i + R_j) − r exceeds the smaller radius, i.e. r < max(R_i, R_j) (the engine's
    blow-up test, done here because this loop already has r² of every pair).
    """
    literally(model)
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            d = (x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2])
            rsq = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
            radius_i = radius[i]
            radius_j = radius[j]
            radsum = radius_i + radius_j
            if not rsq < radsum * radsum:  # strict: touching spheres do not interact
                continue
            touch[k] = 1
            if overlap_pair[0] < 0:
                radius_big = max(radius_i, radius_j)
                if rsq < radius_big * radius_big:
                    overlap_pair[0] = i
                    overlap_pair[1] = j
            state = read_history(model, history, k)
            df, dti, dtj, state = pair_response(
                model, type_pair_parameters(c, type_[i], type_[j]),
                d, rsq, radius_i, radius_j, rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0,
                (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]),
                (omega[i, 0], omega[i, 1], omega[i, 2]), (omega[j, 0], omega[j, 1], omega[j, 2]),
                state, dt, update_history)
            write_history(model, history, k, state)
            for a in range(3):
                f[i, a] += df[a]
                torque[i, a] += dti[a]
            if j < nlocal:
                for a in range(3):
                    f[j, a] -= df[a]
                    torque[j, a] += dtj[a]


@njit(inline="always")
def add_incoming(f, torque, neighbors, cross_k, cross_flag, cross_buffer, in_q, start, stop):
    """The j side of the buffered cross pairs in_q[start:stop], in slot order: f_j −= ΔF,
    τ_j += Δτ_j (called twice per chunk, not per contact: array arguments cost nothing here)."""
    for t in range(start, stop):
        q = in_q[t]
        if cross_flag[q]:
            j = neighbors[cross_k[q]]
            for a in range(3):
                f[j, a] -= cross_buffer[q, a]
                torque[j, a] += cross_buffer[q, 6 + a]


@njit(parallel=True, **JIT)
def compute_pair_forces_threaded(model, c,
                                 x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                                 history, touch, dt, update_history, f, torque, overlap_pair,
                                 chunk_rows, chunk_cross, cross_k, cross_row, chunk_in, chunk_in_split, in_q,
                                 cross_buffer, cross_flag, chunk_deep):
    """compute_pair_forces on threads, bit-identical to it (same arguments, plus a chunk plan
    from `plan_pair_chunks`).

    The rows are cut into contiguous chunks, one per thread. In the serial loop every atom
    receives its contributions in list-slot order k, so an atom of chunk C gets first those of
    pairs in earlier chunks' rows, then those of its own chunk, then those of later chunks.
    Phase 1 (threaded over the cross pairs, i and j in different chunks) computes those pairs
    into `cross_buffer` (ΔF, Δτ_i, Δτ_j). Phase 2 (one thread per chunk) adds an atom's
    incoming cross contributions from earlier chunks, runs its rows in order — a cross pair's
    i side is added from the buffer at its own slot — and then the ones from later chunks. So
    every f and τ receives the same additions in the same order as in the serial loop.
    """
    literally(model)
    ncross = cross_k.shape[0]
    nchunk = chunk_rows.shape[0] - 1
    for q in prange(ncross):  # phase 1: pairs whose two atoms are in different chunks
        k = cross_k[q]
        i = cross_row[q]
        j = neighbors[k]
        cross_flag[q] = 0
        d = (x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2])
        rsq = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
        radius_i = radius[i]
        radius_j = radius[j]
        radsum = radius_i + radius_j
        if not rsq < radsum * radsum:
            continue
        touch[k] = 1
        radius_big = max(radius_i, radius_j)
        cross_flag[q] = 2 if rsq < radius_big * radius_big else 1
        state = read_history(model, history, k)
        df, dti, dtj, state = pair_response(
            model, type_pair_parameters(c, type_[i], type_[j]),
            d, rsq, radius_i, radius_j, rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0,
            (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]),
            (omega[i, 0], omega[i, 1], omega[i, 2]), (omega[j, 0], omega[j, 1], omega[j, 2]),
            state, dt, update_history)
        write_history(model, history, k, state)
        for a in range(3):
            cross_buffer[q, a] = df[a]
            cross_buffer[q, 3 + a] = dti[a]
            cross_buffer[q, 6 + a] = dtj[a]
    for ch in prange(nchunk):  # phase 2: each chunk's rows, in list order
        chunk_deep[ch] = -1
        add_incoming(f, torque, neighbors, cross_k, cross_flag, cross_buffer, in_q,
                     chunk_in[ch], chunk_in_split[ch])  # from earlier chunks' rows
        q = chunk_cross[ch]
        q_end = chunk_cross[ch + 1]
        next_cross = cross_k[q] if q < q_end else -1
        for i in range(chunk_rows[ch], chunk_rows[ch + 1]):
            for k in range(first[i], first[i + 1]):
                if k == next_cross:  # computed in phase 1: add its i side here, in order
                    if cross_flag[q]:
                        for a in range(3):
                            f[i, a] += cross_buffer[q, a]
                            torque[i, a] += cross_buffer[q, 3 + a]
                    q += 1
                    next_cross = cross_k[q] if q < q_end else -1
                    continue
                j = neighbors[k]
                d = (x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2])
                rsq = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
                radius_i = radius[i]
                radius_j = radius[j]
                radsum = radius_i + radius_j
                if not rsq < radsum * radsum:
                    continue
                touch[k] = 1
                if chunk_deep[ch] < 0:
                    radius_big = max(radius_i, radius_j)
                    if rsq < radius_big * radius_big:
                        chunk_deep[ch] = k
                state = read_history(model, history, k)
                df, dti, dtj, state = pair_response(
                    model, type_pair_parameters(c, type_[i], type_[j]),
                    d, rsq, radius_i, radius_j, rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0,
                    (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]),
                    (omega[i, 0], omega[i, 1], omega[i, 2]), (omega[j, 0], omega[j, 1], omega[j, 2]),
                    state, dt, update_history)
                write_history(model, history, k, state)
                for a in range(3):
                    f[i, a] += df[a]
                    torque[i, a] += dti[a]
                if j < nlocal:  # not a cross pair, so j is in this chunk
                    for a in range(3):
                        f[j, a] -= df[a]
                        torque[j, a] += dtj[a]
        add_incoming(f, torque, neighbors, cross_k, cross_flag, cross_buffer, in_q,
                     chunk_in_split[ch], chunk_in[ch + 1])  # from later chunks' rows
    # the first deep pair in list order, as the serial loop reports it
    k_first = -1
    for ch in range(nchunk):
        if chunk_deep[ch] >= 0 and (k_first < 0 or chunk_deep[ch] < k_first):
            k_first = chunk_deep[ch]
    for q in range(ncross):
        if cross_flag[q] == 2 and (k_first < 0 or cross_k[q] < k_first):
            k_first = cross_k[q]
    if k_first >= 0:
        overlap_pair[0] = np.searchsorted(first, k_first, side="right") - 1
        overlap_pair[1] = neighbors[k_first]


@njit(**JIT)
def plan_pair_chunks(first, neighbors, nlocal, nchunk):
    """Chunk plan of compute_pair_forces_threaded for a half list (rebuilt with the list).

    Rows are cut into `nchunk` contiguous chunks of about equal pair counts. Cross pairs
    (both atoms owned, in different chunks) are listed in slot order: cross_k (slot),
    cross_row (i); chunk_cross[c]:chunk_cross[c+1] are those in chunk c's rows. in_q lists the
    cross pairs by the chunk of j (chunk_in[c]:chunk_in[c+1], slot order within), of which
    chunk_in[c]:chunk_in_split[c] come from rows before chunk c."""
    m = first[nlocal]
    chunk_rows = np.empty(nchunk + 1, np.int64)
    chunk_rows[0] = 0
    c = 1
    for i in range(nlocal + 1):
        while c < nchunk and first[i] >= (c * m) // nchunk:
            chunk_rows[c] = i
            c += 1
    while c < nchunk:
        chunk_rows[c] = nlocal
        c += 1
    chunk_rows[nchunk] = nlocal
    owner = np.empty(nlocal, np.int32)
    for ch in range(nchunk):
        for i in range(chunk_rows[ch], chunk_rows[ch + 1]):
            owner[i] = ch
    chunk_cross = np.zeros(nchunk + 1, np.int64)
    chunk_in = np.zeros(nchunk + 1, np.int64)
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            if j < nlocal and owner[j] != owner[i]:
                chunk_cross[owner[i] + 1] += 1
                chunk_in[owner[j] + 1] += 1
    for ch in range(nchunk):
        chunk_cross[ch + 1] += chunk_cross[ch]
        chunk_in[ch + 1] += chunk_in[ch]
    ncross = chunk_cross[nchunk]
    cross_k = np.empty(ncross, np.int64)
    cross_row = np.empty(ncross, np.int64)
    in_q = np.empty(ncross, np.int64)
    chunk_in_split = chunk_in[:nchunk].copy()
    fill = chunk_in[:nchunk].copy()
    q = 0
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            if j < nlocal and owner[j] != owner[i]:
                cross_k[q] = k
                cross_row[q] = i
                cj = owner[j]
                in_q[fill[cj]] = q
                fill[cj] += 1
                if owner[i] < cj:
                    chunk_in_split[cj] += 1
                q += 1
    return chunk_rows, chunk_cross, cross_k, cross_row, chunk_in, chunk_in_split, in_q


@njit(inline="always")
def wall_gap(geometry_kind, axis, position, cylinder_radius, center_b, center_c, x_i, radius_i):
    """(D, d) of one atom: the surface gap to a plane or cylinder wall (contact iff D ≤ 0) and
    the wall→particle vector d in xyz. x_i: the atom's position as a tuple."""
    if geometry_kind == PLANE:
        gap, d_axis = plane_wall_gap(x_i[axis], position, radius_i)
        if axis == 0:
            d = (d_axis, -0.0, -0.0)
        elif axis == 1:
            d = (-0.0, d_axis, -0.0)
        else:
            d = (-0.0, -0.0, d_axis)
    else:
        axis_b = (axis + 1) % 3
        axis_c = (axis + 2) % 3
        gap, d_b, d_c = cylinder_wall_gap(x_i[axis_b] - center_b, x_i[axis_c] - center_c,
                                          cylinder_radius, radius_i)
        if axis == 0:
            d = (-0.0, d_b, d_c)
        elif axis == 1:
            d = (d_c, -0.0, d_b)
        else:
            d = (d_b, d_c, -0.0)
    return gap, d


@njit(inline="always")
def spinning_wall_velocity(axis, spin, center_b, center_c, x_i):
    """Surface velocity of a cylinder turning about its axis: spin × r, with spin the vector
    (shear speed along the axis) and r the offset from the axis as 3.8 lays it out, the two
    off-axis offsets in the order (axis+1, axis+2) filling the slots other than the axis
    (for a y cylinder that puts the z offset in the x slot and the x offset in the z slot)."""
    b = x_i[(axis + 1) % 3] - center_b
    c = x_i[(axis + 2) % 3] - center_c
    if axis == 0:
        r = (0.0, b, c)
    elif axis == 1:
        r = (b, 0.0, c)
    else:
        r = (b, c, 0.0)
    return (spin[1] * r[2] - spin[2] * r[1],
            spin[2] * r[0] - spin[0] * r[2],
            spin[0] * r[1] - spin[1] * r[0])


@njit(inline="always")
def wall_response(model, p, d, gap, radius_i, mass_i, v_i, omega_i,
                  wall_velocity, history, dt, update_history):
    """One atom touching a wall (gap D ≤ 0): (ΔF, Δτ_i, history'). The wall is a body of
    infinite mass and radius (R* = R_i, m* = m_i); the overlap is recomputed from r = R − δ_w
    and the contact radius uses δ_w. Scalars and tuples only, shared by the serial
    and the threaded wall loops."""
    delta_w = -gap
    r = radius_i - delta_w
    rinv = 1.0 / r
    normal = (d[0] * rinv, d[1] * rinv, d[2] * rinv)
    overlap = radius_i - r
    contact_radius = radius_i - 0.5 * delta_w
    v_rel = (v_i[0] - wall_velocity[0], v_i[1] - wall_velocity[1], v_i[2] - wall_velocity[2])
    v_n = normal_velocity(v_rel, normal)
    w = wall_rotation_term(contact_radius, omega_i, rinv)
    vtr = contact_point_velocity(v_rel, normal, v_n, d, w)
    df, dti, _, history = contact_response(
        model, 1,
        p, normal, overlap, r, radius_i, mass_i,
        radius_i, radius_i, mass_i, mass_i, contact_radius, contact_radius,
        v_n, vtr, w, history, dt, update_history)
    return df, dti, history


@njit(**JIT)
def compute_wall_forces(model, geometry_kind, c,
                        axis, position, cylinder_radius, center_b, center_c, wall_velocity, wall_type,
                        x, v, omega, radius, rmass, type_, in_group, n, atoms, history, dt, update_history,
                        f, torque):
    """Granular forces of one primitive wall (plane or cylinder) on the atoms of a group.

    atoms: int64[:], the atoms to visit (all of 0..n-1, or the engine's candidate list: an
    atom's wall force depends on that atom alone, so the visiting order changes no bit).
    history: float64[len(atoms), history_size], row q for atom atoms[q]; zeroed for every
    visited atom not touching the wall.
    """
    literally(model)
    literally(geometry_kind)
    for q in range(atoms.shape[0]):
        i = atoms[q]
        radius_i = radius[i]
        gap, d = wall_gap(geometry_kind, axis, position, cylinder_radius, center_b, center_c,
                          (x[i, 0], x[i, 1], x[i, 2]), radius_i)
        if in_group[i] == 0 or gap > 0.0:
            for col in range(history.shape[1]):
                history[q, col] = 0.0
            continue
        state = read_history(model, history, q)
        if geometry_kind == SPINNING_CYLINDER:
            v_wall = spinning_wall_velocity(axis, wall_velocity, center_b, center_c,
                                            (x[i, 0], x[i, 1], x[i, 2]))
        else:
            v_wall = wall_velocity
        df, dti, state = wall_response(
            model, type_pair_parameters(c, type_[i], wall_type), d, gap,
            radius_i, rmass[i], (v[i, 0], v[i, 1], v[i, 2]), (omega[i, 0], omega[i, 1], omega[i, 2]),
            v_wall, state, dt, update_history)
        write_history(model, history, q, state)
        for a in range(3):
            f[i, a] += df[a]
            torque[i, a] += dti[a]


@njit(parallel=True, **JIT)
def compute_wall_forces_threaded(model, geometry_kind, c, axis, position, cylinder_radius, center_b, center_c,
                                 wall_velocity, wall_type, x, v, omega, radius, rmass, type_, in_group, n,
                                 atoms, history, dt, update_history, f, torque):
    """compute_wall_forces with the visited atoms split over threads (each atom's wall force
    and history depend on that atom alone, and every listed atom appears once: bit-identical)."""
    literally(model)
    literally(geometry_kind)
    for q in prange(atoms.shape[0]):
        i = atoms[q]
        radius_i = radius[i]
        gap, d = wall_gap(geometry_kind, axis, position, cylinder_radius, center_b, center_c,
                          (x[i, 0], x[i, 1], x[i, 2]), radius_i)
        if in_group[i] == 0 or gap > 0.0:
            for col in range(history.shape[1]):
                history[q, col] = 0.0
            continue
        state = read_history(model, history, q)
        if geometry_kind == SPINNING_CYLINDER:
            v_wall = spinning_wall_velocity(axis, wall_velocity, center_b, center_c,
                                            (x[i, 0], x[i, 1], x[i, 2]))
        else:
            v_wall = wall_velocity
        df, dti, state = wall_response(
            model, type_pair_parameters(c, type_[i], wall_type), d, gap,
            radius_i, rmass[i], (v[i, 0], v[i, 1], v[i, 2]), (omega[i, 0], omega[i, 1], omega[i, 2]),
            v_wall, state, dt, update_history)
        write_history(model, history, q, state)
        for a in range(3):
            f[i, a] += df[a]
            torque[i, a] += dti[a]


@functools.lru_cache(maxsize=None)
def fast_kernels() -> dict:
    """The `-mode fast` kernels: the fastmath twins (physics/jit.py `fast_twin`) of the four
    loops above, built on first use. Same arguments and loop order; every law, step and
    geometry function they reach is a fastmath twin too, cached under its own name, so the
    exact kernels and their caches are never touched."""
    return {kernel.py_func.__name__: fast_twin(kernel)
            for kernel in (compute_pair_forces, compute_pair_forces_threaded, compute_wall_forces,
                           compute_wall_forces_threaded)}


def _kernel(exact, fast: bool):
    return fast_kernels()[exact.py_func.__name__] if fast else exact


# ---------------------------------------------------------------------------------------
# Python side: compile/load one specialisation per argument-type set, call its entry point
# ---------------------------------------------------------------------------------------


def _type_key(value):
    if isinstance(value, np.ndarray):
        flags = value.flags
        return (value.dtype.str, value.ndim, flags.c_contiguous, flags.f_contiguous, flags.writeable,
                flags.aligned)
    return type(value)


try:  # numba's own C-level type fingerprint (what its dispatcher keys on), ~0.3 µs each
    from numba._dispatcher import compute_fingerprint as _fingerprint

    def _type_keys(args: tuple) -> tuple:
        return tuple(map(_fingerprint, args))

except ImportError:  # pragma: no cover - a numba without it

    def _type_keys(args: tuple) -> tuple:
        return tuple(map(_type_key, args))


def _entry_point(dispatcher, literals: tuple[int, ...], fixed: tuple, args: tuple, cache: dict):
    """The compiled function for these literal ids, the kernel's fixed arguments (same
    types on every call) and the types of `args` (loaded from the on-disk cache when
    available). Calling it directly skips numba's per-call literal re-dispatch."""
    key = _type_keys(args)
    entry = cache.get(key)
    if entry is None:
        signature = tuple(types.literal(v) for v in literals) + tuple(numba.typeof(a) for a in fixed + args)
        dispatcher.compile(signature)
        entry = dispatcher.overloads[signature].entry_point
        cache[key] = entry
    return entry


class PairKernel:
    """Pair forces of one `pair_style gran` law (contract: docs/architecture.md). `fast`: the
    fastmath kernels of `-mode fast` (not bit-identical to LIGGGHTS)."""

    def __init__(self, spec: ContactSpec, materials: MaterialTable, fast: bool = False):
        self.spec = spec
        self.fast = bool(fast)
        self._serial = _kernel(compute_pair_forces, self.fast)
        self._threaded = _kernel(compute_pair_forces_threaded, self.fast)
        self.plan: KernelPlan = make_plan(spec)
        self.coefficients = contact_coefficients(spec, materials)
        self.history_size = self.plan.history_size
        # per history column: −1 if the partner's copy is negated (engine/history.py)
        self.history_signs = np.array(self.plan.history_signs, dtype=np.float64)
        self._literals = (self.plan.code,)
        self._fixed = (self.coefficients,)
        self._entries: dict = {}
        self._threaded_entries: dict = {}
        # after compute: the first pair (i, j) overlapping by more than the smaller radius, or −1
        self.overlap_pair = np.full(2, -1, np.int64)

    def compute(self, x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                history, touch, dt, update_history, f, torque) -> None:
        self.overlap_pair[:] = -1
        args = (x, v, omega, radius, rmass, type_, frozen, int(nlocal), first, neighbors, history, touch,
                float(dt), bool(update_history), f, torque, self.overlap_pair)
        _entry_point(self._serial, self._literals, self._fixed, args, self._entries)(
            *self._literals, *self._fixed, *args)

    def plan_threads(self, first, neighbors, nlocal, nchunk: int) -> tuple:
        """The chunk plan (and its work arrays) of `compute_threaded` for this list."""
        plan = plan_pair_chunks(first, neighbors, int(nlocal), int(nchunk))
        ncross = len(plan[2])
        return plan + (np.empty((ncross, 9)), np.empty(ncross, np.uint8), np.empty(int(nchunk), np.int64))

    def compute_threaded(self, x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                         history, touch, dt, update_history, f, torque, plan) -> None:
        """`compute` on numba threads (one chunk each), bit-identical to it; `plan` from
        plan_threads for the current list."""
        self.overlap_pair[:] = -1
        args = (x, v, omega, radius, rmass, type_, frozen, int(nlocal), first, neighbors, history, touch,
                float(dt), bool(update_history), f, torque, self.overlap_pair, *plan)
        _entry_point(self._threaded, self._literals, self._fixed, args, self._threaded_entries)(
            *self._literals, *self._fixed, *args)


class WallKernel:
    """Forces of one primitive `fix wall/gran` (plane or cylinder) with its own law (`fast`: as
    PairKernel's)."""

    def __init__(self, spec: ContactSpec, materials: MaterialTable, geometry: tuple, wall_type: int,
                 shear=None, fast: bool = False):
        self.spec = spec
        self.fast = bool(fast)
        self._serial = _kernel(compute_wall_forces, self.fast)
        self._threaded = _kernel(compute_wall_forces_threaded, self.fast)
        self.plan: KernelPlan = make_plan(spec)
        self.coefficients = contact_coefficients(spec, materials)
        self.history_size = self.plan.history_size
        self.geometry = geometry
        self.wall_type = int(wall_type)
        kind = geometry[0]
        self.axis = AXES[kind[0]]
        if kind.endswith("plane"):
            self.geometry_kind = PLANE
            self.position = float(geometry[1])
            self.cylinder_radius = self.center_b = self.center_c = 0.0
        elif kind.endswith("cylinder"):
            self.geometry_kind = CYLINDER
            self.position = 0.0
            self.cylinder_radius, self.center_b, self.center_c = (float(g) for g in geometry[1:4])
        else:
            raise ValueError(f"unknown primitive wall {kind!r}")
        velocity = [0.0, 0.0, 0.0]
        if shear is not None:
            shear_axis, speed = int(shear[0]), float(shear[1])
            if self.geometry_kind == CYLINDER and shear_axis != self.axis:
                # 3.8 turns the mantle about the axis: the speed is an angular velocity
                self.geometry_kind = SPINNING_CYLINDER
                velocity[self.axis] = speed
            else:
                velocity[shear_axis] = speed
        self.wall_velocity = tuple(velocity)
        self._literals = (self.plan.code, self.geometry_kind)
        self._fixed = (self.coefficients, self.axis,
                       self.position, self.cylinder_radius, self.center_b, self.center_c, self.wall_velocity,
                       self.wall_type)
        self._entries: dict = {}
        self._threaded_entries: dict = {}

    def compute(self, x, v, omega, radius, rmass, type_, in_group, n, history, dt, update_history,
                f, torque, atoms=None, threaded: bool = False) -> None:
        """`atoms` (int64[:], optional): visit only these atoms (the engine's candidates near
        the wall); `history` then has one row per listed atom (row q for atoms[q]). Without
        `atoms` every atom 0..n-1 is visited and history row i belongs to atom i."""
        if atoms is None:
            atoms = np.arange(int(n), dtype=np.int64)
        args = (x, v, omega, radius, rmass, type_, in_group, int(n), atoms, history, float(dt),
                bool(update_history), f, torque)
        if threaded:  # the same arithmetic per atom, the atoms split over numba's threads
            kernel, entries = self._threaded, self._threaded_entries
        else:
            kernel, entries = self._serial, self._entries
        _entry_point(kernel, self._literals, self._fixed, args, entries)(*self._literals, *self._fixed, *args)
