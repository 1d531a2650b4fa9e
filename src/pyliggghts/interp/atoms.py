"""Box and atoms: `region`, `create_box`, `lattice`, `create_atoms`, `read_data`, `write_data`,
`set`, `group`, `velocity`, and the group functions of formulas (count(), mass(), xcm(), ...).

LIGGGHTS 3.8 defaults: regions, `create_atoms single` and `velocity` use `units box`; new atoms
have radius 0.5 and density 1; `set diameter|density` recompute the mass as
(((4π/3)·r)·r)·r·ρ.
"""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.deck.commands import Word
from pyliggghts.deck.errors import DeckError, did_you_mean
from pyliggghts.engine.state import Domain
from pyliggghts.geometry import regions as reg
from pyliggghts.geometry.atom_edits import remove_rigid_rotation
from pyliggghts.geometry.lattice import BASIS, Lattice, inside_box
from pyliggghts.geometry.tet_mesh import TetMesh, duplicate_pair, place_points
from pyliggghts.variables import UNKNOWN, VariableError
from pyliggghts.interp.heat import set_property_atom
from pyliggghts.interp.vocabulary import name_problem, style_problem
from pyliggghts.io import data as datafile
from pyliggghts.io import tet_mesh as tetfile
from pyliggghts.output import dump as dumpmod
from pyliggghts.output import log as logout
from pyliggghts.output import thermo as thermomod

from pyliggghts.interp.words import (_box, _choice, _float, _group, _int, _need, _type_range, _word,
                                     _yes_no, handler)


# ---- regions, box, atoms --------------------------------------------------------------

REGION_STYLES = ("block", "cylinder", "sphere", "mesh/tet")


def _bound(sim, word: Word, k: int, side: int) -> float:
    if word.text in ("INF", "EDGE"):
        dom = sim.system.domain
        if word.text == "EDGE" and dom is None:
            raise DeckError.at(word.span, "cannot use EDGE in a region before the box exists")
        if dom is not None:
            return float(dom.lo[k] if side == 0 else dom.hi[k])
        return -reg.BIG if side == 0 else reg.BIG
    return _float(sim, word, "region bound")


@handler("region")
def do_region(sim, cmd):
    rid = _word(cmd, 0, "region ID style args").text
    style = _word(cmd, 1, "region ID style args")
    if style.text == "delete":  # `region ID delete` removes a region (3.8's Domain::delete_region)
        if len(cmd.args) != 2:
            raise DeckError.at(cmd.span, "Illegal region command")
        if rid not in sim.regions:
            raise DeckError.at(cmd.args[0].span, f"Delete region ID does not exist{did_you_mean(rid, sim.regions)}")
        del sim.regions[rid]
        return
    if style.text not in REGION_STYLES:
        raise style_problem("region", style.text, style.span, REGION_STYLES)
    style = style.text
    a = cmd.args
    if style == "mesh/tet":
        # 3.8 reads the options first: units lattice stops it before the file is opened
        side_in, units = _region_options(a[14:])
        if units == "lattice":
            raise DeckError.at(cmd.span, "Lattice scaling not implemented for region mesh/tet, please use "
                                         "'units box'")
        shape, rest = _tet_mesh_shape(sim, cmd, side_in), a[14:]
    elif style == "block":
        _need(cmd, 8, "region ID block xlo xhi ylo yhi zlo zhi")
        lo = tuple(_bound(sim, a[2 + 2 * k], k, 0) for k in range(3))
        hi = tuple(_bound(sim, a[3 + 2 * k], k, 1) for k in range(3))
        shape, rest = reg.Block(lo, hi), a[8:]
        scaled = ("lo", "hi")
    elif style == "cylinder":
        _need(cmd, 8, "region ID cylinder x|y|z c1 c2 radius lo hi")
        axis = "xyz".index(_choice(a[2], ("x", "y", "z"), "cylinder axis"))
        c1, c2 = _float(sim, a[3], "c1"), _float(sim, a[4], "c2")
        radius = _float(sim, a[5], "radius")
        lo, hi = _bound(sim, a[6], axis, 0), _bound(sim, a[7], axis, 1)
        if radius <= 0:
            raise DeckError.at(a[5].span, "Illegal region cylinder command: radius must be > 0")
        shape, rest = reg.Cylinder(axis, c1, c2, radius, lo, hi), a[8:]
    else:
        _need(cmd, 6, "region ID sphere x y z radius")
        centre = tuple(_float(sim, a[2 + k], "centre") for k in range(3))
        shape, rest = reg.Sphere(centre, _float(sim, a[5], "radius")), a[6:]
    side_in, units = _region_options(rest)
    if units == "lattice":
        if sim.lattice is None:
            raise DeckError.at(cmd.span, "region with units lattice needs a lattice command first")
        shape = _scale_shape(shape, sim.lattice.scale)
    sim.regions[rid] = reg.Region(rid, shape, side_in)


