"""`read_data` / `write_data` for atom_style granular (= sphere), LIGGGHTS 3.8 layout
(manual: read_data.html, write_data.html).

Atoms line: `id type diameter density x y z [ix iy iz]`; Velocities line: `id vx vy vz wx wy wz`.
Mass from the file is m = (((4π/3)·r)·r)·r·ρ with r = 0.5·diameter (4π/3 as 4.0·π/3.0),
m = ρ when the diameter is 0. write_data writes density back as m/((4π/3)·r·r·r), every
float with %.16e and the atoms in local (storage) order.
"""

from __future__ import annotations

import itertools
import math
import os
import stat
from dataclasses import dataclass, field

import numpy as np

from pyliggghts.engine.state import Domain, ParticleState

FOUR_THIRDS_PI = 4.0 * math.pi / 3.0

_HEADER_KEYS = ("atoms", "atom types", "xlo xhi", "ylo yhi", "zlo zhi", "xy xz yz", "bonds",
                "angles", "dihedrals", "impropers", "bond types", "angle types", "dihedral types",
                "improper types", "extra bond per atom", "ellipsoids", "lines", "triangles")
_SECTIONS = ("Atoms", "Velocities", "Masses", "Bonds", "Angles", "Dihedrals", "Impropers",
             "Ellipsoids", "Lines", "Triangles", "Pair Coeffs", "Bond Coeffs")


class DataFileError(Exception):
    """A malformed data file; `line` is the 1-based line number in the file."""

    def __init__(self, message: str, line: int | None = None):
        super().__init__(message)
        self.line = line


def sphere_mass(radius: float, density: float) -> float:
    """m = (((4π/3)·r)·r)·r·ρ, or ρ for a point particle (r = 0)."""
    if radius == 0.0:
        return density
    return FOUR_THIRDS_PI * radius * radius * radius * density


def sphere_density(radius: float, mass: float) -> float:
    if radius == 0.0:
        return mass
    return mass / (FOUR_THIRDS_PI * radius * radius * radius)


@dataclass
class DataFile:
    """What a data file holds: header counts, box, and per-atom rows in file order.

    Velocities are kept as rows too (`vel_tag[k]`, `vel[k] = (vx vy vz wx wy wz)`), in file
    order; where a tag repeats, its last row counts.
    """

    natoms: int = 0
    ntypes: int = 0
    lo: np.ndarray = field(default_factory=lambda: np.full(3, -0.5))
    hi: np.ndarray = field(default_factory=lambda: np.full(3, 0.5))
    tag: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    type: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))  # 1-based here
    diameter: np.ndarray = field(default_factory=lambda: np.zeros(0))
    density: np.ndarray = field(default_factory=lambda: np.zeros(0))
    x: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    image: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int32))
    vel_tag: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    vel: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))

    @property
    def n_velocities(self) -> int:
        """How many atoms the Velocities sections name (repeated tags count once)."""
        return int(np.unique(self.vel_tag).size)

    @property
    def velocities(self) -> dict[int, tuple[float, ...]]:
        """tag → (vx, vy, vz, wx, wy, wz), the last row of each tag."""
        return {int(t): tuple(row) for t, row in zip(self.vel_tag.tolist(), self.vel.tolist())}


class NotTextError(DataFileError):
    """The file is not a text data file: `reason` is 'nul', 'gzip', 'too large' or 'empty'."""

    def __init__(self, reason: str, offset: int | None = None):
        super().__init__(reason)
        self.reason = reason
        self.offset = offset


def _strip(line: str) -> str:
    return line.split("#", 1)[0].strip()


