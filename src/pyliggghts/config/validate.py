"""Commands → validated configuration: ContactSpec per pair style / wall fix, MaterialTable.

Everything a deck says about granular contacts passes through here, in all three syntaxes
users have (LIGGGHTS 3.x `gran model ...`, the 2.x `gran/hertz/history ...` styles and the
LAMMPS positional form, the last two in config/legacy.py). Every problem found in a command
is collected; the DeckError raised at the end lists all of them, each with its span.
Range checks and their texts follow LIGGGHTS 3.8 (its fix property/global checks).
"""

from __future__ import annotations

from typing import Iterable, Sequence

import numpy as np

from pyliggghts.config import legacy, registry
from pyliggghts.config.contact import ContactSpec, WallSpec
from pyliggghts.config.materials import MaterialTable
from pyliggghts.config.parsing import (  # noqa: F401  (Problems, parse_* are imported from here)
    _FLOAT,
    Problems,
    not_supported,
    parse_float,
    parse_int,
    spec_from_choices,
)
from pyliggghts.config.registry import (
    FAMILY_SELECTOR,
    KEYWORDS,
    PROPERTIES,
    SELECTOR_FAMILY,
    UNSUPPORTED_MODEL_KEYWORDS,
    UNSUPPORTED_SUBMODELS,
    required_properties,
    submodels,
)
from pyliggghts.deck.commands import Command, Word
from pyliggghts.deck.errors import DeckError, Diagnostic, SourceSpan, did_you_mean

def _end_span(cmd: Command) -> SourceSpan:
    """Just past the last word (for 'missing argument' messages)."""
    last = cmd.args[-1].span if cmd.args else cmd.span
    column = (last.end_column or last.column + 1)
    return SourceSpan(last.file, last.line, column, last.line, column + 1, last.text)


# ---------------------------------------------------------------------------------------
# LIGGGHTS 3.x model syntax: model M [tangential T] [cohesion C] [rolling_friction R]
# [surface S] then on/off keywords
# ---------------------------------------------------------------------------------------

SELECTOR_ORDER = tuple(FAMILY_SELECTOR.values())  # model, tangential, cohesion, rolling_friction, surface
ORDER_TEXT = "model, tangential, cohesion, rolling_friction, surface, then the on/off keywords"


def _choice_text(family: str) -> str:
    return ", ".join(registry.choices(family, include_off=family != "normal"))


def parse_selectors(words: Sequence[Word], problems: Problems, where: str) -> tuple[dict[str, str], int]:
    """Read the model/value pairs at the start of `words`, in the fixed order.

    Returns ({family: sub-model name}, index of the first word after them). A missing or
    unknown normal model leaves 'normal' out of the dict.
    """
    chosen: dict[str, str] = {}
    k = 0
    if not words or words[0].text != "model":
        span = words[0].span if words else None
        got = f", got '{words[0].text}'" if words else ""
        problems.error(span, f"{where} must start with 'model <normal model>'{got}",
                       f"choices: {_choice_text('normal')}")
        return chosen, 0
    for selector in SELECTOR_ORDER:
        if k >= len(words) or words[k].text != selector:
            continue
        family = SELECTOR_FAMILY[selector]
        if k + 1 >= len(words):
            problems.error(words[k].span, f"'{selector}' needs a value", f"choices: {_choice_text(family)}")
            return chosen, k + 1
        value = words[k + 1]
        names = submodels(family)
        if value.text in names and not (family == "normal" and value.text == "off"):
            chosen[family] = value.text
        elif value.text in UNSUPPORTED_SUBMODELS.get(family, ()):
            problems.items.append(not_supported(value.span, f"{selector} {value.text}"))
            chosen.setdefault("unsupported", value.text)
        else:
            label = {"normal": "normal", "tangential": "tangential", "cohesion": "cohesion",
                     "rolling": "rolling friction", "surface": "surface"}[family]
            problems.error(value.span,
                           f"unknown {label} model '{value.text}'"
                           f"{did_you_mean(value.text, list(names))}",
                           f"choices: {_choice_text(family)}")
            chosen.setdefault("unsupported", value.text)
        k += 2
    return chosen, k


