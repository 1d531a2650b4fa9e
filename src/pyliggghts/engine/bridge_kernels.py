"""The pair kernel of the liquid-bridge cohesion models (cohesion easo/capillary/viscous,
washino/capillary/viscous: physics/liquid_bridge.py). Loaded only by decks that use one.

It is engine/kernels.py's serial pair loop with two additions, in LIGGGHTS 3.8's order:
- the cohesion step reads both particles' surface liquid content and contributes a force
  vector and torques (capillary + viscous), before the tangential and rolling steps;
- pairs in the list that do not touch but are closer than the contact distance factor
  (r² < f²·(R_i + R_j)²) get the close step ("surfacesClose"): the bridge is stretched,
  formed or broken (the liquid of a broken bridge goes into liquidFlux), the other
  families' histories are zeroed and the pair stays flagged (its history survives a rebuild).
Kept apart so the dry kernels (and their disk cache) do not change. Serial only: a broken
bridge writes the fluxes of both atoms.
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np
from numba import literally, njit
from numba.extending import overload

from pyliggghts.engine.kernels import (
    JIT,
    PairKernel,
    _decoded,
    _entry_point,
    _layout,
    _literal,
    _step,
    read_history,
    type_pair_parameters,
    write_history,
)
from pyliggghts.physics.geometry import (
    contact_point_velocity,
    normal_velocity,
    pair_effective_mass,
    pair_effective_radius,
    pair_rotation_term,
)
from pyliggghts.physics.tangential import tangential_torque


@functools.lru_cache(maxsize=None)
def _zeros(size: int):
    """zeros() → the tuple (0.0,)·size (built like kernels._column_reader)."""
    if size == 0:
        @njit(inline="always")
        def zeros():
            return ()
        return zeros
    head = _zeros(size - 1)

    @njit(inline="always")
    def zeros():
        return head() + (0.0,)
    return zeros


def _bridge_steps(code: int):
    models, options = _decoded(code)
    cohesion = models["cohesion"]
    if not cohesion.bridge:
        raise numba.errors.TypingError(f"cohesion {cohesion.keyword} is not a liquid-bridge model")
    return models, options, _step(cohesion, tuple((k, options[k]) for k in cohesion.options), False)


def bridge_contact_response(model, p, normal, overlap, r, r_eff, m_eff, radius_i, radius_j, mass_i, mass_j,
                            contact_radius_i, contact_radius_j, v_n, vtr, omega_rel, liquid_i, liquid_j,
                            history, dt, update_history):
    """kernels.contact_response for a touching pair with a liquid bridge: (ΔF, Δτ_i, Δτ_j, history',
    w_i', w_j') (the liquid contents after the model's limit)."""
    raise TypeError("only callable from numba-compiled code (resolved by the @overload below)")


@overload(bridge_contact_response, prefer_literal=True, jit_options={"error_model": "numpy"})
def _bridge_contact_response(model, p, normal, overlap, r, r_eff, m_eff, radius_i, radius_j, mass_i, mass_j,
                             contact_radius_i, contact_radius_j, v_n, vtr, omega_rel, liquid_i, liquid_j,
                             history, dt, update_history):
    models, options, (touching, _close) = _bridge_steps(_literal(model))

    def step(family):
        chosen = models[family]
        return None if chosen.is_off else _step(chosen, tuple((k, options[k]) for k in chosen.options), False)

    NORMAL = step("normal")
    TANGENTIAL = step("tangential")
    ROLLING = step("rolling")
    HAS_TANGENTIAL = TANGENTIAL is not None
    HAS_ROLLING = ROLLING is not None
    COHESION = touching

    def impl(model, p, normal, overlap, r, r_eff, m_eff, radius_i, radius_j, mass_i, mass_j,
             contact_radius_i, contact_radius_j, v_n, vtr, omega_rel, liquid_i, liquid_j,
             history, dt, update_history):
        h_surface, h_normal, h_cohesion, h_tangential, h_rolling = history
        f_n, k_n, k_t, gamma_n, gamma_t, h_normal = NORMAL(p, r_eff, m_eff, overlap, v_n, h_normal,
                                                           update_history)
        df_x = 0.0 + f_n * normal[0]
        df_y = 0.0 + f_n * normal[1]
        df_z = 0.0 + f_n * normal[2]
        dfc, tci, tcj, f_n, h_cohesion, liquid_i, liquid_j = COHESION(
            p, f_n, r, radius_i, radius_j, normal, v_n, vtr, contact_radius_i, contact_radius_j, liquid_i, liquid_j,
            h_cohesion)
        df_x += dfc[0]
        df_y += dfc[1]
        df_z += dfc[2]
        dti_x = 0.0 + tci[0]
        dti_y = 0.0 + tci[1]
        dti_z = 0.0 + tci[2]
        dtj_x = 0.0 + tcj[0]
        dtj_y = 0.0 + tcj[1]
        dtj_z = 0.0 + tcj[2]
        if HAS_TANGENTIAL:
            f_t, h_tangential = TANGENTIAL(p, normal, vtr, k_t, gamma_t, f_n, h_tangential, dt, update_history)
            t = tangential_torque(normal, f_t)
            dti_x += -contact_radius_i * t[0]
            dti_y += -contact_radius_i * t[1]
            dti_z += -contact_radius_i * t[2]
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
                (h_surface, h_normal, h_cohesion, h_tangential, h_rolling), liquid_i, liquid_j)

    return impl


