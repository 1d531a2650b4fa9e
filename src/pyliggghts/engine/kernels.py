"""Pair and wall granular force kernels (spec contact_models.md §0-§4, §10).

One module-level numba function per loop (pairs, walls), specialised on literal model ids
and option flags. The per-contact laws are chosen by two `@overload` selectors
(`normal_coefficients`, `contact_response`) that bake the literal ids into their
implementation as constants; numba prunes the branches of absent sub-models before typing,
so a hertz-only scene neither types nor compiles any rolling, cohesion or viscous code.
(A plain `if model == 2` on a literal argument is NOT pruned by numba 0.68: its branch
pruner resolves literal arguments only against None.) Each specialisation is cached on
disk (`cache=True`); the Python wrappers compile (or load) it once and then call its entry
point directly: calling the dispatcher with plain ints would retry a non-literal compile
on every call (~12 ms).

Inside the loops, per-contact functions get only scalars and tuples (type-pair parameters,
history values): arrays passed to a non-inlined function cost atomic reference-count
updates on every contact (a shared per-contact helper that took the arrays made the pair
loop 6-8x slower). So the serial and the threaded loops spell out the same few array reads
and writes around the shared scalar functions (`pair_response`, `wall_gap`, `wall_response`);
one source cannot serve both either: numba's disk cache keys a function by its byte code,
not by its `parallel` flag.

Per contact the sub-models run in LIGGGHTS's order surface → normal → cohesion →
tangential → rolling, into per-contact accumulators:
ΔF = ((0 + normal) + cohesion) + tangential, Δτ_i = (0 + tangential) − rolling,
Δτ_j = (0 + tangential) + rolling.
"""

