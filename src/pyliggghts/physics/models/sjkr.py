"""`cohesion sjkr`: simplified JKR cohesion over the intersection circle of the two spheres.

Pair: A = −(π/4)((r−R_i−R_j)(r+R_i−R_j)(r−R_i+R_j)(r+R_i+R_j))/r²; wall: A = π(R² − r²).
"""

from __future__ import annotations

import math

from pyliggghts.physics.jit import law
from pyliggghts.physics.cohesion import COEFFICIENTS, REQUIREMENTS, make_cohesion_step
from pyliggghts.physics.submodel import SubModel

PI = math.pi


@law
def sjkr_pair_area(r, radius_i, radius_j):
    """Area of the intersection circle of two spheres at centre distance r:
    A = −(π/4) ((r−R_i−R_j)(r+R_i−R_j)(r−R_i+R_j)(r+R_i+R_j)) / r²."""
    product = (((r - radius_i) - radius_j) * ((r + radius_i) - radius_j)) * ((r - radius_i) + radius_j)
    product = product * ((r + radius_i) + radius_j)
    return (((-PI) / 4.0) * product) / (r * r)


@law
def sjkr_wall_area(radius, r):
    """A = π (R² − r²), r = centre-to-wall distance."""
    return (radius * radius - r * r) * PI


MODEL = SubModel(
    "cohesion", "sjkr", 1, "cohesion_model sjkr",
    options=("tangential_reduce",),
    requirements=REQUIREMENTS,
    coefficients=COEFFICIENTS,
    make_step=lambda options, wall: make_cohesion_step(sjkr_pair_area, sjkr_wall_area, options, wall),
)
