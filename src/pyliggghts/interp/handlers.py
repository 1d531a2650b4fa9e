"""One small function per deck command, found through `HANDLERS` (no if-chains on names).

Each handler takes the `Simulation` and the parsed `Command`, checks its words (every
problem is a DeckError pointing at the offending word) and changes the System or the
interpreter state. Semantics and defaults are LIGGGHTS 3.8's (spec deck_conventions,
contact_models §5.4): `region` and `create_atoms single` default to `units box`,
`velocity` too, `thermo_modify lost` defaults to ignore, the default thermo style is
`step atoms ke cpu`.
"""

from __future__ import annotations

import math
import os
import sys
import time
from typing import Callable

import numpy as np

from pyliggghts.deck.commands import Command, Word
from pyliggghts.deck.errors import DeckError, did_you_mean
from pyliggghts.engine.state import Domain
from pyliggghts.engine import system as sysmod
from pyliggghts.interp import regions as reg
from pyliggghts.interp.lattice import BASIS, Lattice, inside_box
from pyliggghts.interp.variables import VariableError, evaluate_formula
from pyliggghts.io import data as datafile
from pyliggghts.output import dump as dumpmod
from pyliggghts.output import log as logout
from pyliggghts.output import thermo as thermomod

HANDLERS: dict[str, Callable] = {}

DEFAULT_DT = {"si": 1e-8, "cgs": 1e-8, "lj": 0.005, "real": 1.0, "metal": 0.001, "micro": 2.0, "nano": 0.00045}
DEFAULT_SKIN = {"si": 0.001, "cgs": 0.1, "lj": 0.3, "real": 2.0, "metal": 2.0, "micro": 0.1, "nano": 0.1}


def handler(*names: str):
    def register(fn):
        for name in names:
            HANDLERS[name] = fn
        return fn
    return register


# ---- word helpers ---------------------------------------------------------------------


def _need(cmd: Command, count: int, usage: str) -> None:
    if len(cmd.args) < count:
        where = cmd.args[-1].span if cmd.args else cmd.span
        raise DeckError.at(where, f"{cmd.name}: expected {usage}")


def _word(cmd: Command, k: int, usage: str) -> Word:
    _need(cmd, k + 1, usage)
    return cmd.args[k]


def _float(sim, word: Word, what: str) -> float:
    text = word.text
    if text.startswith("v_"):
        try:
            return float(sim.variables.evaluate(text[2:], sim))
        except VariableError as exc:
            raise DeckError.at(word.span, str(exc)) from None
    try:
        return float(text)
    except ValueError:
        raise DeckError.at(word.span, f"{what} must be a number, not '{text}'") from None


def _int(word: Word, what: str) -> int:
    try:
        return int(word.text)
    except ValueError:
        raise DeckError.at(word.span, f"{what} must be an integer, not '{word.text}'") from None


def _yes_no(word: Word, what: str) -> bool:
    if word.text in ("yes", "on"):
        return True
    if word.text in ("no", "off"):
        return False
    raise DeckError.at(word.span, f"{what} must be yes or no, not '{word.text}'")


def _choice(word: Word, choices, what: str) -> str:
    if word.text not in choices:
        raise DeckError.at(word.span, f"unknown {what} '{word.text}'{did_you_mean(word.text, choices)} "
                                      f"(choices: {', '.join(choices)})")
    return word.text


def _box(sim, cmd: Command):
    if sim.system.domain is None:
        raise DeckError.at(cmd.span, f"{cmd.name} command before simulation box is defined "
                                     "(use create_box or read_data first)")
    return sim.system.domain


def _group(sim, word: Word) -> str:
    if word.text not in sim.system.groups:
        raise DeckError.at(word.span, f"could not find group ID '{word.text}'"
                                      f"{did_you_mean(word.text, sim.system.groups)}")
    return word.text


def _type_range(word: Word, n_types: int) -> tuple[int, int]:
    """'2', '*', '2*', '*3', '1*4' → 1-based inclusive bounds."""
    text = word.text
    try:
        if "*" not in text:
            lo = hi = int(text)
        else:
            a, b = text.split("*", 1)
            lo = int(a) if a else 1
            hi = int(b) if b else n_types
    except ValueError:
        raise DeckError.at(word.span, f"invalid type range '{text}'") from None
    return lo, hi


# ---- setup commands -------------------------------------------------------------------


@handler("units")
def do_units(sim, cmd):
    style = _choice(_word(cmd, 0, "units style"), list(DEFAULT_DT), "units style")
    if sim.system.domain is not None:
        raise DeckError.at(cmd.span, "units command after simulation box is defined")
    sim.system.units = style
    if not sim.dt_set:
        sim.system.dt = DEFAULT_DT[style]
    sim.system.neighbor.skin = DEFAULT_SKIN[style]


@handler("atom_style")
def do_atom_style(sim, cmd):
    style = _choice(_word(cmd, 0, "atom style"), ("granular", "sphere"), "atom style")
    if sim.system.domain is not None:
        raise DeckError.at(cmd.span, "atom_style command after simulation box is defined")
    sim.system.atom_style = style


@handler("atom_modify")
def do_atom_modify(sim, cmd):
    args = cmd.args
    k = 0
    while k < len(args):
        key = _choice(args[k], ("map", "sort", "first"), "atom_modify keyword")
        if key == "map":
            _choice(_word(cmd, k + 1, "map array|hash"), ("array", "hash"), "map style")
            k += 2
        elif key == "first":
            _word(cmd, k + 1, "first group-ID")
            k += 2
        else:
            every = _int(_word(cmd, k + 1, "sort Nfreq binsize"), "sort frequency")
            binsize = _float(sim, _word(cmd, k + 2, "sort Nfreq binsize"), "sort bin size")
            if every < 0 or binsize < 0:
                raise DeckError.at(args[k].span, "Illegal atom_modify sort: values must be >= 0")
            sim.system.sort = sysmod.SortSettings(every=every, binsize=binsize)
            k += 3


@handler("boundary")
def do_boundary(sim, cmd):
    _need(cmd, 3, "three boundary styles, e.g. 'boundary f f f'")
    pairs = []
    for w in cmd.args[:3]:
        text = w.text
        lo, hi = (text[0], text[0]) if len(text) == 1 else (text[0], text[1]) if len(text) == 2 else (None, None)
        if lo is None or lo not in "pfsm" or hi not in "pfsm" or ((lo == "p") != (hi == "p")):
            raise DeckError.at(w.span, f"invalid boundary style '{text}' (use p, f, s, m or a pair like fm; "
                                       "p must be on both sides)")
        pairs.append((lo, hi))
    if sim.system.domain is not None:
        raise DeckError.at(cmd.span, "boundary command after simulation box is defined")
    sim.boundary = tuple(pairs)


