"""`model hooke`: linear spring whose stiffness follows from a characteristic impact velocity.

k_n = (16/15)√R* Y* ((15 m* v_c²)/(16 √R* Y*))^(1/5), k_t = k_n (·0.285714286 with ktToKnUser),
γ_n = γ_t = √(4 m* k_n L² / (L² + π²)), L = ln e (or, with `viscous on`, ln e_max + St_c/St).
"""

from __future__ import annotations

import math

from pyliggghts.physics.jit import law, sqrt, step_function
from pyliggghts.physics.normal import limit_attraction, normal_force
from pyliggghts.physics.properties import (
    CHARACTERISTIC_VELOCITY,
    POISSONS_RATIO,
    RESTITUTION,
    YOUNGS_MODULUS,
    elementwise_log,
    scalar,
    table,
    zeros,
)
from pyliggghts.physics.submodel import Coefficient, Property, Requirement, SubModel

# `ktToKnUser on`: k_t = k_n·0.285714286 (a decimal literal, not exactly 2/7).
KT_TO_KN_USER = 0.285714286
PI = math.pi


@law
def hooke_stiffness(y_eff, r_eff, m_eff, v_char):
    """Hooke: k_n = (16/15)√R* Y* · ((15 m* v_c²)/(16 √R* Y*))^(1/5) (no δ dependence)."""
    s = sqrt(r_eff)
    return (((16.0 / 15.0) * s) * y_eff) * math.pow((((15.0 * m_eff) * v_char) * v_char) / ((16.0 * s) * y_eff), 0.2)


@law
def hooke_damping(k_n, m_eff, log_restitution):
    """γ_n = √(4 m* k_n L² / (L² + π²)), L = ln e."""
    l_sq = log_restitution * log_restitution
    return sqrt((((4.0 * m_eff) * k_n) * l_sq) / (l_sq + PI * PI))


@law
def viscous_log_restitution(m_eff, v_n, r_eff, fluid_viscosity, critical_stokes, log_max_restitution):
    """`viscous on`: St = m* v_n / (6π μ_f R*²) with the SIGNED v_n, L = ln e_max + St_c/St.
    At v_n = 0 this is inf and the damping becomes NaN, as in LIGGGHTS."""
    stokes = (m_eff * v_n) / ((((6.0 * PI) * fluid_viscosity) * r_eff) * r_eff)
    return log_max_restitution + critical_stokes / stokes


def _positive(message):
    return lambda v, units, soft, hard: message if v <= 0 else None


FLUID_VISCOSITY = Property("FluidViscosity", "fluid_viscosity", "peratomtypepair", "Pa s", 1e-3,
                           _positive("coeffMu > 0 required (FluidViscosity)"))
CRITICAL_STOKES = Property("CriticalStokes", "critical_stokes", "peratomtypepair", "1", 10.0,
                           _positive("CriticalStokes > 0 required"))
MAX_RESTITUTION = Property("MaximumRestitution", "max_restitution", "peratomtypepair", "1", 0.9,
                           lambda v, units, soft, hard: "0 < MaximumRestitution <= 1 required"
                           if v <= 0 or v > 1 else None)


def _log_restitution(materials, options):
    if options["viscous"]:
        return zeros(materials)
    return elementwise_log(table(materials, "restitution"))


def _viscous(field, log=False):
    def gather(materials, options):
        if not options["viscous"]:
            return zeros(materials)
        values = table(materials, field)
        return elementwise_log(values) if log else values
    return gather


# the caller names are LIGGGHTS's: it asks for the restitution "as requested by model hooke viscous"
REQUIREMENTS = (
    Requirement(YOUNGS_MODULUS), Requirement(POISSONS_RATIO),
    Requirement(RESTITUTION, "model hooke viscous", unless="viscous"),
    Requirement(CHARACTERISTIC_VELOCITY),
    Requirement(FLUID_VISCOSITY, "model hooke viscous", only_if="viscous"),
    Requirement(CRITICAL_STOKES, "model hooke viscous", only_if="viscous"),
    Requirement(MAX_RESTITUTION, "model hooke viscous", only_if="viscous"),
)
COEFFICIENTS = (
    Coefficient("y_eff", lambda m, o: m.y_eff),
    Coefficient("log_restitution", _log_restitution),
    Coefficient("characteristic_velocity", lambda m, o: scalar(m, "characteristic_velocity"), scalar=True),
    Coefficient("fluid_viscosity", _viscous("fluid_viscosity")),
    Coefficient("critical_stokes", _viscous("critical_stokes")),
    Coefficient("log_max_restitution", _viscous("max_restitution", log=True)),
)


def make_step(options, wall):
    DAMP_T = options["tangential_damping"]
    LIMIT = options["limit_force"]
    KT_TO_KN = options["kt_to_kn_user"]
    VISCOUS = options["viscous"]

    @step_function
    def step(p, r_eff, m_eff, overlap, v_n, history, update_history):
        k_n = hooke_stiffness(p.y_eff, r_eff, m_eff, p.characteristic_velocity)
        k_t = k_n
        if KT_TO_KN:
            k_t = k_n * KT_TO_KN_USER
        if VISCOUS:
            log_e = viscous_log_restitution(m_eff, v_n, r_eff, p.fluid_viscosity, p.critical_stokes,
                                            p.log_max_restitution)
        else:
            log_e = p.log_restitution
        gamma_n = hooke_damping(k_n, m_eff, log_e)
        gamma_t = gamma_n
        if not DAMP_T:
            gamma_t = 0.0
        f_n = normal_force(k_n, gamma_n, overlap, v_n)
        if LIMIT:
            f_n = limit_attraction(f_n)
        return f_n, k_n, k_t, gamma_n, gamma_t, history

    return step


MODEL = SubModel(
    "normal", "hooke", 0, "model hooke",
    options=("tangential_damping", "limit_force", "kt_to_kn_user", "viscous"),
    requirements=REQUIREMENTS,
    coefficients=COEFFICIENTS,
    whitelist={
        "no_history": "off/off off/cdt off/epsd off/epsd2 off/epsd3 sjkr/off sjkr/cdt sjkr/epsd sjkr/epsd2 "
                      "sjkr/epsd3 sjkr2/off sjkr2/cdt sjkr2/epsd sjkr2/epsd2",
        "history": "off/off off/cdt off/epsd off/epsd2 off/epsd3 sjkr/off sjkr/cdt sjkr/epsd sjkr/epsd2 "
                   "sjkr2/off sjkr2/cdt sjkr2/epsd",
    },
    make_step=make_step,
)
