"""`fix ID group ave/time Nevery Nrepeat Nfreq value ... [mode scalar|vector] [ave one|running|window M]
[start S] [off N] [file F] [overwrite] [title1|title2|title3 T]`: parsing, 3.8's checks and the
values (c_ID, c_ID[i], f_ID, f_ID[i], v_name of equal style), sampled at the end of the step
(deck order among the end_of_step fixes) and at a run's setup when it falls on a sampling step.
output/time_average.py holds the averaging and the file format.

`mode scalar` gives the fix a global scalar (one value) or vector (several), f_ID and f_ID[i];
`mode vector` averages global vectors of one common length, and f_ID[i] is then the undivided
total of the first column, as 3.8 returns it. A value's extensive flag carries over to thermo's
`norm yes`.
"""

from __future__ import annotations

import os

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.fix import Fix
from pyliggghts.variables import VariableError

from pyliggghts.interp.fixes import FIX_STYLES, compute_scalar_or_vector, compute_vector, has_vector
from pyliggghts.interp.words import _int, _need
from pyliggghts.output.time_average import ILLEGAL
from pyliggghts.output.time_average import TimeAverage, append_text, header_text, parse_options, parse_value

COMPUTE, FIX, VARIABLE = "c", "f", "v"


def compute_outputs(comp) -> tuple[bool, int, bool, bool]:
    """(has a global scalar, global vector length (0: none), scalar extensive, vector extensive)."""
    if comp.style in ("erotate/sphere", "ke", "ke/multisphere", "erotate/multisphere"):
        return True, 0, True, False
    if comp.style == "temp":
        return True, 6, False, True
    if comp.style == "reduce":
        n = len(comp.args) - 1
        extensive = comp.args[0] == "sum"
        return n == 1, n if n > 1 else 0, extensive, extensive
    return False, 0, False, False


def fix_outputs(fix) -> tuple[bool, int]:
    """(has a global scalar, global vector length (0: none)) of a fix."""
    scalar = getattr(fix, "global_scalar", None)
    vector = fix.global_vector()
    return scalar is not None and scalar() is not None, 0 if vector is None else len(vector)


class FixAveTime(Fix):
    """The fix: `values` (kind, id, index) with index 0 for none, evaluated through `sim`;
    `average` does the arithmetic (output.time_average)."""

    def __init__(self, sim, fid: str, group: str, values: list[tuple[str, str, int]], average: TimeAverage,
                 *, path: str | None, overwrite: bool, extensive: list[bool]):
        self.sim, self.id, self.group, self.style = sim, fid, group, "ave/time"
        self.values, self.average = values, average
        self.path, self.overwrite, self.extensive = path, overwrite, extensive
        self.filepos = 0

    @property
    def global_freq(self) -> int:
        return self.average.nfreq

    @property
    def nvalid(self) -> int:
        return self.average.nvalid

    def global_scalar(self):
        if self.average.mode != "scalar" or len(self.values) != 1:
            return None
        return self.average.scalar()

    def global_vector(self):
        if (self.average.mode == "scalar") == (len(self.values) == 1):
            return None  # a scalar, or vector mode's array
        return self.average.vector()

    def is_extensive(self, index: int | None) -> bool:
        """Does thermo divide f_ID / f_ID[index] by the atom count under `norm yes`?"""
        if self.average.mode == "scalar":
            return self.extensive[0 if index is None else index - 1]
        return self.extensive[0]

    def init_run(self, step: int) -> None:
        self.average.catch_up(step)

    def reset_timestep(self, system, step: int, old: int) -> None:
        if step > self.average.nvalid:  # 3.8's FixAveTime::reset_timestep
            raise DeckError.at(self.sim.current_span, f"Fix ave/time missed timestep (reset to {step}, the next "
                                                      f"sample was due at step {self.average.nvalid})")

    def sample_at_setup(self, system) -> None:
        self.end_of_step(system, None)

    def end_of_step(self, system, run) -> None:
        if system.step != self.average.nvalid:
            return
        try:
            done = self.average.add(system.step, [self._value(v) for v in self.values])
        except VariableError as exc:
            raise DeckError.at(self.sim.current_span, f"fix {self.id} ave/time: {exc}") from None
        if done and self.path is not None:
            overwrite_at = self.filepos if self.overwrite else None
            try:
                append_text(self.path, self.average.file_text(system.step), overwrite_at=overwrite_at,
                            truncate=self.average.mode == "scalar")
            except OSError as exc:
                raise DeckError.at(self.sim.current_span, f"fix {self.id} ave/time: cannot write {self.path}: "
                                                          f"{exc.strerror}") from None

    def _value(self, value):
        kind, name, index = value
        sim = self.sim
        vector_mode = self.average.mode == "vector"
        if kind == VARIABLE:
            return float(sim.variables.evaluate(name, sim))
        if kind == FIX:
            fix = next(f for f in sim.system.fixes if f.id == name)
            if vector_mode:
                return np.asarray(fix.global_vector(), dtype=np.float64)
            return float(fix.global_scalar() if index == 0 else fix.global_vector()[index - 1])
        comp = sim.computes[name]
        if vector_mode or index:
            vector = compute_vector(sim, comp)[0] if has_vector(comp) else \
                np.asarray(compute_scalar_or_vector(sim, comp, False)[0], dtype=np.float64)
            return vector if vector_mode else float(vector[index - 1])
        return float(compute_scalar_or_vector(sim, comp, False)[0])


