"""Cohesion laws (spec contact_models.md §4): F_coh = −k_coh·A, only while in contact.

The areas are the LIGGGHTS 3.8 ones, including the factor-2 difference between the pair
and the wall form of sjkr2.
"""

from __future__ import annotations

import math

from numba import njit

JIT = dict(cache=True, error_model="numpy")
PI = math.pi


@njit(**JIT)
def sjkr_pair_area(r, radius_i, radius_j):
    """Area of the intersection circle of two spheres at centre distance r:
    A = −(π/4) ((r−R_i−R_j)(r+R_i−R_j)(r−R_i+R_j)(r+R_i+R_j)) / r²."""
    product = (((r - radius_i) - radius_j) * ((r + radius_i) - radius_j)) * ((r - radius_i) + radius_j)
    product = product * ((r + radius_i) + radius_j)
    return (((-PI) / 4.0) * product) / (r * r)


@njit(**JIT)
def sjkr_wall_area(radius, r):
    """A = π (R² − r²), r = centre-to-wall distance."""
    return (radius * radius - r * r) * PI


@njit(**JIT)
def sjkr2_pair_area(r, radius_i, radius_j):
    """A = 2π (2 R_i R_j/(R_i+R_j)) (R_i+R_j−r) = 4π R* δ."""
    return ((PI * 2.0) * (((2.0 * radius_i) * radius_j) / (radius_i + radius_j))) * ((radius_i + radius_j) - r)


@njit(**JIT)
def sjkr2_wall_area(radius, r):
    """A = 2π R (R − r) = 2π R δ."""
    return ((PI * 2.0) * radius) * (radius - r)


@njit(**JIT)
def cohesion_force(cohesion_energy_density, area):
    """F_coh = (−k_coh)·A (attractive, negative)."""
    return (-cohesion_energy_density) * area