def _region_options(rest) -> tuple[bool, str]:
    """(side in, units) from the words after a region's shape arguments."""
    side_in, units = True, "box"
    for k in range(0, len(rest), 2):
        key = _choice(rest[k], ("side", "units", "move", "rotate", "open"), "region keyword")
        if k + 1 >= len(rest):
            raise DeckError.at(rest[k].span, f"region keyword '{key}' needs a value")
        if key == "side":
            side_in = _choice(rest[k + 1], ("in", "out"), "side") == "in"
        elif key == "units":
            units = _choice(rest[k + 1], ("box", "lattice"), "units")
        else:
            raise DeckError.at(rest[k].span, f"region keyword '{key}' is not supported")
    return side_in, units


_TET_USAGE = "region ID mesh/tet file F scale s move dx dy dz rotate ax ay az"


def _tet_mesh_shape(sim, cmd, side_in: bool) -> TetMesh:
    """The tetrahedra of `region ID mesh/tet file F scale s move dx dy dz rotate ax ay az`: the
    file's points moved, scaled, rotated (angles in degrees), all inside the box. For `side in`
    3.8 also builds the surface, which refuses duplicates and an empty or tiny mesh."""
    a = cmd.args
    if len(a) < 14:
        raise DeckError.at(cmd.span, f"Illegal region mesh/tet command: expected {_TET_USAGE} [side in|out] "
                                     f"[units box]")
    for k, key in ((2, "file"), (4, "scale"), (6, "move"), (10, "rotate")):
        if a[k].text != key:
            raise DeckError.at(a[k].span, f"Illegal region mesh/tet command, expecting keyword '{key}' "
                                          f"(usage: {_TET_USAGE})")
    dom = sim.system.domain
    if dom is None:
        raise DeckError.at(cmd.span, "Cannot load mesh before simulation box is defined.")
    name = a[3].text
    if len(name) < 5:
        raise DeckError.at(a[3].span, "Illegal command, file name too short for input of tet mesh")
    scale = _float(sim, a[5], "mesh/tet scale")
    move = [_float(sim, a[7 + k], "mesh/tet move") for k in range(3)]
    angles = [_float(sim, a[11 + k], "mesh/tet rotate angle") for k in range(3)]
    try:
        mesh = tetfile.read_tet_mesh(sim._path(name))
    except tetfile.TetMeshFormatError as exc:
        raise DeckError.at(a[3].span, str(exc).replace(sim._path(name), name)) from None
    for _ in range(mesh.empty_lines):
        sim.out.screen_only("Note: Skipping empty line in VTK mesh file\n")
    points = place_points(mesh.points, scale, move, angles)
    if not np.all((points >= dom.lo) & (points <= dom.hi)):
        raise DeckError.at(a[3].span, "VTK mesh file is incompatible with simulation box: One or more vertices "
                                      "outside simulation box")
    if mesh.other_cells:
        sim.out.both(logout.warning_line("VTK file contains other types than tetrahedra - only tets are currently "
                                         "supported in LIGGGHTS, other cells are discarded",
                                         "./src/input_mesh_tet.cpp:319"))
    nodes = points[mesh.tets]
    pair = duplicate_pair(nodes) if side_in else None
    if pair is not None:
        raise DeckError.at(a[3].span, f"duplicate elements {pair[0]} and {pair[1]} in tet for region {a[0].text}")
    if side_in and (len(nodes) == 0 or float(nodes.max()) - float(nodes.min()) < 1e-4):
        raise DeckError.at(a[3].span, "Mesh error - root causes: (a) mesh empty or (b) dimensions too small - use "
                                      "different unit system")
    return TetMesh.from_nodes(nodes)


