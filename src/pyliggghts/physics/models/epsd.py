"""`rolling_friction epsd`: elastic-plastic spring-dashpot, k_r = 2.25 k_n μ_r² R*²,
dashpot C = 2η√(I_r k_r) below the plastic limit |T| ≤ |F_n| R* μ_r.
"""

from __future__ import annotations

from pyliggghts.physics.jit import law
from pyliggghts.physics.rolling import (
    DAMPING_COEFFICIENT,
    DAMPING_REQUIREMENT,
    FRICTION_COEFFICIENT,
    FRICTION_REQUIREMENT,
    SPRING_HISTORY,
    make_epsd_step,
)
from pyliggghts.physics.submodel import SubModel


@law
def epsd_rolling_stiffness(k_n, mu_r, r_eff):
    """epsd: k_r = 2.25 k_n μ_r² R*²."""
    return ((((2.25 * k_n) * mu_r) * mu_r) * r_eff) * r_eff


@law
def _stiffness(p, k_n, k_t, mu_r, r_eff):
    return epsd_rolling_stiffness(k_n, mu_r, r_eff)


MODEL = SubModel(
    "rolling", "epsd", 2, "rolling_model epsd",
    options=("torsion_torque",),
    requirements=(FRICTION_REQUIREMENT, DAMPING_REQUIREMENT),
    coefficients=(FRICTION_COEFFICIENT, DAMPING_COEFFICIENT),
    history=SPRING_HISTORY,
    make_step=lambda options, wall: make_epsd_step(_stiffness, True, options, wall),
)
