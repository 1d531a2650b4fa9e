"""`fix ID group ave/histo Nevery Nrepeat Nfreq lo hi Nbin value ... [mode scalar|vector]
[ave one|running|window M] [start S] [beyond ignore|end|extra] [overwrite] [file F]
[title1|title2|title3 T]`: parsing, 3.8's checks and the values; the fix is
sampling.average.FixAveHisto, output/histogram.py holds the bins, the arithmetic and the file.

Values are all global (c_ID, c_ID[i], f_ID, f_ID[i], v_name equal-style; `mode vector` takes
whole global vectors) or all per-atom (x y z vx vy vz fx fy fz, per-atom c_ID[/i], f_ID,
atom-style v_name; the group's atoms in index order). Sampled at the end of the step on the
ave/time sampling steps and at a run's setup when it is one. f_ID[1..4] is the global vector
[total counts, missing counts, min, max] of the combined periods.

In vector mode 3.8 reuses the value counter while binning a fix's global vector, so the values
after such an f_ID are skipped when the vector is at least as long as the rest of the list;
pyliggghts does the same. 3.8 also takes every c_ (f_) input's kind from the first value's
compute (fix). Not supported: a c_ or f_ input when the first value is not of the same sort
(3.8 crashes), f_ID[i] of a per-atom fix array (3.8 reads another column); global arrays
(c_ID[i] / f_ID[i] in vector mode) and local values do not exist here.
"""

from __future__ import annotations

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.atom_values import ATTRIBUTE, COMPUTE, FIX, VECTOR_ATTRIBUTES, compute_columns, fix_columns
from pyliggghts.interp.atom_values import AtomReader, is_reference, need_words, parse_reference
from pyliggghts.interp.ave_time import compute_outputs, fix_outputs
from pyliggghts.interp.fixes import FIX_STYLES, compute_scalar_or_vector, compute_vector, has_vector
from pyliggghts.interp.words import _float, _int
from pyliggghts.output.histogram import Histogram, header_text
from pyliggghts.sampling.average import GLOBAL, PERATOM, FixAveHisto
from pyliggghts.sampling.options import create_fix_file, histo_options
from pyliggghts.variables import VariableError

ILLEGAL = "Illegal fix ave/histo command"



def make_fix(sim, cmd, fid: str, group: str) -> FixAveHisto:
    need_words(cmd, 10, "ave/histo", "fix ID group ave/histo Nevery Nrepeat Nfreq lo hi Nbin value1 [value2 ...] "
                                     "[keyword value ...]")
    a = cmd.args
    nevery = _int(a[3], "ave/histo Nevery")
    nrepeat = _int(a[4], "ave/histo Nrepeat")
    nfreq = _int(a[5], "ave/histo Nfreq")
    lo = _float(sim, a[6], "ave/histo lo")
    hi = _float(sim, a[7], "ave/histo hi")
    nbins = _int(a[8], "ave/histo Nbin")
    k = 9
    words, values = [], []
    while k < len(a) and (a[k].text in VECTOR_ATTRIBUTES or is_reference(a[k].text)):
        w = a[k]
        values.append((ATTRIBUTE, w.text, 0) if w.text in VECTOR_ATTRIBUTES else parse_reference(w, ILLEGAL))
        words.append(w)
        k += 1
    opts = histo_options(a[k:])
    if nevery <= 0 or nrepeat <= 0 or nfreq <= 0:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: Nevery, Nrepeat and Nfreq must be > 0")
    if nfreq % nevery or (nrepeat - 1) * nevery >= nfreq:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: Nfreq must be a multiple of Nevery and (Nrepeat-1)*Nevery < Nfreq")
    if lo >= hi:
        raise DeckError.at(a[7].span, f"{ILLEGAL}: lo must be below hi")
    if nbins <= 0:
        raise DeckError.at(a[8].span, f"{ILLEGAL}: Nbin must be > 0")
    if opts["ave"] != "running" and opts["overwrite"]:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: overwrite needs ave running")
    if not values:
        raise DeckError.at(a[9].span, f"{ILLEGAL}: no values (x y z vx vy vz fx fy fz c_ID f_ID v_name)")
    vector_mode = opts["mode"] == "vector"
    kind = None
    for w, value in zip(words, values):
        if value[0] in (COMPUTE, FIX) and values[0][0] != value[0]:
            # 3.8 takes every compute's (fix's) kind from the first value's ID and crashes without one
            prefix = "c_" if value[0] == COMPUTE else "f_"
            raise DeckError.at(w.span, f"not supported yet: fix ave/histo with a {prefix} input after a different "
                                       "first input (LIGGGHTS 3.8 crashes on it)")
        this = _value_kind(sim, w, (value[0], values[0][1], 0) if value[0] in (COMPUTE, FIX) else value)
        if kind is None:
            kind = this
        elif this != kind:
            raise DeckError.at(w.span, "Fix ave/histo inputs are not all global, peratom, or local")
    if kind == PERATOM and not vector_mode:
        raise DeckError.at(cmd.span, "Fix ave/histo cannot input per-atom values in scalar mode")
    for w, value in zip(words, values):
        _check_value(sim, w, value, kind, vector_mode, nevery)
    histogram = Histogram(lo, hi, nbins + 2 if opts["beyond"] == "extra" else nbins, beyond=opts["beyond"],
                          ave=opts["ave"], nwindow=opts["nwindow"])
    path = sim._path(opts["file"].text) if opts["file"] is not None else None
    read = AtomReader(sim, group) if kind == PERATOM else GlobalReader(sim, vector_mode)
    fix = FixAveHisto(sim, fid, group, nevery, nrepeat, nfreq, values, histogram, read, kind=kind,
                      vector_mode=vector_mode, start=opts["start"], path=path, overwrite=opts["overwrite"])
    if path is not None:
        header = header_text(fid, opts["titles"])
        create_fix_file(sim.dry is not None, path, opts["file"], header, "ave/histo")
        fix.filepos = len(header.encode())
    return fix