def _scale_shape(shape, s):
    if isinstance(shape, reg.Block):
        return reg.Block(tuple(v * s for v in shape.lo), tuple(v * s for v in shape.hi))
    if isinstance(shape, reg.Cylinder):
        return reg.Cylinder(shape.axis, shape.c1 * s, shape.c2 * s, shape.radius * s, shape.lo * s, shape.hi * s)
    return reg.Sphere(tuple(v * s for v in shape.centre), shape.radius * s)


def _region(sim, word: Word) -> reg.Region:
    if word.text not in sim.regions:
        raise DeckError.at(word.span, f"could not find region ID '{word.text}'{did_you_mean(word.text, sim.regions)}")
    return sim.regions[word.text]


def _make_box(sim, lo, hi):
    sim.system.domain = Domain(np.array(lo, dtype=np.float64), np.array(hi, dtype=np.float64),
                               sim.boundary)


@handler("create_box")
def do_create_box(sim, cmd):
    n = _int(_word(cmd, 0, "create_box N region-ID"), "number of atom types")
    region = _region(sim, _word(cmd, 1, "create_box N region-ID"))
    if sim.system.domain is not None:
        raise DeckError.at(cmd.span, "Cannot create_box after simulation box is defined")
    if not region.is_block:
        raise DeckError.at(cmd.args[1].span, "create_box region must be of type block")
    if n < 1:
        raise DeckError.at(cmd.args[0].span, "create_box needs at least one atom type")
    lo, hi = region.extent()
    _make_box(sim, lo, hi)
    sim.system.n_types = n
    sim.out.both("Created orthogonal box = (%g %g %g) to (%g %g %g)\n" % (*lo, *hi))
    sim.out.both("  1 by 1 by 1 MPI processor grid\n")


@handler("lattice")
def do_lattice(sim, cmd):
    style = _word(cmd, 0, "lattice style scale")
    if style.text not in BASIS and style.text != "none":
        raise name_problem("lattice style", style, list(BASIS) + ["none"])
    style = style.text
    scale = _float(sim, _word(cmd, 1, "lattice style scale"), "lattice scale")
    origin = (0.0, 0.0, 0.0)
    rest = cmd.args[2:]
    k = 0
    while k < len(rest):
        if rest[k].text == "origin":
            _need(cmd, 2 + k + 4, "origin x y z")
            origin = tuple(_float(sim, rest[k + 1 + d], "origin") for d in range(3))
            k += 4
        else:
            raise DeckError.at(rest[k].span, f"lattice keyword '{rest[k].text}' is not supported (only origin)")
    if style == "none":
        sim.lattice = None
        return
    if sim.system.units == "lj":
        scale = math.pow(len(BASIS[style]) / scale, 1.0 / 3.0)
    sim.lattice = Lattice(style, scale, origin)
    sim.out.both("Lattice spacing in x,y,z = %g %g %g\n" % sim.lattice.spacing)


def _new_atoms(sim, itype: int, xs: np.ndarray) -> int:
    state = sim.system.state
    start = state.max_tag()
    n = len(xs)
    if n == 0:
        return 0
    radius, density = 0.5, 1.0
    state.append(n, tag=np.arange(start + 1, start + n + 1), type=itype - 1, mask=1, x=xs,
                 radius=radius, density=density, rmass=datafile.sphere_mass(radius, density))
    return n


