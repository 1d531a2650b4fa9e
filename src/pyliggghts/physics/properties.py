"""Material properties several sub-models share, and the helpers that gather kernel tables.

A property used by one sub-model only is declared in that sub-model's module. The value ranges
and their messages are LIGGGHTS 3.8's (its `fix property/global` checks).
"""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.physics.submodel import Property

# ---------------------------------------------------------------------------------------
# value checks: (value, units, soft_particles, hard_particles) -> LIGGGHTS's message or None
# ---------------------------------------------------------------------------------------


def _youngs(v, units, soft, hard):
    limits = {"si": (5e6, "5e6", 1e9, "1e9", "SI"), "cgs": (5e7, "5e7", 1e10, "1e10", "CGS")}.get(units)
    if limits is None:
        return None
    lo, lo_text, hi, hi_text, label = limits
    if not soft and v < lo:
        return f"youngsModulus >= {lo_text} required for {label} units (use command 'soft_particles yes' to override)"
    if not hard and v > hi:
        return f"youngsModulus <= {hi_text} required for {label} units (use command 'hard_particles yes' to override)"
    return None


def _poisson(v, units, soft, hard):
    return "0 <= poissonsRatio <= 0.5 required" if v < 0 or v > 0.5 else None


def _restitution(v, units, soft, hard):
    return "0.05 < coefficientRestitution <= 1 required" if v <= 0.05 or v > 1 else None


def _characteristic_velocity(v, units, soft, hard):
    return "characteristicVelocity >= 1e-2 required for SI units" if units == "si" and v < 1e-2 else None


YOUNGS_MODULUS = Property("youngsModulus", "youngs_modulus", "peratomtype", "Pa", 5e6, _youngs)
POISSONS_RATIO = Property("poissonsRatio", "poisson_ratio", "peratomtype", "1", 0.45, _poisson)
RESTITUTION = Property("coefficientRestitution", "restitution", "peratomtypepair", "1", 0.5, _restitution)
FRICTION = Property("coefficientFriction", "friction", "peratomtypepair", "1", 0.5)
ROLLING_FRICTION = Property("coefficientRollingFriction", "rolling_friction", "peratomtypepair", "1", 0.05)
CHARACTERISTIC_VELOCITY = Property("characteristicVelocity", "characteristic_velocity", "scalar", "m/s", 1.0,
                                   _characteristic_velocity)
COHESION_ENERGY_DENSITY = Property("cohesionEnergyDensity", "cohesion_energy_density", "peratomtypepair",
                                   "J/m^3", 3e5)
ROLLING_VISCOUS_DAMPING = Property("coefficientRollingViscousDamping", "rolling_viscous_damping",
                                   "peratomtypepair", "1", 0.3)
# the stiffness models' coefficients (hooke/stiffness and hertz/stiffness)
KN = Property("kn", "kn", "peratomtypepair", "N/m", 2e4)
KT = Property("kt", "kt", "peratomtypepair", "N/m", 1e4)
GAMMAN = Property("gamman", "gamman", "peratomtypepair", "1/s", 500.0)
GAMMAT = Property("gammat", "gammat", "peratomtypepair", "1/s", 250.0)

# ---------------------------------------------------------------------------------------
# gathering kernel tables from a MaterialTable (float64[n, n] per type pair)
# ---------------------------------------------------------------------------------------


def table(materials, field: str) -> np.ndarray:
    """The property `field` as a contiguous float64[n, n] (a per-type value is broadcast)."""
    n = materials.n_types
    value = materials.get(field)
    if value is None:
        return np.zeros((n, n))
    return np.ascontiguousarray(np.broadcast_to(np.asarray(value, dtype=np.float64), (n, n)))


def zeros(materials) -> np.ndarray:
    """The table of a coefficient the chosen options do not use (never read by the kernel)."""
    return np.zeros((materials.n_types, materials.n_types))


def scalar(materials, field: str) -> float:
    value = materials.get(field)
    return 0.0 if value is None else float(value)


def elementwise_log(values: np.ndarray) -> np.ndarray:
    """ln of every entry with math.log (glibc): numpy's vectorised log may round differently."""
    out = np.empty_like(values)
    for idx, value in np.ndenumerate(values):
        out[idx] = math.log(value)
    return out