# Rows of the numeric sections as numpy parses them in bulk; the integer columns are parsed as
# integers, so '1.0' or an out-of-range value fails there as int() does in the line parser.
_ATOM_ROWS = {
    7: np.dtype([("tag", "<i8"), ("type", "<i4"), ("diameter", "<f8"), ("density", "<f8"),
                 ("x", "<f8", (3,))]),
    10: np.dtype([("tag", "<i8"), ("type", "<i4"), ("diameter", "<f8"), ("density", "<f8"),
                  ("x", "<f8", (3,)), ("image", "<i4", (3,))]),
}
_VELOCITY_ROWS = np.dtype([("tag", "<i8"), ("vel", "<f8", (6,))])
_CHUNK = 4096  # lines per bulk parse: big enough to amortise the call, small enough to stay lean
# Bytes that Python's str.splitlines() or str.strip() treat specially but a binary line
# iterator does not: a file holding any of them, a lone '\r' (an old Mac line end) or any
# non-ASCII byte is decoded whole and read the slow way.
_UNPLAIN = (b"\x00", b"\x0b", b"\x0c", b"\x1c", b"\x1d", b"\x1e", b"\x1f")


def parse_data(text: str) -> DataFile:
    """Parse the text of a data file (granular/sphere atom lines)."""
    return _parse(iter(text.splitlines()), len(text))


# A data file with non-ASCII bytes is decoded whole: beyond this size it is refused rather than
# read into memory (/dev/urandom, a huge file with a stray byte).
MAX_DECODED_BYTES = 256 << 20
_GZIP_MAGIC = b"\x1f\x8b"


def read_data_file(path) -> DataFile:
    """Read a data file from disk without holding its text in memory.

    Plain ASCII files (the normal case) are streamed as binary lines, with the Atoms and
    Velocities rows parsed by numpy in chunks; anything else (up to `MAX_DECODED_BYTES`) is
    decoded whole and parsed like `parse_data`, so both give the same numbers, line numbers and
    errors. A NUL byte stops the reading at once, so `/dev/zero` fails fast. Raises `OSError`,
    `NotTextError` (binary, NUL bytes, gzip, too large, empty) or `DataFileError`.
    """
    with open(path, "rb") as fh:
        if fh.read(2) == _GZIP_MAGIC:
            raise NotTextError("gzip")  # LIGGGHTS 3.8 cannot open gzipped data files either
        fh.seek(0)
        if _is_plain(fh):
            fh.seek(0)
            st = os.fstat(fh.fileno())
            size = st.st_size if stat.S_ISREG(st.st_mode) else _MAX_ATOMS * _MIN_ROW_BYTES
            return _parse(fh, size)  # '\n' and '\r\n' end lines here as in str.splitlines()
        fh.seek(0)
        raw = _read_capped(fh)
        return _parse(iter(_decode(raw).splitlines()), len(raw))


def _read_capped(fh) -> bytes:
    """The whole file, read in pieces: NotTextError at the first NUL byte or past the cap."""
    parts, total = [], 0
    while chunk := fh.read(1 << 20):
        if b"\x00" in chunk:
            raise NotTextError("nul")
        total += len(chunk)
        if total > MAX_DECODED_BYTES:
            raise NotTextError("too large")
        parts.append(chunk)
    return b"".join(parts)


def _is_plain(fh) -> bool:
    """True for a non-blank, all-ASCII file free of the bytes in `_UNPLAIN` and of lone '\r'."""
    blank = True
    while chunk := fh.read(1 << 20):
        if chunk.endswith(b"\r"):
            chunk += fh.read(1)  # its '\n', if any
        if b"\x00" in chunk:
            raise NotTextError("nul")
        if (not chunk.isascii() or any(b in chunk for b in _UNPLAIN)  # memchr scans
                or b"\r" in chunk and chunk.count(b"\r") != chunk.count(b"\r\n")):
            return False
        blank = blank and chunk.isspace()
    return not blank