@handler("create_atoms")
def do_create_atoms(sim, cmd):
    dom = _box(sim, cmd)
    itype = _int(_word(cmd, 0, "create_atoms type style"), "atom type")
    if not 1 <= itype <= sim.system.n_types:
        raise DeckError.at(cmd.args[0].span, f"Invalid atom type in create_atoms command (type {itype}; "
                                             f"the box has {sim.system.n_types} types)")
    style = _choice(_word(cmd, 1, "create_atoms type style"), ("single", "box", "region"), "create_atoms style")
    periodic = dom.periodic
    if style == "single":
        _need(cmd, 5, "create_atoms type single x y z")
        x = np.array([_float(sim, cmd.args[2 + d], "coordinate") for d in range(3)])
        rest = cmd.args[5:]
        if len(rest) >= 2 and rest[0].text == "units":
            if _choice(rest[1], ("box", "lattice"), "units") == "lattice":
                if sim.lattice is None:
                    raise DeckError.at(rest[1].span, "create_atoms units lattice needs a lattice command")
                x = x * sim.lattice.scale
        for d in range(3):  # periodic remap as LAMMPS does before the sub-domain test
            if periodic[d]:
                length = dom.hi[d] - dom.lo[d]
                if x[d] < dom.lo[d]:
                    x[d] += length
                if x[d] >= dom.hi[d]:
                    x[d] -= length
        xs = x.reshape(1, 3)
        keep = np.all((xs >= dom.lo) & (xs < dom.hi), axis=1)
        n = _new_atoms(sim, itype, xs[keep])
    else:
        if sim.lattice is None:
            raise DeckError.at(cmd.span, "Cannot create atoms with undefined lattice (add a lattice command)")
        region = _region(sim, _word(cmd, 2, "create_atoms type region ID")) if style == "region" else None
        points = sim.lattice.points(dom.lo, dom.hi)
        keep = inside_box(points, dom.lo, dom.hi, periodic)
        if region is not None:
            keep &= region.contains(points)
        n = _new_atoms(sim, itype, points[keep])
    sim.out.both("Created %d atoms\n" % n)


_NOT_TEXT = {
    "gzip": "data file '{name}' is gzip-compressed: unpack it first (LIGGGHTS 3.8 cannot read it either)",
    "too large": "data file '{name}' holds non-ASCII bytes and is larger than %d MiB: binary or corrupt?"
                 % (datafile.MAX_DECODED_BYTES >> 20),
    "nul": "data file '{name}' contains NUL bytes: binary or corrupt?",
    "empty": "data file '{name}' is empty",
}


@handler("read_data")
def do_read_data(sim, cmd):
    word = _word(cmd, 0, "read_data file")
    if sim.system.domain is not None:
        raise DeckError.at(cmd.span, "Cannot read_data after simulation box is defined")
    path = sim._path(word.text)
    try:
        data = datafile.read_data_file(path)
    except OSError as exc:
        raise DeckError.at(word.span, f"Cannot open file {word.text}: {exc.strerror}") from None
    except datafile.NotTextError as exc:
        raise DeckError.at(word.span, _NOT_TEXT[exc.reason].format(name=word.text, offset=exc.offset)) from None
    except datafile.DataFileError as exc:
        where = f"{word.text}:{exc.line}: " if exc.line else ""
        raise DeckError.at(word.span, f"{where}{exc}") from None
    except (ValueError, IndexError, OverflowError) as exc:  # a number the parser could not read
        raise DeckError.at(word.span, f"{word.text}: malformed data file ({exc})") from None
    if data.natoms > 0 and len(data.tag) == 0:
        raise DeckError.at(word.span, f"data file '{word.text}' declares {data.natoms} atoms but has no "
                                      f"Atoms section: truncated?")
    if data.ntypes < 1:
        raise DeckError.at(word.span, f"data file '{word.text}' declares no atom types ('N atom types' line)")
    if not (np.isfinite(data.lo).all() and np.isfinite(data.hi).all() and (data.hi > data.lo).all()):
        raise DeckError.at(word.span, f"data file '{word.text}': the box bounds must be finite with lo < hi")
    ids, counts = np.unique(np.asarray(data.tag), return_counts=True)
    if len(ids) and counts.max() > 1:
        # LIGGGHTS 3.8 does not check this; the contact history is keyed by atom ID
        raise DeckError.at(word.span, f"data file '{word.text}': atom ID {int(ids[counts > 1][0])} appears "
                                      f"{int(counts.max())} times in Atoms (atom IDs must be unique)")
    sim.out.screen_only("Reading data file ...\n")
    _make_box(sim, data.lo, data.hi)
    sim.system.n_types = data.ntypes
    sim.out.both("  orthogonal box = (%g %g %g) to (%g %g %g)\n" % (*data.lo, *data.hi))
    sim.out.both("  1 by 1 by 1 MPI processor grid\n")
    try:
        n = datafile.append_atoms(sim.system.state, sim.system.domain, data)
    except datafile.DataFileError as exc:
        raise DeckError.at(word.span, f"{word.text}: {exc}") from None
    sim.out.both("  %d atoms\n" % n)
    if len(data.vel_tag):
        sim.out.both("  %d velocities\n" % data.n_velocities)


