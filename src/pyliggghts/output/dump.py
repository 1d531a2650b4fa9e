"""`dump ID group custom N file columns...` text writer, byte-compatible with LIGGGHTS 3.8
(LIGGGHTS manual: dump.html, dump_modify.html).

Frame layout: ITEM: TIMESTEP / NUMBER OF ATOMS / BOX BOUNDS <ff ff ff> with `%g %g`, then
`ITEM: ATOMS ` + each column name and a space, then one line per atom where every value
is printed with its column's format followed by a space (the default is `%d` for integer
columns, `%g` for the rest; `dump_modify format "<one string>"` gives one format per column,
split on whitespace). Each frame is flushed when written, so a crash keeps whole frames.
A `*` in the file name writes one file per frame with the step in place of the `*`.

`dump_modify` settings kept here, as 3.8 applies them: `region` and `thresh` drop atoms after the
group (in that order; a threshold drops an atom when the comparison fails, so NaN passes `<`);
`sort id|N|-N` orders the lines by id or by the Nth column's value (a stable sort, as glibc's
qsort is a merge sort); `label` adds an ITEM: LABEL block after the time step; `element` names
the types in the `element` column (default "C").

`dump xyz` (DumpXYZ): a count line, `Atoms. Timestep: N`, then one `type x y z` line per atom
formatted by one line format (default "%s %g %g %g", the type as its element name, default its
number), sorted by id unless `dump_modify sort off`.
"""

from __future__ import annotations

import operator
import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from pyliggghts.engine.state import Domain, ParticleState
from pyliggghts.output.log import OutputFileError, discard, open_exclusive, open_output, write_output

INT_COLUMNS = frozenset({"id", "type", "ix", "iy", "iz", "mol", "id_multisphere", "proc", "procp1"})
# the type as a name (dump_modify element); its value is the type number, as 3.8 packs it
STRING_COLUMNS = frozenset({"element"})

# dump_modify thresh: the comparison an atom must pass; 3.8 drops it when the opposite holds
DROP_UNLESS = {"<": operator.ge, "<=": operator.gt, ">": operator.le, ">=": operator.lt,
               "==": operator.ne, "!=": operator.eq}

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
    if name in ("type", "element"):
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


BUILTIN_COLUMNS = ("id", "type", "element", "mol", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu",
                   "xsu", "ysu", "zsu", "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz", "q",
                   "mux", "muy", "muz", "mu", "radius", "diameter", "density", "omegax", "omegay",
                   "omegaz", "angmomx", "angmomy", "angmomz", "tqx", "tqy", "tqz")


def is_valid_column(name: str) -> bool:
    return name in BUILTIN_COLUMNS or name.startswith(("c_", "f_", "v_"))


def boundary_string(domain: Domain) -> str:
    """'ff ff ff', 'pp pp ff', ... (lo and hi letter per axis)."""
    return " ".join(lo + hi for lo, hi in domain.boundary)


