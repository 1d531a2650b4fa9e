"""`dump ID group custom N file columns...` text writer, byte-compatible with LIGGGHTS 3.8
(LIGGGHTS manual: dump.html, dump_modify.html).

Frame layout: ITEM: TIMESTEP / NUMBER OF ATOMS / BOX BOUNDS <ff ff ff> with `%g %g`, then
`ITEM: ATOMS ` + each column name and a space, then one line per atom where every value
is printed with its column's format followed by a space (the default is `%d` for integer
columns, `%g` for the rest; `dump_modify format "<one string>"` gives one format per column,
split on whitespace). Each frame is flushed when written, so a crash keeps whole frames.
A `*` in the file name writes one file per frame with the step in place of the `*`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.output.log import OutputFileError, discard, open_exclusive, open_output, write_output

INT_COLUMNS = frozenset({"id", "type", "ix", "iy", "iz", "mol", "id_multisphere", "proc", "procp1"})

def make_folder(path: str) -> None:
    """LIGGGHTS 3.8 creates the folders of a dump file that do not exist yet [obs]."""
    folder = os.path.dirname(path)
    if folder:
        try:
            os.makedirs(folder, exist_ok=True)
        except OSError as exc:
            raise OutputFileError(exc.errno, f"cannot create the folder '{folder}' of '{path}': {exc.strerror}") from None


# built-in per-atom columns: name → function(state, domain) returning an array[n]
_VEC = {"x": ("x", 0), "y": ("x", 1), "z": ("x", 2), "vx": ("v", 0), "vy": ("v", 1), "vz": ("v", 2),
        "fx": ("f", 0), "fy": ("f", 1), "fz": ("f", 2),
        "omegax": ("omega", 0), "omegay": ("omega", 1), "omegaz": ("omega", 2),
        "tqx": ("torque", 0), "tqy": ("torque", 1), "tqz": ("torque", 2),
        "ix": ("image", 0), "iy": ("image", 1), "iz": ("image", 2)}


def atom_column(state: ParticleState, domain: Domain, name: str) -> np.ndarray | None:
    """The built-in per-atom quantity `name` as array[n], or None if it is not built in."""
    if name in _VEC:
        array, k = _VEC[name]
        return getattr(state, array)[:, k]
    if name == "id":
        return state.tag
    if name == "type":
        return state.type + 1
    if name == "mass":
        return state.rmass
    if name == "radius":
        return state.radius
    if name == "diameter":
        return 2.0 * state.radius
    if name == "density":
        return state.density
    if name in ("xs", "ys", "zs"):
        k = "xyz".index(name[0])
        return (state.x[:, k] - domain.lo[k]) * (1.0 / (domain.hi[k] - domain.lo[k]))  # 3.8 multiplies by 1/L
    if name in ("xu", "yu", "zu"):
        k = "xyz".index(name[0])
        return state.x[:, k] + state.image[:, k] * (domain.hi[k] - domain.lo[k])
    if name in ("xsu", "ysu", "zsu"):
        k = "xyz".index(name[0])
        return (state.x[:, k] - domain.lo[k]) * (1.0 / (domain.hi[k] - domain.lo[k])) + state.image[:, k]
    if name in ("angmomx", "angmomy", "angmomz"):
        k = "xyz".index(name[-1])
        return 0.4 * state.rmass * state.radius * state.radius * state.omega[:, k]
    if name == "mol":  # the body id of a clump member (fix multisphere keeps it), else 0
        if "molecule" in state.arrays:
            return state.arrays["molecule"][: state.n]
        return np.zeros(state.n, dtype=np.int64)
    if name in ("q", "mux", "muy", "muz", "mu"):
        return np.zeros(state.n)
    return None


BUILTIN_COLUMNS = ("id", "type", "mol", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu",
                   "xsu", "ysu", "zsu", "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz", "q",
                   "mux", "muy", "muz", "mu", "radius", "diameter", "density", "omegax", "omegay",
                   "omegaz", "angmomx", "angmomy", "angmomz", "tqx", "tqy", "tqz")


def is_valid_column(name: str) -> bool:
    return name in BUILTIN_COLUMNS or name.startswith(("c_", "f_", "v_"))


def boundary_string(domain: Domain) -> str:
    """'ff ff ff', 'pp pp ff', ... (lo and hi letter per axis)."""
    return " ".join(lo + hi for lo, hi in domain.boundary)


def format_value(fmt: str, value, integer: bool) -> str:
    """C printf of one value; integer columns go through int() as LAMMPS casts them."""
    if integer:
        v = int(value)
        if fmt[-1] in "eEfgG":
            return fmt % float(v)
        return fmt % v
    if fmt[-1] in "diouxX":
        return fmt % int(value)
    return fmt % float(value)


def printf_values(values, integer: bool) -> list:
    """A column as the Python numbers its printf cells take: int(value) for the integer
    columns (as LAMMPS casts them), float(value) for the rest, converted as one array."""
    a = np.asarray(values)
    if not integer:
        return a.astype(np.float64).tolist()
    if a.dtype.kind in "biu":
        return a.astype(np.int64).tolist()
    if a.size and not (np.isfinite(a).all() and np.abs(a).max() < 2.0 ** 63):
        return [int(v) for v in a.tolist()]  # int() raises on nan/inf, and big values stay exact
    return np.trunc(a).astype(np.int64).tolist()


def rows_text(cells: list[str], lists: list[list], n: int, line_end: str = "\n") -> str:
    """n rows of the cells (printf formats, one per column) of the column lists, printed by
    one `%` over the whole table: the row format repeated n times, the values interleaved."""
    ncols = len(cells)
    if n == 0 or ncols == 0:
        return line_end * n
    flat: list = [None] * (n * ncols)
    for c, column in enumerate(lists):
        flat[c::ncols] = column
    return (("".join(cells) + line_end) * n) % tuple(flat)


def frame_text(step: int, domain: Domain, columns: tuple[str, ...], values: list[np.ndarray],
               formats: tuple[str, ...]) -> str:
    """One complete dump frame (values: one array per column, already ordered and filtered)."""
    n = len(values[0]) if values else 0
    out = [
        "ITEM: TIMESTEP\n%d\n" % step,
        "ITEM: NUMBER OF ATOMS\n%d\n" % n,
        "ITEM: BOX BOUNDS %s\n" % boundary_string(domain),
    ]
    for k in range(3):
        out.append("%g %g\n" % (domain.lo[k], domain.hi[k]))
    out.append("ITEM: ATOMS " + "".join(c + " " for c in columns) + "\n")
    lists = [printf_values(v, c in INT_COLUMNS) for c, v in zip(columns, values)]
    out.append(rows_text([f + " " for f in formats], lists, n))
    return "".join(out)


@dataclass
class DumpCustom:
    """One `dump custom`. `extra(name)` supplies c_/f_/v_ columns as array[n]."""

    id: str
    group: str
    every: int
    path: str
    columns: tuple[str, ...]
    sort_id: bool = False
    user_format: str | None = None
    first: bool = False
    pad: int = 0
    append: bool = False
    last_step: int | None = None
    every_var: str | None = None  # `dump_modify every v_name`: the variable gives the next step
    next_step: int | None = None
    _file: object = field(default=None, repr=False)

    @property
    def multifile(self) -> bool:
        return "*" in self.path

    def __post_init__(self) -> None:
        self.path = self.path.replace("%", "0")  # one file per processor: there is one, proc 0

    def formats(self) -> tuple[str, ...]:
        if self.user_format is None:
            return tuple("%d" if c in INT_COLUMNS else "%g" for c in self.columns)
        words = self.user_format.split()
        if len(words) < len(self.columns):
            raise ValueError(f"Dump_modify format string is too short: {len(words)} formats for "
                             f"{len(self.columns)} columns")
        words = tuple(words[: len(self.columns)])
        for fmt, column in zip(words, self.columns):  # a bad word fails here, before any frame is cut
            try:
                format_value(fmt + " ", 1, column in INT_COLUMNS)
            except (TypeError, ValueError, OverflowError):
                raise ValueError(f"Dump_modify format '{fmt}' for column '{column}' is not a printf "
                                 f"format of one value (e.g. %g, %.17g, %d)") from None
        return words

    def due(self, step: int) -> bool:
        """True when `step` is a dump step not yet written."""
        if self.every_var is not None:
            return self.next_step == step and self.last_step != step
        return step % self.every == 0 and self.last_step != step

    def file_for(self, step: int):
        if self.multifile:
            name = self.path.replace("*", str(step).zfill(self.pad) if self.pad else str(step))
            make_folder(name)
            return open_output(name, "w", "dump file")
        if self._file is None:
            make_folder(self.path)
            self._file = open_exclusive(self.path, "a" if self.append else "w", "dump file")
        return self._file

    def write(self, step: int, state: ParticleState, domain: Domain, mask: np.ndarray,
              extra: Callable[[str], np.ndarray] | None = None) -> None:
        """Write the frame of `step` for the atoms selected by bool mask[n]."""
        values = []
        for c in self.columns:
            v = atom_column(state, domain, c)
            if v is None:
                if extra is None:
                    raise ValueError(f"dump {self.id}: no value for column '{c}'")
                v = np.asarray(extra(c))
            values.append(np.asarray(v)[: state.n][mask])
        if self.sort_id:
            order = np.argsort(state.tag[mask], kind="stable")
            values = [v[order] for v in values]
        text = frame_text(step, domain, self.columns, values, self.formats())
        f = self.file_for(step)
        try:
            write_output(f, text, f.name, "dump file", step)
        except OSError:
            discard(f)  # its unwritten rest would fail again at close; the frames before stay
            self._file = None
            raise
        if self.multifile:
            f.close()
        self.last_step = step

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def open_dump(dump: DumpCustom, cwd: str | None) -> DumpCustom:
    """Resolve the dump's file name against the deck's directory."""
    if cwd and not os.path.isabs(dump.path):
        dump.path = os.path.join(cwd, dump.path)
    return dump