@handler("write_data")
def do_write_data(sim, cmd):
    word = _word(cmd, 0, "write_data file")
    dom = _box(sim, cmd)
    sim.out.screen_only("System init for write_data ...\n")
    name = word.text.replace("*", str(sim.system.step))
    if sim.dry is not None or getattr(sim.engine_run, "quiet", False):  # a dry run, mpirun ranks > 0
        return
    text = datafile.data_text(sim.system.state, dom, sim.system.n_types, sim.system.step, logout.VERSION)
    fh = logout.open_output(sim._path(name), "w", "data file")
    try:
        logout.write_output(fh, text, name, "data file", sim.system.step)
    except OSError:
        logout.discard(fh)
        raise
    fh.close()


# ---- set, group, velocity --------------------------------------------------------------

_SET_KEYS = ("type", "type/fraction", "diameter", "density", "mass", "x", "y", "z", "vx", "vy", "vz",
             "omegax", "omegay", "omegaz", "image", "property/atom")


def _id_range(word: Word) -> tuple[int, int]:
    text = word.text
    try:
        if "*" in text:
            a, b = text.split("*", 1)
            return (int(a) if a else 1), (int(b) if b else 2**62)
        v = int(text)
        return v, v
    except ValueError:
        raise DeckError.at(word.span, f"invalid atom ID '{text}'") from None


def _selection(sim, style_word: Word, id_word: Word) -> np.ndarray:
    state = sim.system.state
    style = style_word.text
    if style == "atom":
        lo, hi = _id_range(id_word)
        return (state.tag >= lo) & (state.tag <= hi)
    if style == "type":
        lo, hi = _type_range(id_word, sim.system.n_types)
        return (state.type + 1 >= lo) & (state.type + 1 <= hi)
    if style == "group":
        return sim.system.group_mask(_group(sim, id_word))
    if style == "region":
        return _region(sim, id_word).contains(state.x)
    raise DeckError.at(style_word.span, f"unknown set style '{style}' (choices: atom, type, group, region)")


def _per_atom(sim, word: Word, n: int) -> np.ndarray:
    """A set/velocity value: a number, or v_name (equal or atom style)."""
    if word.text.startswith("v_"):
        name = word.text[2:]
        var = sim.variables.variables.get(name)
        if var is None:
            raise DeckError.at(word.span, f"Variable name '{name}' for set command does not exist")
        try:
            value = sim.variables.evaluate(name, sim, per_atom=(var.style == "atom"))
        except VariableError as exc:
            raise DeckError.at(word.span, str(exc)) from None
        return np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)).copy()
    return np.full(n, _float(sim, word, "set value"))


@handler("set")
def do_set(sim, cmd):
    _box(sim, cmd)
    _need(cmd, 4, "set style ID keyword value ...")
    sel = _selection(sim, cmd.args[0], cmd.args[1])
    state = sim.system.state
    sim.out.screen_only("Setting atom values ...\n")
    k = 2
    while k < len(cmd.args):
        if cmd.args[k].text not in _SET_KEYS:
            raise name_problem("set keyword", cmd.args[k], _SET_KEYS)
        key = cmd.args[k].text
        if key == "property/atom":  # the values are the rest of the command
            k = set_property_atom(sim, cmd, k, sel)
            sim.out.both("  %d settings made for %s\n" % (int(sel.sum()), key))
            continue
        if key == "image":
            _need(cmd, k + 4, "image nx ny nz")
            for d in range(3):
                if cmd.args[k + 1 + d].text != "NULL":
                    state.image[sel, d] = _int(cmd.args[k + 1 + d], "image flag")
            k += 4
        elif key == "type/fraction":
            _need(cmd, k + 4, "type/fraction type fraction seed")
            changed = _set_type_fraction(sim, sel, *cmd.args[k + 1:k + 4])
            sim.out.both("  %d settings made for %s\n" % (changed, key))
            k += 4
            continue
        else:
            value = _per_atom(sim, _word(cmd, k + 1, f"{key} value"), state.n)[sel]
            _set_values(sim, key, sel, value, cmd.args[k + 1])
            k += 2
        sim.out.both("  %d settings made for %s\n" % (int(sel.sum()), key))