@handler("newton")
def do_newton(sim, cmd):
    sim.system.newton = _yes_no(_word(cmd, 0, "newton on|off"), "newton")


@handler("communicate", "comm_modify")
def do_communicate(sim, cmd):
    args = [a.text for a in cmd.args]
    k = 0
    if cmd.name == "communicate":
        _choice(_word(cmd, 0, "communicate single|multi"), ("single", "multi"), "communicate style")
        k = 1
    while k < len(args):
        if args[k] == "vel":
            sim.system.comm_vel = _yes_no(_word(cmd, k + 1, "vel yes|no"), "vel")
        elif args[k] == "cutoff":
            sim.comm_cutoff = _float(sim, _word(cmd, k + 1, "cutoff value"), "communication cutoff")
        elif args[k] != "group":
            raise DeckError.at(cmd.args[k].span, f"unknown {cmd.name} keyword '{args[k]}' (choices: vel, cutoff)")
        k += 2


@handler("dimension")
def do_dimension(sim, cmd):
    d = _int(_word(cmd, 0, "dimension 3"), "dimension")
    if d != 3:
        raise DeckError.at(cmd.args[0].span, "only 3d simulations are supported (dimension 3)")
    sim.system.dimension = d


@handler("processors")
def do_processors(sim, cmd):
    _need(cmd, 3, "three processor counts")
    for w in cmd.args[:3]:
        if w.text not in ("1", "*"):
            raise DeckError.at(w.span, "pyliggghts runs on one process: use 'processors 1 1 1' (or *)")


@handler("timestep")
def do_timestep(sim, cmd):
    dt = _float(sim, _word(cmd, 0, "timestep value"), "timestep")
    if dt <= 0:
        raise DeckError.at(cmd.args[0].span, "timestep must be positive")
    # elapsed time is kept per timestep segment (thermo `time` = atime + (step - atimestep)·dt)
    sim.atime = getattr(sim, "atime", 0.0) + (sim.system.step - getattr(sim, "atimestep", 0)) * sim.system.dt
    sim.atimestep = sim.system.step
    sim.system.dt = dt
    sim.dt_set = True


@handler("reset_timestep")
def do_reset_timestep(sim, cmd):
    """Sets the step only: LIGGGHTS 3.8 keeps the elapsed-time origin, so `time` jumps [obs]."""
    n = _int(_word(cmd, 0, "reset_timestep N"), "timestep")
    if n < 0:
        raise DeckError.at(cmd.args[0].span, "Timestep must be >= 0")
    sim.system.step = n
    for dump in sim.dumps.values():
        dump.next_step = None


@handler("compute_modify")
def do_compute_modify(sim, cmd):
    cid = _word(cmd, 0, "compute_modify ID keyword value").text
    if cid not in sim.computes and cid not in ("thermo_temp", "thermo_press", "thermo_pe"):
        raise DeckError.at(cmd.args[0].span, f"Could not find compute_modify ID '{cid}'{did_you_mean(cid, sim.computes)}")
    rest = cmd.args[1:]
    if not rest or len(rest) % 2:
        raise DeckError.at(cmd.span, "Illegal compute_modify command: keyword/value pairs expected")
    for k in range(0, len(rest), 2):
        _choice(rest[k], ("extra", "dynamic", "update_on_run_end"), "compute_modify keyword")
    if cid == "thermo_temp":
        sim.out.both(logout.warning_line("Changing thermo_temp compute object. This object is deprecated and will "
                                         "be removed in the future.", "./src/compute.cpp:161"))


@handler("mass")
def do_mass(sim, cmd):
    raise DeckError.at(cmd.span, "Cannot set mass for this atom style (granular atoms carry their own mass: "
                                 "use 'set ... density' or 'set ... mass')")


@handler("neighbor")
def do_neighbor(sim, cmd):
    skin = _float(sim, _word(cmd, 0, "neighbor skin bin"), "skin")
    _choice(_word(cmd, 1, "neighbor skin bin"), ("bin", "nsq", "multi"), "neighbor style")
    if skin < 0:
        raise DeckError.at(cmd.args[0].span, "neighbor skin must be >= 0")
    sim.system.neighbor.skin = skin


@handler("neigh_modify")
def do_neigh_modify(sim, cmd):
    nb = sim.system.neighbor
    k = 0
    args = cmd.args
    while k < len(args):
        key = _choice(args[k], ("delay", "every", "check", "one", "page", "binsize", "exclude", "include"),
                      "neigh_modify keyword")
        value = _word(cmd, k + 1, f"{key} value")
        if key == "delay":
            nb.delay = _int(value, "delay")
        elif key == "every":
            nb.every = _int(value, "every")
            if nb.every <= 0:
                raise DeckError.at(value.span, "neigh_modify every must be > 0")
        elif key == "check":
            nb.check = _yes_no(value, "check")
        elif key == "one":
            nb.one = _int(value, "one")
        elif key == "page":
            nb.page = _int(value, "page")
        elif key == "binsize":
            nb.binsize = _float(sim, value, "binsize")
        else:
            raise DeckError.at(args[k].span, f"neigh_modify {key} is not supported")
        k += 2


@handler("soft_particles", "hard_particles")
def do_soft_hard(sim, cmd):
    flag = _yes_no(_word(cmd, 0, "yes|no"), cmd.name)
    setattr(sim, cmd.name, flag)


# ---- regions, box, atoms --------------------------------------------------------------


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
    style = _choice(_word(cmd, 1, "region ID style args"), ("block", "cylinder", "sphere"), "region style")
    a = cmd.args
    if style == "block":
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
    side_in, units = True, "box"
    k = 0
    while k < len(rest):
        key = _choice(rest[k], ("side", "units", "move", "rotate", "open"), "region keyword")
        if k + 1 >= len(rest):
            raise DeckError.at(rest[k].span, f"region keyword '{key}' needs a value")
        if key == "side":
            side_in = _choice(rest[k + 1], ("in", "out"), "side") == "in"
        elif key == "units":
            units = _choice(rest[k + 1], ("box", "lattice"), "units")
        else:
            raise DeckError.at(rest[k].span, f"region keyword '{key}' is not supported")
        k += 2
    if units == "lattice":
        if sim.lattice is None:
            raise DeckError.at(cmd.span, "region with units lattice needs a lattice command first")
        shape = _scale_shape(shape, sim.lattice.scale)
    sim.regions[rid] = reg.Region(rid, shape, side_in)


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
                               getattr(sim, "boundary", (("p", "p"),) * 3))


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
    style = _choice(_word(cmd, 0, "lattice style scale"), list(BASIS) + ["none"], "lattice style")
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
        raise DeckError.at(cmd.args[0].span, f"Invalid atom type {itype} in create_atoms command "
                                             f"(the box has {sim.system.n_types} types)")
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