def _selector_order_error(word: Word, problems: Problems) -> None:
    problems.error(word.span, f"wrong keyword order: '{word.text}' must come earlier",
                   f"the order is: {ORDER_TEXT}")


def apply_keyword(words: Sequence[Word], k: int, chosen: dict[str, str], options: dict[str, bool],
                  problems: Problems, values=("on", "off")) -> int:
    """Read the on/off model keyword at words[k] into `options`; returns the next index."""
    word = words[k]
    spec = KEYWORDS[word.text]
    if k + 1 >= len(words):
        problems.error(word.span, f"'{word.text}' needs a value (on or off)")
        return k + 1
    value = words[k + 1]
    if value.text not in values:
        hint = "LIGGGHTS 2.x 'viscous stokes' is written 'viscous on' in 3.x" if (
            word.text == "viscous" and value.text == "stokes") else None
        problems.error(value.span, f"while parsing '{word.text}' argument: expected on or off, "
                                   f"got '{value.text}'", hint)
        return k + 2
    model = chosen.get(spec.family, "off")
    if "normal" in chosen and model not in spec.accepted_by:
        accepted = " or ".join(spec.accepted_by)
        owner = {"normal": "model", "cohesion": "cohesion", "rolling": "rolling_friction"}[spec.family]
        problems.error(word.span, f"'{word.text}' is only accepted with {owner} {accepted} "
                                  f"(this one uses {owner} {model})")
        return k + 2
    if spec.field in options:  # LIGGGHTS 3.8 accepts this; the last value wins
        problems.items.append(Diagnostic(word.span, f"'{word.text}' is given twice; the last value "
                                                    f"({value.text}) is used", "warning"))
    options[spec.field] = value.text == "on"
    return k + 2


def unknown_keyword(word: Word, problems: Problems, extra: Iterable[str] = ()) -> None:
    if word.text in UNSUPPORTED_MODEL_KEYWORDS or word.text.startswith("heating_"):
        problems.items.append(not_supported(word.span, f"model keyword '{word.text}'"))
        return
    choices = list(KEYWORDS) + list(SELECTOR_ORDER) + list(extra)
    problems.error(word.span, f"unknown keyword '{word.text}'{did_you_mean(word.text, choices)}",
                   f"the order is: {ORDER_TEXT}")


def _skip_value(words: Sequence[Word], k: int) -> int:
    """2 if an unknown keyword at words[k] is followed by an on/off value (skip both), else 1."""
    return 2 if k + 1 < len(words) and words[k + 1].text in ("on", "off", "yes", "no") else 1


def _spec_3x(words: Sequence[Word], problems: Problems) -> ContactSpec | None:
    chosen, k = parse_selectors(words, problems, "pair_style gran")
    if k == 0:
        return None  # no 'model' first: the rest cannot be read in order
    options: dict[str, bool] = {}
    while k < len(words):
        word = words[k]
        if word.text in KEYWORDS:
            k = apply_keyword(words, k, chosen, options, problems)
        elif word.text in SELECTOR_ORDER:
            _selector_order_error(word, problems)
            k += 2
        else:
            unknown_keyword(word, problems)
            k += _skip_value(words, k)
    spec = spec_from_choices(chosen)
    return spec.with_options(**options) if spec else None


# ---------------------------------------------------------------------------------------
# pair_style
# ---------------------------------------------------------------------------------------

# pair styles of LIGGGHTS 3.8 other than gran (liggghts -h)
UNSUPPORTED_PAIR_STYLES = ("bubble", "gran_bubble", "hybrid", "hybrid/overlay", "line/lj", "soft",
                           "sph/artVisc/tensCorr", "none")


