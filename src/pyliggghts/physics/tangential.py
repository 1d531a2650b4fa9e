"""What every tangential model shares: the torque of the friction force, t = n × F_t.

The tangential models themselves are modules of `pyliggghts.physics.models`.
"""

from __future__ import annotations

from numba import njit

JIT = dict(cache=True, error_model="numpy", fastmath=False)  # physics/jit.py says why explicit


@njit(**JIT)
def tangential_torque(normal, f_t):
    """t = n × F_t; the contact adds −c_i t to τ_i and −c_j t to τ_j."""
    return (
        normal[1] * f_t[2] - normal[2] * f_t[1],
        normal[2] * f_t[0] - normal[0] * f_t[2],
        normal[0] * f_t[1] - normal[1] * f_t[0],
    )