def _decode(raw: bytes) -> str:
    """UTF-8, else latin-1 (as decks are read): a comment may hold any byte but NUL."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    if "\x00" in text:
        raise NotTextError("nul")
    if not text.strip():
        raise NotTextError("empty")
    return text


def _text(line: str | bytes) -> str:
    return line.decode("ascii") if isinstance(line, bytes) else line  # bytes only from plain files


def _blank(line: str | bytes) -> bool:
    line = _text(line)
    return not line or line.isspace() or ("#" in line and not _strip(line))


# the shortest Atoms or Velocities line: seven one-character values, six blanks and a line end
_MIN_ROW_BYTES = 14
_MAX_ATOMS = 2**31 - 1  # LIGGGHTS counts local atoms in a 32-bit int


def _parse(lines, size: int) -> DataFile:
    """The data file whose lines (str or ASCII bytes, with or without their line ends)
    `lines` yields; `size` is the file's length, which bounds the atoms it can hold."""
    lines = iter(lines)
    data = DataFile()
    lineno = 1 if next(lines, None) is not None else 0  # the first line is always skipped
    line = None
    for line in lines:
        lineno += 1
        line = _text(line)
        body = _strip(line)
        if not body:
            line = None
            continue
        key = next((k for k in sorted(_HEADER_KEYS, key=len, reverse=True) if body.endswith(k)), None)
        if key is None:
            break  # the first section name
        words = body[: -len(key)].split()
        try:
            if key == "atoms":
                data.natoms = int(words[0])
                _check_atom_count(data.natoms, size, lineno)
            elif key == "atom types":
                data.ntypes = int(words[0])
            elif key in ("xlo xhi", "ylo yhi", "zlo zhi"):
                k = "xyz".index(key[0])
                data.lo[k], data.hi[k] = float(words[0]), float(words[1])
            elif key == "xy xz yz":
                if any(float(w) != 0.0 for w in words[:3]):
                    raise DataFileError("triclinic boxes are not supported", lineno)
        except (ValueError, IndexError):
            raise DataFileError(f"invalid header line '{line.strip()}'", lineno) from None
        line = None
    atoms_seen = False
    velocity_parts = []
    while line is not None:
        name = _strip(_text(line))
        if name:
            if name not in _SECTIONS:
                raise DataFileError(f"unknown section '{name}' in data file", lineno)
            count = data.natoms if name in ("Atoms", "Velocities") else data.ntypes if name == "Masses" else None
            if count is None:
                raise DataFileError(f"section '{name}' is not supported for atom_style granular", lineno)
            end_line = lineno + 1  # running out of rows is reported here at the earliest
            if next(lines, None) is not None:  # the line after a section name is skipped
                lineno += 1
            if name == "Atoms":
                _allocate_atoms(data, count)
                atoms_seen = True
            elif name == "Velocities":
                velocity_parts.append((np.zeros(count, np.int64), np.zeros((count, 6))))
            done = 0
            for chunk, rows in _chunks(lines, count):
                if name == "Atoms":
                    _atom_rows(data, done, chunk, rows, lineno + 1)
                elif name == "Velocities":
                    _velocity_rows(*velocity_parts[-1], done, chunk, rows, lineno + 1)
                lineno += len(chunk)
                done += rows
            if done < count:
                raise DataFileError(f"unexpected end of data file in section '{name}'",
                                    max(lineno, end_line))
        line = next(lines, None)
        if line is not None:
            lineno += 1
    if not atoms_seen:
        _allocate_atoms(data, 0)
    if velocity_parts:
        data.vel_tag = np.concatenate([t for t, _ in velocity_parts])
        data.vel = np.concatenate([v for _, v in velocity_parts])
    return data


def _check_atom_count(natoms: int, size: int, lineno: int) -> None:
    """Refuse a count no file of this size can hold before anything is allocated for it."""
    if natoms < 0:
        raise DataFileError(f"invalid atom count {natoms} in the header", lineno)
    if natoms > _MAX_ATOMS:
        raise DataFileError(f"Per-processor system is too big: the header declares {natoms} atoms "
                            f"(at most {_MAX_ATOMS})", lineno)
    if natoms * _MIN_ROW_BYTES > size:
        raise DataFileError(f"the header declares {natoms} atoms, more than a file of {size} bytes can "
                            f"hold (an Atoms line takes at least {_MIN_ROW_BYTES} bytes): truncated "
                            f"or a wrong count?", lineno)


def _chunks(lines, count: int):
    """Consume the next `count` non-blank lines of `lines` (and the blank ones among them) in
    chunks of at most `_CHUNK` lines: yields (the chunk's lines, how many are non-blank).
    Never reads past the last row, so the caller's iterator goes on after the section."""
    while count > 0:
        chunk = list(itertools.islice(lines, min(count, _CHUNK)))
        if not chunk:
            return
        # blank lines are rare: count them with C-level loops, line by line only with a '#'
        empty = chunk[0][:0]  # '' or b''
        blank = sum(map(type(empty).isspace, chunk)) + chunk.count(empty)
        if ("#" if isinstance(empty, str) else b"#") in empty.join(chunk):
            blank = sum(map(_blank, chunk))
        rows = len(chunk) - blank
        yield chunk, rows
        count -= rows