def contact_from_pair_style(cmd: Command, *, dimension: int = 3,
                            warnings: list[Diagnostic] | None = None) -> ContactSpec:
    """The ContactSpec of a `pair_style` command in any of its three syntaxes.

    DeckError listing every problem of the line (unknown models with suggestions, keyword
    order, on/off values, keywords the chosen model does not accept, positional numbers).
    `warnings`, if given, receives the non-fatal remarks (e.g. a keyword given twice).
    """
    problems = Problems()
    if not cmd.args:
        raise DeckError.at(_end_span(cmd), "pair_style needs a style",
                           "e.g. pair_style gran model hertz tangential history")
    style = cmd.args[0]
    words = cmd.args[1:]
    spec = None
    if style.text == "gran":
        spec = _spec_3x(words, problems)
    elif style.text in legacy.LEGACY_PAIR_STYLES:
        if words and legacy.looks_positional(words[0]):
            spec = legacy.positional_pair(style, words, problems, end=_end_span(cmd))[0]
        else:
            spec = legacy.legacy_spec(style, words, problems)
    elif style.text in UNSUPPORTED_PAIR_STYLES:
        problems.items.append(not_supported(style.span, f"pair_style {style.text}"))
    else:
        choices = ["gran", *legacy.LEGACY_PAIR_STYLES, *UNSUPPORTED_PAIR_STYLES]
        problems.error(style.span, f"unknown pair style '{style.text}'{did_you_mean(style.text, choices)}")
    problems.raise_if_any(warnings)
    assert spec is not None
    return spec


def positional_properties(cmd: Command) -> dict[str, float]:
    """Material values a LAMMPS-style positional `pair_style gran/... Kn Kt ...` implies
    ({} for the other syntaxes). They hold for every type pair."""
    if len(cmd.args) > 1 and cmd.args[0].text in legacy.LEGACY_PAIR_STYLES and legacy.looks_positional(cmd.args[1]):
        problems = Problems()
        _, values = legacy.positional_pair(cmd.args[0], cmd.args[1:], problems, end=_end_span(cmd))
        problems.raise_if_any()
        return values
    return {}


# ---------------------------------------------------------------------------------------
# fix wall/gran
# ---------------------------------------------------------------------------------------

PLANES = ("xplane", "yplane", "zplane")
CYLINDERS = ("xcylinder", "ycylinder", "zcylinder")
# fix wall/gran keywords of 3.8 that are not implemented here
UNSUPPORTED_WALL_KEYWORDS = ("wiggle", "rotate",
                             "store_force_contact", "store_force_contact_stress", "contact_area",
                             "track_energy", "heattransfer")


def _parse_primitive(cmd: Command, words: Sequence[Word], k: int, n_types: int, problems: Problems):
    """`primitive type T <geometry> args` starting at words[k] == 'primitive'.
    Returns (wall_type 0-based or None, geometry or None, next index)."""
    fix_id = cmd.args[0].text if cmd.args else "?"
    k += 1
    wall_type = geometry = None
    if k >= len(words) or words[k].text != "type":
        span = words[k].span if k < len(words) else _end_span(cmd)
        problems.error(span, f"Fix wall/gran (id {fix_id}): expecting keyword 'type'",
                       "e.g. primitive type 1 zplane 0.0")
        if k >= len(words) or words[k].text not in PLANES + CYLINDERS:
            return None, None, k
        # the geometry follows directly: read it, so its words raise no further errors
    elif k + 1 >= len(words):
        problems.error(words[k].span, "'type' needs the wall's material type")
        return None, None, k + 1
    else:
        try:
            t = parse_int(words[k + 1], "the wall type")
            if not 1 <= t <= n_types:
                problems.error(words[k + 1].span, f"Fix wall/gran (id {fix_id}): 1 <= type <= max type as "
                                                  f"defined in create_box ({n_types}) required, got {t}")
            else:
                wall_type = t - 1
        except DeckError as exc:
            problems.extend(exc)
        k += 2
    if k >= len(words):
        problems.error(_end_span(cmd), "primitive wall needs a geometry",
                       f"choices: {', '.join(PLANES + CYLINDERS)}")
        return wall_type, None, k
    kind = words[k]
    if kind.text in PLANES:
        need, labels = 1, ("the plane position",)
    elif kind.text in CYLINDERS:
        need, labels = 3, ("the cylinder radius", "the first axis coordinate", "the second axis coordinate")
    else:
        problems.error(kind.span, f"unknown primitive wall '{kind.text}'"
                                  f"{did_you_mean(kind.text, PLANES + CYLINDERS)}",
                       f"choices: {', '.join(PLANES + CYLINDERS)}")
        k += 1
        while k < len(words) and _FLOAT.match(words[k].text):  # its numbers
            k += 1
        return wall_type, None, k
    args = words[k + 1:k + 1 + need]
    if len(args) < need:
        problems.error(kind.span, f"'{kind.text}' needs {need} number{'s' if need > 1 else ''} "
                                  f"({', '.join(labels)})")
        return wall_type, None, k + 1 + len(args)
    values = []
    for word, label in zip(args, labels):
        try:
            values.append(parse_float(word, label))
        except DeckError as exc:
            problems.extend(exc)
    if len(values) == need:
        if kind.text in CYLINDERS and values[0] <= 0:
            problems.error(args[0].span, f"the cylinder radius must be > 0, got {args[0].text}")
        geometry = (kind.text, *values)
    return wall_type, geometry, k + 1 + need


