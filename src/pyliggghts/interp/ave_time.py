"""`fix ID group ave/time Nevery Nrepeat Nfreq value ... [keyword value ...]` (LIGGGHTS 3.8 = LAMMPS 2013).

Values are c_ID, c_ID[i], f_ID, f_ID[i] and v_name (equal style). On the steps
Nfreq·k − (Nrepeat − 1 − j)·Nevery, j = 0..Nrepeat−1 (at the end of the step, after the
other fixes' end_of_step before it in deck order, and at a run's setup when it falls on one),
each value is added to a sum that starts at 0.0; on the Nfreq step the sum is divided by
(double) Nrepeat. `ave one` keeps that average; `running` adds it to a total and divides by
the number of averages; `window M` keeps the last M averages (total += new, total −= the one
that leaves, divided by how many are in). A column named by `off N` is not averaged: it is the
last value. `start S`: the first Nfreq step is ≥ S.

`mode scalar` (default): the fix's global scalar (one value) or vector (several), f_ID and
f_ID[i]. `mode vector`: each value is a global vector (c_ID, f_ID) of one common length; the
fix's vector f_ID[i] is then the *undivided* total of the first column, as 3.8 returns it.

File (`file F`): "# Time-averaged data for fix ID", then "# TimeStep v1 v2 ..." (the values as
written) or, in vector mode, "# TimeStep Number-of-rows" and "# Row c_a f_b[2] ..."; one line
per Nfreq step: the step and " %g" per value (vector mode: "step nrows", then "row %g ...").
`title1/2/3` replace the comment lines; `overwrite` (only with `ave running`) keeps just the
last line.
"""

from __future__ import annotations

import os

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.fix import Fix
from pyliggghts.variables import VariableError

from pyliggghts.interp.fixes import FIX_STYLES, compute_scalar_or_vector, compute_vector, has_vector
from pyliggghts.interp.words import _int, _need

COMPUTE, FIX, VARIABLE = "c", "f", "v"


def compute_outputs(comp) -> tuple[bool, int, bool, bool]:
    """(has a global scalar, global vector length (0: none), scalar extensive, vector extensive)."""
    if comp.style in ("erotate/sphere", "ke"):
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


