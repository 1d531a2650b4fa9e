"""`fix ID group ave/atom Nevery Nrepeat Nfreq value ...`: per-atom averages of x y z vx vy vz
fx fy fz, c_ID[/i], f_ID[/i], v_name over Nrepeat samples Nevery apart ending on each multiple
of Nfreq (the sampling steps of fix ave/time: output.time_average.next_valid).

Each sample adds the group's values to a per-atom sum that starts at 0 (x is the position as
it is, not unwrapped); the sum is divided by (double) Nrepeat on the Nfreq step, so between
two such steps f_ID reads a partial sum, as in 3.8. The values follow their atoms
(state.arrays). The fix reads f_ID (one value) or f_ID[i] (several), per atom.
"""

from __future__ import annotations

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.fix import Fix
from pyliggghts.interp.atom_values import ATTRIBUTE, VECTOR_ATTRIBUTES, check_reference, is_reference
from pyliggghts.interp.atom_values import need_words, parse_reference, per_atom_value
from pyliggghts.interp.fixes import FIX_STYLES
from pyliggghts.interp.words import _int
from pyliggghts.output.time_average import next_valid

ILLEGAL = "Illegal fix ave/atom command"


class FixAveAtom(Fix):
    def __init__(self, sim, fid: str, group: str, nevery: int, nrepeat: int, nfreq: int, values: list):
        self.sim, self.id, self.group, self.style = sim, fid, group, "ave/atom"
        self.nevery, self.nrepeat, self.nfreq, self.values = nevery, nrepeat, nfreq, values
        self.key = f"fix_ave_atom_{fid}"
        self.irepeat = 0
        self.nvalid = next_valid(sim.system.step, nevery, nrepeat, nfreq, 0)

    @property
    def peratom_freq(self) -> int:
        return self.nfreq

    @property
    def per_atom_columns(self) -> int:
        return 0 if len(self.values) == 1 else len(self.values)

    def attach(self, state) -> None:
        state.add_property(self.key, np.zeros(len(self.values)))

    def detach(self, state) -> None:
        state.drop_property(self.key)

    def init_run(self, step: int) -> None:
        if self.nvalid < step:
            self.irepeat = 0
            self.nvalid = next_valid(step, self.nevery, self.nrepeat, self.nfreq, 0)

    def sample_at_setup(self, system) -> None:
        self.end_of_step(system, None)

    def end_of_step(self, system, run) -> None:
        step = system.step
        if step != self.nvalid:
            return
        state = system.state
        n = state.n
        sums = state.arrays[self.key]
        if self.irepeat == 0:
            sums[:n] = 0.0
        chosen = system.group_mask(self.group)[:n]
        for m, value in enumerate(self.values):
            sample = per_atom_value(self.sim, value, self.group)
            sums[:n, m] = np.where(chosen, sums[:n, m] + sample, sums[:n, m])
        self.irepeat += 1
        if self.irepeat < self.nrepeat:
            self.nvalid += self.nevery
            return
        self.irepeat = 0
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery
        sums[:n] /= float(self.nrepeat)

    def per_atom(self, state, index: int | None) -> np.ndarray:
        sums = state.arrays[self.key][: state.n]
        if len(self.values) == 1:
            if index not in (None, 0):
                raise ValueError(f"fix {self.id} computes one value per atom: use f_{self.id} (no index)")
            return sums[:, 0]
        if index is None or not 1 <= index <= len(self.values):
            raise ValueError(f"fix {self.id} computes {len(self.values)} values per atom: "
                             f"use f_{self.id}[1..{len(self.values)}]")
        return sums[:, index - 1]

    def global_vector(self):
        return None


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
    fix = FixAveAtom(sim, fid, group, nevery, nrepeat, nfreq, values)
    fix.attach(sim.system.state)
    return fix


FIX_STYLES["ave/atom"] = make_fix
