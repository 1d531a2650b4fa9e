"""`fix property/atom`, `fix heat/gran[/conduction]`, `set ... property/atom NAME v...` and what
a run's setup reads for heat transfer (thermalConductivity, thermalCapacity and, for the area
correction, youngsModulusOriginal from fix property/global). The engine side is
engine/property_atom.py and engine/heat.py.
"""

from __future__ import annotations

import re

import numpy as np

from pyliggghts.deck.errors import DeckError, Diagnostic
from pyliggghts.engine.fixes import WallGranFix
from pyliggghts.config.heat import heat_material_tables
from pyliggghts.engine.heat import AREA_MODES, HeatGranFix, TransportEquationFix
from pyliggghts.engine.property_atom import PropertyAtomFix
from pyliggghts.interp.words import _choice, _float, _need

PROPERTY_ATOM_STYLES = ("scalar", "vector")
_LEADING_NUMBER = re.compile(r"\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def property_fixes(sim) -> list[PropertyAtomFix]:
    return [f for f in sim.system.fixes if isinstance(f, PropertyAtomFix)]


def _check_new_properties(sim, cmd, fixes: list[PropertyAtomFix], fid: str) -> None:
    """3.8 refuses a second property/atom fix of a name (unless it replaces the fix of that ID)."""
    for new in fixes:
        for old in property_fixes(sim):
            if old.name == new.name and old.id != new.id and old.id != fid:
                raise DeckError.at(cmd.args[0].span, f"Fix property/atom (id {new.id}): there is already a fix "
                                                     f"that registers a variable of the same name ('{new.name}', "
                                                     f"fix {old.id})")


def fix_property_atom(sim, cmd, fid, group):
    """fix ID group property/atom NAME scalar|vector restart commGhost commRev v1 [v2 ...]."""
    usage = "fix ID group property/atom name scalar|vector yes|no yes|no yes|no value(s)"
    _need(cmd, 9, usage)
    words = cmd.args
    name = words[3].text
    style = words[4].text
    if style == "vector_one_entry":
        vector = True
    else:
        vector = _choice(words[4], PROPERTY_ATOM_STYLES, "fix property/atom style") == "vector"
    flags = [_choice(w, ("yes", "no"), label) == "yes"
             for w, label in zip(words[5:8], ("restart flag", "communicate-ghost flag", "reverse-communicate flag"))]
    values = words[8:]
    if len(values) == 1 and vector and style != "vector_one_entry":
        raise DeckError.at(values[0].span, "Error in fix property/atom: Number of default values provided not "
                                           "consistent with vector style. Provide more than 1 value or use style "
                                           "'scalar'")
    if len(values) > 1 and not vector:
        raise DeckError.at(values[1].span, "Error in fix property/atom: Number of default values provided not "
                                           "consistent with scalar style. Provide 1 value or use style 'vector'")
    for w in values:
        if w.text == "none":
            raise DeckError.at(w.span, "not supported yet: fix property/atom default value 'none'")
    defaults = tuple(_float(sim, w, "fix property/atom default value") for w in values)
    fix = PropertyAtomFix(fid, group, name, vector, defaults, *flags)
    _check_new_properties(sim, cmd, [fix], fid)
    fix.attach(sim.system.state)
    return fix


def fix_heat_gran(sim, cmd, fid, group):
    """fix ID group heat/gran[/conduction] initial_temperature T0 [contact_area overlap|projection|
    constant A] [area_correction yes|no] [store_contact_data no]."""
    style = cmd.args[2].text
    words = cmd.args
    if len(words) < 5:
        raise DeckError.at(cmd.span, f"Fix {style} (id {fid}): not enough arguments",
                           "e.g. fix heattransfer all heat/gran initial_temperature 300.")
    if words[3].text != "initial_temperature":
        raise DeckError.at(words[3].span, f"Fix {style} (id {fid}): expecting keyword 'initial_temperature'")
    t0 = _float(sim, words[4], "initial_temperature")
    if any(isinstance(f, HeatGranFix) and f.id != fid for f in sim.system.fixes):
        raise DeckError.at(words[2].span, f"Fix {style} (id {fid}): cannot have more than one fix of this style")
    area_mode, fixed_area, correction = AREA_MODES["overlap"], 0.0, False
    k = 5
    while k < len(words):
        key = words[k].text
        if key == "contact_area":
            _need(cmd, k + 2, "contact_area overlap|projection|constant A")
            mode = _choice(words[k + 1], tuple(AREA_MODES), "contact_area mode")
            area_mode = AREA_MODES[mode]
            k += 2
            if mode == "constant":
                _need(cmd, k + 1, "contact_area constant A")
                fixed_area = _float(sim, words[k], "contact_area constant value")
                if fixed_area <= 0.0:
                    raise DeckError.at(words[k].span, f"Fix {style} (id {fid}): 'contact_area constant' value "
                                                      "must be > 0")
                k += 1
        elif key == "area_correction":
            _need(cmd, k + 2, "area_correction yes|no")
            correction = _choice(words[k + 1], ("yes", "no"), "area_correction") == "yes"
            k += 2
        elif key == "store_contact_data":
            _need(cmd, k + 2, "store_contact_data yes|no")
            if _choice(words[k + 1], ("yes", "no"), "store_contact_data") == "yes":
                raise DeckError.at(words[k + 1].span, "not supported yet: fix heat/gran store_contact_data yes")
            k += 2
        elif style == "heat/gran/conduction":
            raise DeckError.at(words[k].span, f"Fix {style} (id {fid}): unknown keyword '{key}'")
        else:
            break  # 3.8's heat/gran stops reading at the first word it does not know
    if area_mode != AREA_MODES["overlap"] and correction:
        raise DeckError.at(cmd.span, f"Fix {style} (id {fid}): can use 'area_correction' only for "
                                     "'contact_area = overlap'")
    transport = TransportEquationFix("ste_heattransfer", group)
    fix = HeatGranFix(fid, group, t0, style, area_mode, fixed_area, correction, transport)
    companions = fix.companions()
    _check_new_properties(sim, cmd, [f for f in companions if isinstance(f, PropertyAtomFix)], fid)
    ids = {f.id for f in companions}
    sim.system.fixes[:] = [f for f in sim.system.fixes if f.id not in ids]
    for extra in companions:
        if isinstance(extra, PropertyAtomFix):
            extra.attach(sim.system.state)
    return fix


def set_property_atom(sim, cmd, k: int, sel: np.ndarray) -> int:
    """`set ... property/atom NAME v1 [v2 ...]` at cmd.args[k]: the fix registering NAME gets
    the values for the selected atoms; returns the index after it (3.8: the values are the rest
    of the command)."""
    _need(cmd, k + 3, "property/atom name value(s)")
    name_word = cmd.args[k + 1]
    fix = next((f for f in property_fixes(sim) if f.name == name_word.text), None)
    if fix is None:
        raise DeckError.at(name_word.span, "Could not identify the per-atom property you want to set "
                                           f"('{name_word.text}': no fix property/atom registers it)")
    values = cmd.args[k + 2:]
    count = len(fix.defaults)
    if len(values) != count:
        raise DeckError.at(name_word.span, "The number of values for the set property/atom does not match the "
                                           f"number needed ({len(values)} given, {count} needed)")
    if values[0].text.startswith("v_"):
        raise DeckError.at(values[0].span, "not supported yet: set property/atom with a variable")
    if fix.just_created:
        raise DeckError.at(cmd.args[k].span, "May not use the set command right after fix property/atom without "
                                             "a prior run. Add a 'run 0' between fix property/atom and set")
    row = np.array([_atof(w.text) for w in values])
    target = fix.values(sim.system.state)
    target[sel] = row if fix.vector else row[0]
    return len(cmd.args)


def _atof(text: str) -> float:
    """C's atof: the longest leading number, 0 if none (3.8 reads set property/atom values so)."""
    match = _LEADING_NUMBER.match(text)
    return float(match.group(0)) if match else 0.0


def set_up_properties(sim) -> None:
    """What a run's setup does to new property/atom fixes (the engine's PropertyAtomFix.setup),
    for a dry run, which stops before the engine: they are no longer `just_created`."""
    for fix in property_fixes(sim):
        fix.just_created = False


def heat_tables(sim) -> list[Diagnostic]:
    """At each run: the heat fix's per-type tables (config/heat.py), or what 3.8's init refuses."""
    s = sim.system
    heat = next((f for f in s.fixes if isinstance(f, HeatGranFix)), None)
    hot_walls = [f for f in s.fixes if isinstance(f, WallGranFix) and f.temperature is not None]
    if heat is None:
        if hot_walls:
            return [Diagnostic(sim.current_span, f"Fix wall/gran (id {hot_walls[0].id}): a wall temperature needs "
                                                 "fix heat/gran (Could not locate a fix/property storing value(s) "
                                                 "for Temp)")]
        return []
    tables = heat_material_tables(sim.properties, s.n_types, s.pair, heat.style, heat.area_correction)
    if isinstance(tables, str):
        return [Diagnostic(sim.current_span, tables)]
    heat.transport.tables = tables
    return []
