"""Kernel plan: what one ContactSpec compiles to, derived from the sub-model declarations.

`make_plan` packs the spec into one integer, the literal the kernels are specialised on: the
declared `ident` of each family's sub-model and one bit per on/off option (`encode` / `decode`).
It also fixes the history layout. `contact_coefficients` gathers the per-type-pair tables the
declared sub-models read, into `ContactCoefficients`, a named tuple with one field per
coefficient any declared sub-model names (tables a scene does not use are zeros; the kernel
never reads them).
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, fields

import numpy as np

from pyliggghts.config.contact import ContactSpec
from pyliggghts.config.materials import MaterialTable
from pyliggghts.config.registry import HISTORY_ORDER, SUBMODELS, chosen, history_layout, submodels

# Wall geometry kinds (literal ids of the wall kernel).
PLANE = 0
CYLINDER = 1
SPINNING_CYLINDER = 2  # `shear` across a cylinder's axis: the mantle turns about the axis
AXES = {"x": 0, "y": 1, "z": 2}

ID_BITS = 6  # per family: up to 64 sub-models each
OPTION_FIELDS = tuple(f.name for f in fields(ContactSpec) if "keyword" in f.metadata)


def encode(spec: ContactSpec) -> int:
    """The packed literal of a spec: family idents (HISTORY_ORDER, ID_BITS each), then the
    option bits (OPTION_FIELDS order, lowest bit last)."""
    code = 0
    for family, model in chosen(spec).items():
        code = (code << ID_BITS) | model.ident
    for name in OPTION_FIELDS:
        code = (code << 1) | int(bool(getattr(spec, name)))
    return code


def decode(code: int) -> tuple[dict, dict[str, bool]]:
    """(family → SubModel, option field → bool) of a packed literal; KeyError for an ident no
    module declares."""
    options = {}
    for name in reversed(OPTION_FIELDS):
        options[name] = bool(code & 1)
        code >>= 1
    models = {}
    for family in reversed(HISTORY_ORDER):
        ident = code & ((1 << ID_BITS) - 1)
        code >>= ID_BITS
        by_ident = {s.ident: s for s in submodels(family).values()}
        if ident not in by_ident:
            raise KeyError(f"no {family} sub-model has the id {ident}")
        models[family] = by_ident[ident]
    if code:
        raise KeyError("the packed model literal has bits beyond its families")
    return {family: models[family] for family in HISTORY_ORDER}, {k: options[k] for k in OPTION_FIELDS}


@dataclass(frozen=True)
class KernelPlan:
    """The literal and history layout of one compiled contact kernel.

    history_columns: (family, first column, size) of every family that keeps history;
    history_signs: per column, −1.0 if the value changes sign when the pair is seen from the
    other atom (a shear displacement), +1.0 if it does not (a maximum overlap)."""

    code: int
    history_size: int
    history_columns: tuple[tuple[str, int, int], ...]
    history_signs: tuple[float, ...]


def make_plan(spec: ContactSpec) -> KernelPlan:
    models = chosen(spec)
    wide = [f"{m.family} {m.keyword}" for m in models.values() if m.widens_cutoff and m.contact_distance is None]
    if wide:  # its close step needs pairs beyond contact in the list, as far as it says
        raise ValueError(f"{', '.join(wide)} acts beyond touching spheres but declares no contact distance")
    columns, signs = [], []
    offset = 0
    for family in HISTORY_ORDER:
        size = models[family].history_size
        if size:
            columns.append((family, offset, size))
            offset += size
        for column in models[family].history:
            signs += [-1.0 if column.flips else 1.0] * column.size
    assert offset == sum(s.stop - s.start for s in history_layout(spec).values())
    return KernelPlan(encode(spec), offset, tuple(columns), tuple(signs))


def contact_distance_factor(spec: ContactSpec, materials: MaterialTable) -> float:
    """The factor on R_i + R_j up to which pairs are visited (LIGGGHTS's contact distance
    factor): 1, or the largest any chosen sub-model registers."""
    factor = 1.0
    options = spec.options()
    for model in chosen(spec).values():
        if model.contact_distance is not None:
            factor = max(factor, model.contact_distance(materials, options))
    return factor


def has_bridge(spec: ContactSpec) -> bool:
    """Whether the spec's cohesion is a liquid bridge (per-atom liquid, close pairs)."""
    return chosen(spec)["cohesion"].bridge


def _coefficient_fields() -> dict[str, bool]:
    """name → scalar? of every coefficient a declared sub-model reads (declaration order)."""
    out: dict[str, bool] = {}
    for s in SUBMODELS:
        for c in s.coefficients:
            if out.setdefault(c.name, c.scalar) != c.scalar:
                raise ValueError(f"coefficient {c.name} is declared both as a table and as a scalar")
    return out


COEFFICIENT_FIELDS = _coefficient_fields()
# Per-type-pair tables float64[n, n] (scalars for the scalar coefficients) a contact kernel reads.
ContactCoefficients = collections.namedtuple("ContactCoefficients", tuple(COEFFICIENT_FIELDS))
# The same values for one contact's type pair (i type, j type), read once per contact.
TypePairParameters = collections.namedtuple("TypePairParameters", tuple(COEFFICIENT_FIELDS))


def contact_coefficients(spec: ContactSpec, materials: MaterialTable) -> ContactCoefficients:
    """Gather (and mix, via MaterialTable) the tables `spec`'s sub-models declare."""
    n = materials.n_types
    options = spec.options()
    values: dict[str, object] = {}
    for model in chosen(spec).values():
        for c in model.coefficients:
            if c.name not in values:
                value = c.gather(materials, options)
                values[c.name] = float(value) if c.scalar else np.ascontiguousarray(value, dtype=np.float64)
    return ContactCoefficients(**{name: values.get(name, 0.0 if scalar else np.zeros((n, n)))
                                  for name, scalar in COEFFICIENT_FIELDS.items()})
