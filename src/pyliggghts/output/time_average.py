"""The arithmetic and the file of `fix ave/time` (LIGGGHTS 3.8 = LAMMPS 2013), values in, averages out.

Sampling steps: Nfreq·k − (Nrepeat − 1 − j)·Nevery, j = 0..Nrepeat−1, the first Nfreq multiple
not below `start` (`next_valid`). Each value is added to a sum that starts at 0.0; on the Nfreq
step the sum is divided by (double) Nrepeat. `ave one` keeps that average; `running` adds it to
a total and divides by the number of averages; `window M` keeps the last M averages (total +=
new, then total −= the one that leaves; divided by how many are in). An `off` column is not
averaged: it is the last value (and the total holds norm × that value).

File: "# Time-averaged data for fix ID", then "# TimeStep v1 v2 ..." (the values as written) or,
in vector mode, "# TimeStep Number-of-rows" and "# Row c_a f_b ..."; one line per Nfreq step:
the step and " %g" per value (vector mode: "step nrows", then "row %g ..." per row).
`title1/2/3` replace the comment lines. `overwrite` rewrites from the end of the header: scalar
mode truncates after the new line, vector mode does not (3.8).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from pyliggghts.deck.errors import DeckError

ILLEGAL = "Illegal fix ave/time command"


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


@dataclass(eq=False)
class TimeAverage:
    """State of one ave/time: `current` (the sums of this Nfreq period, then their average),
    `total`, `norm`, and the window; shape (nvalues,) in scalar mode, (nrows, nvalues) in vector
    mode. `nvalid` is the next sampling step."""

    nevery: int
    nrepeat: int
    nfreq: int
    nvalues: int
    mode: str = "scalar"
    nrows: int = 0
    ave: str = "one"
    nwindow: int = 0
    start: int = 0
    off: frozenset[int] = frozenset()  # 1-based columns
    step: int = 0  # the step the fix was defined at
    current: np.ndarray = field(init=False)
    total: np.ndarray = field(init=False)
    window: np.ndarray | None = field(init=False)
    irepeat: int = 0
    iwindow: int = 0
    window_full: bool = False
    norm: int = 0
    nvalid: int = field(init=False)

    def __post_init__(self):
        shape = (self.nvalues,) if self.mode == "scalar" else (self.nrows, self.nvalues)
        self.current = np.zeros(shape)
        self.total = np.zeros(shape)
        self.window = np.zeros((self.nwindow,) + shape) if self.ave == "window" else None
        self.nvalid = next_valid(self.step, self.nevery, self.nrepeat, self.nfreq, self.start)

    def catch_up(self, step: int) -> None:
        """A run's init: if the next sampling step has passed, start over from `step`."""
        if self.nvalid < step:
            self.irepeat = 0
            self.nvalid = next_valid(step, self.nevery, self.nrepeat, self.nfreq, self.start)

    def add(self, step: int, samples: list) -> bool:
        """Add one sample per value (floats, or vectors of nrows in vector mode); True when this
        completed an Nfreq average."""
        if self.irepeat == 0:
            self.current[...] = 0.0
        for j, sample in enumerate(samples):
            if j + 1 in self.off:
                self.current[..., j] = sample
            else:
                self.current[..., j] = self.current[..., j] + sample
        self.irepeat += 1
        if self.irepeat < self.nrepeat:
            self.nvalid += self.nevery
            return False
        self.irepeat = 0
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery
        averaged = [j for j in range(self.nvalues) if j + 1 not in self.off]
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
        return True

    def scalar(self) -> float:
        return float(self.total[0] / self.norm) if self.norm else 0.0

    def vector(self) -> np.ndarray:
        """f_ID[i]: scalar mode total/norm; vector mode the first column's total, not divided (3.8)."""
        if self.mode == "scalar":
            return self.total / self.norm if self.norm else np.zeros(self.nvalues)
        return self.total[:, 0].copy() if self.norm else np.zeros(self.nrows)

    def file_text(self, step: int) -> str:
        out = (self.total / self.norm).tolist()
        if self.mode == "scalar":
            return "%d" % step + "".join(" %g" % v for v in out) + "\n"
        return "%d %d\n" % (step, self.nrows) + "".join(
            "%d" % (i + 1) + "".join(" %g" % v for v in row) + "\n" for i, row in enumerate(out))