def bridge_close_response(model, p, d, rsq, radius_i, radius_j, v_rel, omega_i, omega_j, liquid_i, liquid_j,
                          history, dt):
    """A pair within the contact distance, not touching: (has force, ΔF, Δτ_i, Δτ_j, history',
    flux_i, flux_j, w_i', w_j'); every family but the cohesion gets its history zeroed (3.8's surfacesClose)."""
    raise TypeError("only callable from numba-compiled code (resolved by the @overload below)")


@overload(bridge_close_response, prefer_literal=True, jit_options={"error_model": "numpy"})
def _bridge_close_response(model, p, d, rsq, radius_i, radius_j, v_rel, omega_i, omega_j, liquid_i, liquid_j,
                           history, dt):
    code = _literal(model)
    _models, _options, (_touching, close) = _bridge_steps(code)
    (_, n_s), (_, n_n), _, (_, n_t), (_, n_r) = _layout(code)
    zs, zn, zt, zr = (_zeros(n) for n in (n_s, n_n, n_t, n_r))

    def impl(model, p, d, rsq, radius_i, radius_j, v_rel, omega_i, omega_j, liquid_i, liquid_j, history, dt):
        has_force, df, dti, dtj, h_cohesion, flux_i, flux_j, liquid_i, liquid_j = close(
            p, d, rsq, radius_i, radius_j, v_rel, omega_i, omega_j, liquid_i, liquid_j, history[2], dt)
        return (has_force, df, dti, dtj, (zs(), zn(), h_cohesion, zt(), zr()), flux_i, flux_j,
                liquid_i, liquid_j)

    return impl


@njit(inline="always")
def bridge_pair_response(model, p, d, rsq, radius_i, radius_j, mass_i, mass_j, frozen_i, frozen_j, v_rel,
                         omega_i, omega_j, liquid_i, liquid_j, history, dt, update_history):
    """kernels.pair_response with the two liquid contents."""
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
    return bridge_contact_response(model, p, normal, overlap, r, r_eff, m_eff, radius_i, radius_j, mass_i, mass_j,
                                   contact_radius_i, contact_radius_j, v_n, vtr, omega_rel, liquid_i, liquid_j,
                                   history, dt, update_history)


@njit(**JIT)
def compute_bridge_pair_forces(model, c, x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                               history, touch, dt, update_history, f, torque, overlap_pair,
                               liquid, liquid_flux, close_factor_sq):
    """compute_pair_forces (engine/kernels.py) with liquid bridges.

    liquid: float64[ntotal] surface liquid content (ghosts: their owner's; a model's limit lowers
    the values in place, as 3.8 does to its per-atom array); liquid_flux:
    float64[≥ nlocal], receives the owned atoms' flux of broken bridges; close_factor_sq: the
    contact distance factor squared (pairs with (R_i+R_j)² ≤ r² < f²(R_i+R_j)² are close)."""
    literally(model)
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            d = (x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2])
            rsq = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
            radius_i = radius[i]
            radius_j = radius[j]
            radsum = radius_i + radius_j
            v_rel = (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2])
            omega_i = (omega[i, 0], omega[i, 1], omega[i, 2])
            omega_j = (omega[j, 0], omega[j, 1], omega[j, 2])
            p = type_pair_parameters(c, type_[i], type_[j])
            if rsq < radsum * radsum:
                touch[k] = 1
                if overlap_pair[0] < 0:
                    radius_big = max(radius_i, radius_j)
                    if rsq < radius_big * radius_big:
                        overlap_pair[0] = i
                        overlap_pair[1] = j
                state = read_history(model, history, k)
                df, dti, dtj, state, liquid_i, liquid_j = bridge_pair_response(
                    model, p, d, rsq, radius_i, radius_j, rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0,
                    v_rel, omega_i, omega_j, liquid[i], liquid[j], state, dt, update_history)
                write_history(model, history, k, state)
                liquid[i] = liquid_i
                liquid[j] = liquid_j
            elif rsq < close_factor_sq * radsum * radsum:
                touch[k] = 1
                state = read_history(model, history, k)
                has_force, df, dti, dtj, state, flux_i, flux_j, liquid_i, liquid_j = bridge_close_response(
                    model, p, d, rsq, radius_i, radius_j, v_rel, omega_i, omega_j, liquid[i], liquid[j],
                    state, dt)
                write_history(model, history, k, state)
                liquid[i] = liquid_i
                liquid[j] = liquid_j
                liquid_flux[i] += flux_i
                if j < nlocal:
                    liquid_flux[j] += flux_j
                if not has_force:
                    continue
            else:
                continue
            for a in range(3):
                f[i, a] += df[a]
                torque[i, a] += dti[a]
            if j < nlocal:
                for a in range(3):
                    f[j, a] -= df[a]
                    torque[j, a] += dtj[a]


class BridgePairKernel(PairKernel):
    """PairKernel of a law with a liquid-bridge cohesion model (serial only)."""

    bridge = True

    def compute_bridge(self, x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors, history, touch,
                       dt, update_history, f, torque, liquid, liquid_flux, contact_distance_factor) -> None:
        self.overlap_pair[:] = -1
        factor = float(contact_distance_factor)
        args = (x, v, omega, radius, rmass, type_, frozen, int(nlocal), first, neighbors, history, touch,
                float(dt), bool(update_history), f, torque, self.overlap_pair,
                np.ascontiguousarray(liquid, dtype=np.float64), liquid_flux, factor * factor)
        _entry_point(compute_bridge_pair_forces, self._literals, self._fixed, args, self._entries)(
            *self._literals, *self._fixed, *args)
