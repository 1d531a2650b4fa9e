"""The vocabulary of granular contact physics, derived from the sub-model declarations.

Every sub-model a deck can name is one module of `pyliggghts.physics.models` declaring a
`SubModel`; this module collects them into the tables the parser, `--check`, the validator, the
planner and the docs read: SUBMODELS (with each family's "off" entry), PROPERTIES (every
material property a declared model requires), KEYWORDS (each on/off option with the models
that declare it), `required_properties`, `history_layout` and `describe_contact`. Nothing here
is written per model.
"""

from __future__ import annotations

from dataclasses import dataclass

from pyliggghts.config.contact import SELECTORS, ContactSpec, option_keywords
from pyliggghts.physics.models import SUBMODELS as DECLARED
from pyliggghts.physics.submodel import FAMILIES, Property, SubModel, absent

PropertySpec = Property  # the name other modules import
SubModelSpec = SubModel

# the family entries that stand for "none": they need nothing and compile to nothing
ABSENT = (absent("surface", "default"), absent("tangential"), absent("cohesion"), absent("rolling"))
SUBMODELS: tuple[SubModel, ...] = ABSENT + DECLARED


def _check_declarations(models: tuple[SubModel, ...]) -> None:
    seen: dict[tuple[str, object], SubModel] = {}
    for s in models:
        if s.family not in FAMILIES:
            raise ValueError(f"{s.keyword}: unknown family {s.family!r}")
        for key in ((s.family, s.keyword), (s.family, s.ident)):
            if key in seen:
                raise ValueError(f"{s.family} {s.keyword}: {key[1]!r} is also used by {seen[key].keyword}")
            seen[key] = s
        unknown = set(s.options) - {name for name, _ in option_keywords().values()}
        if unknown:
            raise ValueError(f"{s.family} {s.keyword}: options {sorted(unknown)} are not ContactSpec fields")


_check_declarations(SUBMODELS)

FAMILY_SELECTOR = dict(SELECTORS)  # family → the 3.x selector word, in LIGGGHTS's order
SELECTOR_FAMILY = {v: k for k, v in FAMILY_SELECTOR.items()}


def submodels(family: str) -> dict[str, SubModel]:
    """Keyword → declaration for one family, e.g. submodels('rolling')['cdt']."""
    return {s.keyword: s for s in SUBMODELS if s.family == family}


def submodel(family: str, keyword: str) -> SubModel:
    for s in SUBMODELS:
        if s.family == family and s.keyword == keyword:
            return s
    raise KeyError((family, keyword))


def family_name(family: str, keyword: str) -> str:
    """The keyword of a ContactSpec family value (ContactSpec stores keywords already)."""
    return submodel(family, keyword).keyword


def choices(family: str, include_off: bool = True) -> list[str]:
    return [n for n, s in submodels(family).items() if include_off or not s.is_off]


def _collect_properties() -> dict[str, Property]:
    out: dict[str, Property] = {}
    for s in SUBMODELS:
        for req in s.requirements:
            known = out.setdefault(req.property.name, req.property)
            if known is not req.property:
                raise ValueError(f"property {req.property.name} is declared twice ({s.keyword})")
    return out


PROPERTIES: dict[str, Property] = _collect_properties()

# ---------------------------------------------------------------------------------------
# on/off keywords: the ContactSpec options, accepted by the sub-models that declare them
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class KeywordSpec:
    """An on/off model keyword: which sub-models accept it and which ContactSpec field it sets."""

    name: str
    field: str
    family: str  # the family whose sub-models accept it
    accepted_by: tuple[str, ...]  # sub-model keywords (within `family`) that declare it
    default: bool


def _collect_keywords() -> dict[str, KeywordSpec]:
    out = {}
    for keyword, (name, default) in option_keywords().items():
        owners = [s for s in SUBMODELS if name in s.options]
        families = {s.family for s in owners}
        if len(families) != 1:
            raise ValueError(f"option {keyword} must be declared by sub-models of one family, got {families}")
        out[keyword] = KeywordSpec(keyword, name, families.pop(), tuple(s.keyword for s in owners), default)
    return out


KEYWORDS: dict[str, KeywordSpec] = _collect_keywords()
KEYWORD_BY_FIELD: dict[str, KeywordSpec] = {k.field: k for k in KEYWORDS.values()}