def _set_type_fraction(sim, sel, type_word, fraction_word, seed_word) -> int:
    """3.8's set type/fraction: each selected atom draws from a Park–Miller stream seeded by a
    hash of (seed, its position) and takes the new type when the draw is <= fraction."""
    from pyliggghts.insert.marsaglia import coordinate_seed
    from pyliggghts.insert.random import ParkMiller

    newtype = _int(type_word, "type/fraction type")
    fraction = _float(sim, fraction_word, "type/fraction fraction")
    seed = _int(seed_word, "type/fraction seed")
    if not 1 <= newtype <= sim.system.n_types or not 0.0 <= fraction <= 1.0:
        raise DeckError.at(type_word.span, "Invalid value in set command (type/fraction type fraction seed)")
    if seed <= 0:
        raise DeckError.at(seed_word.span, "Invalid random number seed in set command")
    state = sim.system.state
    rng = ParkMiller(1)
    changed = 0
    for i in np.flatnonzero(sel).tolist():
        rng.reset(coordinate_seed(seed, state.x[i]))
        for _ in range(5):
            rng.uniform()
        if rng.uniform() > fraction:
            continue
        state.type[i] = newtype - 1
        changed += 1
    return changed


def _set_values(sim, key, sel, value, word):
    state = sim.system.state
    idx = np.nonzero(sel)[0]
    if key == "type":
        t = value.astype(int)
        if np.any((t < 1) | (t > sim.system.n_types)):
            raise DeckError.at(word.span, f"Invalid value in set command: type must be 1..{sim.system.n_types}")
        state.type[idx] = t - 1
    elif key == "diameter":
        if np.any(value < 0):
            raise DeckError.at(word.span, "Invalid diameter in set command (must be >= 0)")
        for i, d in zip(idx, value):
            state.radius[i] = 0.5 * d
            if state.density[i] > 0.0:
                state.rmass[i] = datafile.sphere_mass(state.radius[i], state.density[i])
    elif key == "density":
        if np.any(value <= 0):
            raise DeckError.at(word.span, "Invalid density in set command (must be > 0)")
        for i, rho in zip(idx, value):
            state.density[i] = rho
            state.rmass[i] = datafile.sphere_mass(state.radius[i], rho)
    elif key == "mass":
        if np.any(value <= 0):
            raise DeckError.at(word.span, "Invalid mass in set command (must be > 0)")
        state.rmass[idx] = value
    else:
        array, d = dumpmod._VEC[key]
        getattr(state, array)[idx, d] = value


@handler("group")
def do_group(sim, cmd):
    name = _word(cmd, 0, "group ID style args").text
    style = _word(cmd, 1, "group ID style args")
    groups = sim.system.groups
    state = sim.system.state
    if style.text == "delete":
        if name not in groups:
            raise DeckError.at(cmd.args[0].span, f"Could not find group delete group ID '{name}'")
        if name == "all":
            raise DeckError.at(cmd.args[0].span, "Cannot delete group all")
        bit = groups.pop(name)
        state.mask[:] &= ~np.int32(1 << bit)
        return
    if name not in groups:
        used = set(groups.values())
        free = [b for b in range(32) if b not in used]
        if not free:
            raise DeckError.at(cmd.args[0].span, "Too many groups (at most 32)")
        groups[name] = free[0]
    bit = np.int32(1 << groups[name])
    kind = _choice(style, ("region", "type", "id", "subtract", "union", "intersect", "clear", "empty"), "group style")
    rest = cmd.args[2:]
    if kind == "clear":
        state.mask[:] &= ~bit
        return
    if kind == "empty":
        selected = np.zeros(state.n, bool)
    elif kind == "region":
        _need(cmd, 3, "group ID region region-ID")
        selected = _region(sim, rest[0]).contains(state.x)
    elif kind in ("type", "id"):
        values = state.type + 1 if kind == "type" else state.tag
        selected = _select_values(sim, cmd, rest, values, kind)
    else:
        _need(cmd, 3, f"group ID {kind} group-ID ...")
        masks = [sim.system.group_mask(_group(sim, w)) for w in rest]
        if kind == "subtract":
            selected = masks[0].copy()
            for m in masks[1:]:
                selected &= ~m
        elif kind == "union":
            selected = np.logical_or.reduce(masks)
        else:
            selected = np.logical_and.reduce(masks)
    state.mask[selected] |= bit
    count = int(((state.mask & bit) != 0).sum())
    sim.out.both("%d atoms in group %s\n" % (count, name))


