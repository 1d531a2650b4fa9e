"""Readers for LIGGGHTS/LAMMPS text output: `dump custom` files and the thermo tables of a log.

- `read_dump(path)`: one dump file, a `*` series (`dump.*.txt` → one frame per file, ordered by
  the number the `*` stands for) or gzip-compressed files (`.gz`), read line by line, into a
  list of `DumpFrame`s in file order (`DumpFrames`; a last frame cut short is reported in its
  `cut`, the complete frames before it are kept). `dump custom/vtk` files (`.vtk`, `.vtk.gz`,
  `.vtu`; io/vtk.py) read as one frame each, the step from the number in the file name. Atoms are kept in the order written; `DumpFrame.sorted_by_id()` and the
  compare module match atoms by id, so unsorted dumps (`dump_modify sort` off) are fine.
- `read_log(path)`: every thermo table of a `log.liggghts` (ours or the real program's) as a
  list of `ThermoRun`s, one per `run`, with the column names and the rows.

Numbers are parsed with Python's float(), so `%.17g` values round-trip bit for bit.
"""

from __future__ import annotations

import glob
import gzip
import os
import re
from dataclasses import dataclass, field

import numpy as np

from pyliggghts.io.vtk import VtkFormatError, is_vtk, read_vtk_particles


class DumpFormatError(ValueError):
    """A dump or log file that does not have the expected layout; the message says file:line."""


@dataclass(frozen=True)
class DumpFrame:
    """One snapshot of a dump.

    timestep: int; natoms: int; box: float64[3, 2] (lo, hi per axis) or float64[3, 3] for a
    triclinic box (lo_bound, hi_bound, tilt); boundary: e.g. "ff ff ff" ("" if absent);
    columns: names from the ITEM: ATOMS line; data: float64[natoms, len(columns)].
    """

    timestep: int
    natoms: int
    box: np.ndarray
    boundary: str
    columns: tuple
    data: np.ndarray
    source: str = ""

    def column(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"{self.source}: no column {name!r} at step {self.timestep} "
                           f"(columns: {' '.join(self.columns)})") from None

    @property
    def ids(self) -> np.ndarray:
        return self.column("id").astype(np.int64)

    def sorted_by_id(self) -> "DumpFrame":
        if "id" not in self.columns:
            return self
        order = np.argsort(self.ids, kind="stable")
        return DumpFrame(self.timestep, self.natoms, self.box, self.boundary, self.columns,
                         self.data[order], self.source)

    def to_pandas(self):
        """The atoms as a pandas DataFrame, one column per dump column (`id` and `type` as
        integers); the step is in `.attrs["timestep"]`. ImportError with a hint without pandas."""
        frame = _pandas().DataFrame(self.data, columns=list(self.columns))
        for name in _INTEGER_COLUMNS.intersection(self.columns):
            frame[name] = frame[name].astype(np.int64)
        frame.attrs["timestep"] = self.timestep
        return frame


# dump columns that hold integers (written as such by both programs)
_INTEGER_COLUMNS = frozenset({"id", "type", "mol", "ix", "iy", "iz", "proc"})


def _pandas():
    try:
        import pandas
    except ImportError:
        raise ImportError("to_pandas() needs pandas, which is not installed (pip install pandas); "
                          "each frame's .data and .columns hold the same table as numpy") from None
    return pandas


def _open_text(path: str):
    if path.endswith(".gz"):
        return gzip.open(path, "rt", encoding="utf-8", errors="replace")
    return open(path, "r", encoding="utf-8", errors="replace")


MAX_LINE_CHARS = 1 << 20  # a dump line is a few hundred characters; longer is not a dump


