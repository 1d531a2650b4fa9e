"""LIGGGHTS 3.8's binary restart files (`write_restart`, `restart N`), read without the program.

    is_liggghts_restart(path) -> bool
    read_liggghts_restart(path) -> LiggghtsRestart        raises LiggghtsRestartError

The layout is LAMMPS's (2013) one, in the writer's byte order (little-endian here), no magic
number: the file opens with the version entry (code 0, a length, "Version LIGGGHTS-...").

    header     (int code, value)* until code −1; value int32, int64 (step, counts), float64
               (box, special bonds) or a string (int32 length with the NUL, bytes)
    groups     int32 ngroup, then per slot a string (length 0 = a deleted group) until
               ngroup names were seen; slot k is mask bit k
    types      (int code 0 = mass, float64[ntypes])* until −1
    force      (int code 0 = pair, string style, the style's own data)* until −1; pair gran
               writes its contact model's int64 hash and int32 setflag[i][j] for i <= j
    fixes      int32 count, (string id, string style, int32 nbytes, bytes)* : global state;
               int32 count, (string id, string style, int32 maxsize)* : per-atom data
    atoms      per writing process: int32 n, float64[n] holding one record per atom:
               count, x, y, z, tag, type, mask, image (integers as the bits of an int64),
               vx, vy, vz, radius, rmass, density, ωx, ωy, ωz, then for each per-atom fix
               its own record (count, values) in the order of the per-atom list

Every size is checked against what is left in the file before anything is allocated, so a
truncated or edited file is one LiggghtsRestartError line naming the file and the part.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np

# header codes of LAMMPS's write_restart (the numbers are the file format)
_VERSION, _UNITS, _NTIMESTEP, _ATOM_STYLE = 0, 4, 5, 22
_INT64_CODES = {5, 23, 25, 28, 31, 34}  # step, natoms, nbonds, nangles, ndihedrals, nimpropers
_FLOAT_CODES = set(range(37, 52))  # box bounds, special_lj/coul, xy xz yz
_STRING_CODES = {_VERSION, _UNITS, _ATOM_STYLE}
_LAST_CODE = 51
_BOUNDARY = {0: "p", 1: "f", 2: "s", 3: "m"}
_ATOM_FIELDS = 17  # count + the 16 values of atom_style granular (sphere)
_MAX_STRING = 4096
_MAX_GROUPS = 32
_MAX_TYPES = 1 << 20
_IMGMASK, _IMGBITS, _IMGMAX = 1023, 10, 512


class LiggghtsRestartError(Exception):
    """A LIGGGHTS restart file that cannot be read (one line: file and what is wrong)."""


@dataclass(frozen=True)
class FixRecord:
    """One fix's global state: its id, style and the bytes it wrote (as float64 when they fit)."""

    id: str
    style: str
    raw: bytes

    @property
    def values(self) -> np.ndarray:
        return np.frombuffer(self.raw[: len(self.raw) // 8 * 8], "<f8").copy()


@dataclass
class PerAtomFix:
    """One fix's per-atom data: atom k's values are values[start[k]:start[k + 1]] (file order,
    without the record's own count)."""

    id: str
    style: str
    maxsize: int
    start: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))
    values: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def of_atom(self, k: int) -> np.ndarray:
        return self.values[self.start[k]: self.start[k + 1]]


@dataclass
class LiggghtsRestart:
    """What a LIGGGHTS 3.8 restart file holds. Atoms in file order (the writer's local order);
    types, tags, masks and image flags as LIGGGHTS numbers them (types from 1)."""

    path: str
    version: str
    units: str
    step: int
    dimension: int
    nprocs: int
    newton_pair: int
    boundary: tuple[tuple[str, str], tuple[str, str], tuple[str, str]]
    atom_style: str
    natoms: int
    ntypes: int
    lo: np.ndarray
    hi: np.ndarray
    groups: list[str | None]  # slot k: the group of mask bit k (None: deleted)
    masses: np.ndarray | None
    pair_style: str | None
    pair_hash: int | None
    global_fixes: list[FixRecord]
    peratom_fixes: list[PerAtomFix]
    x: np.ndarray
    tag: np.ndarray
    type: np.ndarray
    mask: np.ndarray
    image: np.ndarray  # int32[n, 3]
    v: np.ndarray
    radius: np.ndarray
    rmass: np.ndarray
    density: np.ndarray
    omega: np.ndarray

    def global_fix(self, fix_id: str, style: str) -> FixRecord | None:
        return next((f for f in self.global_fixes if f.id == fix_id and f.style == style), None)

    def peratom_fix(self, fix_id: str, style: str) -> PerAtomFix | None:
        return next((f for f in self.peratom_fixes if f.id == fix_id and f.style == style), None)