def _parse_mesh_walls(cmd: Command, words: Sequence[Word], k: int, problems: Problems):
    """`mesh n_meshes N meshes ID...` starting at words[k] == 'mesh'.
    Returns (("mesh", ID, ...) or None, next index)."""
    fix_id = cmd.args[0].text if cmd.args else "?"
    k += 1
    if k + 1 >= len(words) or words[k].text != "n_meshes":
        span = words[k].span if k < len(words) else _end_span(cmd)
        problems.error(span, f"Fix wall/gran (id {fix_id}): expecting keyword 'n_meshes'",
                       "e.g. mesh n_meshes 1 meshes cad")
        return None, len(words)
    try:
        count = parse_int(words[k + 1], "the number of meshes")
    except DeckError as exc:
        problems.extend(exc)
        return None, len(words)
    if count < 1:
        problems.error(words[k + 1].span, f"Fix wall/gran (id {fix_id}): 'n_meshes' > 0 required")
        return None, len(words)
    k += 2
    if k >= len(words) or words[k].text != "meshes":
        span = words[k].span if k < len(words) else _end_span(cmd)
        problems.error(span, f"Fix wall/gran (id {fix_id}): expecting keyword 'meshes'",
                       "e.g. mesh n_meshes 1 meshes cad")
        return None, len(words)
    ids = words[k + 1:k + 1 + count]
    if len(ids) < count:
        problems.error(words[k].span, f"Fix wall/gran (id {fix_id}): 'meshes' needs {count} mesh ID"
                                      f"{'s' if count > 1 else ''}, got {len(ids)}")
        return None, len(words)
    return ("mesh", *(w.text for w in ids)), k + 1 + count


