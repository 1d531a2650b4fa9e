"""The per-atom inputs of the averaging and storing fixes (ave/atom, ave/spatial, ave/histo,
store/state): an atom attribute, c_ID / c_ID[i] of a per-atom compute, f_ID / f_ID[i] of a
per-atom fix, v_name of an atom-style variable; 3.8's checks of each, and their values now.
"""

from __future__ import annotations

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.fixes import PER_ATOM_COMPUTES, compute_scalar_or_vector
from pyliggghts.variables import VariableError

COMPUTE, FIX, VARIABLE, ATTRIBUTE = "c", "f", "v", "a"

# attribute -> (state array, column)
VECTOR_ATTRIBUTES = {"x": ("x", 0), "y": ("x", 1), "z": ("x", 2), "vx": ("v", 0), "vy": ("v", 1), "vz": ("v", 2),
                     "fx": ("f", 0), "fy": ("f", 1), "fz": ("f", 2)}


def need_words(cmd, count: int, style: str, usage: str) -> None:
    """3.8's "Illegal fix STYLE command" for a command with fewer than `count` words."""
    if len(cmd.args) < count:
        where = cmd.args[-1].span if cmd.args else cmd.span
        raise DeckError.at(where, f"Illegal fix {style} command: expected {usage}")


def is_reference(text: str) -> bool:
    return text[:2] in ("c_", "f_", "v_")


def parse_reference(word, illegal: str) -> tuple[str, str, int]:
    """c_ID[i] -> ("c", "ID", i); index 0 when there is none."""
    text = word.text
    name, index = text[2:], 0
    if "[" in name:
        if not name.endswith("]"):
            raise DeckError.at(word.span, illegal)
        name, _, idx = name[:-1].partition("[")
        if not idx.isdigit() or int(idx) == 0:
            raise DeckError.at(word.span, f"{illegal}: '{text}' needs a positive integer index")
        index = int(idx)
    return text[0], name, index


def compute_columns(comp) -> int | None:
    """Columns of a compute's per-atom values (0: a vector), None when it has none."""
    if comp.style not in PER_ATOM_COMPUTES:
        return None
    if comp.style == "displace/atom":
        return 4
    if comp.style == "property/atom":
        return len(comp.args) if len(comp.args) > 1 else 0
    if comp.style == "coord/atom":
        return len(comp.options[1]) if len(comp.options[1]) > 1 else 0
    return 0


def fix_columns(fix) -> int | None:
    """Columns of a fix's per-atom values (0: a vector), None when it has none."""
    if not hasattr(fix, "per_atom"):
        return None
    columns = getattr(fix, "per_atom_columns", None)
    if columns is not None:
        return columns
    return len(fix.defaults) if getattr(fix, "vector", False) else 0  # fix property/atom


def check_reference(sim, word, value, what: str, nevery: int) -> None:
    """3.8's checks of a per-atom c_/f_/v_ input of fix `what` (e.g. "ave/atom")."""
    kind, name, index = value
    span = word.span
    if kind == COMPUTE:
        comp = sim.computes.get(name)
        if comp is None:
            raise DeckError.at(span, f"Compute ID for fix {what} does not exist ('{name}')")
        cols = compute_columns(comp)
        if cols is None:
            raise DeckError.at(span, f"Fix {what} compute does not calculate per-atom values")
        _check_columns(span, what, "compute", cols, index)
    elif kind == FIX:
        fix = next((f for f in sim.system.fixes if f.id == name), None)
        if fix is None:
            raise DeckError.at(span, f"Fix ID for fix {what} does not exist ('{name}')")
        cols = fix_columns(fix)
        if cols is None:
            raise DeckError.at(span, f"Fix {what} fix does not calculate per-atom values")
        _check_columns(span, what, "fix", cols, index)
        if nevery % getattr(fix, "peratom_freq", 1):
            raise DeckError.at(span, f"Fix for fix {what} not computed at compatible time")
    else:
        var = sim.variables.variables.get(name)
        if var is None:
            raise DeckError.at(span, f"Variable name for fix {what} does not exist ('{name}')")
        if var.style != "atom":
            raise DeckError.at(span, f"Fix {what} variable is not atom-style variable")


def _check_columns(span, what: str, source: str, cols: int, index: int) -> None:
    if index == 0 and cols != 0:
        raise DeckError.at(span, f"Fix {what} {source} does not calculate a per-atom vector")
    if index and cols == 0:
        raise DeckError.at(span, f"Fix {what} {source} does not calculate a per-atom array")
    if index > cols:
        raise DeckError.at(span, f"Fix {what} {source} array is accessed out-of-range")


def per_atom_value(sim, value, group: str) -> np.ndarray:
    """float64[n]: the input for the owned atoms now (what 3.8 adds for the group's atoms;
    a variable is evaluated for all and the caller keeps the group's)."""
    kind, name, index = value
    state = sim.system.state
    n = state.n
    if kind == ATTRIBUTE:
        array, column = VECTOR_ATTRIBUTES[name]
        return state.arrays[array][:n, column]
    if kind == COMPUTE:
        result, _ = compute_scalar_or_vector(sim, sim.computes[name], True)
        result = np.asarray(result, dtype=np.float64)
        return result if index == 0 else result[:, index - 1]
    if kind == FIX:
        fix = next(f for f in sim.system.fixes if f.id == name)
        return np.asarray(fix.per_atom(state, index or None), dtype=np.float64)
    try:
        result = sim.variables.evaluate(name, sim, per_atom=True)
    except VariableError as exc:
        raise DeckError.at(sim.current_span, f"variable {name}: {exc}") from None
    return np.broadcast_to(np.asarray(result, dtype=np.float64), (n,))


class AtomReader:
    """read(value) of a fix: per_atom_value for its group (an object, not a closure, so that
    write_restart can store the fix)."""

    def __init__(self, sim, group: str):
        self.sim, self.group = sim, group

    def __call__(self, value) -> np.ndarray:
        return per_atom_value(self.sim, value, self.group)