class DumpFrames(list):
    """The complete frames of a dump (a list of `DumpFrame`s); `cut` holds one sentence per file
    whose last frame was cut short (a run that was killed or a full disk), naming the file,
    the line and the step. Complete frames before the cut are kept."""

    def __init__(self, frames=(), cut=()):
        super().__init__(frames)
        self.cut = list(cut)

    def to_pandas(self):
        """Every frame in one pandas DataFrame: a `timestep` column, then the dump's columns
        (a column missing from some frames is NaN there). ImportError without pandas."""
        pandas = _pandas()
        parts = []
        for frame in self:
            part = frame.to_pandas()
            part.insert(0, "timestep", np.int64(frame.timestep))
            parts.append(part)
        if not parts:
            return pandas.DataFrame({"timestep": np.zeros(0, np.int64)})
        return pandas.concat(parts, ignore_index=True)


def _series(path: str) -> list[tuple[int, str]]:
    """(the integer the `*` matched, file) of a `*` pattern, ordered by that integer."""
    pattern = re.compile("^" + re.escape(path).replace(r"\*", r"(\d+)") + "$")
    found = []
    for name in glob.glob(path):
        m = pattern.match(name)
        if m:
            found.append((int(m.group(1)), name))
    if not found:
        if not path.endswith(".gz"):
            return _series(path + ".gz")  # a compressed series
        raise FileNotFoundError(f"no files match {path[:-3]!r}")
    return sorted(found)


def read_dump(path) -> DumpFrames:
    """All complete frames of a dump file or a `*` series (plain or .gz); see the module
    docstring. A last frame cut short is left out and reported in `.cut`; a file with no
    complete frame, or damaged anywhere else, raises DumpFormatError."""
    path = os.fspath(path)
    if "*" in os.path.basename(path):
        frames = DumpFrames()
        for step, name in _series(path):
            part = _read_one(name, step)
            frames.extend(part)
            frames.cut += part.cut
        return frames
    if not os.path.exists(path) and os.path.exists(path + ".gz"):
        path += ".gz"
    return _read_one(path)


def _parse_floats(words, where):
    try:
        return np.array([float(w) for w in words], dtype=np.float64)
    except ValueError as exc:
        raise DumpFormatError(f"{where}: not a number ({exc})") from None


class _Cut(Exception):
    """The file ends inside a frame."""


class _Lines:
    """The lines of an open text file, one at a time (never the whole file), numbered from 1,
    with one line of look-ahead; a line longer than MAX_LINE_CHARS is an error."""

    def __init__(self, fh, path: str):
        self.fh, self.path, self.number = fh, path, 0
        self.ended_cleanly = True  # the last line read ended with a line break
        self._next = self._read()

    def _read(self):
        line = self.fh.readline(MAX_LINE_CHARS + 1)
        if not line:
            return None
        if len(line) > MAX_LINE_CHARS:
            raise DumpFormatError(f"{self.path}:{self.number + 1}: line longer than {MAX_LINE_CHARS} "
                                  f"characters: not a dump file")
        return line

    def peek(self):
        return None if self._next is None else self._next.rstrip("\r\n")

    def take(self, what: str) -> str:
        line = self._next
        if line is None:
            raise _Cut(what)
        self.number += 1
        self.ended_cleanly = line.endswith("\n")
        self._next = self._read()
        return line.rstrip("\r\n")

    def where(self, k: int | None = None) -> str:
        return f"{self.path}:{self.number if k is None else k}"


def _read_vtk(path: str, step: int | None) -> DumpFrames:
    """One custom/vtk particle file as a frame; the step is the number in its name."""
    if step is None:
        numbers = re.findall(r"\d+", os.path.basename(path))
        step = int(numbers[-1]) if numbers else 0
    try:
        points, arrays = read_vtk_particles(path)
    except VtkFormatError as exc:
        raise DumpFormatError(str(exc)) from None
    columns = {c: arrays[c] for c in ("id", "type") if c in arrays}
    columns.update(x=points[:, 0], y=points[:, 1], z=points[:, 2])
    columns.update((c, v) for c, v in arrays.items() if c not in columns)
    data = np.column_stack(list(columns.values())) if len(points) else np.zeros((0, len(columns)))
    return DumpFrames([DumpFrame(step, len(points), np.zeros((3, 2)), "", tuple(columns), data, path)])