def wall_from_fix(cmd: Command, n_types: int, *, warnings: list[Diagnostic] | None = None):
    """`fix ID group wall/gran ...` (3.x form or 2.x `wall/gran/<style>`) → WallSpec.
    `warnings`, if given, receives the non-fatal remarks."""
    problems = Problems()
    if len(cmd.args) < 3:
        raise DeckError.at(_end_span(cmd), "fix needs an ID, a group and a style")
    fix_id, group, style = cmd.args[0], cmd.args[1], cmd.args[2]
    words = cmd.args[3:]
    if words and legacy.looks_positional(words[0]):
        # the coefficients would need a wall material type of their own (neither the run nor
        # `pyliggghts translate` can invent one): ask for the 3.x form
        raise DeckError.at(words[0].span, "not supported yet: LAMMPS-style positional coefficients in "
                                          f"fix {style.text}",
                           "write it in 3.x form, e.g. fix w all wall/gran model hertz/stiffness "
                           "tangential history primitive type 1 zplane 0.0")
    legacy_style = style.text != "wall/gran"
    if legacy_style:
        chosen, k = legacy.legacy_choices(style, problems, wall=True)
    else:
        chosen, k = parse_selectors(words, problems, "fix wall/gran")
        if k == 0:
            problems.raise_if_any()
    options: dict[str, bool] = {}
    wall_type = geometry = shear = temperature = None
    store_force = False
    seen_primitive = False
    given: set[str] = set()  # 2.x keywords seen
    while k < len(words):
        word = words[k]
        text = word.text
        if text == "primitive":
            seen_primitive = True
            wall_type, geometry, k = _parse_primitive(cmd, words, k, n_types, problems)
        elif text == "mesh" and not legacy_style:
            seen_primitive = True
            geometry, k = _parse_mesh_walls(cmd, words, k, problems)
            wall_type = -1  # each mesh has its own material type
        elif text == "shear":
            if k + 2 >= len(words):
                problems.error(word.span, "'shear' needs an axis (x, y or z) and a velocity")
                k = len(words)
                continue
            axis, velocity = words[k + 1], words[k + 2]
            if axis.text not in ("x", "y", "z"):
                problems.error(axis.span, f"'shear' axis must be x, y or z, got '{axis.text}'")
            try:
                v = parse_float(velocity, "the shear velocity")
                if axis.text in ("x", "y", "z"):
                    shear = ("xyz".index(axis.text), v)
            except DeckError as exc:
                problems.extend(exc)
            k += 3
        elif text == "temperature":  # the wall's fixed temperature (heat exchange with heat/gran)
            if k + 1 >= len(words):
                problems.error(word.span, f"Fix wall/gran (id {fix_id.text}): not enough arguments for "
                                          "'temperature'")
            else:
                try:
                    temperature = parse_float(words[k + 1], "the wall temperature")
                except DeckError as exc:
                    problems.extend(exc)
            k += 2
        elif text == "store_force":
            if k + 1 >= len(words) or words[k + 1].text not in ("yes", "no"):
                span = words[k + 1].span if k + 1 < len(words) else word.span
                problems.error(span, "'store_force' needs yes or no")
            else:  # each atom's force from this wall, as the per-atom vector force_<ID>
                store_force = words[k + 1].text == "yes"
            k += 2
        elif text in UNSUPPORTED_WALL_KEYWORDS:
            problems.items.append(not_supported(word.span, f"fix wall/gran {text}"))
            k = len(words)  # the rest belongs to the unsupported feature
        elif legacy_style and text in legacy.LEGACY_KEYWORDS:
            k = legacy.apply_legacy_keyword(words, k, chosen, options, problems, given)
        elif not legacy_style and text in KEYWORDS:
            k = apply_keyword(words, k, chosen, options, problems)
        elif not legacy_style and text in SELECTOR_ORDER:
            _selector_order_error(word, problems)
            k += 2
        else:
            extra = ("primitive", "mesh", "shear", "store_force", "temperature")
            if legacy_style:
                problems.error(word.span, f"unknown keyword '{text}'"
                                          f"{did_you_mean(text, list(legacy.LEGACY_KEYWORDS) + list(extra))}")
            else:
                unknown_keyword(word, problems, extra)
            k += _skip_value(words, k)
    if not seen_primitive and not problems:
        problems.error(_end_span(cmd), f"Fix wall/gran (id {fix_id.text}): missing the wall geometry",
                       "e.g. primitive type 1 zplane 0.0 (or mesh n_meshes 1 meshes ID)")
    if legacy_style:
        legacy.finish_legacy(style, chosen, options, problems)
    spec = spec_from_choices(chosen)
    problems.raise_if_any(warnings)
    assert spec is not None and geometry is not None and wall_type is not None
    if temperature is not None and geometry[0] == "mesh":
        problems.items.append(not_supported(cmd.args[0].span, "fix wall/gran mesh ... temperature (a mesh "
                                                              "wall's temperature)"))
        problems.raise_if_any(warnings)
    return WallSpec(fix_id.text, group.text, spec.with_options(**options), geometry, wall_type, shear,
                    temperature, store_force)