def _select_values(sim, cmd, rest, values, kind) -> np.ndarray:
    if not rest:
        raise DeckError.at(cmd.span, f"group {kind} needs values")
    ops = ("<", "<=", ">", ">=", "==", "!=", "<>")
    if rest[0].text in ops:
        op = rest[0].text
        a = _int(_word(cmd, 3, f"group ID {kind} {op} value"), kind)
        if op == "<>":
            b = _int(_word(cmd, 4, f"group ID {kind} <> lo hi"), kind)
            return (values >= a) & (values <= b)
        return {"<": values < a, "<=": values <= a, ">": values > a, ">=": values >= a,
                "==": values == a, "!=": values != a}[op]
    selected = np.zeros(len(values), bool)
    for w in rest:
        parts = w.text.split(":")
        try:
            nums = [int(p) for p in parts]
        except ValueError:
            raise DeckError.at(w.span, f"invalid {kind} value '{w.text}' (use N, N:M or N:M:step)") from None
        if len(nums) == 1:
            selected |= values == nums[0]
        else:
            step = nums[2] if len(nums) == 3 else 1
            selected |= (values >= nums[0]) & (values <= nums[1]) & ((values - nums[0]) % step == 0)
    return selected


@handler("velocity")
def do_velocity(sim, cmd):
    _box(sim, cmd)
    group = _group(sim, _word(cmd, 0, "velocity group style args"))
    style = _word(cmd, 1, "velocity group style args")
    if style.text == "create":
        raise DeckError.at(style.span, "velocity create does not exist in LIGGGHTS 3.8 (styles: set, ramp, zero)")
    kind = _choice(style, ("set", "setAngular", "ramp", "zero"), "velocity style")
    state = sim.system.state
    mask = sim.system.group_mask(group)
    nargs = {"set": 3, "setAngular": 3, "ramp": 6, "zero": 1}[kind]
    _need(cmd, 2 + nargs, f"velocity group {kind} args")
    opts = {"sum": False, "units": "box"}
    rest = cmd.args[2 + nargs:]
    for k in range(0, len(rest), 2):
        key = _choice(rest[k], ("sum", "units", "mom", "rot", "dist", "loop"), "velocity keyword")
        value = rest[k + 1] if k + 1 < len(rest) else None
        if value is None:
            raise DeckError.at(rest[k].span, f"velocity keyword '{key}' needs a value")
        if key == "sum":
            opts["sum"] = _yes_no(value, "sum")
        elif key == "units":
            opts["units"] = _choice(value, ("box", "lattice"), "units")
    scale = np.ones(3)
    if opts["units"] == "lattice":
        if sim.lattice is None:
            raise DeckError.at(cmd.span, "velocity units lattice needs a lattice command")
        scale = np.array(sim.lattice.spacing)
    args = cmd.args[2:2 + nargs]
    if kind == "setAngular":  # 3.8 sets angmom, which granular atoms do not have
        raise DeckError.at(style.span, "setAngular requires the atom property 'angmom' as defined by atom_style "
                                       "ellipsoid (LIGGGHTS 3.8: spheres have no angmom)")
    if kind == "set":
        target = state.v
        for d in range(3):
            if args[d].text == "NULL":
                continue
            value = _per_atom(sim, args[d], state.n) * scale[d]
            target[mask, d] = target[mask, d] + value[mask] if opts["sum"] else value[mask]
    elif kind == "ramp":
        vdim = "xyz".index(_choice(args[0], ("vx", "vy", "vz"), "ramp component")[1])
        vlo, vhi = _float(sim, args[1], "vlo") * scale[vdim], _float(sim, args[2], "vhi") * scale[vdim]
        cdim = "xyz".index(_choice(args[3], ("x", "y", "z"), "ramp coordinate"))
        clo, chi = _float(sim, args[4], "clo") * scale[cdim], _float(sim, args[5], "chi") * scale[cdim]
        frac = np.clip((state.x[:, cdim] - clo) / (chi - clo), 0.0, 1.0)
        value = vlo + frac * (vhi - vlo)
        state.v[mask, vdim] = state.v[mask, vdim] + value[mask] if opts["sum"] else value[mask]
    else:
        _choice(args[0], ("linear", "angular"), "zero style")
        if not mask.any():
            raise DeckError.at(cmd.args[0].span, "Cannot zero momentum of no atoms")
        if args[0].text == "angular":
            prd = sim.system.domain.hi - sim.system.domain.lo
            remove_rigid_rotation(state.x + state.image * prd, state.v, state.rmass, np.flatnonzero(mask).tolist())
        else:
            state.v[mask] -= _centre_of_mass(state.v, state.rmass, mask)


