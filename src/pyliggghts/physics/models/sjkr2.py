"""`cohesion sjkr2`: cohesion over 4πR*δ (pair) or 2πRδ (wall): LIGGGHTS 3.8's factor 2
between the two forms is kept.
"""

from __future__ import annotations

import math

from pyliggghts.physics.jit import law
from pyliggghts.physics.cohesion import COEFFICIENTS, REQUIREMENTS, make_cohesion_step
from pyliggghts.physics.submodel import SubModel

PI = math.pi


@law
def sjkr2_pair_area(r, radius_i, radius_j):
    """A = 2π (2 R_i R_j/(R_i+R_j)) (R_i+R_j−r) = 4π R* δ."""
    return ((PI * 2.0) * (((2.0 * radius_i) * radius_j) / (radius_i + radius_j))) * ((radius_i + radius_j) - r)


@law
def sjkr2_wall_area(radius, r):
    """A = 2π R (R − r) = 2π R δ."""
    return ((PI * 2.0) * radius) * (radius - r)


MODEL = SubModel(
    "cohesion", "sjkr2", 2, "cohesion_model sjkr2",
    options=("tangential_reduce",),
    requirements=REQUIREMENTS,
    coefficients=COEFFICIENTS,
    make_step=lambda options, wall: make_cohesion_step(sjkr2_pair_area, sjkr2_wall_area, options, wall),
)
