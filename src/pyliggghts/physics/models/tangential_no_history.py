"""`tangential no_history`: viscous friction F_t = −γ_t vtr, capped at μ|F_n|."""

from __future__ import annotations

import math

from pyliggghts.physics.jit import law, sqrt, step_function
from pyliggghts.physics.properties import FRICTION, table
from pyliggghts.physics.submodel import Coefficient, Requirement, SubModel


@law
def no_history_tangential_force(vtr, gamma_t, f_n, mu):
    """F_t = −g vtr with g = γ_t, or μ|F_n|/|vtr| when γ_t|vtr| exceeds μ|F_n|."""
    v_rel = sqrt((vtr[0] * vtr[0] + vtr[1] * vtr[1]) + vtr[2] * vtr[2])
    f_max = mu * math.fabs(f_n)
    if f_max < gamma_t * v_rel:
        g = f_max / v_rel
    else:
        g = gamma_t
    return (-g) * vtr[0], (-g) * vtr[1], (-g) * vtr[2]


def make_step(options, wall):
    @step_function
    def step(p, normal, vtr, k_t, gamma_t, f_n, history, dt, update_history):
        return no_history_tangential_force(vtr, gamma_t, f_n, p.friction), history

    return step


# LIGGGHTS names the history model as the caller of both tangential models
MODEL = SubModel(
    "tangential", "no_history", 1, "tangential_model history",
    requirements=(Requirement(FRICTION),),
    coefficients=(Coefficient("friction", lambda m, o: table(m, "friction")),),
    make_step=make_step,
)
