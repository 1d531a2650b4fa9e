"""`model hertz`: Hertz spring with the restitution-derived dashpot (LIGGGHTS 3.8).

s = √(R*δ), S_n = 2Y*s, S_t = 8G*s, k_n = (4/3)Y* s, k_t = S_t,
γ_n = −2√(5/6) β √(S_n m*), γ_t = −2√(5/6) β √(S_t m*), β = ln e / √(ln² e + π²).
"""

from __future__ import annotations

from pyliggghts.physics.jit import law, sqrt, step_function
from pyliggghts.physics.normal import limit_attraction, normal_force
from pyliggghts.physics.properties import POISSONS_RATIO, RESTITUTION, YOUNGS_MODULUS
from pyliggghts.physics.submodel import Coefficient, Requirement, SubModel

# sqrt(5/6) as the literal LIGGGHTS uses (equal to the double math.sqrt(5/6)).
C56 = 0.91287092917527685576


@law
def hertz_coefficients(y_eff, g_eff, beta, r_eff, m_eff, overlap):
    """Hertz: s = √(R*δ), S_n = 2Y*s, S_t = 8G*s,
    k_n = (4/3)Y* s, k_t = S_t, γ_n = −2√(5/6) β √(S_n m*), γ_t = −2√(5/6) β √(S_t m*)."""
    s = sqrt(r_eff * overlap)
    s_n = (2.0 * y_eff) * s
    s_t = (8.0 * g_eff) * s
    k_n = ((4.0 / 3.0) * y_eff) * s
    gamma_n = ((-2.0 * C56) * beta) * sqrt(s_n * m_eff)
    gamma_t = ((-2.0 * C56) * beta) * sqrt(s_t * m_eff)
    return k_n, s_t, gamma_n, gamma_t


def make_step(options, wall):
    DAMP_T = options["tangential_damping"]
    LIMIT = options["limit_force"]

    @step_function
    def step(p, r_eff, m_eff, overlap, v_n, history, update_history):
        k_n, k_t, gamma_n, gamma_t = hertz_coefficients(p.y_eff, p.g_eff, p.beta, r_eff, m_eff, overlap)
        if not DAMP_T:
            gamma_t = 0.0
        f_n = normal_force(k_n, gamma_n, overlap, v_n)
        if LIMIT:
            f_n = limit_attraction(f_n)
        return f_n, k_n, k_t, gamma_n, gamma_t, history

    return step


MODEL = SubModel(
    "normal", "hertz", 1, "model hertz",
    options=("tangential_damping", "limit_force"),
    requirements=(Requirement(YOUNGS_MODULUS), Requirement(POISSONS_RATIO), Requirement(RESTITUTION)),
    coefficients=(Coefficient("y_eff", lambda m, o: m.y_eff), Coefficient("g_eff", lambda m, o: m.g_eff),
                  Coefficient("beta", lambda m, o: m.beta)),
    whitelist={"no_history": "off/off off/cdt off/epsd sjkr/off sjkr2/off",
               "history": "off/off off/cdt sjkr/off"},
    make_step=make_step,
)
