"""Validated contact-model configuration shared by the parser, the planner and the engine.

A `ContactSpec` says which sub-model of each family a pair style (or a wall fix) uses and
which on/off options are set. The LIGGGHTS 3.x parser, the 2.x legacy translator and the
LAMMPS positional form all produce it; the engine compiles one kernel per distinct
`ContactSpec.key()`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, fields, replace


class NormalModel(enum.IntEnum):
    HOOKE = 0
    HERTZ = 1
    HOOKE_STIFFNESS = 2
    HERTZ_STIFFNESS = 3


class TangentialModel(enum.IntEnum):
    OFF = 0
    NO_HISTORY = 1
    HISTORY = 2


class CohesionModel(enum.IntEnum):
    OFF = 0
    SJKR = 1
    SJKR2 = 2


class RollingModel(enum.IntEnum):
    OFF = 0
    CDT = 1
    EPSD = 2
    EPSD2 = 3
    EPSD3 = 4


class SurfaceModel(enum.IntEnum):
    DEFAULT = 0


@dataclass(frozen=True)
class ContactSpec:
    """One granular contact law: a sub-model per family plus the on/off keywords.

    Defaults are those of LIGGGHTS 3.8 (`tangential_damping on`, everything else off).
    Keyword applicability (e.g. `viscous` is hooke-only) is enforced by the validator,
    not here; a `ContactSpec` that reaches the engine is always a legal combination.
    """

    normal: NormalModel
    tangential: TangentialModel = TangentialModel.OFF
    cohesion: CohesionModel = CohesionModel.OFF
    rolling: RollingModel = RollingModel.OFF
    surface: SurfaceModel = SurfaceModel.DEFAULT
    tangential_damping: bool = True
    limit_force: bool = False
    kt_to_kn_user: bool = False
    viscous: bool = False
    absolute_damping: bool = False
    tangential_reduce: bool = False
    torsion_torque: bool = False

    def key(self) -> tuple:
        """Hashable identity of the compiled kernel this spec needs."""
        return tuple(int(getattr(self, f.name)) for f in fields(self))

    def with_options(self, **options) -> "ContactSpec":
        return replace(self, **options)

    def describe(self) -> str:
        """A 3.x-syntax description, e.g. 'model hertz tangential history rolling_friction cdt'."""
        from pyliggghts.config.registry import family_name

        parts = ["model", family_name("normal", self.normal)]
        if self.tangential != TangentialModel.OFF:
            parts += ["tangential", family_name("tangential", self.tangential)]
        if self.cohesion != CohesionModel.OFF:
            parts += ["cohesion", family_name("cohesion", self.cohesion)]
        if self.rolling != RollingModel.OFF:
            parts += ["rolling_friction", family_name("rolling", self.rolling)]
        defaults = ContactSpec(self.normal)
        for f in fields(self):
            if f.name in ("normal", "tangential", "cohesion", "rolling", "surface"):
                continue
            value = getattr(self, f.name)
            if value != getattr(defaults, f.name):
                from pyliggghts.config.registry import KEYWORD_BY_FIELD

                parts += [KEYWORD_BY_FIELD[f.name].name, "on" if value else "off"]
        return " ".join(parts)
