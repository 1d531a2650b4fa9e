"""The vocabulary of granular contact physics: one table, read by the parser, `--check`,
the validator, the planner and the docs.

Every sub-model a deck can name is one `SubModelSpec`; every on/off keyword is one
`KeywordSpec`; every material property a model can ask for is one `PropertySpec`.
Facts (names, required properties, range checks, message texts) follow LIGGGHTS 3.8 as
recorded in shared/spec/contact_models.md §1-§7.
"""

from __future__ import annotations

from dataclasses import dataclass

from pyliggghts.config.contact import (
    CohesionModel,
    ContactSpec,
    NormalModel,
    RollingModel,
    SurfaceModel,
    TangentialModel,
)

# --------------------------------------------------------------------------------------
# material properties (fix ID all property/global NAME STYLE values)
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PropertySpec:
    """A `fix property/global` material property.

    `style` is the shape LIGGGHTS requires; `field` is the attribute name inside
    `MaterialTable` (physics names inside, deck names at the boundary).
    """

    name: str
    field: str
    style: str  # "scalar" | "peratomtype" | "peratomtypepair"
    unit: str
    example: float  # a plausible value, used in "add this line" suggestions


PROPERTIES: dict[str, PropertySpec] = {
    p.name: p
    for p in (
        PropertySpec("youngsModulus", "youngs_modulus", "peratomtype", "Pa", 5e6),
        PropertySpec("poissonsRatio", "poisson_ratio", "peratomtype", "1", 0.45),
        PropertySpec("coefficientRestitution", "restitution", "peratomtypepair", "1", 0.5),
        PropertySpec("coefficientFriction", "friction", "peratomtypepair", "1", 0.5),
        PropertySpec("coefficientRollingFriction", "rolling_friction", "peratomtypepair", "1", 0.05),
        PropertySpec(
            "coefficientRollingViscousDamping", "rolling_viscous_damping", "peratomtypepair", "1", 0.3
        ),
        PropertySpec("cohesionEnergyDensity", "cohesion_energy_density", "peratomtypepair", "J/m^3", 3e5),
        PropertySpec("characteristicVelocity", "characteristic_velocity", "scalar", "m/s", 1.0),
        PropertySpec("rollingStiffness", "rolling_stiffness", "scalar", "1", 3.0),
        PropertySpec("kn", "kn", "peratomtypepair", "N/m", 2e4),
        PropertySpec("kt", "kt", "peratomtypepair", "N/m", 1e4),
        PropertySpec("gamman", "gamman", "peratomtypepair", "1/s", 500.0),
        PropertySpec("gammat", "gammat", "peratomtypepair", "1/s", 250.0),
        PropertySpec("gamman_abs", "gamman_abs", "peratomtypepair", "kg/s", 0.3),
        PropertySpec("gammat_abs", "gammat_abs", "peratomtypepair", "kg/s", 0.15),
        PropertySpec("FluidViscosity", "fluid_viscosity", "peratomtypepair", "Pa s", 1e-3),
        PropertySpec("CriticalStokes", "critical_stokes", "peratomtypepair", "1", 10.0),
        PropertySpec("MaximumRestitution", "max_restitution", "peratomtypepair", "1", 0.9),
    )
}

# --------------------------------------------------------------------------------------
# on/off keywords of pair_style gran / fix wall/gran
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class KeywordSpec:
    """An on/off model keyword: which sub-models accept it and which ContactSpec field it sets."""

    name: str
    field: str
    family: str  # the family whose sub-models accept it
    accepted_by: tuple[str, ...]  # sub-model names (within `family`) that accept it
    default: bool