@handler("read_data")
def do_read_data(sim, cmd):
    word = _word(cmd, 0, "read_data file")
    if sim.system.domain is not None:
        raise DeckError.at(cmd.span, "Cannot read_data after simulation box is defined")
    path = sim._path(word.text)
    try:
        with open(path) as fh:
            text = fh.read()
    except OSError as exc:
        raise DeckError.at(word.span, f"cannot open data file '{word.text}': {exc.strerror}") from None
    try:
        data = datafile.parse_data(text)
    except datafile.DataFileError as exc:
        where = f"{word.text}:{exc.line}: " if exc.line else ""
        raise DeckError.at(word.span, f"{where}{exc}") from None
    sim.out.screen_only("Reading data file ...\n")
    _make_box(sim, data.lo, data.hi)
    sim.system.n_types = data.ntypes
    sim.out.both("  orthogonal box = (%g %g %g) to (%g %g %g)\n" % (*data.lo, *data.hi))
    sim.out.both("  1 by 1 by 1 MPI processor grid\n")
    n = datafile.append_atoms(sim.system.state, sim.system.domain, data)
    sim.out.both("  %d atoms\n" % n)
    if data.velocities:
        sim.out.both("  %d velocities\n" % len(data.velocities))


@handler("write_data")
def do_write_data(sim, cmd):
    word = _word(cmd, 0, "write_data file")
    dom = _box(sim, cmd)
    sim.out.screen_only("System init for write_data ...\n")
    name = word.text.replace("*", str(sim.system.step))
    text = datafile.data_text(sim.system.state, dom, sim.system.n_types, sim.system.step, logout.VERSION)
    with open(sim._path(name), "w") as fh:
        fh.write(text)


# ---- set, group, velocity --------------------------------------------------------------

_SET_KEYS = ("type", "diameter", "density", "mass", "x", "y", "z", "vx", "vy", "vz",
             "omegax", "omegay", "omegaz", "image")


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
        key = _choice(cmd.args[k], _SET_KEYS, "set keyword")
        if key == "image":
            _need(cmd, k + 4, "image nx ny nz")
            for d in range(3):
                if cmd.args[k + 1 + d].text != "NULL":
                    state.image[sel, d] = _int(cmd.args[k + 1 + d], "image flag")
            k += 4
        else:
            value = _per_atom(sim, _word(cmd, k + 1, f"{key} value"), state.n)[sel]
            _set_values(sim, key, sel, value, cmd.args[k + 1])
            k += 2
        sim.out.both("  %d settings made for %s\n" % (int(sel.sum()), key))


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
    kind = _choice(style, ("set", "ramp", "zero"), "velocity style")
    state = sim.system.state
    mask = sim.system.group_mask(group)
    nargs = {"set": 3, "ramp": 6, "zero": 1}[kind]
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
    if kind == "set":
        for d in range(3):
            if args[d].text == "NULL":
                continue
            value = _per_atom(sim, args[d], state.n) * scale[d]
            state.v[mask, d] = state.v[mask, d] + value[mask] if opts["sum"] else value[mask]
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
        if args[0].text == "linear" and mask.any():
            m = state.rmass[mask]
            vcm = (state.v[mask] * m[:, None]).sum(axis=0) / m.sum()
            state.v[mask] -= vcm
        elif args[0].text == "angular":
            state.omega[mask] = 0.0


# ---- fixes and computes -----------------------------------------------------------------


def _fix_id_unique(sim, fid: str) -> None:
    sim.system.fixes[:] = [f for f in sim.system.fixes if f.id != fid]  # redefining replaces


@handler("fix")
def do_fix(sim, cmd):
    _need(cmd, 3, "fix ID group style args")
    fid = cmd.args[0].text
    group = _group(sim, cmd.args[1])
    style = cmd.args[2].text
    maker = FIX_STYLES.get(style)
    if maker is None and style in _insert_styles():
        maker = _fix_insertion
    if maker is None:
        raise DeckError.at(cmd.args[2].span, f"unknown fix style '{style}'{did_you_mean(style, FIX_STYLES)}")
    fix = maker(sim, cmd, fid, group)
    old = [k for k, f in enumerate(sim.system.fixes) if f.id == fid]
    if old:
        sim.system.fixes[old[0]] = fix
    else:
        sim.system.fixes.append(fix)


def _fix_nve_sphere(sim, cmd, fid, group):
    return sysmod.NveSphereFix(fid, group)


def _fix_gravity(sim, cmd, fid, group):
    _need(cmd, 8, "fix ID group gravity magnitude vector x y z")
    magnitude = _float(sim, cmd.args[3], "gravity magnitude")
    _choice(cmd.args[4], ("vector",), "gravity style")
    direction = tuple(_float(sim, cmd.args[5 + d], "gravity direction") for d in range(3))
    if direction == (0.0, 0.0, 0.0):
        raise DeckError.at(cmd.args[5].span, "gravity direction must not be the zero vector")
    return sysmod.GravityFix(fid, group, magnitude, direction)


def _fix_freeze(sim, cmd, fid, group):
    return sysmod.FreezeFix(fid, group)


def _fix_viscous(sim, cmd, fid, group):
    _need(cmd, 4, "fix ID group viscous gamma")
    return sysmod.ViscousFix(fid, group, _float(sim, cmd.args[3], "viscous gamma"))


def _fix_wall_reflect(sim, cmd, fid, group):
    dom = _box(sim, cmd)
    faces = []
    rest = cmd.args[3:]
    k = 0
    while k < len(rest):
        face = rest[k].text
        if face == "units":
            k += 2
            continue
        if face not in ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi"):
            raise DeckError.at(rest[k].span, f"unknown wall/reflect face '{face}' (xlo, xhi, ylo, yhi, zlo, zhi)")
        if k + 1 >= len(rest):
            raise DeckError.at(rest[k].span, f"wall/reflect {face} needs a position or EDGE")
        axis = "xyz".index(face[0])
        side = face[1:]
        pos = rest[k + 1]
        value = float(dom.lo[axis] if side == "lo" else dom.hi[axis]) if pos.text == "EDGE" else _float(sim, pos, "wall position")
        if dom.periodic[axis]:
            raise DeckError.at(rest[k].span, "Cannot use fix wall/reflect in periodic dimension")
        faces.append((axis, side, value))
        k += 2
    if not faces:
        raise DeckError.at(cmd.span, "fix wall/reflect needs at least one face")
    return sysmod.WallReflectFix(fid, group, tuple(faces))


