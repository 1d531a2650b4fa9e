"""`rolling_friction epsd3`: epsd with a user stiffness factor, k_r = k_rs k_n μ_r² R*²."""

from __future__ import annotations

from pyliggghts.physics.jit import law
from pyliggghts.physics.properties import scalar
from pyliggghts.physics.rolling import (
    DAMPING_COEFFICIENT,
    DAMPING_REQUIREMENT,
    FRICTION_COEFFICIENT,
    FRICTION_REQUIREMENT,
    SPRING_HISTORY,
    make_epsd_step,
)
from pyliggghts.physics.submodel import Coefficient, Property, Requirement, SubModel

ROLLING_STIFFNESS = Property("rollingStiffness", "rolling_stiffness", "scalar", "1", 3.0,
                             lambda v, units, soft, hard: "rollingStiffness >= 1 required for SI units"
                             if units == "si" and v < 1 else None)


@law
def epsd3_rolling_stiffness(k_rs, k_n, mu_r, r_eff):
    """epsd3: k_r = k_rs k_n μ_r² R*²."""
    return ((((k_rs * k_n) * mu_r) * mu_r) * r_eff) * r_eff


@law
def _stiffness(p, k_n, k_t, mu_r, r_eff):
    return epsd3_rolling_stiffness(p.rolling_stiffness, k_n, mu_r, r_eff)


MODEL = SubModel(
    "rolling", "epsd3", 4, "rolling_model epsd3",
    options=("torsion_torque",),
    requirements=(FRICTION_REQUIREMENT, DAMPING_REQUIREMENT, Requirement(ROLLING_STIFFNESS)),
    coefficients=(FRICTION_COEFFICIENT, DAMPING_COEFFICIENT,
                  Coefficient("rolling_stiffness", lambda m, o: scalar(m, "rolling_stiffness"), scalar=True)),
    history=SPRING_HISTORY,
    make_step=lambda options, wall: make_epsd_step(_stiffness, True, options, wall),
)