def header_text(fid: str, words: list[str], columns: list[str], mode: str, titles: dict) -> str:
    """The comment lines: `words` as written in the command, `columns` the vector-mode names."""
    lines = [titles.get("title1", f"# Time-averaged data for fix {fid}")]
    if "title2" in titles:
        lines.append(titles["title2"])
    elif mode == "scalar":
        lines.append("# TimeStep" + "".join(" " + w for w in words))
    else:
        lines.append("# TimeStep Number-of-rows")
    if mode == "vector":
        lines.append(titles.get("title3") or "# Row" + "".join(" " + c for c in columns))
    return "".join(line + "\n" for line in lines)


def append_text(path: str, text: str, *, overwrite_at: int | None = None, truncate: bool = False) -> None:
    """Add `text` to the file, or write it from byte `overwrite_at` on (then truncate if asked)."""
    with open(path, "a" if overwrite_at is None else "r+") as fh:
        if overwrite_at is not None:
            fh.seek(overwrite_at)
        fh.write(text)
        if overwrite_at is not None and truncate:
            fh.truncate()


# ---- the command's words -------------------------------------------------------------------


def _integer(word, what: str) -> int:
    if not re.fullmatch(r"[+-]?\d+", word.text):
        raise DeckError.at(word.span, f"{what} must be an integer, not '{word.text}'")
    return int(word.text)


def parse_value(word) -> tuple[str, str, int]:
    text = word.text
    name, index = text[2:], 0
    if "[" in name:
        if not name.endswith("]"):
            raise DeckError.at(word.span, ILLEGAL)
        name, _, idx = name[:-1].partition("[")
        if not idx.isdigit():
            raise DeckError.at(word.span, f"{ILLEGAL}: '{text}' needs a positive integer index")
        index = int(idx)
    return text[0], name, index


def parse_options(rest) -> dict:
    opts = {"file": None, "ave": "one", "nwindow": 0, "start": 0, "mode": "scalar", "off": [],
            "overwrite": False, "titles": {}}
    k = 0
    while k < len(rest):
        key = rest[k].text

        def value(n=1):
            if k + n >= len(rest):
                raise DeckError.at(rest[k].span, f"{ILLEGAL}: '{key}' needs a value")
            return rest[k + n]

        if key == "file":
            opts["file"] = value()
            k += 2
        elif key == "ave":
            word = value()
            if word.text not in ("one", "running", "window"):
                raise DeckError.at(word.span, f"{ILLEGAL}: ave must be one, running or window")
            opts["ave"] = word.text
            if word.text == "window":
                m_word = value(2)
                opts["nwindow"] = _integer(m_word, "ave window M")
                if opts["nwindow"] <= 0:
                    raise DeckError.at(m_word.span, f"{ILLEGAL}: window M must be > 0")
                k += 1
            k += 2
        elif key == "start":
            opts["start"] = _integer(value(), "ave/time start")
            k += 2
        elif key == "mode":
            word = value()
            if word.text not in ("scalar", "vector"):
                raise DeckError.at(word.span, f"{ILLEGAL}: mode must be scalar or vector")
            opts["mode"] = word.text
            k += 2
        elif key == "off":
            opts["off"].append(_integer(value(), "ave/time off column"))
            k += 2
        elif key == "overwrite":
            opts["overwrite"] = True
            k += 1
        elif key in ("title1", "title2", "title3"):
            opts["titles"][key] = value().text
            k += 2
        else:
            raise DeckError.at(rest[k].span, f"{ILLEGAL}: unknown keyword '{key}' (file, ave, start, mode, off, "
                                             f"overwrite, title1, title2, title3)")
    return opts