def _fix_wall_gran(sim, cmd, fid, group):
    from pyliggghts.config import validate

    _box(sim, cmd)
    fix = validate.wall_from_fix(cmd, sim.system.n_types)
    sim.wall_spans = getattr(sim, "wall_spans", {})
    sim.wall_spans[fid] = cmd.span
    if len(cmd.args) > 3 and cmd.args[3].text == "model":
        _whitelist_warning(sim, fix.contact)
    return fix


def _fix_property_global(sim, cmd, fid, group):
    _need(cmd, 5, "fix ID group property/global name style values")
    sim.properties[cmd.args[3].text] = cmd
    sim.property_fix_ids = getattr(sim, "property_fix_ids", {})
    sim.property_fix_ids[fid] = cmd.args[3].text
    return sysmod.InertFix(fid, group, "property/global", tuple(a.text for a in cmd.args[3:]))


def _insert_styles():
    from pyliggghts.insert import FIX_STYLES as INSERT_STYLES

    return INSERT_STYLES


def _fix_insertion(sim, cmd, fid, group):
    """Templates, distributions and insert/pack|rate/region (pyliggghts.insert). Inserters go
    into the fix list (the engine calls them); templates and distributions are looked up by id."""
    from pyliggghts.insert import build_fix

    s = sim.system
    obj = build_fix(cmd, fixes=sim.insert_objects, regions=sim.regions, step=s.step, groups=s.groups, dt=s.dt)
    sim.insert_objects[fid] = obj
    if hasattr(obj, "maybe_insert"):
        return obj
    return sysmod.InertFix(fid, group, cmd.args[2].text, tuple(a.text for a in cmd.args[3:]))


def _fix_inert(sim, cmd, fid, group):
    return sysmod.InertFix(fid, group, cmd.args[2].text, tuple(a.text for a in cmd.args[3:]))


FIX_STYLES = {
    "nve/sphere": _fix_nve_sphere,
    "gravity": _fix_gravity,
    "freeze": _fix_freeze,
    "viscous": _fix_viscous,
    "wall/reflect": _fix_wall_reflect,
    "wall/gran": _fix_wall_gran,
    "property/global": _fix_property_global,
    "check/timestep/gran": _fix_inert,
}
# LIGGGHTS 2.x wall styles (wall/gran/hertz/history, ...): config.validate translates them
def _legacy_wall_styles():
    from pyliggghts.config.legacy import LEGACY_WALL_STYLES

    return LEGACY_WALL_STYLES


FIX_STYLES.update({style: _fix_wall_gran for style in _legacy_wall_styles()})


@handler("unfix")
def do_unfix(sim, cmd):
    fid = _word(cmd, 0, "unfix ID").text
    ids = [f.id for f in sim.system.fixes]
    if fid not in ids:
        raise DeckError.at(cmd.args[0].span, f"Could not find fix ID '{fid}' to delete{did_you_mean(fid, ids)}")
    sim.system.fixes[:] = [f for f in sim.system.fixes if f.id != fid]
    sim.insert_objects.pop(fid, None)
    name = getattr(sim, "property_fix_ids", {}).pop(fid, None)
    if name is not None:
        sim.properties.pop(name, None)


REDUCE_INPUTS = ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz")
COMPUTE_STYLES = ("erotate/sphere", "ke", "property/atom", "reduce")
PROPERTY_ATOM = ("id", "type", "mass", "x", "y", "z", "xu", "yu", "zu", "vx", "vy", "vz", "fx", "fy", "fz",
                 "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz", "radius", "diameter", "density",
                 "ix", "iy", "iz", "angmomx", "angmomy", "angmomz")


@handler("compute")
def do_compute(sim, cmd):
    from pyliggghts.interp.interpreter import Compute

    _need(cmd, 3, "compute ID group style args")
    cid = cmd.args[0].text
    group = _group(sim, cmd.args[1])
    style = _choice(cmd.args[2], COMPUTE_STYLES, "compute style")
    args = tuple(a.text for a in cmd.args[3:])
    if cid in sim.computes:
        raise DeckError.at(cmd.args[0].span, f"Reuse of compute ID '{cid}'")
    if style == "property/atom":
        if not args:
            raise DeckError.at(cmd.span, "compute property/atom needs at least one attribute")
        for w in cmd.args[3:]:
            _choice(w, PROPERTY_ATOM, "property/atom attribute")
    if style == "reduce":
        if len(args) < 2:
            raise DeckError.at(cmd.span, "compute reduce needs a mode and at least one input")
        _choice(cmd.args[3], ("sum", "min", "max", "ave", "sumsq", "avesq"), "reduce mode")
        for w in cmd.args[4:]:
            if not w.text.startswith(("c_", "f_", "v_")):
                _choice(w, REDUCE_INPUTS, "compute reduce input")
    sim.computes[cid] = Compute(cid, group, style, args, cmd.span)


@handler("uncompute")
def do_uncompute(sim, cmd):
    cid = _word(cmd, 0, "uncompute ID").text
    if cid not in sim.computes:
        raise DeckError.at(cmd.args[0].span, f"Could not find compute ID '{cid}' to delete")
    del sim.computes[cid]