def is_liggghts_restart(path: str) -> bool:
    """True when the file opens like a LIGGGHTS (LAMMPS 2013) restart: code 0, a length, "Version "."""
    try:
        with open(path, "rb") as f:
            head = f.read(16)
    except OSError:
        return False
    return len(head) >= 16 and head[:4] == b"\0\0\0\0" and head[8:16] == b"Version "


class _Reader:
    def __init__(self, path: str, data: bytes):
        self.path, self.data, self.pos = path, data, 0
        self.part = "header"

    def fail(self, what: str):
        raise LiggghtsRestartError(f"LIGGGHTS restart file {self.path}: {what} (in the {self.part}, "
                                   f"byte {self.pos})")

    def need(self, nbytes: int, what: str) -> None:
        if nbytes < 0 or self.pos + nbytes > len(self.data):
            self.fail(f"truncated: {what} needs {nbytes} bytes, {len(self.data) - self.pos} left")

    def i32(self, what: str) -> int:
        self.need(4, what)
        value = struct.unpack_from("<i", self.data, self.pos)[0]
        self.pos += 4
        return value

    def i64(self, what: str) -> int:
        self.need(8, what)
        value = struct.unpack_from("<q", self.data, self.pos)[0]
        self.pos += 8
        return value

    def f64(self, what: str) -> float:
        self.need(8, what)
        value = struct.unpack_from("<d", self.data, self.pos)[0]
        self.pos += 8
        return value

    def doubles(self, count: int, what: str) -> np.ndarray:
        if count < 0:
            self.fail(f"negative size {count} of {what}")
        self.need(8 * count, what)
        values = np.frombuffer(self.data, "<f8", count, self.pos).copy()
        self.pos += 8 * count
        return values

    def string(self, what: str, *, empty: bool = False) -> str | None:
        n = self.i32(f"the length of {what}")
        if n == 0 and empty:
            return None
        if not 1 <= n <= _MAX_STRING:
            self.fail(f"bad length {n} of {what}")
        self.need(n, what)
        raw = self.data[self.pos: self.pos + n]
        self.pos += n
        if raw[-1:] != b"\0":
            self.fail(f"{what} does not end with a NUL")
        try:
            return raw[:-1].decode("ascii")
        except UnicodeDecodeError:
            self.fail(f"{what} is not ASCII text")


def _header(r: _Reader) -> dict[int, object]:
    values: dict[int, object] = {}
    code = r.i32("a header code")
    if code != _VERSION:
        r.fail("not a LIGGGHTS restart file (it must open with the version entry)")
    while code != -1:
        if not 0 <= code <= _LAST_CODE:
            r.fail(f"unknown header code {code}")
        if code in _STRING_CODES:
            values[code] = r.string(f"header entry {code}")
        elif code in _INT64_CODES:
            values[code] = r.i64(f"header entry {code}")
        elif code in _FLOAT_CODES:
            values[code] = r.f64(f"header entry {code}")
        else:
            values[code] = r.i32(f"header entry {code}")
        code = r.i32("a header code")
    return values


def _groups(r: _Reader) -> list[str | None]:
    r.part = "groups"
    ngroup = r.i32("the group count")
    if not 0 <= ngroup <= _MAX_GROUPS:
        r.fail(f"bad group count {ngroup}")
    slots: list[str | None] = []
    while sum(name is not None for name in slots) < ngroup:
        if len(slots) == _MAX_GROUPS:
            r.fail(f"fewer than {ngroup} group names in {_MAX_GROUPS} slots")
        slots.append(r.string("a group name", empty=True))
    return slots