def _bulk(chunk: list[str], rows: int, dtype: np.dtype) -> np.ndarray | None:
    """The chunk's rows parsed by numpy, or None where the line parser must decide."""
    try:
        parsed = np.loadtxt(chunk, dtype=dtype, comments="#", ndmin=1, encoding="latin1")
    except (ValueError, OverflowError, TypeError):
        return None
    return parsed if len(parsed) == rows else None


def _atom_rows(data: DataFile, k: int, chunk: list[str], rows: int, first: int) -> None:
    """Atoms k, k+1, ... from a chunk of Atoms lines, the first of which is line `first`."""
    if rows == 0:
        return
    head = next(line for line in chunk if not _blank(line))
    dtype = _ATOM_ROWS.get(len(_strip(_text(head)).split()))
    parsed = _bulk(chunk, rows, dtype) if dtype is not None else None
    if parsed is not None and _valid_atoms(parsed, data.ntypes):
        sl = slice(k, k + rows)
        data.tag[sl] = parsed["tag"]
        data.type[sl] = parsed["type"]
        data.diameter[sl] = parsed["diameter"]
        data.density[sl] = parsed["density"]
        data.x[sl] = parsed["x"]
        if "image" in dtype.names:
            data.image[sl] = parsed["image"]
        return
    for line_no, line in enumerate(chunk, first):  # finds and reports the first bad line
        if not _blank(line):
            _fill_atom(data, k, _strip(_text(line)).split(), line_no)
            k += 1


def _valid_atoms(parsed: np.ndarray, ntypes: int) -> bool:
    """The checks of `_fill_atom`, for a whole chunk at once (NaN passes them, as in LIGGGHTS)."""
    return bool(((parsed["type"] >= 1) & (parsed["type"] <= ntypes) & (parsed["tag"] >= 1)
                 & ~(parsed["diameter"] < 0.0) & ~(parsed["density"] <= 0.0)).all())


def _velocity_rows(tags: np.ndarray, vel: np.ndarray, k: int, chunk: list[str], rows: int,
                   first: int) -> None:
    if rows == 0:
        return
    parsed = _bulk(chunk, rows, _VELOCITY_ROWS)
    if parsed is not None:
        tags[k: k + rows] = parsed["tag"]
        vel[k: k + rows] = parsed["vel"]
        return
    for line_no, line in enumerate(chunk, first):
        if _blank(line):
            continue
        words = _strip(_text(line)).split()
        if len(words) != 7:
            raise DataFileError("a Velocities line needs 'id vx vy vz wx wy wz'", line_no)
        tag = int(words[0])
        if not -2**63 <= tag < 2**63:
            raise DataFileError(f"atom ID {tag} in a Velocities line is out of range", line_no)
        tags[k] = tag
        vel[k] = [float(v) for v in words[1:]]
        k += 1


def _allocate_atoms(data: DataFile, n: int) -> None:
    data.tag = np.zeros(n, np.int64)
    data.type = np.zeros(n, np.int32)
    data.diameter = np.zeros(n)
    data.density = np.zeros(n)
    data.x = np.zeros((n, 3))
    data.image = np.zeros((n, 3), np.int32)