# ---------------------------------------------------------------------------------------
# fix property/global → MaterialTable
# ---------------------------------------------------------------------------------------

# shape names LIGGGHTS accepts for each required style
STYLE_ALIASES = {
    "scalar": ("scalar",),
    "peratomtype": ("peratomtype", "atomtype", "vector"),
    "peratomtypepair": ("peratomtypepair", "atomtypepair", "matrix"),
}
ALL_STYLES = ("scalar", "vector", "peratomtype", "atomtype", "matrix", "peratomtypepair", "atomtypepair")


def example_line(name: str, n_types: int, fix_id: str = "m") -> str:
    """The `fix property/global` line that would define property `name` for n types."""
    prop = PROPERTIES[name]
    value = f"{prop.example:g}"
    if prop.style == "scalar":
        values = value
    elif prop.style == "peratomtype":
        values = " ".join([value] * n_types)
    else:
        values = f"{n_types} " + " ".join([value] * (n_types * n_types))
    return f"fix {fix_id} all property/global {name} {prop.style} {values}"


def _range_problems(name: str, values: np.ndarray, words: Sequence[Word], units: str, soft: bool,
                    hard: bool) -> list[tuple[int, str]]:
    """(index of the offending value, LIGGGHTS 3.8 message) for every value out of its declared range."""
    prop = PROPERTIES[name]
    out = []
    for idx, v in enumerate(values.ravel()):
        message = prop.problem(v, units, soft, hard)
        if message:
            out.append((idx, message))
    return out


def _type_label(style: str, idx: int, n: int) -> str:
    if style == "peratomtype":
        return f"type {idx + 1}"
    if style == "peratomtypepair":
        return f"types {idx // n + 1}-{idx % n + 1}"
    return "the value"


def _read_property(name: str, caller: str, cmd: Command, n_types: int, problems: Problems):
    """The array of one property command, shaped for its required style, or None."""
    prop = PROPERTIES[name]
    fix_id = cmd.args[0].text if cmd.args else "?"
    style_word = cmd.args[4] if len(cmd.args) > 4 else None
    values = list(cmd.args[5:])
    if style_word is None:
        problems.error(_end_span(cmd), f"property/global {name} needs a style and values",
                       f"e.g. {example_line(name, n_types, fix_id)}")
        return None, []
    if style_word.text not in ALL_STYLES:
        problems.error(style_word.span, f"unknown property/global style '{style_word.text}'"
                                        f"{did_you_mean(style_word.text, ALL_STYLES)}",
                       f"choices: {', '.join(ALL_STYLES)}")
        return None, []
    if style_word.text not in STYLE_ALIASES[prop.style]:
        problems.error(style_word.span, f"Fix property/global (id {fix_id}): {prop.style} style required "
                                        f"for fix property/global variable {name} for usage with {caller}",
                       f"e.g. {example_line(name, n_types, fix_id)}")
        return None, []
    numbers: list[float] = []
    ok = True
    if prop.style == "peratomtypepair":
        if not values:
            problems.error(_end_span(cmd), f"{name} {style_word.text} needs the type count N, then N*N values",
                           f"e.g. {example_line(name, n_types, fix_id)}")
            return None, []
        try:
            n = parse_int(values[0], f"the type count of {name}")
        except DeckError as exc:
            problems.extend(exc)
            return None, []
        values = values[1:]
        if n != n_types:
            problems.error(cmd.args[5].span, f"Fix property/global (id {fix_id}): {name} is given for {n} "
                                             f"atom types, but create_box defines {n_types}",
                           f"e.g. {example_line(name, n_types, fix_id)}")
            return None, []
        expected = n * n
    elif prop.style == "peratomtype":
        expected = n_types
    else:
        expected = 1
    if len(values) != expected:
        span = values[expected].span if len(values) > expected else _end_span(cmd)
        if prop.style == "peratomtype" and len(values) < expected:
            message = (f"Fix property/global (id {fix_id}): Length not sufficient for variable {name} for "
                       f"usage with {caller} ({len(values)} value{'s' if len(values) != 1 else ''} for "
                       f"{n_types} atom types)")
        elif prop.style == "peratomtype":
            message = (f"Fix property/global (id {fix_id}): Length not correct for variable {name}, length "
                       f"should be equal to {n_types} (= number of atom types), got {len(values)}")
        elif prop.style == "peratomtypepair":
            message = (f"Fix property/global (id {fix_id}): {name} needs {expected} values "
                       f"({n_types}x{n_types} matrix), got {len(values)}")
        else:
            message = f"Fix property/global (id {fix_id}): scalar {name} needs exactly 1 value, got {len(values)}"
        problems.error(span, message, f"e.g. {example_line(name, n_types, fix_id)}")
        return None, []
    for word in values:
        try:
            numbers.append(parse_float(word, name))
        except DeckError as exc:
            problems.extend(exc)
            ok = False
    if not ok:
        return None, []
    array = np.array(numbers, dtype=np.float64)
    if prop.style == "peratomtypepair":
        array = array.reshape(n_types, n_types)
        asym = [(i, j) for i in range(n_types) for j in range(i + 1, n_types) if array[i, j] != array[j, i]]
        if asym:
            i, j = asym[0]
            problems.error(values[j * n_types + i].span,
                           f"Fix property/global (id {fix_id}): per-atomtype property matrix must be symmetric "
                           f"({name}: value for types {i + 1}-{j + 1} is {values[i * n_types + j].text}, "
                           f"for types {j + 1}-{i + 1} it is {values[j * n_types + i].text})")
            return None, []
    elif prop.style == "scalar":
        array = array.reshape(())
    return array, values


