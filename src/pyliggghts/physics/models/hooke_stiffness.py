"""`model hooke/stiffness`: linear spring and dashpot with the user's coefficients.

k_n = kn, k_t = kt, γ_n = m* gamman, γ_t = m* gammat (with `absolute_damping on`: γ_n =
gamman_abs, γ_t = gammat_abs, no mass factor).
"""

from __future__ import annotations

from pyliggghts.physics.jit import step_function
from pyliggghts.physics.normal import limit_attraction, normal_force
from pyliggghts.physics.properties import GAMMAN, GAMMAT, KN, KT, table
from pyliggghts.physics.submodel import Coefficient, Property, Requirement, SubModel

GAMMAN_ABS = Property("gamman_abs", "gamman_abs", "peratomtypepair", "kg/s", 0.3)
GAMMAT_ABS = Property("gammat_abs", "gammat_abs", "peratomtypepair", "kg/s", 0.15)


def _damping(field):
    # the kernel reads one table per direction; absolute_damping fills it from the *_abs property
    return lambda m, o: table(m, field + ("_abs" if o.get("absolute_damping") else ""))


STIFFNESS_COEFFICIENTS = (
    Coefficient("kn", lambda m, o: table(m, "kn")), Coefficient("kt", lambda m, o: table(m, "kt")),
    Coefficient("gamman", _damping("gamman")), Coefficient("gammat", _damping("gammat")),
)


def make_step(options, wall):
    DAMP_T = options["tangential_damping"]
    LIMIT = options["limit_force"]
    ABSOLUTE = options["absolute_damping"]

    @step_function
    def step(p, r_eff, m_eff, overlap, v_n, history, update_history):
        k_n = p.kn
        k_t = p.kt
        if ABSOLUTE:
            gamma_n = p.gamman
            gamma_t = p.gammat
        else:
            gamma_n = m_eff * p.gamman
            gamma_t = m_eff * p.gammat
        if not DAMP_T:
            gamma_t = 0.0
        f_n = normal_force(k_n, gamma_n, overlap, v_n)
        if LIMIT:
            f_n = limit_attraction(f_n)
        return f_n, k_n, k_t, gamma_n, gamma_t, history

    return step


MODEL = SubModel(
    "normal", "hooke/stiffness", 2, "model hooke/stiffness",
    options=("tangential_damping", "limit_force", "absolute_damping"),
    requirements=(Requirement(KN), Requirement(KT), Requirement(GAMMAN, unless="absolute_damping"),
                  Requirement(GAMMAN_ABS, only_if="absolute_damping"),
                  Requirement(GAMMAT, unless="absolute_damping"),
                  Requirement(GAMMAT_ABS, only_if="absolute_damping")),
    coefficients=STIFFNESS_COEFFICIENTS,
    whitelist={"no_history": "off/off off/cdt off/epsd off/epsd2 off/epsd3 sjkr/off sjkr/cdt sjkr/epsd "
                             "sjkr2/off sjkr2/cdt",
               "history": "off/off off/cdt off/epsd off/epsd2 sjkr/off sjkr/cdt sjkr2/off"},
    make_step=make_step,
)