class GlobalReader:
    """read(value) of a global ave/histo: the numbers one input gives to bin now (a scalar, a
    vector element, or in vector mode a whole global vector)."""

    def __init__(self, sim, vector_mode: bool):
        self.sim, self.vector_mode = sim, vector_mode

    def __call__(self, value) -> np.ndarray:
        return _global_numbers(self.sim, value, self.vector_mode)


def _global_numbers(sim, value, vector_mode: bool) -> np.ndarray:
    kind, name, index = value
    try:
        if kind == COMPUTE:
            comp = sim.computes[name]
            if vector_mode or index:
                vector = compute_vector(sim, comp)[0] if has_vector(comp) else \
                    np.asarray(compute_scalar_or_vector(sim, comp, False)[0], dtype=np.float64)
                return np.asarray(vector, dtype=np.float64) if vector_mode else np.array([float(vector[index - 1])])
            return np.array([float(compute_scalar_or_vector(sim, comp, False)[0])])
        if kind == FIX:
            fix = next(f for f in sim.system.fixes if f.id == name)
            if vector_mode:
                return np.asarray(fix.global_vector(), dtype=np.float64)
            return np.array([float(fix.global_scalar() if index == 0 else fix.global_vector()[index - 1])])
        return np.array([float(sim.variables.evaluate(name, sim))])
    except VariableError as exc:
        raise DeckError.at(sim.current_span, f"fix ave/histo: {exc}") from None


def _value_kind(sim, word, value) -> str:
    kind, name, _ = value
    if kind == ATTRIBUTE:
        return PERATOM
    if kind == COMPUTE:
        comp = sim.computes.get(name)
        if comp is None:
            raise DeckError.at(word.span, f"Compute ID for fix ave/histo does not exist ('{name}')")
        return PERATOM if compute_columns(comp) is not None else GLOBAL
    if kind == FIX:
        fix = next((f for f in sim.system.fixes if f.id == name), None)
        if fix is None:
            raise DeckError.at(word.span, f"Fix ID for fix ave/histo does not exist ('{name}')")
        return PERATOM if fix_columns(fix) is not None else GLOBAL
    var = sim.variables.variables.get(name)
    if var is None:
        raise DeckError.at(word.span, f"Variable name for fix ave/histo does not exist ('{name}')")
    if var.style == "equal":
        return GLOBAL
    if var.style == "atom":
        return PERATOM
    raise DeckError.at(word.span, "Fix ave/histo input is invalid variable")


def _check_value(sim, word, value, kind: str, vector_mode: bool, nevery: int) -> None:
    """3.8's checks of one input (its kind already known)."""
    source, name, index = value
    span = word.span
    if source == COMPUTE:
        comp = sim.computes[name]
        if kind == PERATOM:
            cols = compute_columns(comp)
            _columns(span, "compute", cols, index)
            return
        scalar, length, _, _ = compute_outputs(comp)
        if vector_mode:
            if index:
                raise DeckError.at(span, "Fix ave/histo compute does not calculate a global array")
            if not length:
                raise DeckError.at(span, "Fix ave/histo compute does not calculate a global vector")
        elif index == 0 and not scalar:
            raise DeckError.at(span, "Fix ave/histo compute does not calculate a global scalar")
        elif index and not length:
            raise DeckError.at(span, "Fix ave/histo compute does not calculate a global vector")
        elif index > length:
            raise DeckError.at(span, "Fix ave/histo compute vector is accessed out-of-range")
    elif source == FIX:
        fix = next(f for f in sim.system.fixes if f.id == name)
        if kind == PERATOM:
            cols = fix_columns(fix)
            _columns(span, "fix", cols, index)
            if index:
                raise DeckError.at(span, f"not supported yet: a per-atom fix array column in fix ave/histo "
                                         f"('{word.text}': 3.8 reads another column's numbers)")
            freq = getattr(fix, "peratom_freq", 1)
        else:
            scalar, length = fix_outputs(fix)
            if vector_mode:
                if index:
                    raise DeckError.at(span, "Fix ave/histo fix does not calculate a global array")
                if not length:
                    raise DeckError.at(span, "Fix ave/histo fix does not calculate a global vector")
            elif index == 0 and not scalar:
                raise DeckError.at(span, "Fix ave/histo fix does not calculate a global scalar")
            elif index and not length:
                raise DeckError.at(span, "Fix ave/histo fix does not calculate a global vector")
            elif index > length:
                raise DeckError.at(span, "Fix ave/histo fix vector is accessed out-of-range")
            freq = fix.global_freq
        if nevery % max(freq, 1):
            raise DeckError.at(span, "Fix for fix ave/histo not computed at compatible time")


def _columns(span, source: str, cols: int, index: int) -> None:
    if index == 0 and cols != 0:
        raise DeckError.at(span, f"Fix ave/histo {source} does not calculate a per-atom vector")
    if index and cols == 0:
        raise DeckError.at(span, f"Fix ave/histo {source} does not calculate a per-atom array")
    if index > cols:
        raise DeckError.at(span, f"Fix ave/histo {source} array is accessed out-of-range")





FIX_STYLES["ave/histo"] = make_fix