# ---------------------------------------------------------------------------------------
# what one ContactSpec needs
# ---------------------------------------------------------------------------------------

CHECK_ORDER = ("normal", "cohesion", "tangential", "rolling")  # LIGGGHTS's property checks
HISTORY_ORDER = ("surface", "normal", "cohesion", "tangential", "rolling")  # history columns


def chosen(spec: ContactSpec) -> dict[str, SubModel]:
    """family → the declared sub-model `spec` selects (KeyError for an undeclared keyword)."""
    return {family: submodel(family, getattr(spec, family)) for family in HISTORY_ORDER}


def required_properties(spec: ContactSpec) -> list[tuple[str, str]]:
    """(property name, caller) pairs a contact law needs, in LIGGGHTS's check order
    (normal → cohesion → tangential → rolling), each sub-model's option-dependent ones
    included (e.g. hooke `viscous on` asks for FluidViscosity instead of coefficientRestitution)."""
    options = spec.options()
    models = chosen(spec)
    out = []
    for family in CHECK_ORDER:
        model = models[family]
        out.extend((r.property.name, r.caller or model.caller) for r in model.requirements if r.applies(options))
    return out


def history_layout(spec: ContactSpec) -> dict[str, slice]:
    """Columns of the per-contact history array, by history name, family after family
    (the shear displacement before the rolling spring torque, as LIGGGHTS stores them)."""
    layout: dict[str, slice] = {}
    offset = 0
    models = chosen(spec)
    for family in HISTORY_ORDER:
        for column in models[family].history:
            layout[column.name] = slice(offset, offset + column.size)
            offset += column.size
    return layout


def history_size(spec: ContactSpec) -> int:
    return sum(s.stop - s.start for s in history_layout(spec).values())


def describe_contact(spec: ContactSpec, label: str = "") -> list[str]:
    """`--check` summary lines of one contact law: its sub-models (with their history columns)
    and the material properties it requires, e.g.
    ['model hertz tangential history', '  normal hertz', '  tangential history (history: shear_history x3)',
     '  needs: youngsModulus (peratomtype), ...']."""
    models = chosen(spec)
    lines = [f"{label}{spec.describe()}"]
    for family in ("normal", "tangential", "cohesion", "rolling"):
        model = models[family]
        if model.is_off:
            continue
        history = ", ".join(f"{h.name} x{h.size}" for h in model.history)
        lines.append(f"  {family} {model.keyword}" + (f" (history: {history})" if history else ""))
    needed = [f"{name} ({PROPERTIES[name].shape})" for name, _ in required_properties(spec)]
    if needed:
        lines.append("  needs: " + ", ".join(needed))
    return lines


# --------------------------------------------------------------------------------------
# the sub-models LIGGGHTS 3.8 knows (liggghts -h, 3.8.0): those no module declares are answered
# "not supported yet: ..." by the checker instead of "unknown ..."
# --------------------------------------------------------------------------------------

LIGGGHTS_SUBMODELS: dict[str, tuple[str, ...]] = {
    "normal": ("edinburgh", "edinburgh/stiffness", "hertz", "hertz/stiffness", "hooke", "hooke/hysteresis",
               "hooke/stiffness", "luding", "thornton_ning"),
    "tangential": ("history", "tan_luding", "no_history"),
    "cohesion": ("easo/capillary/viscous", "sjkr", "sjkr2", "washino/capillary/viscous"),
    "rolling": ("cdt", "epsd", "epsd2", "epsd3", "luding"),
    "surface": ("default", "multicontact", "superquadric"),
}
UNSUPPORTED_SUBMODELS: dict[str, tuple[str, ...]] = {
    family: tuple(name for name in names if name not in submodels(family))
    for family, names in LIGGGHTS_SUBMODELS.items()
}

# accepted by some 3.8 models, not implemented here (energy bookkeeping, heat sources)
UNSUPPORTED_MODEL_KEYWORDS: tuple[str, ...] = (
    "heating_normal_hertz", "heating_normal_hooke", "heating_tangential_history",
    "heating_rolling_epsd", "heating_cohesion_sjkr", "computeDissipatedEnergy",
    "computeElasticPotential", "elasticpotential", "dissipatedflag",
)
