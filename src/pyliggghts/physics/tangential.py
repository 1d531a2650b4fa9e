"""Tangential (friction) laws (spec contact_models.md §2).

`history`: a linear spring on the shear displacement ξ (shear_history) with a Coulomb cap;
`no_history`: viscous friction capped at μ|F_n|. Vectors are 3-tuples.
"""

from __future__ import annotations

import math

from numba import njit

JIT = dict(cache=True, error_model="numpy")


@njit(**JIT)
def advance_shear_history(shear, vtr, normal, dt):
    """ξ += vtr·dt, then drop the normal part: ξ −= (ξ·n) n (no rescaling to keep |ξ|)."""
    s_x = shear[0] + vtr[0] * dt
    s_y = shear[1] + vtr[1] * dt
    s_z = shear[2] + vtr[2] * dt
    rho = (s_x * normal[0] + s_y * normal[1]) + s_z * normal[2]
    return s_x - rho * normal[0], s_y - rho * normal[1], s_z - rho * normal[2]


@njit(**JIT)
def history_tangential_force(shear, vtr, k_t, gamma_t, f_n, mu):
    """Shear-history friction. Returns (F_t, capped): capped is True when the Coulomb cap
    scaled a non-zero spring force (then the caller resets ξ).

    F_el = −k_t ξ. Sliding when k_t|ξ| > μ|F_n|: F_t = F_el·(μ|F_n|/(k_t|ξ|)), no damping
    (F_t = 0 if |ξ| = 0). Sticking: F_t = F_el − γ_t vtr (the damping is not capped).
    """
    shear_mag = math.sqrt((shear[0] * shear[0] + shear[1] * shear[1]) + shear[2] * shear[2])
    fel_x = -(k_t * shear[0])
    fel_y = -(k_t * shear[1])
    fel_z = -(k_t * shear[2])
    f_shear = k_t * shear_mag
    f_max = mu * math.fabs(f_n)
    if f_shear > f_max:
        if shear_mag != 0.0:
            ratio = f_max / f_shear
            return (fel_x * ratio, fel_y * ratio, fel_z * ratio), True
        return (0.0, 0.0, 0.0), False
    return (fel_x - gamma_t * vtr[0], fel_y - gamma_t * vtr[1], fel_z - gamma_t * vtr[2]), False


@njit(**JIT)
def sliding_shear_history(f_t, k_t):
    """While sliding, the spring is reset to the capped force: ξ = −F_t/k_t."""
    return -f_t[0] / k_t, -f_t[1] / k_t, -f_t[2] / k_t


@njit(**JIT)
def no_history_tangential_force(vtr, gamma_t, f_n, mu):
    """F_t = −g vtr with g = γ_t, or μ|F_n|/|vtr| when γ_t|vtr| exceeds μ|F_n|."""
    v_rel = math.sqrt((vtr[0] * vtr[0] + vtr[1] * vtr[1]) + vtr[2] * vtr[2])
    f_max = mu * math.fabs(f_n)
    if f_max < gamma_t * v_rel:
        g = f_max / v_rel
    else:
        g = gamma_t
    return (-g) * vtr[0], (-g) * vtr[1], (-g) * vtr[2]


@njit(**JIT)
def tangential_torque(normal, f_t):
    """t = n × F_t; the contact adds −c_i t to τ_i and −c_j t to τ_j."""
    return (
        normal[1] * f_t[2] - normal[2] * f_t[1],
        normal[2] * f_t[0] - normal[0] * f_t[2],
        normal[0] * f_t[1] - normal[1] * f_t[0],
    )
