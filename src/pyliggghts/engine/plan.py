"""Kernel plan: what one ContactSpec compiles to (spec contact_models.md §1-§4).

`make_plan` maps the config enums to the plain integer ids the kernels are specialised on
(numba literals), and fixes the history layout. `contact_coefficients` gathers the
per-type-pair material tables a kernel reads, by name. This module is the only place where
config enums become kernel integers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from pyliggghts.config.contact import (
    CohesionModel,
    ContactSpec,
    NormalModel,
    RollingModel,
    TangentialModel,
)
from pyliggghts.config.materials import MaterialTable
from pyliggghts.config.registry import history_layout

# Plain ints for the kernels (the only enum → int mapping).
HOOKE = int(NormalModel.HOOKE)
HERTZ = int(NormalModel.HERTZ)
HOOKE_STIFFNESS = int(NormalModel.HOOKE_STIFFNESS)
HERTZ_STIFFNESS = int(NormalModel.HERTZ_STIFFNESS)
TANGENTIAL_OFF = int(TangentialModel.OFF)
NO_HISTORY = int(TangentialModel.NO_HISTORY)
HISTORY = int(TangentialModel.HISTORY)
COHESION_OFF = int(CohesionModel.OFF)
SJKR = int(CohesionModel.SJKR)
SJKR2 = int(CohesionModel.SJKR2)
ROLLING_OFF = int(RollingModel.OFF)
CDT = int(RollingModel.CDT)
EPSD = int(RollingModel.EPSD)
EPSD2 = int(RollingModel.EPSD2)
EPSD3 = int(RollingModel.EPSD3)

# Wall geometry kinds (literal ids of the wall kernel).
PLANE = 0
CYLINDER = 1
AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class KernelPlan:
    """Literal ids and history layout of one compiled contact kernel."""

    normal: int
    tangential: int
    cohesion: int
    rolling: int
    tangential_damping: int
    limit_force: int
    kt_to_kn_user: int
    viscous: int
    absolute_damping: int
    tangential_reduce: int
    torsion_torque: int
    history_size: int
    shear_column: int  # first shear-history column, -1 if none
    rolling_column: int  # first rolling-history column, -1 if none

    def literals(self) -> tuple[int, ...]:
        """The kernel's leading literal arguments, in signature order."""
        return (
            self.normal, self.tangential, self.cohesion, self.rolling,
            self.tangential_damping, self.limit_force, self.kt_to_kn_user, self.viscous,
            self.absolute_damping, self.tangential_reduce, self.torsion_torque,
        )


def make_plan(spec: ContactSpec) -> KernelPlan:
    layout = history_layout(spec)
    shear = layout.get("shear_history")
    rolling = layout.get("rolling_history")
    return KernelPlan(
        normal=int(spec.normal),
        tangential=int(spec.tangential),
        cohesion=int(spec.cohesion),
        rolling=int(spec.rolling),
        tangential_damping=int(spec.tangential_damping),
        limit_force=int(spec.limit_force),
        kt_to_kn_user=int(spec.kt_to_kn_user),
        viscous=int(spec.viscous),
        absolute_damping=int(spec.absolute_damping),
        tangential_reduce=int(spec.tangential_reduce),
        torsion_torque=int(spec.torsion_torque),
        history_size=max((s.stop for s in layout.values()), default=0),
        shear_column=shear.start if shear else -1,
        rolling_column=rolling.start if rolling else -1,
    )


class ContactCoefficients(NamedTuple):
    """Per-type-pair tables float64[n, n] (and two scalars) a contact kernel reads.

    Tables a spec does not use are zero-filled; the kernel never reads them (its branches
    are pruned on the literal model ids), they only keep the argument types uniform.
    """

    y_eff: np.ndarray
    g_eff: np.ndarray
    beta: np.ndarray
    log_restitution: np.ndarray
    characteristic_velocity: float
    kn: np.ndarray
    kt: np.ndarray
    gamman: np.ndarray
    gammat: np.ndarray
    fluid_viscosity: np.ndarray
    critical_stokes: np.ndarray
    log_max_restitution: np.ndarray
    friction: np.ndarray
    rolling_friction: np.ndarray
    rolling_viscous_damping: np.ndarray
    rolling_stiffness: float
    cohesion_energy_density: np.ndarray


class TypePairParameters(NamedTuple):
    """The material scalars of one contact's type pair (i type, j type), read from
    `ContactCoefficients` once per contact and passed by value to the contact laws."""

    y_eff: float
    g_eff: float
    beta: float
    log_restitution: float
    characteristic_velocity: float
    kn: float
    kt: float
    gamman: float
    gammat: float
    fluid_viscosity: float
    critical_stokes: float
    log_max_restitution: float
    friction: float
    rolling_friction: float
    rolling_viscous_damping: float
    rolling_stiffness: float
    cohesion_energy_density: float


def _elementwise_log(table: np.ndarray) -> np.ndarray:
    # math.log (glibc), element by element: numpy's vectorised log may round differently.
    out = np.empty_like(table)
    for idx, value in np.ndenumerate(table):
        out[idx] = math.log(value)
    return out


def contact_coefficients(spec: ContactSpec, materials: MaterialTable) -> ContactCoefficients:
    """Gather (and mix, via MaterialTable) the tables `spec` needs, as float64[n, n]."""
    n = materials.n_types
    zeros = np.zeros((n, n))

    def table(name: str) -> np.ndarray:
        value = materials.get(name)
        if value is None:
            return zeros
        return np.ascontiguousarray(np.broadcast_to(np.asarray(value, dtype=np.float64), (n, n)))

    def scalar(name: str) -> float:
        value = materials.get(name)
        return 0.0 if value is None else float(value)

    elastic = spec.normal in (NormalModel.HOOKE, NormalModel.HERTZ)
    uses_restitution = elastic and not (spec.normal == NormalModel.HOOKE and spec.viscous)
    damping = "_abs" if spec.absolute_damping else ""
    viscous = spec.normal == NormalModel.HOOKE and spec.viscous
    return ContactCoefficients(
        y_eff=np.ascontiguousarray(materials.y_eff) if elastic else zeros,
        g_eff=np.ascontiguousarray(materials.g_eff) if elastic else zeros,
        beta=np.ascontiguousarray(materials.beta) if uses_restitution else zeros,
        log_restitution=_elementwise_log(table("restitution")) if uses_restitution else zeros,
        characteristic_velocity=scalar("characteristic_velocity"),
        kn=table("kn"),
        kt=table("kt"),
        gamman=table("gamman" + damping),
        gammat=table("gammat" + damping),
        fluid_viscosity=table("fluid_viscosity") if viscous else zeros,
        critical_stokes=table("critical_stokes") if viscous else zeros,
        log_max_restitution=_elementwise_log(table("max_restitution")) if viscous else zeros,
        friction=table("friction"),
        rolling_friction=table("rolling_friction"),
        rolling_viscous_damping=table("rolling_viscous_damping"),
        rolling_stiffness=scalar("rolling_stiffness"),
        cohesion_energy_density=table("cohesion_energy_density"),
    )