def _read_one(path: str, step: int | None = None) -> DumpFrames:
    if is_vtk(path):
        return _read_vtk(path, step)
    frames, cut = [], []
    with _open_text(path) as fh:
        lines = _Lines(fh, path)
        while lines.peek() is not None:
            if not lines.peek().strip():
                lines.take("")
                continue
            start = lines.number + 1
            try:
                frames.append(_read_frame(lines, path))
            except _Cut as exc:
                cut.append(f"{path}:{lines.number}: the last frame (from line {start}) is cut short: "
                           f"the file ends where {exc} should be")
    if cut and not frames:
        raise DumpFormatError(f"{path}:{lines.number}: file ends inside a frame, and no frame before it "
                              f"is complete")
    return DumpFrames(frames, cut)


def _read_frame(lines: _Lines, path: str) -> DumpFrame:
    line = lines.take("").strip()
    if line != "ITEM: TIMESTEP":
        raise DumpFormatError(f"{lines.where()}: expected 'ITEM: TIMESTEP', found {line[:60]!r}")
    word = lines.take("a timestep")
    try:
        timestep = int(word.split()[0])
    except (ValueError, IndexError):
        raise DumpFormatError(f"{lines.where()}: bad timestep {word[:40]!r}") from None
    natoms, box, boundary, columns, data = None, None, "", None, None
    rows_item = "ITEM: ATOMS"  # dump local: ITEM: NUMBER OF ENTRIES, then ITEM: ENTRIES (or its label)
    while lines.peek() is not None and not lines.peek().startswith("ITEM: TIMESTEP"):
        item = lines.take("").strip()
        if item.startswith("ITEM: NUMBER OF ") and not item.startswith("ITEM: NUMBER OF ATOMS"):
            rows_item = "ITEM: " + item[len("ITEM: NUMBER OF "):].strip()
        if item.startswith("ITEM: NUMBER OF "):
            word = lines.take("an atom count")
            try:
                natoms = int(word.split()[0])
            except (ValueError, IndexError):
                raise DumpFormatError(f"{lines.where()}: bad atom count") from None
            if natoms < 0:
                raise DumpFormatError(f"{lines.where()}: bad atom count")
        elif item.startswith("ITEM: BOX BOUNDS"):
            words = item.split()[3:]
            triclinic = words[:3] == ["xy", "xz", "yz"]
            boundary = " ".join(words[3:] if triclinic else words)
            rows = [_parse_floats(lines.take("box bounds").split(), lines.where()) for _ in range(3)]
            width = 3 if triclinic else 2
            if any(len(r) < width for r in rows):
                raise DumpFormatError(f"{lines.where(lines.number - 2)}: box bounds need {width} numbers per line")
            box = np.array([r[:width] for r in rows])
        elif item.split()[:2] == rows_item.split()[:2]:
            columns = tuple(item.split()[2:])
            if natoms is None:
                raise DumpFormatError(f"{lines.where()}: ITEM: ATOMS before ITEM: NUMBER OF ATOMS")
            first = lines.number + 1
            body = []
            for k in range(natoms):
                body.append(lines.take(f"atom line {k + 1} of {natoms}"))
            words = " ".join(body).split()
            if len(words) != natoms * len(columns):
                bad = next((k for k, b in enumerate(body) if len(b.split()) != len(columns)), 0)
                if bad == natoms - 1 and lines.peek() is None and not lines.ended_cleanly:
                    raise _Cut(f"the rest of atom line {natoms}")  # cut inside the last line
                raise DumpFormatError(f"{lines.where(first + bad)}: expected {len(columns)} values per atom line "
                                      f"({' '.join(columns)})")
            data = _parse_floats(words, lines.where(first)).reshape(natoms, len(columns))
        elif item.startswith("ITEM:"):
            lines.take("a value")  # ITEM: LABEL / TIME / UNITS: one value line
        else:
            raise DumpFormatError(f"{lines.where()}: unexpected line {item[:60]!r}")
    if natoms is None or columns is None:
        if lines.peek() is None:
            raise _Cut("the atoms section")
        raise DumpFormatError(f"{path}: frame of step {timestep} has no atoms section")
    return DumpFrame(timestep, natoms, box if box is not None else np.zeros((3, 2)), boundary,
                     columns, data, path)


