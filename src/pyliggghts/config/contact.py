"""Validated contact-model configuration shared by the parser, the planner and the engine.

A `ContactSpec` says which sub-model of each family a pair style (or a wall fix) uses, by its
keyword, and which on/off options are set. The LIGGGHTS 3.x parser, the 2.x legacy translator
and the LAMMPS positional form all produce it; the engine compiles one kernel per distinct
`ContactSpec.key()`. The sub-models themselves are declared in `pyliggghts.physics.models`;
this module depends on nothing else in the project.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, fields, replace

SELECTORS = {  # ContactSpec field → the 3.x selector word, in the order LIGGGHTS requires them
    "normal": "model",
    "tangential": "tangential",
    "cohesion": "cohesion",
    "rolling": "rolling_friction",
    "surface": "surface",
}


class NormalModel(enum.StrEnum):
    """Names of the normal models pyliggghts ships with (any declared keyword is valid)."""

    HOOKE = "hooke"
    HERTZ = "hertz"
    HOOKE_STIFFNESS = "hooke/stiffness"
    HERTZ_STIFFNESS = "hertz/stiffness"


class TangentialModel(enum.StrEnum):
    OFF = "off"
    NO_HISTORY = "no_history"
    HISTORY = "history"


class CohesionModel(enum.StrEnum):
    OFF = "off"
    SJKR = "sjkr"
    SJKR2 = "sjkr2"
    EASO = "easo/capillary/viscous"
    WASHINO = "washino/capillary/viscous"


class RollingModel(enum.StrEnum):
    OFF = "off"
    CDT = "cdt"
    EPSD = "epsd"
    EPSD2 = "epsd2"
    EPSD3 = "epsd3"


class SurfaceModel(enum.StrEnum):
    DEFAULT = "default"


def option(keyword: str, default: bool = False):
    """An on/off model keyword of pair_style gran / fix wall/gran, stored as a bool field."""
    return field(default=default, metadata={"keyword": keyword})


@dataclass(frozen=True)
class ContactSpec:
    """One granular contact law: a sub-model keyword per family plus the on/off keywords.

    Defaults are those of LIGGGHTS 3.8 (`tangential_damping on`, everything else off).
    Keyword applicability (e.g. `viscous` only with the models that declare it) is enforced by
    the validator, not here; a `ContactSpec` that reaches the engine is a legal combination.
    """

    normal: str
    tangential: str = "off"
    cohesion: str = "off"
    rolling: str = "off"
    surface: str = "default"
    tangential_damping: bool = option("tangential_damping", True)
    limit_force: bool = option("limitForce")
    kt_to_kn_user: bool = option("ktToKnUser")
    viscous: bool = option("viscous")
    absolute_damping: bool = option("absolute_damping")
    tangential_reduce: bool = option("tangential_reduce")
    torsion_torque: bool = option("torsionTorque")
    limit_liquid_content: bool = option("limitLiquidContent")
    modify_lb_volume: bool = option("modifyLbVolume")

    def __post_init__(self):
        for name in SELECTORS:  # plain strings inside (enum members compare equal to them)
            object.__setattr__(self, name, str(getattr(self, name)))

    def key(self) -> tuple:
        """Hashable identity of the compiled kernel this spec needs."""
        return tuple(getattr(self, f.name) for f in fields(self))

    def options(self) -> dict[str, bool]:
        """The on/off options by field name."""
        return {f.name: bool(getattr(self, f.name)) for f in fields(self) if "keyword" in f.metadata}

    def with_options(self, **options) -> "ContactSpec":
        return replace(self, **options)

    def describe(self) -> str:
        """A 3.x-syntax description, e.g. 'model hertz tangential history rolling_friction cdt'."""
        parts = ["model", self.normal]
        for name in ("tangential", "cohesion", "rolling"):
            if getattr(self, name) != "off":
                parts += [SELECTORS[name], getattr(self, name)]
        for f in fields(self):
            if "keyword" in f.metadata and getattr(self, f.name) != f.default:
                parts += [f.metadata["keyword"], "on" if getattr(self, f.name) else "off"]
        return " ".join(parts)


def option_keywords() -> dict[str, tuple[str, bool]]:
    """keyword → (ContactSpec field, default) of every on/off option."""
    return {f.metadata["keyword"]: (f.name, f.default) for f in fields(ContactSpec) if "keyword" in f.metadata}


@dataclass(frozen=True)
class WallSpec:
    """A primitive `fix wall/gran` as the deck defines it (the engine's WallGranFix runs it).

    geometry: ("xplane"|"yplane"|"zplane", position) or
              ("xcylinder"|"ycylinder"|"zcylinder", radius, c1, c2)
    wall_type: 0-based material type of the wall; shear: None or (axis 0..2, velocity);
    temperature: None or the wall's fixed temperature (heat exchange with fix heat/gran);
    store_force: each atom's force from the wall is kept in the per-atom vector force_<ID>.
    """

    id: str
    group: str
    contact: ContactSpec
    geometry: tuple
    wall_type: int
    shear: tuple[int, float] | None = None
    temperature: float | None = None
    store_force: bool = False
