"""`rolling_friction epsd2`: elastic-plastic spring without dashpot, k_r = k_t R*²."""

from __future__ import annotations

from pyliggghts.physics.jit import law
from pyliggghts.physics.rolling import FRICTION_COEFFICIENT, FRICTION_REQUIREMENT, SPRING_HISTORY, make_epsd_step
from pyliggghts.physics.submodel import SubModel


@law
def epsd2_rolling_stiffness(k_t, r_eff):
    """epsd2: k_r = k_t R*²."""
    return (k_t * r_eff) * r_eff


@law
def _stiffness(p, k_n, k_t, mu_r, r_eff):
    return epsd2_rolling_stiffness(k_t, r_eff)


MODEL = SubModel(
    "rolling", "epsd2", 3, "rolling_model epsd2",
    options=("torsion_torque",),
    requirements=(FRICTION_REQUIREMENT,),
    coefficients=(FRICTION_COEFFICIENT,),
    history=SPRING_HISTORY,
    make_step=lambda options, wall: make_epsd_step(_stiffness, False, options, wall),
)
