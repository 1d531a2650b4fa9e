"""Sums over atoms in storage order with one left-to-right accumulator (numba): the rounding
of LIGGGHTS 3.8's compute ke, erotate/sphere and reduce. Imported only when a value is
computed, so reading a deck (and `--check`) never loads numba.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def mass_speed_squared_sum(v, rmass):
    """Σ_i m_i·((v_x² + v_y²) + v_z²), i = 0..n-1 in storage order.

    One left-to-right accumulator and LIGGGHTS's grouping, so the rounding is compute ke's.
    """
    total = 0.0
    for i in range(rmass.shape[0]):
        total += rmass[i] * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2])
    return total


@njit(cache=True, error_model="numpy")
def mass_speed_squared_sum_masked(v, rmass, mask, groupbit):
    """Σ m_i·((v_x² + v_y²) + v_z²) over the atoms with `mask[i] & groupbit` (storage order)."""
    total = 0.0
    for i in range(rmass.shape[0]):
        if mask[i] & groupbit:
            total += rmass[i] * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2])
    return total


@njit(cache=True, error_model="numpy")
def mass_velocity_tensor_masked(v, rmass, mask, groupbit):
    """[Σ m·vx·vx, Σ m·vy·vy, Σ m·vz·vz, Σ m·vx·vy, Σ m·vx·vz, Σ m·vy·vz] over the atoms with
    `mask & groupbit`, storage order, each term (m·v_a)·v_b (compute temp's vector)."""
    t = np.zeros(6)
    for i in range(rmass.shape[0]):
        if mask[i] & groupbit:
            m = rmass[i]
            t[0] += m * v[i, 0] * v[i, 0]
            t[1] += m * v[i, 1] * v[i, 1]
            t[2] += m * v[i, 2] * v[i, 2]
            t[3] += m * v[i, 0] * v[i, 1]
            t[4] += m * v[i, 0] * v[i, 2]
            t[5] += m * v[i, 1] * v[i, 2]
    return t


@njit(cache=True, error_model="numpy")
def spin_sum_masked(omega, radius, rmass, mask, groupbit):
    """Σ ((ω_x² + ω_y²) + ω_z²)·r·r·m over the atoms with `mask & groupbit`, storage order.

    compute erotate/sphere = this sum · (0.5·mvv2e·0.4) (solid-sphere inertia 2/5·m·r²); one
    left-to-right accumulator and that grouping, which gave LIGGGHTS 3.8's bits [obs].
    """
    total = 0.0
    for i in range(rmass.shape[0]):
        if mask[i] & groupbit:
            w = omega[i, 0] * omega[i, 0] + omega[i, 1] * omega[i, 1] + omega[i, 2] * omega[i, 2]
            total += w * radius[i] * radius[i] * rmass[i]
    return total


@njit(cache=True, error_model="numpy")
def ordered_sum(values):
    """Σ x_i left to right: compute reduce sum (and ave's numerator) over the group's atoms."""
    total = 0.0
    for i in range(values.shape[0]):
        total += values[i]
    return total