def compute_scalar_or_vector(sim, comp, per_atom: bool):
    """(value, extensive): a float, a 1-d vector, or per-atom array[n] / array[n, k]."""
    state = sim.system.state
    mask = sim.system.group_mask(comp.group)
    if comp.style == "erotate/sphere":
        total = 0.0
        w, r, m = state.omega, state.radius, state.rmass
        for i in np.nonzero(mask)[0]:
            total += (w[i, 0] * w[i, 0] + w[i, 1] * w[i, 1] + w[i, 2] * w[i, 2]) * r[i] * r[i] * m[i]
        return total * (0.5 * thermomod.MVV2E.get(sim.system.units, 1.0) * 0.4), True
    if comp.style == "ke":
        total = 0.0
        v, m = state.v, state.rmass
        for i in np.nonzero(mask)[0]:
            total += m[i] * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2])
        return (0.5 * thermomod.MVV2E.get(sim.system.units, 1.0)) * total, True
    if comp.style == "property/atom":
        cols = []
        for name in comp.args:
            col = np.asarray(dumpmod.atom_column(state, sim.system.domain, name), dtype=np.float64)
            cols.append(np.where(mask, col, 0.0))
        return (cols[0] if len(cols) == 1 else np.stack(cols, axis=1)), False
    # reduce
    mode = comp.args[0]
    values = []
    for ref in comp.args[1:]:
        values.append(_reduce_input(sim, ref)[mask])
    out = []
    for vals in values:
        if mode in ("sum", "ave", "sumsq", "avesq"):
            acc = 0.0
            for x in vals.tolist():
                acc += x * x if mode in ("sumsq", "avesq") else x
            if mode in ("ave", "avesq"):
                acc = acc / len(vals) if len(vals) else 0.0
            out.append(acc)
        elif mode == "min":
            out.append(float(vals.min()) if len(vals) else 1e20)
        else:
            out.append(float(vals.max()) if len(vals) else -1e20)
    extensive = mode in ("sum", "sumsq")
    return (out[0] if len(out) == 1 else np.array(out)), extensive


def _reduce_input(sim, ref: str) -> np.ndarray:
    state = sim.system.state
    base, index = ref, None
    if "[" in ref and ref.endswith("]"):
        base, index = ref[:-1].split("[", 1)
        index = int(index)
    if base.startswith(("c_", "v_", "f_")):
        return np.asarray(reference_value(sim, base, index, True), dtype=np.float64)
    col = dumpmod.atom_column(state, sim.system.domain, ref)
    if col is None:
        raise DeckError.at(sim.current_span, f"compute reduce: unknown input '{ref}'")
    return np.asarray(col, dtype=np.float64)


def reference_value(sim, ref: str, index: int | None, per_atom: bool):
    """Value of c_ID[/index], f_ID or v_name for formulas, thermo and dumps."""
    kind, name = ref[:2], ref[2:]
    if kind == "v_":
        return sim.variables.evaluate(name, sim, per_atom=per_atom)
    if kind == "f_":
        raise VariableError(f"fix reference '{ref}' is not supported (no fix provides a value)")
    comp = sim.computes.get(name)
    if comp is None:
        raise VariableError(f"Could not find compute ID '{name}'")
    value, _ = compute_scalar_or_vector(sim, comp, per_atom)
    value = np.asarray(value) if not isinstance(value, float) else value
    if index is not None:
        if isinstance(value, float):
            raise VariableError(f"compute '{name}' has no vector to index")
        if value.ndim == 2:
            return value[:, index - 1]
        return float(value[index - 1]) if value.ndim == 1 and comp.style == "reduce" else value
    return value


# ---- thermo -------------------------------------------------------------------------------


def thermo_value(sim, name: str):
    """A thermo keyword's value now (None if `name` is not a thermo keyword)."""
    s = sim.system
    dom = s.domain
    state = s.state
    if name == "step":
        return float(s.step)
    if name == "atoms":
        return float(state.n)
    if name == "dt":
        return s.dt
    if name == "time":
        return getattr(sim, "atime", 0.0) + (s.step - getattr(sim, "atimestep", 0)) * s.dt
    if name in ("cpu", "elapsed", "elaplong"):
        if name == "cpu":
            return time.perf_counter() - sim.run_started if getattr(sim, "in_run", False) else 0.0
        return float(s.step - sim.run_bounds_steps[0]) if name == "elapsed" else float(s.step)
    if name == "ke":
        return thermomod.translational_ke(state.v, state.rmass, s.units)
    if name == "temp":
        return thermomod.temperature(state.v, state.rmass, s.units)
    if name in ("pe", "press", "evdwl", "ecoul", "epair", "ebond", "eangle", "edihed", "eimp", "emol",
                "elong", "etail", "enthalpy"):
        return 0.0
    if name == "etotal":
        return thermomod.translational_ke(state.v, state.rmass, s.units)
    if dom is None:
        return None
    if name == "vol":
        L = dom.hi - dom.lo
        return float(L[0] * L[1] * L[2])
    if name in ("lx", "ly", "lz"):
        k = "xyz".index(name[1])
        return float(dom.hi[k] - dom.lo[k])
    if name in ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi"):
        k = "xyz".index(name[0])
        return float(dom.lo[k] if name[1:] == "lo" else dom.hi[k])
    return None


def _row_text(sim) -> str:
    t = sim.thermo
    return thermomod.row_line(t.keywords, thermo_row(sim), t.float_format, t.int_format, t.column_formats)


def thermo_row(sim) -> tuple:
    values = []
    norm = sim.thermo.normalise(sim.system.units)
    natoms = sim.system.state.n
    for key in sim.thermo.keywords:
        extensive = key in thermomod.EXTENSIVE
        if key.startswith(("c_", "v_", "f_")):
            base, index = key, None
            if key.endswith("]"):
                base, idx = key[:-1].split("[", 1)
                index = int(idx)
            if base.startswith("c_"):
                comp = sim.computes.get(base[2:])
                if comp is None:
                    raise DeckError.at(sim.current_span, f"Could not find thermo compute ID '{base[2:]}'")
                value, extensive = compute_scalar_or_vector(sim, comp, False)
                if comp.style == "property/atom":
                    raise DeckError.at(sim.current_span, f"Thermo compute '{base[2:]}' is per-atom; thermo needs a "
                                                         "global value (reduce it with compute reduce)")
                value = value if index is None else value[index - 1]
            else:
                value = reference_value(sim, base, index, False)
                extensive = False
        else:
            value = thermo_value(sim, key)
        if norm and extensive and natoms > 0:
            value = value / natoms
        values.append(value)
    return tuple(values)


def _thermo_key_ok(sim, w: Word) -> str:
    key = w.text
    if key.startswith(("c_", "v_", "f_")) or key in thermomod.HEADERS:
        return key
    raise DeckError.at(w.span, f"Invalid keyword '{key}' in thermo_style custom command"
                               f"{did_you_mean(key, thermomod.HEADERS)}")


@handler("thermo")
def do_thermo(sim, cmd):
    n = _int(_word(cmd, 0, "thermo N"), "thermo interval")
    if n < 0:
        raise DeckError.at(cmd.args[0].span, "thermo interval must be >= 0")
    sim.thermo.every = n