KEYWORDS: dict[str, KeywordSpec] = {
    k.name: k
    for k in (
        KeywordSpec(
            "tangential_damping", "tangential_damping", "normal",
            ("hooke", "hertz", "hooke/stiffness", "hertz/stiffness"), True,
        ),
        KeywordSpec(
            "limitForce", "limit_force", "normal",
            ("hooke", "hertz", "hooke/stiffness", "hertz/stiffness"), False,
        ),
        KeywordSpec("ktToKnUser", "kt_to_kn_user", "normal", ("hooke",), False),
        KeywordSpec("viscous", "viscous", "normal", ("hooke",), False),
        KeywordSpec("absolute_damping", "absolute_damping", "normal", ("hooke/stiffness",), False),
        KeywordSpec("tangential_reduce", "tangential_reduce", "cohesion", ("sjkr", "sjkr2"), False),
        KeywordSpec(
            "torsionTorque", "torsion_torque", "rolling", ("cdt", "epsd", "epsd2", "epsd3"), False
        ),
    )
}
KEYWORD_BY_FIELD: dict[str, KeywordSpec] = {k.field: k for k in KEYWORDS.values()}

# --------------------------------------------------------------------------------------
# sub-models
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SubModelSpec:
    """One selectable sub-model (`model hertz`, `rolling_friction epsd`, ...).

    `caller` is the name LIGGGHTS prints in "as requested by <caller>"; `properties` are
    those it always needs (option-dependent ones are added by `required_properties`);
    `history_size` is the number of per-contact doubles it keeps.
    """

    family: str  # "normal" | "tangential" | "cohesion" | "rolling" | "surface"
    name: str
    model_id: int
    caller: str
    properties: tuple[str, ...]
    history_size: int = 0


SUBMODELS: tuple[SubModelSpec, ...] = (
    SubModelSpec("normal", "hooke", NormalModel.HOOKE, "model hooke",
                 ("youngsModulus", "poissonsRatio", "coefficientRestitution", "characteristicVelocity")),
    SubModelSpec("normal", "hertz", NormalModel.HERTZ, "model hertz",
                 ("youngsModulus", "poissonsRatio", "coefficientRestitution")),
    SubModelSpec("normal", "hooke/stiffness", NormalModel.HOOKE_STIFFNESS, "model hooke/stiffness",
                 ("kn", "kt", "gamman", "gammat")),
    SubModelSpec("normal", "hertz/stiffness", NormalModel.HERTZ_STIFFNESS, "model hertz/stiffness",
                 ("kn", "kt", "gamman", "gammat")),
    SubModelSpec("tangential", "off", TangentialModel.OFF, "tangential_model off", ()),
    SubModelSpec("tangential", "no_history", TangentialModel.NO_HISTORY, "tangential_model history",
                 ("coefficientFriction",)),
    SubModelSpec("tangential", "history", TangentialModel.HISTORY, "tangential_model history",
                 ("coefficientFriction",), history_size=3),
    SubModelSpec("cohesion", "off", CohesionModel.OFF, "cohesion_model off", ()),
    SubModelSpec("cohesion", "sjkr", CohesionModel.SJKR, "cohesion_model sjkr", ("cohesionEnergyDensity",)),
    SubModelSpec("cohesion", "sjkr2", CohesionModel.SJKR2, "cohesion_model sjkr2", ("cohesionEnergyDensity",)),
    SubModelSpec("rolling", "off", RollingModel.OFF, "rolling_model off", ()),
    SubModelSpec("rolling", "cdt", RollingModel.CDT, "rolling_model cdt", ("coefficientRollingFriction",)),
    SubModelSpec("rolling", "epsd", RollingModel.EPSD, "rolling_model epsd",
                 ("coefficientRollingFriction", "coefficientRollingViscousDamping"), history_size=3),
    SubModelSpec("rolling", "epsd2", RollingModel.EPSD2, "rolling_model epsd2",
                 ("coefficientRollingFriction",), history_size=3),
    SubModelSpec("rolling", "epsd3", RollingModel.EPSD3, "rolling_model epsd3",
                 ("coefficientRollingFriction", "coefficientRollingViscousDamping", "rollingStiffness"),
                 history_size=3),
    SubModelSpec("surface", "default", SurfaceModel.DEFAULT, "surface_model default", ()),
)