def format_value(fmt: str, value, integer: bool, names: tuple[str, ...] | None = None) -> str:
    """C printf of one value; integer columns go through int() as LAMMPS casts them; with
    `names` the value is a type number printed as its name (names[type - 1])."""
    if names is not None:
        return fmt % names[int(value) - 1]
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
               formats: tuple[str, ...], label: str | None = None,
               typenames: tuple[str, ...] = ()) -> str:
    """One complete dump frame (values: one array per column, already ordered and filtered)."""
    n = len(values[0]) if values else 0
    out = [
        "ITEM: TIMESTEP\n%d\n" % step,
        "" if label is None else "ITEM: LABEL\n%s\n" % label,
        "ITEM: NUMBER OF ATOMS\n%d\n" % n,
        "ITEM: BOX BOUNDS %s\n" % boundary_string(domain),
    ]
    for k in range(3):
        out.append("%g %g\n" % (domain.lo[k], domain.hi[k]))
    out.append("ITEM: ATOMS " + "".join(c + " " for c in columns) + "\n")
    lists = [[typenames[t - 1] for t in np.asarray(v).astype(np.int64).tolist()] if c in STRING_COLUMNS
             else printf_values(v, c in INT_COLUMNS) for c, v in zip(columns, values)]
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
    sort_column: int = 0  # with sort_id: 0 = by id, N > 0 = by the Nth column's value
    sort_descending: bool = False
    region: object = None  # dump_modify region: an interp region (its contains(x))
    thresholds: tuple = ()  # dump_modify thresh: (attribute, operator, value) each
    label: str | None = None
    typenames: tuple[str, ...] | None = None  # dump_modify element (None: 3.8's default)
    n_types: int = 1
    _file: object = field(default=None, repr=False)

    @property
    def multifile(self) -> bool:
        return "*" in self.path

    def __post_init__(self) -> None:
        self.path = self.path.replace("%", "0")  # one file per processor: there is one, proc 0

    def type_names(self, n_types: int) -> tuple[str, ...]:
        """The element name of each type (dump custom's default: "C")."""
        return self.typenames if self.typenames is not None else ("C",) * n_types

    def formats(self) -> tuple[str, ...]:
        if self.user_format is None:
            return tuple("%d" if c in INT_COLUMNS else "%s" if c in STRING_COLUMNS else "%g" for c in self.columns)
        words = self.user_format.split()
        if len(words) < len(self.columns):
            raise ValueError(f"Dump_modify format string is too short: {len(words)} formats for "
                             f"{len(self.columns)} columns")
        words = tuple(words[: len(self.columns)])
        for fmt, column in zip(words, self.columns):  # a bad word fails here, before any frame is cut
            try:
                format_value(fmt + " ", 1, column in INT_COLUMNS, ("C",) if column in STRING_COLUMNS else None)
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

    def chosen(self, state: ParticleState, domain: Domain, mask: np.ndarray,
               extra: Callable[[str], np.ndarray] | None) -> np.ndarray:
        """The group mask less the atoms outside the region and those failing a threshold."""
        mask = np.array(mask, dtype=bool)
        if self.region is not None:
            mask &= np.asarray(self.region.contains(state.x[: state.n]), dtype=bool)
        for attribute, op, value in self.thresholds:
            values = np.asarray(self.column_values(attribute, state, domain, extra), dtype=np.float64)
            mask &= ~DROP_UNLESS[op](values[: state.n], value)
        return mask

    def column_values(self, name: str, state: ParticleState, domain: Domain,
                      extra: Callable[[str], np.ndarray] | None) -> np.ndarray:
        v = atom_column(state, domain, name)
        if v is None:
            if extra is None:
                raise ValueError(f"dump {self.id}: no value for column '{name}'")
            v = np.asarray(extra(name))
        return np.asarray(v)[: state.n]

    def ordered(self, values: list[np.ndarray], tags: np.ndarray) -> list[np.ndarray]:
        """The rows in 3.8's sort order (by id, or by a column's value, ascending or not)."""
        if not self.sort_id:
            return values
        if self.sort_column == 0:
            key = tags
        else:
            key = np.asarray(values[self.sort_column - 1], dtype=np.float64)
            key = -key if self.sort_descending else key
        order = np.argsort(key, kind="stable")
        return [v[order] for v in values]

    def frame(self, step: int, state: ParticleState, domain: Domain, mask: np.ndarray,
              extra: Callable[[str], np.ndarray] | None) -> str:
        mask = self.chosen(state, domain, mask, extra)
        values = [self.column_values(c, state, domain, extra)[mask] for c in self.columns]
        values = self.ordered(values, state.tag[: state.n][mask])
        names = self.type_names(self.n_types) if "element" in self.columns else ()
        return frame_text(step, domain, self.columns, values, self.formats(), self.label, names)

    def write(self, step: int, state: ParticleState, domain: Domain, mask: np.ndarray,
              extra: Callable[[str], np.ndarray] | None = None) -> None:
        """Write the frame of `step` for the atoms selected by bool mask[n]."""
        text = self.frame(step, state, domain, mask, extra)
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


XYZ_FORMAT = "%s %g %g %g"


@dataclass
class DumpXYZ(DumpCustom):
    """One `dump xyz`: columns id type x y z packed, the line `name x y z`; sorted by id by
    default (3.8 gives it a sort buffer that sorts)."""

    columns: tuple[str, ...] = ("id", "type", "x", "y", "z")
    sort_id: bool = True

    def type_names(self, n_types: int) -> tuple[str, ...]:
        return self.typenames if self.typenames is not None else tuple(str(t) for t in range(1, n_types + 1))

    def line_format(self) -> str:
        fmt = XYZ_FORMAT if self.user_format is None else self.user_format
        try:
            fmt % ("1", 0.0, 0.0, 0.0)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"Dump_modify format '{fmt}' for dump xyz is not a printf format of the four "
                             "values type x y z (e.g. \"%s %.17g %.17g %.17g\")") from None
        return fmt + "\n"

    def formats(self) -> tuple[str, ...]:
        self.line_format()
        return ()

    def frame(self, step: int, state: ParticleState, domain: Domain, mask: np.ndarray,
              extra: Callable[[str], np.ndarray] | None) -> str:
        mask = np.asarray(mask, dtype=bool)
        values = [self.column_values(c, state, domain, None)[mask] for c in self.columns]
        tags, types, x, y, z = (v.tolist() for v in self.ordered(values, state.tag[: state.n][mask]))
        names = self.type_names(self.n_types)
        fmt = self.line_format()
        out = ["%d\nAtoms. Timestep: %d\n" % (len(tags), step)]
        out += [fmt % (names[int(t) - 1], a, b, c) for t, a, b, c in zip(types, x, y, z)]
        return "".join(out)


def open_dump(dump: DumpCustom, cwd: str | None) -> DumpCustom:
    """Resolve the dump's file name against the deck's directory."""
    if cwd and not os.path.isabs(dump.path):
        dump.path = os.path.join(cwd, dump.path)
    return dump
