"""What the cohesion models share: F_coh = −k_coh·A, only while in contact.

The cohesion models themselves (sjkr, sjkr2) are modules of `pyliggghts.physics.models`; each
gives the contact area A of a pair and of a wall.
"""

from __future__ import annotations

from pyliggghts.physics.jit import law, step_function
from pyliggghts.physics.properties import COHESION_ENERGY_DENSITY, table
from pyliggghts.physics.submodel import Coefficient, Requirement

REQUIREMENTS = (Requirement(COHESION_ENERGY_DENSITY),)
COEFFICIENTS = (Coefficient("cohesion_energy_density", lambda m, o: table(m, "cohesion_energy_density")),)


@law
def cohesion_force(cohesion_energy_density, area):
    """F_coh = (−k_coh)·A (attractive, negative)."""
    return (-cohesion_energy_density) * area


def make_cohesion_step(pair_area, wall_area, options, wall):
    """The step of a cohesion model with these area laws; `tangential_reduce on` makes the
    friction limit see F_n + F_coh."""
    REDUCE = options["tangential_reduce"]
    if wall:
        @step_function
        def area_of(r, radius_i, radius_j):
            return wall_area(radius_i, r)
    else:
        @step_function
        def area_of(r, radius_i, radius_j):
            return pair_area(r, radius_i, radius_j)

    @step_function
    def step(p, f_n, r, radius_i, radius_j):
        f_coh = cohesion_force(p.cohesion_energy_density, area_of(r, radius_i, radius_j))
        if REDUCE:
            f_n = f_n + f_coh
        return f_coh, f_n

    return step