FAMILIES = ("normal", "tangential", "cohesion", "rolling", "surface")
# The 3.x selector word of each family, in the order LIGGGHTS requires them.
FAMILY_SELECTOR = {
    "normal": "model",
    "tangential": "tangential",
    "cohesion": "cohesion",
    "rolling": "rolling_friction",
    "surface": "surface",
}
SELECTOR_FAMILY = {v: k for k, v in FAMILY_SELECTOR.items()}


def submodels(family: str) -> dict[str, SubModelSpec]:
    """Name → spec for one family, e.g. submodels('rolling')['cdt']."""
    return {s.name: s for s in SUBMODELS if s.family == family}


def submodel(family: str, model_id: int) -> SubModelSpec:
    for s in SUBMODELS:
        if s.family == family and s.model_id == int(model_id):
            return s
    raise KeyError((family, model_id))


def family_name(family: str, model_id: int) -> str:
    return submodel(family, model_id).name


def choices(family: str, include_off: bool = True) -> list[str]:
    return [n for n in submodels(family) if include_off or n != "off"]


def required_properties(spec: ContactSpec) -> list[tuple[str, str]]:
    """(property name, caller) pairs a contact law needs, in LIGGGHTS's check order
    (normal → cohesion → tangential → rolling), with option-dependent substitutions:
    hooke `viscous on` needs FluidViscosity/CriticalStokes/MaximumRestitution instead of
    coefficientRestitution; hooke/stiffness `absolute_damping on` needs gamman_abs/gammat_abs.
    """
    out: list[tuple[str, str]] = []
    normal = submodel("normal", spec.normal)
    for name in normal.properties:
        if spec.normal == NormalModel.HOOKE and name == "coefficientRestitution":
            if spec.viscous:
                continue
            out.append((name, "model hooke viscous"))
            continue
        if spec.absolute_damping and name in ("gamman", "gammat"):
            name = name + "_abs"
        out.append((name, normal.caller))
    if spec.normal == NormalModel.HOOKE and spec.viscous:
        for name in ("FluidViscosity", "CriticalStokes", "MaximumRestitution"):
            out.append((name, "model hooke viscous"))
    for family, model in (("cohesion", spec.cohesion), ("tangential", spec.tangential),
                          ("rolling", spec.rolling)):
        sub = submodel(family, model)
        out.extend((name, sub.caller) for name in sub.properties)
    return out


def history_layout(spec: ContactSpec) -> dict[str, slice]:
    """Columns of the per-contact history array: shear displacement first, then the
    rolling spring torque (LIGGGHTS stores the rolling history after the shear history)."""
    layout: dict[str, slice] = {}
    offset = 0
    for family, model, column in (("tangential", spec.tangential, "shear_history"),
                                  ("rolling", spec.rolling, "rolling_history")):
        size = submodel(family, model).history_size
        if size:
            layout[column] = slice(offset, offset + size)
            offset += size
    return layout


def history_size(spec: ContactSpec) -> int:
    return sum(s.stop - s.start for s in history_layout(spec).values())

# --------------------------------------------------------------------------------------
# names LIGGGHTS 3.8 accepts that pyliggghts does not implement (yet): the checker answers
# "not supported yet: ..." for them instead of "unknown ..." (liggghts -h, 3.8.0)
# --------------------------------------------------------------------------------------

UNSUPPORTED_SUBMODELS: dict[str, tuple[str, ...]] = {
    "normal": ("edinburgh", "edinburgh/stiffness", "hooke/hysteresis", "luding", "thornton_ning"),
    "tangential": ("tan_luding",),
    "cohesion": ("easo/capillary/viscous", "washino/capillary/viscous"),
    "rolling": ("luding",),
    "surface": ("multicontact", "superquadric"),
}

# accepted by some 3.8 models, not implemented here (energy bookkeeping, heat sources)
UNSUPPORTED_MODEL_KEYWORDS: tuple[str, ...] = (
    "heating_normal_hertz", "heating_normal_hooke", "heating_tangential_history",
    "heating_rolling_epsd", "heating_cohesion_sjkr", "computeDissipatedEnergy",
    "computeElasticPotential", "elasticpotential", "dissipatedflag",
)