def _ordered_sum(values) -> float:
    """Σ in index order, one addition at a time (as LAMMPS loops; numpy's sum is pairwise)."""
    total = 0.0
    for value in values:
        total += value
    return total


def _centre_of_mass(vectors: np.ndarray, rmass: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """LAMMPS group->xcm/vcm: p_k = Σ a_k·m over the group in index order, then p / Σ m."""
    idx = np.nonzero(mask)[0].tolist()
    a, m = vectors.tolist(), rmass.tolist()
    total = _ordered_sum(m[i] for i in idx)
    p = [_ordered_sum(a[i][k] * m[i] for i in idx) for k in range(3)]
    return np.array(p) / total if total > 0 else np.zeros(3)


# ---- atom values and group functions for formulas ---------------------------------------------


def atom_value_by_id(sim, name: str, atom_id: int):
    """`x[ID]` in a formula: the value of the atom with that tag now, 0 if there is none
    (LIGGGHTS 3.8 sums each process's match, so a missing ID reads 0 [obs])."""
    s = sim.system
    if s.domain is None:
        raise VariableError("Variable evaluation before simulation box is defined")
    if sim.dry is not None and sim.dry.atoms_unknown:
        return UNKNOWN
    state = s.state
    where = np.nonzero(state.tag[: state.n] == atom_id)[0]
    if len(where) == 0:
        return 0.0
    column = dumpmod.atom_column(state, s.domain, "radius" if name == "r" else name)
    return float(column[where[0]])



def group_function(sim, name: str, args: list[str]):
    s = sim.system
    if not args or args[0] not in s.groups:
        raise VariableError(f"Group ID '{args[0] if args else ''}' in variable formula does not exist")
    if sim.dry is not None and (sim.dry.atoms_unknown or name == "ke"):
        return UNKNOWN  # the atoms after a run (and ke's compiled sum) are not known without running
    mask = s.group_mask(args[0])
    state = s.state
    if name == "count":
        return float(mask.sum())
    if name == "mass":
        return _ordered_sum(state.rmass[mask].tolist())
    if name in ("xcm", "vcm", "fcm"):
        if len(args) < 2 or args[1] not in ("x", "y", "z"):
            raise VariableError(f"{name}() needs a group and a dimension x, y or z")
        d = "xyz".index(args[1])
        if name == "fcm":
            return _ordered_sum(state.f[mask, d].tolist())
        if name == "xcm":  # unwrapped coordinates, x + image·L
            length = s.domain.hi - s.domain.lo
            src = state.x + state.image * length
        else:
            src = state.v
        return float(_centre_of_mass(src, state.rmass, mask)[d])
    if name == "bound":
        if len(args) < 2:
            raise VariableError("bound() needs a group and xmin|xmax|ymin|ymax|zmin|zmax")
        d = "xyz".index(args[1][0])
        vals = state.x[mask, d]
        return float(vals.min() if args[1].endswith("min") else vals.max())
    if name == "ke":  # compute ke's sum over the group, in storage order (numba)
        return thermomod.group_ke(state.v, state.rmass, state.mask, 1 << s.groups[args[0]], s.units)
    raise VariableError(f"group function '{name}()' is not supported")