@handler("thermo_style")
def do_thermo_style(sim, cmd):
    style = _choice(_word(cmd, 0, "thermo_style style"), ("one", "multi", "custom"), "thermo style")
    if style == "custom":
        _need(cmd, 2, "thermo_style custom keyword ...")
        keys = tuple(_thermo_key_ok(sim, w) for w in cmd.args[1:])
    else:
        keys = thermomod.DEFAULT_KEYWORDS
    if sim.thermo.modified:
        sim.out.both(logout.warning_line("New thermo_style command, previous thermo_modify settings will be lost",
                                         str(cmd.span)))
    sim.thermo = thermomod.Thermo(keywords=keys, every=sim.thermo.every, lost=sim.thermo.lost)


@handler("thermo_modify")
def do_thermo_modify(sim, cmd):
    args = cmd.args
    k = 0
    while k < len(args):
        key = _choice(args[k], ("lost", "norm", "flush", "format", "every", "line", "lost/bond", "temp", "press"),
                      "thermo_modify keyword")
        value = _word(cmd, k + 1, f"{key} value")
        if key == "lost":
            sim.thermo.lost = _choice(value, ("ignore", "warn", "error"), "lost setting")
            sim.system.lost = sim.thermo.lost
        elif key == "norm":
            sim.thermo.norm = _yes_no(value, "norm")
        elif key == "format":
            fmt = _word(cmd, k + 2, "format int|float|N string")
            if value.text == "float":
                sim.thermo.float_format = fmt.text
            elif value.text == "int":
                sim.thermo.int_format = fmt.text
            else:
                sim.thermo.column_formats[_int(value, "thermo column")] = fmt.text
            k += 3
            continue
        k += 2
    sim.thermo.modified = True


# ---- dumps --------------------------------------------------------------------------------


@handler("dump")
def do_dump(sim, cmd):
    _need(cmd, 5, "dump ID group custom N file columns ...")
    did = cmd.args[0].text
    group = _group(sim, cmd.args[1])
    style = cmd.args[2].text
    if style != "custom":
        raise DeckError.at(cmd.args[2].span, f"dump style '{style}' is not supported (only custom)")
    every = _int(cmd.args[3], "dump interval")
    if every <= 0:
        raise DeckError.at(cmd.args[3].span, "Illegal dump command: interval must be > 0")
    if did in sim.dumps:
        raise DeckError.at(cmd.args[0].span, f"Reuse of dump ID '{did}'")
    if len(cmd.args) < 6:
        raise DeckError.at(cmd.span, "dump custom needs at least one column")
    for w in cmd.args[5:]:
        if not dumpmod.is_valid_column(w.text):
            raise DeckError.at(w.span, f"Invalid attribute '{w.text}' in dump custom command"
                                       f"{did_you_mean(w.text, dumpmod.BUILTIN_COLUMNS)}")
    dump = dumpmod.DumpCustom(did, group, every, sim._path(cmd.args[4].text), tuple(w.text for w in cmd.args[5:]))
    sim.dumps[did] = dump


@handler("dump_modify")
def do_dump_modify(sim, cmd):
    did = _word(cmd, 0, "dump_modify ID keyword value").text
    dump = sim.dumps.get(did)
    if dump is None:
        raise DeckError.at(cmd.args[0].span, f"Could not find dump_modify ID '{did}'{did_you_mean(did, sim.dumps)}")
    args = cmd.args[1:]
    k = 0
    while k < len(args):
        key = _choice(args[k], ("sort", "format", "first", "every", "pad", "append", "flush"), "dump_modify keyword")
        if k + 1 >= len(args):
            raise DeckError.at(args[k].span, f"dump_modify {key} needs a value")
        value = args[k + 1]
        if key == "sort":
            if value.text == "off":
                dump.sort_id = False
            elif value.text == "id":
                dump.sort_id = True
            else:
                raise DeckError.at(value.span, "only 'sort id' and 'sort off' are supported")
        elif key == "format":
            if value.text in ("float", "int", "line") and k + 2 < len(args):
                raise DeckError.at(value.span, "Illegal dump_modify command: LIGGGHTS 3.8 takes one format "
                                               "string for the whole line, e.g. format \"%d %.17g ...\"")
            dump.user_format = None if value.text == "none" else value.text
            try:
                dump.formats()
            except ValueError as exc:
                raise DeckError.at(value.span, str(exc)) from None
        elif key == "first":
            dump.first = _yes_no(value, "first")
        elif key == "every":
            if value.text.startswith("v_"):
                name = value.text[2:]
                if not sim.variables.is_equal_style(name):
                    raise DeckError.at(value.span, f"Variable name '{name}' for dump every does not exist "
                                                   "or is not equal-style")
                dump.every_var, dump.next_step = name, None
            else:
                dump.every = _int(value, "every")
                dump.every_var = None
                if dump.every <= 0:
                    raise DeckError.at(value.span, "Illegal dump_modify command: every must be > 0")
        elif key == "pad":
            dump.pad = _int(value, "pad")
        elif key == "append":
            dump.append = _yes_no(value, "append")
        k += 2


@handler("undump")
def do_undump(sim, cmd):
    did = _word(cmd, 0, "undump ID").text
    if did not in sim.dumps:
        raise DeckError.at(cmd.args[0].span, f"Could not find undump ID '{did}'")
    sim.dumps.pop(did).close()


def dump_extra(sim, name: str):
    base, index = name, None
    if name.endswith("]"):
        base, idx = name[:-1].split("[", 1)
        index = int(idx)
    try:
        value = reference_value(sim, base, index, True)
    except VariableError as exc:
        raise DeckError.at(sim.current_span, f"dump column '{name}': {exc}") from None
    value = np.asarray(value, dtype=np.float64)
    if value.ndim == 0:
        return np.full(sim.system.state.n, float(value))
    return value


def write_dumps(sim, setup: bool = False) -> float:
    """Write every dump due at the current step; returns the time spent.

    At a run's setup a dump is written if the step is a multiple of its interval (or it has
    `first yes` and was never written); a `dump_modify every v_name` dump then asks its
    variable for the next step, and again after every frame, as LAMMPS's Output does."""
    t0 = time.perf_counter()
    s = sim.system
    for dump in sim.dumps.values():
        due = dump.due(s.step) if (dump.every_var is None or not setup) else False
        if due or (setup and dump.first and dump.last_step is None):
            try:
                dump.write(s.step, s.state, s.domain, s.group_mask(dump.group), lambda c: dump_extra(sim, c))
            except ValueError as exc:
                raise DeckError.at(sim.current_span, f"dump {dump.id}: {exc}") from None
        if dump.every_var is not None and (setup or due):
            nxt = int(sim.variables.evaluate(dump.every_var, sim))
            if nxt <= s.step:
                raise DeckError.at(sim.current_span, f"Dump every variable returned a bad timestep ({nxt} at "
                                                     f"step {s.step}, dump {dump.id})")
            dump.next_step = nxt
    return time.perf_counter() - t0