def _fill_atom(data: DataFile, k: int, words: list[str], line: int) -> None:
    """Atom k from one Atoms line: id type diameter density x y z [ix iy iz]."""
    if len(words) not in (7, 10):
        raise DataFileError("an Atoms line needs 'id type diameter density x y z [ix iy iz]' "
                            f"(granular), got {len(words)} values", line)
    try:
        data.tag[k] = int(words[0])
        data.type[k] = int(words[1])
        data.diameter[k] = float(words[2])
        data.density[k] = float(words[3])
        data.x[k] = [float(w) for w in words[4:7]]
        if len(words) == 10:
            data.image[k] = [int(w) for w in words[7:10]]
    except ValueError:
        raise DataFileError("non-numeric value in an Atoms line", line) from None
    if data.tag[k] < 1:
        raise DataFileError(f"Invalid atom ID {data.tag[k]} in Atoms section of data file "
                            f"(atom IDs start at 1)", line)
    if not 1 <= data.type[k] <= data.ntypes:
        raise DataFileError(f"Invalid atom type {data.type[k]} in Atoms section of data file "
                            f"(there are {data.ntypes} atom types)", line)
    if data.diameter[k] < 0.0:
        raise DataFileError(f"Invalid radius in Atoms section of data file: diameter "
                            f"{data.diameter[k]:g} is negative", line)
    if data.density[k] <= 0.0:
        raise DataFileError(f"Invalid density in Atoms section of data file: density "
                            f"{data.density[k]:g} is not positive", line)


def append_atoms(state: ParticleState, domain: Domain, data: DataFile) -> int:
    """Add the data file's atoms to `state` in file order; returns how many were added.

    Periodic coordinates are remapped into the box (image flags adjusted). An atom outside a
    non-periodic box or at NaN is an error, as in LIGGGHTS ("Did not assign all atoms
    correctly"), and so is a Velocities row for an ID the Atoms section does not have; the
    state is left untouched then.
    All atoms go in at once, written straight into the state's arrays, with the arithmetic of
    LAMMPS's per-atom remap: one box length added (or subtracted) at a time, then
    x = max(x, lo).
    """
    _check_wrappable(domain, data)
    _check_assignable(domain, data)
    _check_velocity_ids(data)
    n = len(data.tag)
    sl = state.append(n, mask=1, exact=True)
    arrays = {k: a[sl] for k, a in state.arrays.items()}  # views of the new atoms
    x, image = arrays["x"], arrays["image"]
    x[:] = data.x
    image[:] = data.image
    for d in range(3):
        if domain.boundary[d][0] == "p":
            _remap(x[:, d], image[:, d], domain.lo[d], domain.hi[d])
    arrays["tag"][:] = data.tag
    np.subtract(data.type, 1, out=arrays["type"])
    radius, rmass, density = arrays["radius"], arrays["rmass"], arrays["density"]
    np.multiply(0.5, data.diameter, out=radius)
    density[:] = data.density
    np.multiply(FOUR_THIRDS_PI, radius, out=rmass)  # (((4π/3)·r)·r)·r·ρ, in that order
    rmass *= radius
    rmass *= radius
    rmass *= density
    np.copyto(rmass, density, where=radius == 0.0)
    _fill_velocities(data, arrays["tag"], arrays["v"], arrays["omega"])
    return n


def _check_assignable(domain: Domain, data: DataFile) -> None:
    """Every atom at a finite position, inside the box along its non-periodic axes."""
    with np.errstate(invalid="ignore"):
        keep = np.isfinite(data.x).all(axis=1)
        for d in range(3):
            if domain.boundary[d][0] != "p":
                keep &= (domain.lo[d] <= data.x[:, d]) & (data.x[:, d] < domain.hi[d])
    if keep.all():
        return
    k = int(np.flatnonzero(~keep)[0])
    where = " ".join(repr(float(c)) for c in data.x[k])
    raise DataFileError(f"Did not assign all atoms correctly: {int((~keep).sum())} of {len(keep)} atoms "
                        f"lie outside the box or at NaN, the first is atom {int(data.tag[k])} at ({where}); "
                        f"box ({' '.join('%g' % v for v in domain.lo)}) to "
                        f"({' '.join('%g' % v for v in domain.hi)})")


def _check_velocity_ids(data: DataFile) -> None:
    unknown = np.setdiff1d(data.vel_tag, data.tag)
    if unknown.size:
        raise DataFileError(f"Invalid atom ID in Velocities section of data file: atom {int(unknown[0])} "
                            f"is not in the Atoms section ({unknown.size} such IDs)")


_MAX_WRAPS = 1e6  # box lengths; LAMMPS would loop (forever for inf), we refuse