def next_valid(step: int, nevery: int, nrepeat: int, nfreq: int, start: int) -> int:
    """The next step on which the fix samples (3.8's nextvalid)."""
    nvalid = (step // nfreq) * nfreq + nfreq
    while nvalid < start:
        nvalid += nfreq
    if nvalid - nfreq == step and nrepeat == 1:
        nvalid = step
    else:
        nvalid -= (nrepeat - 1) * nevery
    if nvalid < step:
        nvalid += nfreq
    return nvalid


class FixAveTime(Fix):
    """The fix: `values` (kind, id, index) with index 0 for none; `sim` evaluates them."""

    def __init__(self, sim, fid: str, group: str, nevery: int, nrepeat: int, nfreq: int,
                 values: list[tuple[str, str, int]], *, mode: str, ave: str, nwindow: int, start: int,
                 off: set[int], path: str | None, overwrite: bool, nrows: int, extensive: list[bool]):
        self.sim, self.id, self.group, self.style = sim, fid, group, "ave/time"
        self.nevery, self.nrepeat, self.nfreq = nevery, nrepeat, nfreq
        self.values, self.mode, self.ave, self.nwindow, self.start = values, mode, ave, nwindow, start
        self.off, self.path, self.overwrite = off, path, overwrite
        self.nrows, self.extensive = nrows, extensive
        shape = (len(values),) if mode == "scalar" else (nrows, len(values))
        self.current = np.zeros(shape)
        self.total = np.zeros(shape)
        self.window = np.zeros((nwindow,) + shape) if ave == "window" else None
        self.irepeat = self.iwindow = self.norm = 0
        self.window_full = False
        self.filepos = 0
        self.nvalid = next_valid(sim.system.step, nevery, nrepeat, nfreq, start)

    @property
    def global_freq(self) -> int:
        return self.nfreq

    # ---- the fix's own outputs (f_ID, f_ID[i]) ------------------------------------------

    def global_scalar(self):
        if self.mode != "scalar" or len(self.values) != 1:
            return None
        return float(self.total[0] / self.norm) if self.norm else 0.0

    def global_vector(self):
        if self.mode == "scalar":
            if len(self.values) == 1:
                return None
            return self.total / self.norm if self.norm else np.zeros(len(self.values))
        if len(self.values) == 1:
            return self.total[:, 0].copy() if self.norm else np.zeros(self.nrows)
        return None

    def is_extensive(self, index: int | None) -> bool:
        """Does thermo divide f_ID / f_ID[index] by the atom count under `norm yes`?"""
        if self.mode == "scalar":
            return self.extensive[0 if index is None else index - 1]
        return self.extensive[0]

    # ---- the run -------------------------------------------------------------------------

    def run_init(self, step: int) -> None:
        """A run's init (not for a continued `run N pre no`): catch up if steps were skipped."""
        if self.nvalid < step:
            self.irepeat = 0
            self.nvalid = next_valid(step, self.nevery, self.nrepeat, self.nfreq, self.start)

    def end_of_step(self, system, run) -> None:
        if system.step != self.nvalid:
            return
        try:
            self._sample(system.step)
        except VariableError as exc:
            raise DeckError.at(self.sim.current_span, f"fix {self.id} ave/time: {exc}") from None

    def _sample(self, step: int) -> None:
        if self.irepeat == 0:
            self.current[...] = 0.0
        for j, value in enumerate(self.values):
            sample = self._value(value)
            if self.mode == "scalar":
                self.current[j] = sample if j + 1 in self.off else self.current[j] + sample
            else:
                self.current[:, j] = sample if j + 1 in self.off else self.current[:, j] + sample
        self.irepeat += 1
        if self.irepeat < self.nrepeat:
            self.nvalid += self.nevery
            return
        self.irepeat = 0
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery
        averaged = [j for j in range(len(self.values)) if j + 1 not in self.off]
        self.current[..., averaged] = self.current[..., averaged] / float(self.nrepeat)
        if self.ave == "one":
            self.total[...] = self.current
            self.norm = 1
        elif self.ave == "running":
            self.total += self.current
            self.norm += 1
        else:
            self.total += self.current
            if self.window_full:
                self.total -= self.window[self.iwindow]
            self.window[self.iwindow] = self.current
            self.iwindow += 1
            if self.iwindow == self.nwindow:
                self.iwindow, self.window_full = 0, True
            self.norm = self.nwindow if self.window_full else self.iwindow
        for j in self.off:
            self.total[..., j - 1] = self.norm * self.current[..., j - 1]
        if self.path is not None:
            self._write(step)

    def _value(self, value):
        kind, name, index = value
        sim = self.sim
        if kind == VARIABLE:
            return float(sim.variables.evaluate(name, sim))
        if kind == FIX:
            fix = next(f for f in sim.system.fixes if f.id == name)
            if self.mode == "vector":
                return np.asarray(fix.global_vector(), dtype=np.float64)
            return float(fix.global_scalar() if index == 0 else fix.global_vector()[index - 1])
        comp = sim.computes[name]
        if self.mode == "vector" or index:
            vector = compute_vector(sim, comp)[0] if has_vector(comp) else \
                np.asarray(compute_scalar_or_vector(sim, comp, False)[0], dtype=np.float64)
            return vector if self.mode == "vector" else float(vector[index - 1])
        return float(compute_scalar_or_vector(sim, comp, False)[0])

    def _write(self, step: int) -> None:
        out = self.total / self.norm
        if self.mode == "scalar":
            text = "%d" % step + "".join(" %g" % v for v in out.tolist()) + "\n"
        else:
            text = "%d %d\n" % (step, self.nrows) + "".join(
                "%d" % (i + 1) + "".join(" %g" % v for v in row) + "\n" for i, row in enumerate(out.tolist()))
        try:
            with open(self.path, "r+" if self.overwrite else "a") as fh:
                if self.overwrite:
                    fh.seek(self.filepos)
                fh.write(text)
                if self.overwrite and self.mode == "scalar":  # 3.8 truncates in scalar mode only
                    fh.truncate()
        except OSError as exc:
            raise DeckError.at(self.sim.current_span, f"fix {self.id} ave/time: cannot write {self.path}: "
                                                      f"{exc.strerror}") from None


def run_init(sim) -> None:
    """What a run's init does to the ave/time fixes (called at a full setup only)."""
    for fix in sim.system.fixes:
        if isinstance(fix, FixAveTime):
            fix.run_init(sim.system.step)


def setup_sample(sim) -> None:
    """3.8's FixAveTime::setup: the setup step is sampled when it is one of the fix's steps."""
    for fix in sim.system.fixes:
        if isinstance(fix, FixAveTime) and sim.system.step == fix.nvalid:
            fix.end_of_step(sim.system, None)


# ---- the command ---------------------------------------------------------------------------

_ILLEGAL = "Illegal fix ave/time command"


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
    opts = _options(sim, a[k:])
    values = [_parse_value(w) for w in words]
    for j in opts["off"]:
        if not 1 <= j <= len(values):
            raise DeckError.at(cmd.span, "Invalid fix ave/time off column")
    if nevery <= 0 or nrepeat <= 0 or nfreq <= 0:
        raise DeckError.at(cmd.span, f"{_ILLEGAL}: Nevery, Nrepeat and Nfreq must be > 0")
    if nfreq % nevery or (nrepeat - 1) * nevery >= nfreq:
        raise DeckError.at(cmd.span, f"{_ILLEGAL}: Nfreq must be a multiple of Nevery and (Nrepeat-1)*Nevery < Nfreq")
    if opts["ave"] != "running" and opts["overwrite"]:
        raise DeckError.at(cmd.span, f"{_ILLEGAL}: overwrite needs ave running")
    if not values:
        raise DeckError.at(cmd.span, f"{_ILLEGAL}: no c_ID, f_ID or v_name values")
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
    fix = FixAveTime(sim, fid, group, nevery, nrepeat, nfreq, values, mode=mode, ave=opts["ave"],
                     nwindow=opts["nwindow"], start=opts["start"], off=set(opts["off"]), path=path,
                     overwrite=opts["overwrite"], nrows=nrows, extensive=extensive)
    if path is not None and sim.dry is not None:  # --check creates nothing, but sees a file it could not
        folder = os.path.dirname(os.path.abspath(path))
        if not (os.path.isdir(folder) and os.access(folder, os.W_OK)) or os.path.isdir(path):
            raise DeckError.at(opts["file"].span, f"Cannot open fix ave/time file {opts['file'].text}")
    if path is not None and sim.dry is None:
        header = _header(fid, [w.text for w in words], values, mode, opts["titles"])
        try:
            with open(path, "w") as fh:
                fh.write(header)
        except OSError:
            raise DeckError.at(opts["file"].span, f"Cannot open fix ave/time file {opts['file'].text}") from None
        fix.filepos = len(header.encode())
    return fix


def _parse_value(word) -> tuple[str, str, int]:
    text = word.text
    name, index = text[2:], 0
    if "[" in name:
        if not name.endswith("]"):
            raise DeckError.at(word.span, _ILLEGAL)
        name, _, idx = name[:-1].partition("[")
        if not idx.isdigit():
            raise DeckError.at(word.span, f"{_ILLEGAL}: '{text}' needs a positive integer index")
        index = int(idx)
    return text[0], name, index


def _options(sim, rest) -> dict:
    opts = {"file": None, "ave": "one", "nwindow": 0, "start": 0, "mode": "scalar", "off": [],
            "overwrite": False, "titles": {}}
    k = 0
    while k < len(rest):
        key = rest[k].text

        def value(n=1):
            if k + n >= len(rest):
                raise DeckError.at(rest[k].span, f"{_ILLEGAL}: '{key}' needs a value")
            return rest[k + n]

        if key == "file":
            opts["file"] = value()
            k += 2
        elif key == "ave":
            word = value()
            if word.text not in ("one", "running", "window"):
                raise DeckError.at(word.span, f"{_ILLEGAL}: ave must be one, running or window")
            opts["ave"] = word.text
            if word.text == "window":
                m_word = value(2)
                opts["nwindow"] = _int(m_word, "ave window M")
                if opts["nwindow"] <= 0:
                    raise DeckError.at(m_word.span, f"{_ILLEGAL}: window M must be > 0")
                k += 1
            k += 2
        elif key == "start":
            opts["start"] = _int(value(), "ave/time start")
            k += 2
        elif key == "mode":
            word = value()
            if word.text not in ("scalar", "vector"):
                raise DeckError.at(word.span, f"{_ILLEGAL}: mode must be scalar or vector")
            opts["mode"] = word.text
            k += 2
        elif key == "off":
            opts["off"].append(_int(value(), "ave/time off column"))
            k += 2
        elif key == "overwrite":
            opts["overwrite"] = True
            k += 1
        elif key in ("title1", "title2", "title3"):
            opts["titles"][key] = value().text
            k += 2
        else:
            raise DeckError.at(rest[k].span, f"{_ILLEGAL}: unknown keyword '{key}' (file, ave, start, mode, off, "
                                             f"overwrite, title1, title2, title3)")
    return opts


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


def _header(fid: str, words: list[str], values, mode: str, titles: dict) -> str:
    lines = [titles.get("title1", f"# Time-averaged data for fix {fid}")]
    if "title2" in titles:
        lines.append(titles["title2"])
    elif mode == "scalar":
        lines.append("# TimeStep" + "".join(" " + w for w in words))
    else:
        lines.append("# TimeStep Number-of-rows")
    if mode == "vector":
        lines.append(titles.get("title3") or "# Row" + "".join(
            f" {kind}_{name}" + (f"[{index}]" if index else "") for kind, name, index in values))
    return "".join(line + "\n" for line in lines)


# registered with the other fix styles (interp.fixes cannot import this module: it reads computes)
FIX_STYLES["ave/time"] = make_fix
