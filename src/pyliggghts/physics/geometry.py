"""Contact geometry and kinematics.

Pure scalar laws: no particle arrays, no state. Vectors are 3-tuples of float64.
Every expression keeps LIGGGHTS 3.8's operation order (parenthesised as it evaluates), because
the engine reproduces it bit for bit.
"""

from __future__ import annotations

import math

from numba import njit

JIT = dict(cache=True, error_model="numpy", fastmath=False)  # physics/jit.py says why explicit

# Below this radial distance a particle centre is "on the axis" of a cylinder wall.
CYLINDER_AXIS_EPSILON = 1e-13


@njit(**JIT)
def pair_effective_radius(radius_i, radius_j):
    """R* = (R_i·R_j)/(R_i+R_j)."""
    return (radius_i * radius_j) / (radius_i + radius_j)


@njit(**JIT)
def pair_effective_mass(mass_i, mass_j, frozen_i, frozen_j):
    """m* = (m_i·m_j)/(m_i+m_j); a frozen partner counts as infinitely heavy."""
    if frozen_i:
        return mass_j
    if frozen_j:
        return mass_i
    return (mass_i * mass_j) / (mass_i + mass_j)


@njit(**JIT)
def normal_velocity(v_rel, normal):
    """v_n = (v_rx·n_x + v_ry·n_y) + v_rz·n_z: signed, negative while approaching."""
    return (v_rel[0] * normal[0] + v_rel[1] * normal[1]) + v_rel[2] * normal[2]


@njit(**JIT)
def contact_point_velocity(v_rel, normal, v_n, d, w):
    """Tangential velocity of i's contact point relative to j's.

    v_t = v_r − v_n·n; vtr = v_t − d × w, with w = (c_i·ω_i + c_j·ω_j)/r (so vtr = v_t +
    n × (c_i ω_i + c_j ω_j)); `d` is the unnormalised centre difference.
    """
    vt_x = v_rel[0] - v_n * normal[0]
    vt_y = v_rel[1] - v_n * normal[1]
    vt_z = v_rel[2] - v_n * normal[2]
    return (
        vt_x - (d[2] * w[1] - d[1] * w[2]),
        vt_y - (d[0] * w[2] - d[2] * w[0]),
        vt_z - (d[1] * w[0] - d[0] * w[1]),
    )


@njit(**JIT)
def pair_rotation_term(contact_radius_i, omega_i, contact_radius_j, omega_j, rinv):
    """w_k = (c_i·ω_ik + c_j·ω_jk)·(1/r)."""
    return (
        (contact_radius_i * omega_i[0] + contact_radius_j * omega_j[0]) * rinv,
        (contact_radius_i * omega_i[1] + contact_radius_j * omega_j[1]) * rinv,
        (contact_radius_i * omega_i[2] + contact_radius_j * omega_j[2]) * rinv,
    )


@njit(**JIT)
def wall_rotation_term(contact_radius, omega, rinv):
    """w_k = (c·ω_k)·(1/r) for a wall (ω_wall = 0)."""
    return (
        (contact_radius * omega[0]) * rinv,
        (contact_radius * omega[1]) * rinv,
        (contact_radius * omega[2]) * rinv,
    )


@njit(**JIT)
def plane_wall_gap(x_axis, position, radius):
    """Plane wall: (D, d_a) with D the surface gap (contact iff D ≤ 0) and d_a = x_a − P
    the wall→particle component."""
    if x_axis > position:
        gap = (x_axis - position) - radius
    else:
        gap = (position - x_axis) - radius
    return gap, -(position - x_axis)


@njit(**JIT)
def cylinder_wall_gap(e_b, e_c, cylinder_radius, radius):
    """Cylinder wall: (D, d_b, d_c), the gap and the wall→particle vector on the two
    radial axes; e = particle centre − axis. Acts from inside and from outside."""
    rho = math.sqrt(e_b * e_b + e_c * e_c)
    if math.fabs(rho - 0.0) < CYLINDER_AXIS_EPSILON:
        return 0.0, -0.0, -0.0
    if rho > cylinder_radius:
        gap = (rho - cylinder_radius) - radius
        frac = (rho - cylinder_radius) / rho
        return gap, -(-e_b * frac), -(-e_c * frac)
    gap = (cylinder_radius - rho) - radius
    frac = (cylinder_radius - rho) / rho
    return gap, -(e_b * frac), -(e_c * frac)
