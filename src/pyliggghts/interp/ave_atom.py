"""`fix ID group ave/atom Nevery Nrepeat Nfreq value ...`: per-atom averages of x y z vx vy vz
fx fy fz, c_ID[/i], f_ID[/i], v_name over Nrepeat samples Nevery apart ending on each multiple
of Nfreq (the sampling steps of fix ave/time: output.time_average.next_valid).

Each sample adds the group's values to a per-atom sum that starts at 0 (x is the position as
it is, not unwrapped); the sum is divided by (double) Nrepeat on the Nfreq step, so between
two such steps f_ID reads a partial sum, as in 3.8. The values follow their atoms
(state.arrays). The fix reads f_ID (one value) or f_ID[i] (several), per atom. This module
reads the command and makes 3.8's checks; the fix is sampling.average.FixAveAtom.
"""

from __future__ import annotations

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.atom_values import ATTRIBUTE, VECTOR_ATTRIBUTES, check_reference, is_reference
from pyliggghts.interp.atom_values import AtomReader, need_words, parse_reference
from pyliggghts.interp.fixes import FIX_STYLES
from pyliggghts.interp.words import _int
from pyliggghts.sampling.average import FixAveAtom

ILLEGAL = "Illegal fix ave/atom command"


def make_fix(sim, cmd, fid: str, group: str) -> FixAveAtom:
    need_words(cmd, 7, "ave/atom", "fix ID group ave/atom Nevery Nrepeat Nfreq value1 [value2 ...]")
    a = cmd.args
    nevery = _int(a[3], "ave/atom Nevery")
    nrepeat = _int(a[4], "ave/atom Nrepeat")
    nfreq = _int(a[5], "ave/atom Nfreq")
    values, words = [], []
    for w in a[6:]:
        if w.text in VECTOR_ATTRIBUTES:
            values.append((ATTRIBUTE, w.text, 0))
        elif is_reference(w.text):
            values.append(parse_reference(w, ILLEGAL))
        else:
            raise DeckError.at(w.span, f"{ILLEGAL}: unknown value '{w.text}' (x, y, z, vx, vy, vz, fx, fy, fz, "
                                       "c_ID, c_ID[i], f_ID, f_ID[i], v_name)")
        words.append(w)
    if nevery <= 0 or nrepeat <= 0 or nfreq <= 0:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: Nevery, Nrepeat and Nfreq must be > 0")
    if nfreq % nevery or (nrepeat - 1) * nevery >= nfreq:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: Nfreq must be a multiple of Nevery and (Nrepeat-1)*Nevery < Nfreq")
    for w, value in zip(words, values):
        if value[0] != ATTRIBUTE:
            check_reference(sim, w, value, "ave/atom", nevery)
    fix = FixAveAtom(sim, fid, group, nevery, nrepeat, nfreq, values, AtomReader(sim, group))
    fix.attach(sim.system.state)
    return fix


FIX_STYLES["ave/atom"] = make_fix
