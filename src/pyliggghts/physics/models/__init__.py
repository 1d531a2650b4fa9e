"""The contact sub-models pyliggghts implements, one module each (see physics/submodel.py).

To add one: write its module (declaration `MODEL`, laws, step) and add its name to `REGISTERED`;
the registry, validation, kernel plan and kernel selector pick it up from there.
"""

from __future__ import annotations

from importlib import import_module

REGISTERED = (
    "hooke", "hertz", "hooke_stiffness", "hertz_stiffness",
    "hooke_hysteresis",
    "tangential_no_history", "tangential_history",
    "sjkr", "sjkr2", "easo_capillary_viscous", "washino_capillary_viscous",
    "cdt", "epsd", "epsd2", "epsd3",
)
MODULES = tuple(import_module(f"{__name__}.{name}") for name in REGISTERED)
SUBMODELS = tuple(module.MODEL for module in MODULES)