def material_table(properties: dict[str, Command], specs: list[ContactSpec], n_types: int, units: str,
                   soft_particles: bool = False, hard_particles: bool = False, *,
                   origins: Sequence[SourceSpan | None] | None = None,
                   implied: dict[str, float] | None = None) -> MaterialTable:
    """The material table the contact laws in `specs` need, from `fix property/global` commands.

    properties: property name → its command (last definition wins). Checks presence (the
    message names the line to add), style, length against `n_types`, symmetry and the
    3.8 value ranges; every problem is collected into one DeckError.
    origins[i]: span of the command that declared specs[i] (where 'missing' is reported).
    implied: values for every type pair from a LAMMPS positional pair_style (used when the
    deck has no definition of that property).
    """
    problems = Problems()
    implied = implied or {}
    needed: dict[str, tuple[str, SourceSpan | None]] = {}
    for index, spec in enumerate(specs):
        origin = origins[index] if origins and index < len(origins) else None
        for name, caller in required_properties(spec):
            needed.setdefault(name, (caller, origin))
    arrays: dict[str, np.ndarray] = {}
    for name, (caller, origin) in needed.items():
        prop = PROPERTIES[name]
        cmd = properties.get(name)
        if cmd is None:
            if name in implied:
                shape = {"scalar": (), "peratomtype": (n_types,), "peratomtypepair": (n_types, n_types)}[prop.style]
                arrays[name] = np.full(shape, implied[name], dtype=np.float64)
                continue
            problems.error(origin, f"Could not locate a fix/property storing value(s) for {name} "
                                   f"as requested by {caller}.",
                           f"add: {example_line(name, n_types)}")
            continue
        array, words = _read_property(name, caller, cmd, n_types, problems)
        if array is None:
            continue
        bad = _range_problems(name, array, words, units, soft_particles, hard_particles)
        for idx, message in bad[:1]:  # one message per property; it names the first bad value
            label = _type_label(prop.style, idx, n_types)
            problems.error(words[idx].span, f"{message} ({label}: {words[idx].text})")
        if not bad:
            arrays[name] = array
    problems.raise_if_any()
    return MaterialTable.from_properties(n_types, arrays)