def _atoms(r: _Reader, nprocs: int, natoms: int, peratom: list[PerAtomFix]) -> dict[str, np.ndarray]:
    r.part = "atoms"
    chunks = []
    for _ in range(nprocs):
        n = r.i32("an atom chunk size")
        chunks.append(r.doubles(n, "an atom chunk"))
    if r.pos != len(r.data):
        r.fail(f"{len(r.data) - r.pos} bytes after the last atom chunk")
    buf = np.concatenate(chunks) if chunks else np.zeros(0)
    starts = []
    m, total = 0, len(buf)
    while m < total:
        count = buf[m]
        if not (np.isfinite(count) and _ATOM_FIELDS <= count <= total - m and count == int(count)):
            r.fail(f"atom record {len(starts) + 1} has a bad size {count!r}")
        starts.append(m)
        m += int(count)
    if len(starts) != natoms:
        r.fail(f"the header says {natoms} atoms, the file holds {len(starts)}")
    idx = np.asarray(starts, np.int64)
    col = lambda k: buf[idx + k]  # noqa: E731
    bits = lambda k: buf[idx + k].view(np.int64)  # noqa: E731  integers stored as int64 bits
    image = bits(7)
    atoms = {
        "x": np.stack([col(1), col(2), col(3)], axis=1),
        "tag": bits(4).copy(), "type": bits(5).astype(np.int64), "mask": bits(6).astype(np.int64),
        "image": np.stack([(image & _IMGMASK) - _IMGMAX, (image >> _IMGBITS & _IMGMASK) - _IMGMAX,
                           (image >> 2 * _IMGBITS) - _IMGMAX], axis=1).astype(np.int32),
        "v": np.stack([col(8), col(9), col(10)], axis=1),
        "radius": col(11), "rmass": col(12), "density": col(13),
        "omega": np.stack([col(14), col(15), col(16)], axis=1),
    }
    _peratom_values(r, buf, idx, peratom)
    return atoms


def _peratom_values(r: _Reader, buf: np.ndarray, idx: np.ndarray, peratom: list[PerAtomFix]) -> None:
    """Split each atom's extra values into the per-atom fixes' records."""
    n = len(idx)
    lengths = np.zeros((len(peratom), n), np.int64)
    offsets = np.zeros((len(peratom), n), np.int64)
    for k, start in enumerate(idx):
        end = start + int(buf[start])
        m = start + _ATOM_FIELDS
        for f, fix in enumerate(peratom):
            count = buf[m] if m < end else np.nan
            if not (np.isfinite(count) and 1 <= count <= min(end - m, fix.maxsize) and count == int(count)):
                r.fail(f"atom record {k + 1}: bad size {count!r} of fix {fix.id}'s data")
            offsets[f, k], lengths[f, k] = m + 1, int(count) - 1
            m += int(count)
        if m != end:
            r.fail(f"atom record {k + 1}: {end - m} values beyond its fixes' data")
    for f, fix in enumerate(peratom):
        fix.start = np.concatenate([[0], np.cumsum(lengths[f])])
        take = np.concatenate([np.arange(o, o + ln) for o, ln in zip(offsets[f], lengths[f])]) if n else \
            np.zeros(0, np.int64)
        fix.values = buf[take.astype(np.int64)]


def _check_atoms(r: _Reader, atoms: dict, ntypes: int, lo: np.ndarray, hi: np.ndarray) -> None:
    if not len(atoms["tag"]):
        return
    if not (1 <= atoms["type"].min() and atoms["type"].max() <= ntypes):
        r.fail(f"an atom type outside 1..{ntypes}")
    ids, counts = np.unique(atoms["tag"], return_counts=True)
    if ids[0] < 0 or counts.max() > 1:  # the contact histories are keyed by atom ID
        r.fail(f"atom ID {int(ids[0] if ids[0] < 0 else ids[counts > 1][0])} is negative or repeated")
    with np.errstate(invalid="ignore"):  # one process owns [lo, hi) of the box
        outside = int((~((atoms["x"] >= lo) & (atoms["x"] < hi)).all(axis=1)).sum())
    if outside:
        r.fail(f"Did not assign all atoms correctly: {outside} atoms are outside the box or at NaN")