# ---- materials and pair style --------------------------------------------------------------


@handler("pair_style")
def do_pair_style(sim, cmd):
    from pyliggghts.config import validate

    sim.system.pair = validate.contact_from_pair_style(cmd)
    sim.pair_command = cmd
    if len(cmd.args) > 1 and cmd.args[1].text == "model":  # 2.x style names never warn
        _whitelist_warning(sim, sim.system.pair)


def _whitelist_warning(sim, spec) -> None:
    from pyliggghts.interp import whitelist

    if not whitelist.is_compiled(spec):
        sim.out.both(whitelist.WARNING_TEXT)


@handler("pair_coeff")
def do_pair_coeff(sim, cmd):
    _need(cmd, 2, "pair_coeff * *")
    if sim.system.pair is None:
        raise DeckError.at(cmd.span, "pair_coeff command before pair_style is defined")
    if len(cmd.args) > 2:
        raise DeckError.at(cmd.args[2].span, "pair_coeff for granular pair styles takes no coefficients "
                                             "(materials come from fix property/global)")


def build_materials(sim):
    from pyliggghts.config import validate

    specs, origins = [], []
    if sim.system.pair is not None:
        specs.append(sim.system.pair)
        origins.append(sim.pair_command.span if sim.pair_command is not None else None)
    for f in sim.system.fixes:
        if isinstance(f, sysmod.WallGranFix):
            specs.append(f.contact)
            origins.append(getattr(sim, "wall_spans", {}).get(f.id))
    if not specs:
        return None
    implied = validate.positional_properties(sim.pair_command) if sim.pair_command is not None else {}
    return validate.material_table(sim.properties, specs, sim.system.n_types, sim.system.units,
                                   sim.soft_particles, sim.hard_particles, origins=origins, implied=implied)


# ---- run ------------------------------------------------------------------------------------


@handler("run")
def do_run_command(sim, cmd):
    n = _int(_word(cmd, 0, "run N"), "number of steps")
    opts = {"upto": False, "pre": True, "post": True}
    rest = cmd.args[1:]
    k = 0
    while k < len(rest):
        key = _choice(rest[k], ("upto", "pre", "post", "start", "stop", "every"), "run keyword")
        if key == "upto":
            opts["upto"] = True
            k += 1
        elif key in ("pre", "post"):
            opts[key] = _yes_no(_word(cmd, k + 2, f"{key} yes|no"), key)
            k += 2
        elif key in ("start", "stop"):
            _int(_word(cmd, k + 2, f"{key} N"), key)
            k += 2
        else:
            raise DeckError.at(rest[k].span, "run every is not supported")
    if opts["upto"]:
        if n < sim.system.step:
            raise DeckError.at(cmd.args[0].span, f"Invalid run command upto value: step {n} is before "
                                                 f"the current step {sim.system.step}")
        n -= sim.system.step
    if n < 0:
        raise DeckError.at(cmd.args[0].span, "Invalid run command N value (must be >= 0)")
    do_run(sim, n, pre=opts["pre"], post=opts["post"])


def _engine_run():
    from pyliggghts.engine import loop

    return loop.run


def _memory_mbytes(sim) -> float:
    nbytes = sum(a.nbytes for a in sim.system.state.arrays.values())
    return 4.0 + nbytes / 1048576.0


def _message(sim, line: str) -> None:
    text = line.rstrip("\n") + "\n"
    if logout.is_screen_only(line):
        sim.out.screen_only(text)
    else:
        sim.out.both(text)


def do_run(sim, nsteps: int, *, pre: bool = True, post: bool = True) -> None:
    """Run `nsteps` with thermo/dump output, LIGGGHTS's run banner and summary."""
    s = sim.system
    if s.domain is None:
        raise DeckError.at(sim.current_span, "Run command before simulation box is defined")
    if sim.engine_run is not None:
        engine = sim.engine_run
    else:
        try:
            engine = _engine_run()
        except ImportError as exc:
            raise DeckError.at(sim.current_span, f"the time-integration engine is not available ({exc})") from None
    s.materials = build_materials(sim)
    s.engine["on_message"] = lambda line: _message(sim, line)
    start = s.step
    sim.run_bounds_steps = (start, start + nsteps)
    if not hasattr(sim, "atimestep"):
        sim.atime, sim.atimestep = 0.0, 0
    if pre or not getattr(sim, "has_run", False):
        if s.pair is not None and s.neighbor.delay != 0:
            sim.out.both(logout.warning_line("It is heavily recommended to use 'neigh_modify delay 0' with "
                                             "granular pair styles", "./src/pair_gran.cpp:237"))
    sim.has_run = True
    if pre:
        sim.out.both(logout.setup_start())
    state = {"setup_done": False, "natoms": s.state.n, "output_time": 0.0}
    sim.lost = type(sim.lost)()  # lost atoms of this run only
    sim.run_started = time.perf_counter()
    sim.in_run = True
    show_progress = nsteps >= 1000 and sim.out.screen_is_terminal()
    state["shown"] = sim.run_started

    def output_setup():
        state["setup_done"] = True
        if pre:  # after the messages of the fix setups, as LIGGGHTS orders them
            sim.out.both(logout.memory_line(_memory_mbytes(sim)))
        sim.out.both(thermomod.header_line(sim.thermo.keywords) + "\n")
        state["output_time"] += write_dumps(sim, setup=True)
        sim.in_run = False  # the first row's cpu is 0, as LIGGGHTS prints it
        sim.out.both(_row_text(sim) + "\n")
        sim.out.flush()
        sim.in_run = True
        sim.run_started = time.perf_counter()

    def on_step(step: int) -> None:
        lost = state["natoms"] - s.state.n
        if lost > 0:
            sim.lost.add(lost, step)
            # LIGGGHTS 3.8 prints no per-loss WARNING even with `lost warn` [obs]: its atom count is
            # updated where atoms are deleted, so thermo's check never sees a difference
        state["natoms"] = s.state.n
        if not state["setup_done"]:
            output_setup()
            if step == start:
                return
        state["output_time"] += write_dumps(sim)
        if show_progress and time.perf_counter() - state["shown"] > 0.5:
            state["shown"] = time.perf_counter()
            sim.out.progress(logout.progress_text(step, start, start + nsteps, state["shown"] - sim.run_started))
        if step == start + nsteps or (sim.thermo.every > 0 and step % sim.thermo.every == 0):
            sim.out.both(_row_text(sim) + "\n")
            sim.out.flush()

    try:
        stats = engine(s, nsteps, pre=pre, on_step=on_step)
    finally:
        sim.in_run = False
    if not state["setup_done"]:
        output_setup()
    seconds = getattr(stats, "loop_time", 0.0) or time.perf_counter() - sim.run_started
    sim.last_stats = stats
    timings = getattr(stats, "timings", {}) or {}
    sim.out.both(logout.run_summary(
        seconds, nsteps, s.state.n, pair_time=timings.get("pair", 0.0), neigh_time=timings.get("neigh", 0.0),
        comm_time=timings.get("comm", 0.0), output_time=state["output_time"],
        nghost=getattr(stats, "n_ghosts", 0), neighbors=getattr(stats, "n_neighbors", 0),
        builds=getattr(stats, "neighbor_builds", 0), dangerous=getattr(stats, "dangerous_builds", 0), post=post))
    if sim.lost.count:
        sim.out.both(logout.lost_line(sim.lost.count, sim.lost.first_step, sim.lost.last_step))
    sim.out.flush()


