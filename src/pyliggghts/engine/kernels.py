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
updates on every contact.

Per contact the sub-models run in LIGGGHTS's order surface → normal → cohesion →
tangential → rolling, into per-contact accumulators:
ΔF = ((0 + normal) + cohesion) + tangential, Δτ_i = (0 + tangential) − rolling,
Δτ_j = (0 + tangential) + rolling.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import literally, njit, types
from numba.extending import overload

from pyliggghts.config.contact import ContactSpec
from pyliggghts.config.materials import MaterialTable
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
            r = math.sqrt(rsq)
            rinv = 1.0 / r
            normal = (d[0] * rinv, d[1] * rinv, d[2] * rinv)
            overlap = radsum - r
            m_eff = pair_effective_mass(rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0)
            r_eff = pair_effective_radius(radius_i, radius_j)
            v_rel = (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2])
            v_n = normal_velocity(v_rel, normal)
            contact_radius_i = radius_i - 0.5 * overlap
            contact_radius_j = radius_j - 0.5 * overlap
            omega_i = (omega[i, 0], omega[i, 1], omega[i, 2])
            omega_j = (omega[j, 0], omega[j, 1], omega[j, 2])
            w = pair_rotation_term(contact_radius_i, omega_i, contact_radius_j, omega_j, rinv)
            vtr = contact_point_velocity(v_rel, normal, v_n, d, w)
            omega_rel = (omega_i[0] - omega_j[0], omega_i[1] - omega_j[1], omega_i[2] - omega_j[2])
            shear, torque_history = read_history(history, k, shear_column, rolling_column)
            df, dti, dtj, shear, torque_history = contact_response(
                normal_model, tangential_model, cohesion_model, rolling_model,
                tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                tangential_reduce, torsion_torque, 0,
                type_pair_parameters(c, type_[i], type_[j]), normal, overlap, r, r_eff, m_eff,
                radius_i, radius_j, rmass[i], rmass[j], contact_radius_i, contact_radius_j,
                v_n, vtr, omega_rel, shear, torque_history, dt, update_history)
            if update_history:
                write_history(history, k, shear_column, rolling_column, shear, torque_history)
            for a in range(3):
                f[i, a] += df[a]
                torque[i, a] += dti[a]
            if j < nlocal:
                for a in range(3):
                    f[j, a] -= df[a]
                    torque[j, a] += dtj[a]


@njit(**JIT)
def compute_wall_forces(normal_model, tangential_model, cohesion_model, rolling_model,
                        tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
                        tangential_reduce, torsion_torque, geometry_kind, c, shear_column, rolling_column,
                        axis, position, cylinder_radius, center_b, center_c, wall_velocity, wall_type,
                        x, v, omega, radius, rmass, type_, in_group, n, atoms, history, dt, update_history,
                        f, torque):
    """Granular forces of one primitive wall (plane or cylinder) on the atoms of a group.

    The wall is a body of infinite mass and radius (R* = R_i, m* = m_i); contact iff the
    gap D ≤ 0; overlap is recomputed from r = R − δ_w, the contact radius uses δ_w (§0.2).
    history: float64[n, history_size], zeroed for every visited atom not touching the wall.
    atoms: int64[:], the atoms to visit (all of 0..n-1, or the engine's candidate list: an
    atom's wall force depends on that atom alone, so the visiting order changes no bit).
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
    axis_b = (axis + 1) % 3
    axis_c = (axis + 2) % 3
    for q in range(atoms.shape[0]):
        i = atoms[q]
        radius_i = radius[i]
        if geometry_kind == PLANE:
            gap, d_axis = plane_wall_gap(x[i, axis], position, radius_i)
            if axis == 0:
                d = (d_axis, -0.0, -0.0)
            elif axis == 1:
                d = (-0.0, d_axis, -0.0)
            else:
                d = (-0.0, -0.0, d_axis)
        else:
            gap, d_b, d_c = cylinder_wall_gap(x[i, axis_b] - center_b, x[i, axis_c] - center_c,
                                              cylinder_radius, radius_i)
            if axis == 0:
                d = (-0.0, d_b, d_c)
            elif axis == 1:
                d = (d_c, -0.0, d_b)
            else:
                d = (d_b, d_c, -0.0)
        if in_group[i] == 0 or gap > 0.0:
            for col in range(history.shape[1]):
                history[i, col] = 0.0
            continue
        delta_w = -gap
        r = radius_i - delta_w
        rinv = 1.0 / r
        normal = (d[0] * rinv, d[1] * rinv, d[2] * rinv)
        overlap = radius_i - r
        contact_radius = radius_i - 0.5 * delta_w
        v_rel = (v[i, 0] - wall_velocity[0], v[i, 1] - wall_velocity[1], v[i, 2] - wall_velocity[2])
        v_n = normal_velocity(v_rel, normal)
        omega_i = (omega[i, 0], omega[i, 1], omega[i, 2])
        w = wall_rotation_term(contact_radius, omega_i, rinv)
        vtr = contact_point_velocity(v_rel, normal, v_n, d, w)
        shear, torque_history = read_history(history, i, shear_column, rolling_column)
        df, dti, _, shear, torque_history = contact_response(
            normal_model, tangential_model, cohesion_model, rolling_model,
            tangential_damping, limit_force, kt_to_kn_user, viscous, absolute_damping,
            tangential_reduce, torsion_torque, 1,
            type_pair_parameters(c, type_[i], wall_type), normal, overlap, r, radius_i, rmass[i],
            radius_i, radius_i, rmass[i], rmass[i], contact_radius, contact_radius,
            v_n, vtr, w, shear, torque_history, dt, update_history)
        if update_history:
            write_history(history, i, shear_column, rolling_column, shear, torque_history)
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
        # after compute: the first pair (i, j) overlapping by more than the smaller radius, or −1
        self.overlap_pair = np.full(2, -1, np.int64)

    def compute(self, x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                history, touch, dt, update_history, f, torque) -> None:
        self.overlap_pair[:] = -1
        args = (x, v, omega, radius, rmass, type_, frozen, int(nlocal), first, neighbors, history, touch,
                float(dt), bool(update_history), f, torque, self.overlap_pair)
        _entry_point(compute_pair_forces, self._literals, self._fixed, args, self._entries)(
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

    def compute(self, x, v, omega, radius, rmass, type_, in_group, n, history, dt, update_history,
                f, torque, atoms=None) -> None:
        """`atoms` (int64[:], optional): visit only these atoms (the engine's candidates near
        the wall); every other atom must already have a zero history row."""
        if atoms is None:
            atoms = np.arange(int(n), dtype=np.int64)
        args = (x, v, omega, radius, rmass, type_, in_group, int(n), atoms, history, float(dt),
                bool(update_history), f, torque)
        _entry_point(compute_wall_forces, self._literals, self._fixed, args, self._entries)(
            *self._literals, *self._fixed, *args)