def read_liggghts_restart(path: str) -> LiggghtsRestart:
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as exc:
        raise LiggghtsRestartError(f"Cannot open restart file {path}: {exc.strerror}") from None
    r = _Reader(path, data)
    if len(data) >= 8 and data[:4] == b"\0\0\0\0" and struct.unpack_from(">i", data, 4)[0] in range(1, _MAX_STRING):
        r.fail("written with the other byte order (big-endian); convert it where it was written")
    h = _header(r)
    for code, name in ((1, "smallint"), (2, "tagint")):
        if h.get(code, 4) != 4:
            r.fail(f"{name} of {h[code]} bytes (LIGGGHTS 3.8 uses 4)")
    if h.get(3, 8) != 8:
        r.fail(f"bigint of {h[3]} bytes (LIGGGHTS 3.8 uses 8)")
    if h.get(4) is None or h.get(22) is None or 23 not in h or 24 not in h:
        r.fail("the header lacks units, atom style or atom counts")
    natoms, ntypes = int(h[23]), int(h[24])
    if not 0 <= natoms <= len(data) // (8 * _ATOM_FIELDS):
        r.fail(f"bad atom count {natoms}")
    if not 1 <= ntypes <= _MAX_TYPES:
        r.fail(f"bad atom type count {ntypes}")
    nprocs = int(h.get(7, 1))
    if not 1 <= nprocs <= len(data) // 4:
        r.fail(f"bad process count {nprocs}")
    if any(h.get(c, 0) for c in (25, 28, 31, 34)):
        r.fail("bonds, angles, dihedrals or impropers are not granular data")
    boundary = []
    for axis in range(3):
        pair = []
        for side in range(2):
            code = h.get(16 + 2 * axis + side, 0)
            if code not in _BOUNDARY:
                r.fail(f"bad boundary code {code}")
            pair.append(_BOUNDARY[code])
        boundary.append(tuple(pair))
    lo = np.array([h.get(37, 0.0), h.get(39, 0.0), h.get(41, 0.0)])
    hi = np.array([h.get(38, 0.0), h.get(40, 0.0), h.get(42, 0.0)])
    if not (np.isfinite(lo).all() and np.isfinite(hi).all() and (hi > lo).all()):
        r.fail("the box bounds must be finite with lo < hi")
    groups = _groups(r)
    r.part = "type arrays"
    masses = None
    code = r.i32("a type-array code")
    while code != -1:
        if code != 0:
            r.fail(f"unknown type-array code {code}")
        masses = r.doubles(ntypes, "the masses")
        code = r.i32("a type-array code")
    r.part = "force field"
    pair_style = pair_hash = None
    code = r.i32("a force-field code")
    while code != -1:
        if code != 0:
            r.fail(f"force-field section {code} (bonds and the like) is not granular")
        pair_style = r.string("the pair style")
        if pair_style != "gran":
            r.fail(f"pair style '{pair_style}' (pyliggghts reads pair style gran)")
        pair_hash = r.i64("the contact model's hash")
        r.need(4 * (ntypes * (ntypes + 1) // 2), "the pair coefficients' flags")
        r.pos += 4 * (ntypes * (ntypes + 1) // 2)
        code = r.i32("a force-field code")
    r.part = "fixes"
    count = r.i32("the count of fixes with global state")
    if not 0 <= count <= len(data) // 12:
        r.fail(f"bad count {count} of fixes with global state")
    global_fixes = []
    for _ in range(count):
        fid, style = r.string("a fix id"), r.string("a fix style")
        nbytes = r.i32(f"the size of fix {fid}'s state")
        r.need(nbytes, f"fix {fid}'s state")
        global_fixes.append(FixRecord(fid, style, data[r.pos: r.pos + nbytes]))
        r.pos += nbytes
    count = r.i32("the count of fixes with per-atom data")
    if not 0 <= count <= len(data) // 12:
        r.fail(f"bad count {count} of fixes with per-atom data")
    peratom = []
    for _ in range(count):
        fid, style = r.string("a fix id"), r.string("a fix style")
        maxsize = r.i32(f"fix {fid}'s largest record")
        if maxsize < 1:
            r.fail(f"bad record size {maxsize} of fix {fid}")
        peratom.append(PerAtomFix(fid, style, maxsize))
    atoms = _atoms(r, nprocs, natoms, peratom)
    _check_atoms(r, atoms, ntypes, lo, hi)
    if str(h[22]) not in ("granular", "sphere") or int(h.get(6, 3)) != 3:
        r.fail(f"atom style {h[22]} in {h.get(6, 3)}d (pyliggghts reads granular or sphere in 3d)")
    if groups[:1] != ["all"]:
        r.fail("group slot 0 is not 'all'")
    return LiggghtsRestart(
        path=path, version=str(h[0]), units=str(h[4]), step=int(h.get(5, 0)), dimension=int(h.get(6, 3)),
        nprocs=nprocs, newton_pair=int(h.get(11, 1)), boundary=tuple(boundary), atom_style=str(h[22]),
        natoms=natoms, ntypes=ntypes, lo=lo, hi=hi, groups=groups, masses=masses, pair_style=pair_style,
        pair_hash=pair_hash, global_fixes=global_fixes, peratom_fixes=peratom, **atoms)


# ---- the fixes' state, decoded for the fixes that take it -------------------------------------

@dataclass
class PendingRestart:
    """A file's fix records while the deck defines its fixes again: each is handed out once."""

    data: LiggghtsRestart
    claimed: set = field(default_factory=set)  # (fix id, style, part) handed out

    def take(self, fix_id: str, style: str, part: str):
        """The global ("global") or per-atom ("peratom") record, once; None if there is none."""
        if (fix_id, style, part) in self.claimed:
            return None
        find = self.data.global_fix if part == "global" else self.data.peratom_fix
        record = find(fix_id, style)
        if record is not None:
            self.claimed.add((fix_id, style, part))
        return record


def major_minor(version: str) -> str:
    """"Version LIGGGHTS-PUBLIC 3.8.0, ..." -> "3 8" (what LIGGGHTS prints while reading)."""
    words = version.split(" ")
    parts = words[2].split(".") if len(words) > 2 else []
    if len(parts) >= 3 and parts[0].isdigit() and parts[1].isdigit():
        return f"{int(parts[0])} {int(parts[1])}"
    return "0 0"


def fixed_width_rows(fix: PerAtomFix, width: int) -> np.ndarray | None:
    """float64[natoms, width] of a fix whose every atom holds `width` values (None otherwise)."""
    if not np.all(np.diff(fix.start) == width):
        return None
    return fix.values.reshape(-1, width).copy()


def rows_for_tags(file_tags: np.ndarray, rows: np.ndarray, tags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(hit: bool[len(tags)], the file's rows of the hit tags)."""
    if not len(file_tags):
        return np.zeros(len(tags), bool), rows[:0]
    order = np.argsort(file_tags, kind="stable")
    pos = np.minimum(np.searchsorted(file_tags, tags, sorter=order), len(order) - 1)
    hit = file_tags[order[pos]] == tags
    return hit, rows[order[pos[hit]]]


def contact_history_store(data: LiggghtsRestart, fix: PerAtomFix, width: int):
    """Fix contacthistory's per-atom partner lists (npartner, then per partner its tag and
    `width` values) as the tag-keyed store of engine/history.save_pair_history: (row_start
    over tags, partner tags, values), each atom's partners in the file's order."""
    tags = data.tag
    counts = np.zeros((int(tags.max()) if len(tags) else 0) + 2, np.int64)
    parts = []
    for k in range(len(tags)):
        rec = fix.of_atom(k)
        npartner = int(rec[:1].view(np.int64)[0]) if len(rec) else -1
        if npartner < 0 or len(rec) != 1 + npartner * (width + 1):
            raise LiggghtsRestartError(f"LIGGGHTS restart file {data.path}: atom {int(tags[k])}'s contact history "
                                       f"does not hold {width} values per contact")
        block = rec[1:].reshape(npartner, width + 1)
        parts.append((int(tags[k]), block[:, 0].view(np.int64), block[:, 1:]))
        counts[int(tags[k]) + 1] += npartner
    row_start = np.cumsum(counts)
    fill = row_start[:-1].copy()
    partner = np.empty(int(row_start[-1]), np.int64)
    values = np.empty((int(row_start[-1]), width))
    for tag, partners, rows in parts:
        m = fill[tag]
        partner[m: m + len(partners)], values[m: m + len(partners)] = partners, rows
        fill[tag] += len(partners)
    return row_start, partner, values


def stored_triangles(values: np.ndarray) -> np.ndarray | None:
    """float64[n, 3, 3] of a mesh fix's state (element count, element and mesh record sizes,
    then per element its size and its three nodes first); None if it does not parse."""
    if len(values) < 3:
        return None
    n, size = int(values[0]), int(values[1])
    if n < 0 or size < 9 or n * (size + 1) + 3 > len(values):
        return None
    records = values[3: 3 + n * (size + 1)].reshape(n, size + 1)
    if not np.all(records[:, 0] == size + 1) or not np.array_equal(records[:, 10], np.arange(n)):
        return None  # each element's size, and its ID after the nodes: 0, 1, ... (the file order)
    return records[:, 1:10].reshape(n, 3, 3).copy()


def mesh_contact_slots(data: LiggghtsRestart, nneighs_fix: PerAtomFix, tracker: PerAtomFix, width: int):
    """A mesh wall's contacts (fix property/atom n_neighs_mesh_<mesh>: each atom's listed
    triangles; fix contacthistory/mesh tracker_<mesh>: npartner, then per contact the triangle
    ID and `width` values) as per-atom slots: (nneighs: int32[n], partner: int32[n, c] with −1
    for a free slot, history: float64[n, c, width]); None if a record does not fit."""
    n = data.natoms
    if not np.all(np.diff(nneighs_fix.start) == 1):
        return None
    nneighs = nneighs_fix.values.view(np.int64)
    records, most = [], 1
    for k in range(n):
        rec = tracker.of_atom(k)
        npartner = int(rec[:1].view(np.int64)[0]) if len(rec) else -1
        if npartner < 0 or len(rec) != 1 + npartner * (width + 1):
            return None
        block = rec[1:].reshape(npartner, width + 1)
        records.append((block[:, 0].view(np.int64), block[:, 1:]))
        most = max(most, npartner)
    if n and (nneighs.min() < 0 or nneighs.max() > 1 << 20):
        return None
    columns = max(most, int(nneighs.max()) if n else 1, 1)
    partner = np.full((n, columns), -1, np.int32)
    history = np.zeros((n, columns, width))
    for k, (ids, rows) in enumerate(records):
        partner[k, : len(ids)], history[k, : len(ids)] = ids, rows
    return nneighs.astype(np.int32), partner, history


def _seed(value) -> int | None:
    return int(value) if np.isfinite(value) and 1 <= value < 2147483647 and value == int(value) else None


def insertion_state(style: str, values: np.ndarray) -> dict | None:
    """The generator state (and an insertion fix's counters) a particle template, distribution
    or insertion fix restores: a template keeps process 0's insertion generator (its second
    generator is not restored by LIGGGHTS), a distribution and an insertion fix their one
    generator; None if the values do not fit the style."""
    if style == "particletemplate/sphere":
        nprocs = int(values[0]) if len(values) and np.isfinite(values[0]) else 0
        ok = nprocs >= 1 and len(values) == nprocs + 2
        return {"seed": _seed(values[1])} if ok and _seed(values[1]) else None
    if style == "particledistribution/discrete":
        return {"seed": _seed(values[0])} if len(values) == 1 and _seed(values[0]) else None
    if len(values) != 5 or not _seed(values[0]) or not np.isfinite(values).all():
        return None
    return {"seed": _seed(values[0]), "n_inserted": int(values[1]), "first_step": int(values[2]),
            "next_step": int(values[3]), "mass_inserted": float(values[4])}
