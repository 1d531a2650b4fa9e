"""`model hertz/stiffness`: the user's coefficients scaled by the Hertz factor p = √(R*δ).

k_n = p kn, k_t = p kt, γ_n = p m* gamman, γ_t = p m* gammat.
"""

from __future__ import annotations

from pyliggghts.physics.jit import law, sqrt, step_function
from pyliggghts.physics.models.hooke_stiffness import STIFFNESS_COEFFICIENTS
from pyliggghts.physics.normal import limit_attraction, normal_force
from pyliggghts.physics.properties import GAMMAN, GAMMAT, KN, KT
from pyliggghts.physics.submodel import Requirement, SubModel


@law
def hertz_stiffness_coefficients(kn, kt, gamman, gammat, r_eff, m_eff, overlap):
    """hertz/stiffness: p = √(R*δ), k_n = p kn, k_t = p kt, γ_n = p m* gamman, γ_t = p m* gammat."""
    p = sqrt(r_eff * overlap)
    return p * kn, p * kt, (p * m_eff) * gamman, (p * m_eff) * gammat


def make_step(options, wall):
    DAMP_T = options["tangential_damping"]
    LIMIT = options["limit_force"]

    @step_function
    def step(p, r_eff, m_eff, overlap, v_n, history, update_history):
        k_n, k_t, gamma_n, gamma_t = hertz_stiffness_coefficients(p.kn, p.kt, p.gamman, p.gammat,
                                                                  r_eff, m_eff, overlap)
        if not DAMP_T:
            gamma_t = 0.0
        f_n = normal_force(k_n, gamma_n, overlap, v_n)
        if LIMIT:
            f_n = limit_attraction(f_n)
        return f_n, k_n, k_t, gamma_n, gamma_t, history

    return step


MODEL = SubModel(
    "normal", "hertz/stiffness", 3, "model hertz/stiffness",
    options=("tangential_damping", "limit_force"),
    requirements=(Requirement(KN), Requirement(KT), Requirement(GAMMAN), Requirement(GAMMAT)),
    coefficients=STIFFNESS_COEFFICIENTS,
    whitelist={"no_history": "off/off off/cdt sjkr/off", "history": "off/off"},
    make_step=make_step,
)