from __future__ import annotations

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
    CDT,
    COHESION_OFF,
    CYLINDER,
    EPSD,
    EPSD2,
    EPSD3,
    HERTZ,
    HERTZ_STIFFNESS,
    HISTORY,
    HOOKE,
    HOOKE_STIFFNESS,
    PLANE,
    ROLLING_OFF,
    TANGENTIAL_OFF,
    SJKR,
    KernelPlan,
    TypePairParameters,
    contact_coefficients,
    make_plan,
)
from pyliggghts.physics.cohesion import (
    cohesion_force,
    sjkr2_pair_area,
    sjkr2_wall_area,
    sjkr_pair_area,
    sjkr_wall_area,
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
from pyliggghts.physics.normal import (
    KT_TO_KN_USER,
    hertz_coefficients,
    hertz_stiffness_coefficients,
    hooke_damping,
    hooke_stiffness,
    normal_force,
    viscous_log_restitution,
)
from pyliggghts.physics.rolling import (
    cdt_pair_torque,
    cdt_wall_torque,
    epsd2_rolling_stiffness,
    epsd3_rolling_stiffness,
    epsd_damping_coefficient,
    epsd_rolling_stiffness,
    epsd_spring_torque,
    pair_rolling_inertia,
    remove_normal_part,
    wall_rolling_inertia,
)
from pyliggghts.physics.tangential import (
    advance_shear_history,
    history_tangential_force,
    no_history_tangential_force,
    sliding_shear_history,
    tangential_torque,
)

JIT = dict(cache=True, error_model="numpy")


@njit(inline="always")
def type_pair_parameters(c, ti, tj):
    """TypePairParameters of types (ti, tj). Inlined into the loops on purpose: handing
    the table arrays to a per-contact function costs atomic reference-count updates on
    every contact (numba cannot prune them there); scalars by value cost nothing, and
    LLVM drops the loads a model does not use."""
    return TypePairParameters(
        c.y_eff[ti, tj], c.g_eff[ti, tj], c.beta[ti, tj], c.log_restitution[ti, tj], c.characteristic_velocity,
        c.kn[ti, tj], c.kt[ti, tj], c.gamman[ti, tj], c.gammat[ti, tj], c.fluid_viscosity[ti, tj],
        c.critical_stokes[ti, tj], c.log_max_restitution[ti, tj], c.friction[ti, tj], c.rolling_friction[ti, tj],
        c.rolling_viscous_damping[ti, tj], c.rolling_stiffness, c.cohesion_energy_density[ti, tj])


def _literal(value_type):
    """The Python value of a numba literal argument type (model ids and flags)."""
    if not isinstance(value_type, types.Literal):
        raise numba.errors.TypingError("contact kernels need literal model ids and flags")
    return value_type.literal_value


def normal_coefficients(normal_model, tangential_damping, kt_to_kn_user, viscous, absolute_damping,
                        p, r_eff, m_eff, overlap, v_n):
    """(k_n, k_t, γ_n, γ_t) of one contact for the literal normal model (§1.2).

    Resolved at compile time by the overload below: the literal ids become constants of
    the returned implementation, so numba prunes the branches of absent models before
    typing them (they are neither typed nor compiled)."""
    raise TypeError("only callable from numba-compiled code (resolved by the @overload below)")


@overload(normal_coefficients, prefer_literal=True, jit_options={"error_model": "numpy"})
def _normal_coefficients(normal_model, tangential_damping, kt_to_kn_user, viscous, absolute_damping,
                         p, r_eff, m_eff, overlap, v_n):
    NORMAL = _literal(normal_model)
    DAMP_T = _literal(tangential_damping)
    KT_TO_KN = _literal(kt_to_kn_user)
    VISCOUS = _literal(viscous)
    ABSOLUTE = _literal(absolute_damping)

    def impl(normal_model, tangential_damping, kt_to_kn_user, viscous, absolute_damping,
             p, r_eff, m_eff, overlap, v_n):
        if NORMAL == HERTZ:
            k_n, k_t, gamma_n, gamma_t = hertz_coefficients(p.y_eff, p.g_eff, p.beta,
                                                            r_eff, m_eff, overlap)
        elif NORMAL == HOOKE:
            k_n = hooke_stiffness(p.y_eff, r_eff, m_eff, p.characteristic_velocity)
            k_t = k_n
            if KT_TO_KN:
                k_t = k_n * KT_TO_KN_USER
            if VISCOUS:
                log_e = viscous_log_restitution(m_eff, v_n, r_eff, p.fluid_viscosity,
                                                p.critical_stokes, p.log_max_restitution)
            else:
                log_e = p.log_restitution
            gamma_n = hooke_damping(k_n, m_eff, log_e)
            gamma_t = gamma_n
        elif NORMAL == HOOKE_STIFFNESS:
            k_n = p.kn
            k_t = p.kt
            if ABSOLUTE:
                gamma_n = p.gamman  # the tables hold gamman_abs/gammat_abs here
                gamma_t = p.gammat
            else:
                gamma_n = m_eff * p.gamman
                gamma_t = m_eff * p.gammat
        else:  # HERTZ_STIFFNESS
            k_n, k_t, gamma_n, gamma_t = hertz_stiffness_coefficients(
                p.kn, p.kt, p.gamman, p.gammat, r_eff, m_eff, overlap)
        if not DAMP_T:
            gamma_t = 0.0
        return k_n, k_t, gamma_n, gamma_t

    return impl


def contact_response(normal_model, tangential_model, cohesion_model, rolling_model,
                     tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                     tangential_reduce, torsion_torque, wall,
                     p, normal, overlap, r, r_eff, m_eff,
                     radius_i, radius_j, mass_i, mass_j, contact_radius_i, contact_radius_j,
                     v_n, vtr, omega_rel, shear, torque_history, dt, update_history):
    """Force on i, torques on i and j (the force on j is −ΔF) and the new history
    (shear ξ, rolling T_h) of one contact: (ΔF, Δτ_i, Δτ_j, ξ', T_h').

    The first twelve arguments are literal ints (model ids, on/off flags, `wall`); the
    overload below turns them into constants, so the sub-models a scene does not use are
    pruned before typing. `wall` = 1 selects the wall forms of cdt, the cohesion areas and
    I_r (R* = radius_i, m* = mass_i; the j-side values are then ignored). The history
    comes in and goes out as tuples (passing the history array itself would cost two
    atomic reference-count updates per contact); it is advanced only when
    `update_history`, and returned unchanged by models that keep none.
    """
    raise TypeError("only callable from numba-compiled code (resolved by the @overload below)")


@overload(contact_response, prefer_literal=True, jit_options={"error_model": "numpy"})
def _contact_response(normal_model, tangential_model, cohesion_model, rolling_model,
                      tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                      tangential_reduce, torsion_torque, wall,
                      p, normal, overlap, r, r_eff, m_eff,
                      radius_i, radius_j, mass_i, mass_j, contact_radius_i, contact_radius_j,
                      v_n, vtr, omega_rel, shear, torque_history, dt, update_history):
    TANGENTIAL = _literal(tangential_model)
    COHESION = _literal(cohesion_model)
    ROLLING = _literal(rolling_model)
    LIMIT_FORCE = _literal(limit_force)
    REDUCE = _literal(tangential_reduce)
    TORSION = _literal(torsion_torque)
    WALL = _literal(wall)

    def impl(normal_model, tangential_model, cohesion_model, rolling_model,
             tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
             tangential_reduce, torsion_torque, wall,
             p, normal, overlap, r, r_eff, m_eff,
             radius_i, radius_j, mass_i, mass_j, contact_radius_i, contact_radius_j,
             v_n, vtr, omega_rel, shear, torque_history, dt, update_history):
        k_n, k_t, gamma_n, gamma_t = normal_coefficients(normal_model, tangential_damping, kt_to_kn_user,
                                                         viscous, absolute_damping, p,
                                                         r_eff, m_eff, overlap, v_n)
        f_n = normal_force(k_n, gamma_n, overlap, v_n)
        if LIMIT_FORCE:
            if f_n < 0.0:
                f_n = 0.0
        df_x = 0.0 + f_n * normal[0]
        df_y = 0.0 + f_n * normal[1]
        df_z = 0.0 + f_n * normal[2]

        if COHESION != COHESION_OFF:
            if COHESION == SJKR:
                if WALL:
                    area = sjkr_wall_area(radius_i, r)
                else:
                    area = sjkr_pair_area(r, radius_i, radius_j)
            else:
                if WALL:
                    area = sjkr2_wall_area(radius_i, r)
                else:
                    area = sjkr2_pair_area(r, radius_i, radius_j)
            f_coh = cohesion_force(p.cohesion_energy_density, area)
            df_x += f_coh * normal[0]
            df_y += f_coh * normal[1]
            df_z += f_coh * normal[2]
            if REDUCE:
                f_n = f_n + f_coh

        dti_x = 0.0
        dti_y = 0.0
        dti_z = 0.0
        dtj_x = 0.0
        dtj_y = 0.0
        dtj_z = 0.0
        if TANGENTIAL != TANGENTIAL_OFF:
            mu = p.friction
            if TANGENTIAL == HISTORY:
                if update_history:
                    shear = advance_shear_history(shear, vtr, normal, dt)
                f_t, capped = history_tangential_force(shear, vtr, k_t, gamma_t, f_n, mu)
                if update_history and capped:
                    shear = sliding_shear_history(f_t, k_t)
            else:
                f_t = no_history_tangential_force(vtr, gamma_t, f_n, mu)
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

        if ROLLING != ROLLING_OFF:
            mu_r = p.rolling_friction
            if ROLLING == CDT:
                if WALL:
                    tr = cdt_wall_torque(omega_rel, mu_r, k_n, overlap, radius_i)
                else:
                    tr = cdt_pair_torque(omega_rel, mu_r, k_n, overlap, r_eff)
                if not TORSION:
                    tr = remove_normal_part(tr, normal)
            else:
                if TORSION:
                    omega_t = omega_rel
                else:
                    omega_t = remove_normal_part(omega_rel, normal)
                if ROLLING == EPSD:
                    k_r = epsd_rolling_stiffness(k_n, mu_r, r_eff)
                elif ROLLING == EPSD2:
                    k_r = epsd2_rolling_stiffness(k_t, r_eff)
                else:
                    k_r = epsd3_rolling_stiffness(p.rolling_stiffness, k_n, mu_r, r_eff)
                tr, limited = epsd_spring_torque(torque_history, omega_t, k_r, dt, f_n, r_eff, mu_r)
                if update_history:
                    torque_history = tr  # stored without the dashpot
                if ROLLING != EPSD2:
                    if not limited:  # the dashpot acts only below the plastic limit
                        if WALL:
                            inertia = wall_rolling_inertia(mass_i, radius_i)
                        else:
                            inertia = pair_rolling_inertia(mass_i, radius_i, mass_j, radius_j)
                        damping = epsd_damping_coefficient(p.rolling_viscous_damping, inertia, k_r)
                        tr = (tr[0] + damping * omega_t[0], tr[1] + damping * omega_t[1],
                              tr[2] + damping * omega_t[2])
            dti_x -= tr[0]
            dti_y -= tr[1]
            dti_z -= tr[2]
            dtj_x += tr[0]
            dtj_y += tr[1]
            dtj_z += tr[2]
        return (df_x, df_y, df_z), (dti_x, dti_y, dti_z), (dtj_x, dtj_y, dtj_z), shear, torque_history

    return impl


@njit(inline="always")
def read_history(history, row, shear_column, rolling_column):
    """(ξ, T_h) of one contact; zeros for the columns a law does not keep (column −1)."""
    shear = (0.0, 0.0, 0.0)
    torque_history = (0.0, 0.0, 0.0)
    if shear_column >= 0:
        shear = (history[row, shear_column], history[row, shear_column + 1], history[row, shear_column + 2])
    if rolling_column >= 0:
        torque_history = (history[row, rolling_column], history[row, rolling_column + 1],
                          history[row, rolling_column + 2])
    return shear, torque_history


@njit(inline="always")
def write_history(history, row, shear_column, rolling_column, shear, torque_history):
    if shear_column >= 0:
        for a in range(3):
            history[row, shear_column + a] = shear[a]
    if rolling_column >= 0:
        for a in range(3):
            history[row, rolling_column + a] = torque_history[a]


@njit(inline="always")
def pair_response(normal_model, tangential_model, cohesion_model, rolling_model,
                  tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                  tangential_reduce, torsion_torque, p, d, rsq, radius_i, radius_j, mass_i, mass_j,
                  frozen_i, frozen_j, v_rel, omega_i, omega_j, shear, torque_history, dt, update_history):
    """One touching pair: (ΔF, Δτ_i, Δτ_j, ξ', T_h') from d = x_i − x_j, r² = |d|² and the two
    spheres' scalars (§0.1). Scalars and tuples only — an array argument would cost atomic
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
        normal_model, tangential_model, cohesion_model, rolling_model,
        tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
        tangential_reduce, torsion_torque, 0,
        p, normal, overlap, r, r_eff, m_eff,
        radius_i, radius_j, mass_i, mass_j, contact_radius_i, contact_radius_j,
        v_n, vtr, omega_rel, shear, torque_history, dt, update_history)


@njit(**JIT)
def compute_pair_forces(normal_model, tangential_model, cohesion_model, rolling_model,
                        tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                        tangential_reduce, torsion_torque, c, shear_column, rolling_column,
                        x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                        history, touch, dt, update_history, f, torque, overlap_pair):
    """Granular pair forces over a half CSR neighbour list (newton off, §0.1, §11.3).

    x, v, omega, f, torque: float64[ntotal, 3]; radius, rmass: float64[ntotal];
    type_: int32[ntotal]; frozen: uint8[ntotal]; first: int[nlocal + 1]; neighbors: int[m];
    history: float64[m, history_size]; touch: uint8[m] (set to 1 on overlap).
    Forces on ghost partners (j ≥ nlocal) are discarded.
    overlap_pair: int64[2], (−1, −1) on entry; receives the first pair in list order whose
    overlap (R_i + R_j) − r exceeds the smaller radius, i.e. r < max(R_i, R_j) (the engine's
    blow-up test, done here because this loop already has r² of every pair).
    """
    literally(normal_model)
    literally(tangential_model)
    literally(cohesion_model)
    literally(rolling_model)
    literally(tangential_damping)
    literally(limit_force)
    literally(kt_to_kn_user)
    literally(viscous)
    literally(absolute_damping)
    literally(tangential_reduce)
    literally(torsion_torque)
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
            shear, torque_history = read_history(history, k, shear_column, rolling_column)
            df, dti, dtj, shear, torque_history = pair_response(
                normal_model, tangential_model, cohesion_model, rolling_model,
                tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                tangential_reduce, torsion_torque, type_pair_parameters(c, type_[i], type_[j]),
                d, rsq, radius_i, radius_j, rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0,
                (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]),
                (omega[i, 0], omega[i, 1], omega[i, 2]), (omega[j, 0], omega[j, 1], omega[j, 2]),
                shear, torque_history, dt, update_history)
            if update_history:
                write_history(history, k, shear_column, rolling_column, shear, torque_history)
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
def compute_pair_forces_threaded(normal_model, tangential_model, cohesion_model, rolling_model,
                                 tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                                 tangential_reduce, torsion_torque, c, shear_column, rolling_column,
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
    literally(normal_model)
    literally(tangential_model)
    literally(cohesion_model)
    literally(rolling_model)
    literally(tangential_damping)
    literally(limit_force)
    literally(kt_to_kn_user)
    literally(viscous)
    literally(absolute_damping)
    literally(tangential_reduce)
    literally(torsion_torque)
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
        shear, torque_history = read_history(history, k, shear_column, rolling_column)
        df, dti, dtj, shear, torque_history = pair_response(
            normal_model, tangential_model, cohesion_model, rolling_model,
            tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
            tangential_reduce, torsion_torque, type_pair_parameters(c, type_[i], type_[j]),
            d, rsq, radius_i, radius_j, rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0,
            (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]),
            (omega[i, 0], omega[i, 1], omega[i, 2]), (omega[j, 0], omega[j, 1], omega[j, 2]),
            shear, torque_history, dt, update_history)
        if update_history:
            write_history(history, k, shear_column, rolling_column, shear, torque_history)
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
                shear, torque_history = read_history(history, k, shear_column, rolling_column)
                df, dti, dtj, shear, torque_history = pair_response(
                    normal_model, tangential_model, cohesion_model, rolling_model,
                    tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                    tangential_reduce, torsion_torque, type_pair_parameters(c, type_[i], type_[j]),
                    d, rsq, radius_i, radius_j, rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0,
                    (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]),
                    (omega[i, 0], omega[i, 1], omega[i, 2]), (omega[j, 0], omega[j, 1], omega[j, 2]),
                    shear, torque_history, dt, update_history)
                if update_history:
                    write_history(history, k, shear_column, rolling_column, shear, torque_history)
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
    the wall→particle vector d in xyz (§0.2, §10). x_i: the atom's position as a tuple."""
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
def wall_response(normal_model, tangential_model, cohesion_model, rolling_model,
                  tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                  tangential_reduce, torsion_torque, p, d, gap, radius_i, mass_i, v_i, omega_i,
                  wall_velocity, shear, torque_history, dt, update_history):
    """One atom touching a wall (gap D ≤ 0): (ΔF, Δτ_i, ξ', T_h'). The wall is a body of
    infinite mass and radius (R* = R_i, m* = m_i); the overlap is recomputed from r = R − δ_w
    and the contact radius uses δ_w (§0.2). Scalars and tuples only, shared by the serial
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
    df, dti, _, shear, torque_history = contact_response(
        normal_model, tangential_model, cohesion_model, rolling_model,
        tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
        tangential_reduce, torsion_torque, 1,
        p, normal, overlap, r, radius_i, mass_i,
        radius_i, radius_i, mass_i, mass_i, contact_radius, contact_radius,
        v_n, vtr, w, shear, torque_history, dt, update_history)
    return df, dti, shear, torque_history


@njit(**JIT)
def compute_wall_forces(normal_model, tangential_model, cohesion_model, rolling_model,
                        tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                        tangential_reduce, torsion_torque, geometry_kind, c, shear_column, rolling_column,
                        axis, position, cylinder_radius, center_b, center_c, wall_velocity, wall_type,
                        x, v, omega, radius, rmass, type_, in_group, n, atoms, history, dt, update_history,
                        f, torque):
    """Granular forces of one primitive wall (plane or cylinder) on the atoms of a group.

    atoms: int64[:], the atoms to visit (all of 0..n-1, or the engine's candidate list: an
    atom's wall force depends on that atom alone, so the visiting order changes no bit).
    history: float64[len(atoms), history_size], row q for atom atoms[q]; zeroed for every
    visited atom not touching the wall.
    """
    literally(normal_model)
    literally(tangential_model)
    literally(cohesion_model)
    literally(rolling_model)
    literally(tangential_damping)
    literally(limit_force)
    literally(kt_to_kn_user)
    literally(viscous)
    literally(absolute_damping)
    literally(tangential_reduce)
    literally(torsion_torque)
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
        shear, torque_history = read_history(history, q, shear_column, rolling_column)
        df, dti, shear, torque_history = wall_response(
            normal_model, tangential_model, cohesion_model, rolling_model,
            tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
            tangential_reduce, torsion_torque, type_pair_parameters(c, type_[i], wall_type), d, gap,
            radius_i, rmass[i], (v[i, 0], v[i, 1], v[i, 2]), (omega[i, 0], omega[i, 1], omega[i, 2]),
            wall_velocity, shear, torque_history, dt, update_history)
        if update_history:
            write_history(history, q, shear_column, rolling_column, shear, torque_history)
        for a in range(3):
            f[i, a] += df[a]
            torque[i, a] += dti[a]


@njit(parallel=True, **JIT)
def compute_wall_forces_threaded(normal_model, tangential_model, cohesion_model, rolling_model,
                                 tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                                 tangential_reduce, torsion_torque, geometry_kind, c, shear_column,
                                 rolling_column, axis, position, cylinder_radius, center_b, center_c,
                                 wall_velocity, wall_type, x, v, omega, radius, rmass, type_, in_group, n,
                                 atoms, history, dt, update_history, f, torque):
    """compute_wall_forces with the visited atoms split over threads (each atom's wall force
    and history depend on that atom alone, and every listed atom appears once: bit-identical)."""
    literally(normal_model)
    literally(tangential_model)
    literally(cohesion_model)
    literally(rolling_model)
    literally(tangential_damping)
    literally(limit_force)
    literally(kt_to_kn_user)
    literally(viscous)
    literally(absolute_damping)
    literally(tangential_reduce)
    literally(torsion_torque)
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
        shear, torque_history = read_history(history, q, shear_column, rolling_column)
        df, dti, shear, torque_history = wall_response(
            normal_model, tangential_model, cohesion_model, rolling_model,
            tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
            tangential_reduce, torsion_torque, type_pair_parameters(c, type_[i], wall_type), d, gap,
            radius_i, rmass[i], (v[i, 0], v[i, 1], v[i, 2]), (omega[i, 0], omega[i, 1], omega[i, 2]),
            wall_velocity, shear, torque_history, dt, update_history)
        if update_history:
            write_history(history, q, shear_column, rolling_column, shear, torque_history)
        for a in range(3):
            f[i, a] += df[a]
            torque[i, a] += dti[a]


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
    """Pair forces of one `pair_style gran` law (contract: docs/architecture.md)."""

    def __init__(self, spec: ContactSpec, materials: MaterialTable):
        self.spec = spec
        self.plan: KernelPlan = make_plan(spec)
        self.coefficients = contact_coefficients(spec, materials)
        self.history_size = self.plan.history_size
        self._literals = self.plan.literals()
        self._fixed = (self.coefficients, self.plan.shear_column, self.plan.rolling_column)
        self._entries: dict = {}
        self._threaded_entries: dict = {}
        # after compute: the first pair (i, j) overlapping by more than the smaller radius, or −1
        self.overlap_pair = np.full(2, -1, np.int64)

    def compute(self, x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                history, touch, dt, update_history, f, torque) -> None:
        self.overlap_pair[:] = -1
        args = (x, v, omega, radius, rmass, type_, frozen, int(nlocal), first, neighbors, history, touch,
                float(dt), bool(update_history), f, torque, self.overlap_pair)
        _entry_point(compute_pair_forces, self._literals, self._fixed, args, self._entries)(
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
        _entry_point(compute_pair_forces_threaded, self._literals, self._fixed, args, self._threaded_entries)(
            *self._literals, *self._fixed, *args)


class WallKernel:
    """Forces of one primitive `fix wall/gran` (plane or cylinder) with its own law."""

    def __init__(self, spec: ContactSpec, materials: MaterialTable, geometry: tuple, wall_type: int,
                 shear=None):
        self.spec = spec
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
                # a rotating cylinder mantle; LIGGGHTS's behaviour there is unverified
                raise ValueError("shear of a cylinder wall is supported only along its own axis")
            velocity[shear_axis] = speed
        self.wall_velocity = tuple(velocity)
        self._literals = self.plan.literals() + (self.geometry_kind,)
        self._fixed = (self.coefficients, self.plan.shear_column, self.plan.rolling_column, self.axis,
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
            kernel, entries = compute_wall_forces_threaded, self._threaded_entries
        else:
            kernel, entries = compute_wall_forces, self._entries
        _entry_point(kernel, self._literals, self._fixed, args, entries)(*self._literals, *self._fixed, *args)