# ---------------------------------------------------------------------------------------------
# log.liggghts thermo tables

@dataclass(frozen=True)
class ThermoRun:
    """The thermo table of one `run`: columns as printed (`Step`, `Atoms`, `KinEng`, ...),
    rows: float64[n_rows, n_columns], line: 1-based line of the header in the log;
    summary: the counters printed after the run, where present: `steps` and `atoms` (from
    `Loop time of ... for N steps with A atoms`), `neighbor_builds`, `dangerous_builds`."""

    columns: tuple
    rows: np.ndarray
    line: int = 0
    summary: dict = field(default_factory=dict)

    def column(self, name: str) -> np.ndarray:
        return self.rows[:, self.columns.index(name)]


class ThermoLog(list):
    """The `ThermoRun`s of one log (a list) and the log's path (viz.thermo.plot_thermo draws it)."""

    path: str = ""


def _is_number(word: str) -> bool:
    try:
        float(word)
        return True
    except ValueError:
        return False


_LOOP = re.compile(r"^Loop time of \S+ on \d+ procs(?: \(.*?\))? for (\d+) steps with (\d+) atoms")
_COUNTERS = {"Neighbor list builds": "neighbor_builds", "Dangerous builds": "dangerous_builds"}


def _run_summary(lines: list[str], j: int) -> dict:
    """Counters of the run whose table ended at line j (stops at the next run's output)."""
    out = {}
    for line in lines[j: j + 80]:
        m = _LOOP.match(line)
        if m:
            if "steps" in out:
                break
            out.update(steps=int(m.group(1)), atoms=int(m.group(2)))
            continue
        key, _, value = line.partition(" = ")
        if key in _COUNTERS and value.strip().lstrip("-").isdigit():
            out[_COUNTERS[key]] = int(value)
            if key == "Dangerous builds":
                break
    return out


MAX_LOG_LINES = 50_000_000  # a log of a long run has a few hundred thousand


def _log_lines(fh, path: str) -> list[str]:
    """The lines of a log, read one at a time with bounded length and count (a gzip bomb stops)."""
    lines = []
    while line := fh.readline(MAX_LINE_CHARS + 1):
        if len(line) > MAX_LINE_CHARS or len(lines) >= MAX_LOG_LINES:
            raise DumpFormatError(f"{path}:{len(lines) + 1}: more than {MAX_LOG_LINES} lines or a line longer "
                                  f"than {MAX_LINE_CHARS} characters: not a log file")
        lines.append(line.rstrip("\r\n"))
    return lines


def read_log(path) -> ThermoLog:
    """The thermo tables of a log: a header line (first word a name) followed by numeric rows with
    as many fields, up to `Loop time of ...`. WARNING/INFO lines inside a table are skipped."""
    path = os.fspath(path)
    with _open_text(path) as fh:
        lines = _log_lines(fh, path)
    runs, k = [], 0
    while k < len(lines) - 1:
        head = lines[k].split()
        nxt = lines[k + 1].split()
        # a header starts with a name (`Step`); later names may look numeric (c_1 prints as `1`)
        if (head and not _is_number(head[0]) and len(nxt) == len(head)
                and all(_is_number(w) for w in nxt) and not lines[k].startswith(("WARNING", "INFO", "ERROR"))):
            rows, j = [], k + 1
            while j < len(lines):
                words = lines[j].split()
                if len(words) == len(head) and all(_is_number(w) for w in words):
                    rows.append([float(w) for w in words])
                elif lines[j].startswith("Loop time") or (words and not lines[j].startswith(("WARNING", "INFO"))
                                                           and not lines[j].startswith(" ")):
                    break
                j += 1
            runs.append(ThermoRun(tuple(head), np.array(rows, dtype=np.float64).reshape(-1, len(head)), k + 1,
                                  _run_summary(lines, j)))
            k = j
        else:
            k += 1
    log = ThermoLog(runs)
    log.path = path
    return log