def run_init(sim) -> None:
    """What a run's init does to the sampling fixes (ave/time, ave/atom, ...; called at a full
    setup only): a next sampling step already passed starts their period over."""
    for fix in sim.system.fixes:
        init = getattr(fix, "init_run", None)
        if init is not None:
            init(sim.system.step)


def setup_sample(sim) -> None:
    """3.8's setup of the sampling fixes, in fix order: the setup step is sampled when it is
    one of the fix's steps."""
    for fix in sim.system.fixes:
        sample = getattr(fix, "sample_at_setup", None)
        if sample is not None:
            sample(sim.system)


# ---- the command ---------------------------------------------------------------------------



def make_fix(sim, cmd, fid: str, group: str) -> FixAveTime:
    a = cmd.args
    _need(cmd, 7, "fix ID group ave/time Nevery Nrepeat Nfreq value1 [value2 ...] [keyword value ...]")
    nevery = _int(a[3], "ave/time Nevery")
    nrepeat = _int(a[4], "ave/time Nrepeat")
    nfreq = _int(a[5], "ave/time Nfreq")
    k = 6
    words = []
    while k < len(a) and a[k].text[:2] in ("c_", "f_", "v_"):
        words.append(a[k])
        k += 1
    opts = parse_options(a[k:])
    values = [parse_value(w) for w in words]
    for j in opts["off"]:
        if not 1 <= j <= len(values):
            raise DeckError.at(cmd.span, "Invalid fix ave/time off column")
    if nevery <= 0 or nrepeat <= 0 or nfreq <= 0:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: Nevery, Nrepeat and Nfreq must be > 0")
    if nfreq % nevery or (nrepeat - 1) * nevery >= nfreq:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: Nfreq must be a multiple of Nevery and (Nrepeat-1)*Nevery < Nfreq")
    if opts["ave"] != "running" and opts["overwrite"]:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: overwrite needs ave running")
    if not values:
        raise DeckError.at(cmd.span, f"{ILLEGAL}: no c_ID, f_ID or v_name values")
    mode = opts["mode"]
    lengths, extensive = [], []
    for w, (kind, name, index) in zip(words, values):
        length, ext = _check_value(sim, w, kind, name, index, mode, nevery)
        lengths.append(length)
        extensive.append(ext)
    nrows = 0
    if mode == "vector":
        nrows = lengths[0]
        if any(n != nrows for n in lengths):
            raise DeckError.at(cmd.span, "Fix ave/time columns are inconsistent lengths")
    path = sim._path(opts["file"].text) if opts["file"] is not None else None
    average = TimeAverage(nevery, nrepeat, nfreq, len(values), mode=mode, nrows=nrows, ave=opts["ave"],
                          nwindow=opts["nwindow"], start=opts["start"], off=frozenset(opts["off"]),
                          step=sim.system.step)
    fix = FixAveTime(sim, fid, group, values, average, path=path, overwrite=opts["overwrite"], extensive=extensive)
    if path is not None and sim.dry is not None:  # --check creates nothing, but sees a file it could not
        folder = os.path.dirname(os.path.abspath(path))
        if not (os.path.isdir(folder) and os.access(folder, os.W_OK)) or os.path.isdir(path):
            raise DeckError.at(opts["file"].span, f"Cannot open fix ave/time file {opts['file'].text}")
    if path is not None and sim.dry is None:
        columns = [f"{kind}_{name}" + (f"[{index}]" if index else "") for kind, name, index in values]
        header = header_text(fid, [w.text for w in words], columns, mode, opts["titles"])
        try:
            with open(path, "w") as fh:
                fh.write(header)
        except OSError:
            raise DeckError.at(opts["file"].span, f"Cannot open fix ave/time file {opts['file'].text}") from None
        fix.filepos = len(header.encode())
    return fix


