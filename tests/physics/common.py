"""Shared contact specs and materials for the physics tests.

Tests reuse these few ContactSpecs: every distinct spec costs a numba compile (seconds
when cold, a cache load afterwards).
"""

from __future__ import annotations

import numpy as np

from pyliggghts.config.contact import CohesionModel, ContactSpec, NormalModel, RollingModel, TangentialModel
from pyliggghts.config.materials import MaterialTable

HERTZ_HISTORY = ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY)
HOOKE_HISTORY = ContactSpec(NormalModel.HOOKE, TangentialModel.HISTORY)
HERTZ_CDT = ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY, rolling=RollingModel.CDT)
HERTZ_EPSD2 = ContactSpec(NormalModel.HERTZ, TangentialModel.HISTORY, rolling=RollingModel.EPSD2)
HERTZ_SJKR = ContactSpec(NormalModel.HERTZ, cohesion=CohesionModel.SJKR)
HERTZ_SJKR2 = ContactSpec(NormalModel.HERTZ, cohesion=CohesionModel.SJKR2)

YOUNGS = 5e6
POISSON = 0.45


def materials(restitution=0.5, friction=0.5, rolling_friction=0.05, cohesion=3e5, n_types=1) -> MaterialTable:
    """One material for particles and walls (type 0)."""
    pair = lambda value: np.full((n_types, n_types), float(value))  # noqa: E731
    return MaterialTable.from_properties(n_types, {
        "youngsModulus": np.full(n_types, YOUNGS),
        "poissonsRatio": np.full(n_types, POISSON),
        "coefficientRestitution": pair(restitution),
        "coefficientFriction": pair(friction),
        "coefficientRollingFriction": pair(rolling_friction),
        "cohesionEnergyDensity": pair(cohesion),
        "characteristicVelocity": np.array(1.0),
    })

# Y* of two identical materials (and of a wall of the same material): Y / (2 (1 − ν²)).
Y_EFF = YOUNGS / (2.0 * (1.0 - POISSON**2))
