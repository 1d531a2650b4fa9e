"""`read_data` / `write_data` for atom_style granular (= sphere), LIGGGHTS 3.8 layout
(spec deck_conventions §2.6).

Atoms line: `id type diameter density x y z [ix iy iz]`; Velocities line: `id vx vy vz wx wy wz`.
Mass from the file is m = (((4π/3)·r)·r)·r·ρ with r = 0.5·diameter (4π/3 as 4.0·π/3.0),
m = ρ when the diameter is 0. write_data writes density back as m/((4π/3)·r·r·r), every
float with %.16e and the atoms in local (storage) order.
"""

from __future__ import annotations

import math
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
    """What a data file holds: header counts, box, and per-atom rows in file order."""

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
    velocities: dict[int, tuple[float, ...]] = field(default_factory=dict)  # tag → (v, ω)


def _strip(line: str) -> str:
    return line.split("#", 1)[0].strip()


def parse_data(text: str) -> DataFile:
    """Parse the text of a data file (granular/sphere atom lines)."""
    lines = text.splitlines()
    data = DataFile()
    i = 1  # the first line is always skipped
    while i < len(lines):
        body = _strip(lines[i])
        if not body:
            i += 1
            continue
        key = next((k for k in sorted(_HEADER_KEYS, key=len, reverse=True) if body.endswith(k)), None)
        if key is None:
            break
        words = body[: -len(key)].split()
        try:
            if key == "atoms":
                data.natoms = int(words[0])
            elif key == "atom types":
                data.ntypes = int(words[0])
            elif key in ("xlo xhi", "ylo yhi", "zlo zhi"):
                k = "xyz".index(key[0])
                data.lo[k], data.hi[k] = float(words[0]), float(words[1])
            elif key == "xy xz yz":
                if any(float(w) != 0.0 for w in words[:3]):
                    raise DataFileError("triclinic boxes are not supported", i + 1)
        except (ValueError, IndexError):
            raise DataFileError(f"invalid header line '{lines[i].strip()}'", i + 1) from None
        i += 1
    # Atoms lines are parsed straight into arrays: keeping them as word lists cost ~2 kB per
    # atom of peak memory on large data files.
    atoms_seen = False
    while i < len(lines):
        name = _strip(lines[i])
        if not name:
            i += 1
            continue
        if name not in _SECTIONS:
            raise DataFileError(f"unknown section '{name}' in data file", i + 1)
        count = data.natoms if name in ("Atoms", "Velocities") else data.ntypes if name == "Masses" else None
        if count is None:
            raise DataFileError(f"section '{name}' is not supported for atom_style granular", i + 1)
        i += 2  # the line after a section name is skipped
        if name == "Atoms":
            _allocate_atoms(data, count)
            atoms_seen = True
        done = 0
        while done < count:
            if i >= len(lines):
                raise DataFileError(f"unexpected end of data file in section '{name}'", i)
            body = _strip(lines[i])
            i += 1
            if not body:
                continue
            words = body.split()
            if name == "Atoms":
                _fill_atom(data, done, words, i)
            elif name == "Velocities":
                if len(words) != 7:
                    raise DataFileError("a Velocities line needs 'id vx vy vz wx wy wz'", i)
                data.velocities[int(words[0])] = tuple(float(v) for v in words[1:])
            done += 1
    if not atoms_seen:
        _allocate_atoms(data, 0)
    return data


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
    if not 1 <= data.type[k] <= data.ntypes:
        raise DataFileError(f"Invalid atom type {data.type[k]} in Atoms section of data file "
                            f"(there are {data.ntypes} atom types)", line)


def append_atoms(state: ParticleState, domain: Domain, data: DataFile) -> int:
    """Add the data file's atoms to `state` in file order; returns how many were added.

    Periodic coordinates are remapped into the box (image flags adjusted); atoms outside a
    non-periodic box are dropped, as LAMMPS does when it assigns atoms to processors.
    """
    added = 0
    for k in range(len(data.tag)):
        x = data.x[k].copy()
        image = data.image[k].copy()
        keep = True
        for d in range(3):
            lo, hi = domain.lo[d], domain.hi[d]
            if domain.boundary[d][0] == "p":
                length = hi - lo
                while x[d] < lo:
                    x[d] += length
                    image[d] -= 1
                while x[d] >= hi:
                    x[d] -= length
                    image[d] += 1
                x[d] = max(x[d], lo)
            elif not (lo <= x[d] < hi):
                keep = False
        if not keep:
            continue
        radius = 0.5 * data.diameter[k]
        v, w = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        if int(data.tag[k]) in data.velocities:
            vel = data.velocities[int(data.tag[k])]
            v, w = vel[:3], vel[3:]
        state.append(1, tag=data.tag[k], type=data.type[k] - 1, mask=1, x=x, v=v, omega=w,
                     radius=radius, rmass=sphere_mass(radius, data.density[k]),
                     density=data.density[k], image=image)
        added += 1
    return added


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