def _check_value(sim, word, kind, name, index, mode, nevery) -> tuple[int, bool]:
    """3.8's checks of one value; (its vector length in vector mode, extensive)."""
    span = word.span
    if kind == COMPUTE:
        comp = sim.computes.get(name)
        if comp is None:
            raise DeckError.at(span, f"Compute ID for fix ave/time does not exist ('{name}')")
        scalar, length, ext_scalar, ext_vector = compute_outputs(comp)
        if mode == "scalar":
            if index == 0 and not scalar:
                raise DeckError.at(span, "Fix ave/time compute does not calculate a scalar")
            if index and not length:
                raise DeckError.at(span, "Fix ave/time compute does not calculate a vector")
            if index > length:
                raise DeckError.at(span, "Fix ave/time compute vector is accessed out-of-range")
            return 0, ext_scalar if index == 0 else ext_vector
        if index:
            raise DeckError.at(span, "Fix ave/time compute does not calculate an array")
        if not length:
            raise DeckError.at(span, "Fix ave/time compute does not calculate a vector")
        return length, ext_vector
    if kind == FIX:
        fix = next((f for f in sim.system.fixes if f.id == name), None)
        if fix is None:
            raise DeckError.at(span, f"Fix ID for fix ave/time does not exist ('{name}')")
        scalar, length = fix_outputs(fix)
        if mode == "scalar":
            if index == 0 and not scalar:
                raise DeckError.at(span, "Fix ave/time fix does not calculate a scalar")
            if index and not length:
                raise DeckError.at(span, "Fix ave/time fix does not calculate a vector")
            if index > length:
                raise DeckError.at(span, "Fix ave/time fix vector is accessed out-of-range")
        elif index:
            raise DeckError.at(span, "Fix ave/time fix does not calculate an array")
        elif not length:
            raise DeckError.at(span, "Fix ave/time fix does not calculate a vector")
        if nevery % max(fix.global_freq, 1):
            raise DeckError.at(span, "Fix for fix ave/time not computed at compatible time")
        extensive = getattr(fix, "is_extensive", None)
        return length, bool(extensive(index or None)) if extensive else False
    var = sim.variables.variables.get(name)
    if var is None:
        raise DeckError.at(span, f"Variable name for fix ave/time does not exist ('{name}')")
    if var.style != "equal":
        raise DeckError.at(span, "Fix ave/time variable is not equal-style variable")
    if mode == "vector":
        raise DeckError.at(span, "Fix ave/time cannot use variable with vector mode")
    return 0, False


# registered with the other fix styles (interp.fixes cannot import this module: it reads computes)
FIX_STYLES["ave/time"] = make_fix