# ---- variables and flow control --------------------------------------------------------------


@handler("variable")
def do_variable(sim, cmd):
    name = _word(cmd, 0, "variable name style args").text
    style = _word(cmd, 1, "variable name style args").text
    try:
        sim.variables.define(name, style, [a.text for a in cmd.args[2:]])
    except VariableError as exc:
        raise DeckError.at(cmd.args[1].span, str(exc)) from None


@handler("next")
def do_next(sim, cmd):
    _need(cmd, 1, "next variable ...")
    try:
        if sim.variables.next([a.text for a in cmd.args]):
            sim.skip_jump = True
    except VariableError as exc:
        raise DeckError.at(cmd.args[0].span, str(exc)) from None


@handler("jump")
def do_jump(sim, cmd):
    target = _word(cmd, 0, "jump file|SELF [label]").text
    label = cmd.args[1].text if len(cmd.args) > 1 else None
    sim.jump(target, label, cmd.span)


@handler("label")
def do_label(sim, cmd):
    _word(cmd, 0, "label ID")


def _resubstitute(sim, word: Word) -> str:
    """print/if arguments are substituted again (deck_conventions §2.2)."""
    from pyliggghts.deck.parser import substitute
    from pyliggghts.deck.source import LogicalLine

    line = LogicalLine(word.text, word.span)
    return substitute(line, sim.lookup).text


@handler("print")
def do_print(sim, cmd):
    text = " ".join(_resubstitute(sim, w) for w in cmd.args)
    sim.out.both(text + "\n")


@handler("if")
def do_if(sim, cmd):
    """`if "c" then cmds... [elif "c" cmds...]... [else cmds...]` (3.8: no 'then' after elif)."""
    _need(cmd, 3, "if \"condition\" then \"command\" ...")
    args = cmd.args
    if args[1].text != "then":
        raise DeckError.at(args[1].span, "Illegal if command: expected 'then' after the condition")
    k, first = 0, 2
    while True:
        j = first
        while j < len(args) and args[j].text not in ("elif", "else"):
            j += 1
        try:
            value = evaluate_formula(_resubstitute(sim, args[k]), sim.variables, sim)
        except VariableError as exc:
            raise DeckError.at(args[k].span, str(exc)) from None
        if value != 0.0:
            for c in args[first:j]:
                sim.command(c.text)
            return
        if j >= len(args):
            return
        if args[j].text == "else":
            for c in args[j + 1:]:
                sim.command(c.text)
            return
        if j + 1 >= len(args):
            raise DeckError.at(args[j].span, "Illegal if command: elif needs a condition")
        k, first = j + 1, j + 2


@handler("log")
def do_log(sim, cmd):
    name = _word(cmd, 0, "log file|none [append]").text
    append = len(cmd.args) > 1 and cmd.args[1].text == "append"
    sim.out.switch_log(None if name == "none" else sim._path(name), append)


@handler("echo")
def do_echo(sim, cmd):
    sim.out.echo_mode = _choice(_word(cmd, 0, "echo none|screen|log|both"), ("none", "screen", "log", "both"), "echo style")


@handler("include")
def do_include(sim, cmd):
    word = _word(cmd, 0, "include file")
    path = sim._path(word.text)
    if not os.path.exists(path):
        raise DeckError.at(word.span, f"Cannot open input script '{word.text}'")
    sim.push_file(path)


@handler("clear")
def do_clear(sim, cmd):
    for dump in sim.dumps.values():
        dump.close()
    sim.reset()


@handler("quit")
def do_quit(sim, cmd):
    from pyliggghts.interp.interpreter import QuitDeck

    raise QuitDeck()


@handler("shell")
def do_shell(sim, cmd):
    raise DeckError.at(cmd.span, "shell commands are not run by pyliggghts")


# ---- group functions for formulas -------------------------------------------------------------


def group_function(sim, name: str, args: list[str]):
    s = sim.system
    if not args or args[0] not in s.groups:
        raise VariableError(f"Group ID '{args[0] if args else ''}' in variable formula does not exist")
    mask = s.group_mask(args[0])
    state = s.state
    if name == "count":
        return float(mask.sum())
    if name == "mass":
        return float(state.rmass[mask].sum())
    if name in ("xcm", "vcm", "fcm"):
        if len(args) < 2 or args[1] not in ("x", "y", "z"):
            raise VariableError(f"{name}() needs a group and a dimension x, y or z")
        d = "xyz".index(args[1])
        m = state.rmass[mask]
        if name == "fcm":
            return float(state.f[mask, d].sum())
        src = state.x if name == "xcm" else state.v
        total = m.sum()
        return float((src[mask, d] * m).sum() / total) if total > 0 else 0.0
    if name == "bound":
        if len(args) < 2:
            raise VariableError("bound() needs a group and xmin|xmax|ymin|ymax|zmin|zmax")
        d = "xyz".index(args[1][0])
        vals = state.x[mask, d]
        return float(vals.min() if args[1].endswith("min") else vals.max())
    if name == "ke":
        v, m = state.v[mask], state.rmass[mask]
        total = float((m * ((v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1]) + v[:, 2] * v[:, 2])).sum())
        return 0.5 * thermomod.MVV2E.get(s.units, 1.0) * total
    raise VariableError(f"group function '{name}()' is not supported")