def _check_wrappable(domain: Domain, data: DataFile) -> None:
    """Refuse periodic coordinates that cannot be wrapped one box length at a time."""
    for d in range(3):
        if domain.boundary[d][0] != "p" or len(data.x) == 0:
            continue
        lo, hi = domain.lo[d], domain.hi[d]
        with np.errstate(invalid="ignore", over="ignore"):
            lengths = np.abs(data.x[:, d] - 0.5 * (lo + hi)) / (hi - lo)
        bad = np.flatnonzero(np.isinf(lengths) | (lengths > _MAX_WRAPS))
        if bad.size:
            k = bad[0]
            raise DataFileError(f"atom {int(data.tag[k])} has {'xyz'[d]} = {float(data.x[k, d])!r}, too far outside the "
                                f"periodic box to wrap (more than {_MAX_WRAPS:g} box lengths)")


def _remap(xd: np.ndarray, imd: np.ndarray, lo: float, hi: float) -> None:
    """Wrap one periodic coordinate into [lo, hi) in place, counting images: a few passes
    over the atoms still outside, then one by one for far-away stragglers."""
    length = hi - lo
    below = np.flatnonzero(xd < lo)
    for _ in range(8):
        if not below.size:
            break
        xd[below] += length
        imd[below] -= 1
        below = below[xd[below] < lo]
    for i in below.tolist():
        x, image = float(xd[i]), int(imd[i])
        while x < lo:
            x += length
            image -= 1
        xd[i], imd[i] = x, image
    above = np.flatnonzero(xd >= hi)
    for _ in range(8):
        if not above.size:
            break
        xd[above] -= length
        imd[above] += 1
        above = above[xd[above] >= hi]
    for i in above.tolist():
        x, image = float(xd[i]), int(imd[i])
        while x >= hi:
            x -= length
            image += 1
        xd[i], imd[i] = x, image
    np.copyto(xd, lo, where=lo > xd)


def _fill_velocities(data: DataFile, tag: np.ndarray, v: np.ndarray, omega: np.ndarray) -> None:
    """(v, ω) of the atoms with these tags: the last Velocities row of each tag (atoms
    without one keep their zeros)."""
    if len(data.vel_tag) == 0:
        return
    if len(data.vel_tag) == len(tag) and np.array_equal(data.vel_tag, tag) and _unique(tag):
        v[:] = data.vel[:, :3]  # the usual file: one row per atom, in atom order
        omega[:] = data.vel[:, 3:]
        return
    known, first_reversed = np.unique(data.vel_tag[::-1], return_index=True)
    rows = len(data.vel_tag) - 1 - first_reversed  # each known tag's last row
    at = np.minimum(np.searchsorted(known, tag), len(known) - 1)
    found = np.flatnonzero(known[at] == tag)
    src = rows[at[found]]
    v[found] = data.vel[src, :3]
    omega[found] = data.vel[src, 3:]


def _unique(tag: np.ndarray) -> bool:
    ordered = np.sort(tag)
    return bool((ordered[1:] != ordered[:-1]).all())


def data_text(state: ParticleState, domain: Domain, n_types: int, step: int, version: str) -> str:
    """The text `write_data` produces for the current state."""
    out = [f"LAMMPS data file via write_data, version {version}, timestep = {step}\n", "\n",
           f"{state.n} atoms\n", f"{n_types} atom types\n", "\n"]
    for k, name in enumerate(("xlo xhi", "ylo yhi", "zlo zhi")):
        out.append("%.16e %.16e %s\n" % (domain.lo[k], domain.hi[k], name))
    out.append("\nAtoms\n\n")
    tag, typ, r, m, x, im = (a.tolist() for a in (state.tag, state.type, state.radius, state.rmass,
                                                   state.x, state.image))
    for i in range(state.n):
        out.append("%d %d %.16e %.16e %.16e %.16e %.16e %d %d %d\n" % (
            tag[i], typ[i] + 1, 2.0 * r[i], sphere_density(r[i], m[i]), x[i][0], x[i][1], x[i][2],
            im[i][0], im[i][1], im[i][2]))
    out.append("\nVelocities\n\n")
    v, w = state.v.tolist(), state.omega.tolist()
    for i in range(state.n):
        out.append("%d %.16e %.16e %.16e %.16e %.16e %.16e\n" % (tag[i], *v[i], *w[i]))
    return "".join(out)
