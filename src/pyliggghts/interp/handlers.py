"""One small function per deck command, found through `HANDLERS` (no if-chains on names).

Each handler takes the `Interpreter` and the parsed `Command`, checks its words (every
problem is a DeckError pointing at the offending word) and changes the System or the
interpreter state. Semantics and defaults are LIGGGHTS 3.8's: `region` and `create_atoms
single` default to `units box`, `velocity` too, `thermo_modify lost` defaults to ignore, the
default thermo style is `step atoms ke cpu`.
"""

from __future__ import annotations

from pyliggghts.deck.errors import DeckError, did_you_mean
from pyliggghts.engine import system as sysmod
from pyliggghts.output import log as logout

from pyliggghts.interp.vocabulary import name_problem
from pyliggghts.interp.words import (DEFAULT_DT, DEFAULT_SKIN, HANDLERS, _choice, _float, _int, _need, _word,
                                     _yes_no, handler)

# the other command families register their handlers in HANDLERS when imported; the names
# below are what interpreter.py and the Python API use
from pyliggghts.interp import atoms, ave_time, edit_atoms, fix_modify, fixes, flow, outputs, pair, restart, runner  # noqa: F401
from pyliggghts.interp import ave_atom, ave_histo, ave_spatial, store_fixes  # noqa: F401
from pyliggghts.interp.atoms import group_function
from pyliggghts.interp.fixes import FIX_STYLES, reference_value
from pyliggghts.interp.outputs import dry_reference_value, thermo_value, write_dumps
from pyliggghts.interp.runner import do_run

__all__ = ["HANDLERS", "FIX_STYLES", "do_run", "dry_reference_value", "group_function", "reference_value",
           "thermo_value", "write_dumps"]


# ---- setup commands -------------------------------------------------------------------


@handler("units")
def do_units(sim, cmd):
    style = _word(cmd, 0, "units style")
    if style.text not in DEFAULT_DT:
        raise name_problem("units style", style, list(DEFAULT_DT))
    style = style.text
    if sim.system.domain is not None:
        raise DeckError.at(cmd.span, "units command after simulation box is defined")
    sim.system.units = style
    sim.units_span = cmd.args[0].span
    if not sim.dt_set:
        sim.system.dt = DEFAULT_DT[style]
    sim.system.neighbor.skin = DEFAULT_SKIN[style]


@handler("atom_style")
def do_atom_style(sim, cmd):
    style = _word(cmd, 0, "atom style")
    if style.text not in ("granular", "sphere"):
        raise name_problem("atom style", style, ("granular", "sphere"))
    style = style.text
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


@handler("communicate")
def do_communicate(sim, cmd):
    """`communicate single|multi [vel yes|no] [cutoff R] [group ID]` (3.8 has no comm_modify)."""
    args = [a.text for a in cmd.args]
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
    if d == 2:
        raise DeckError.at(cmd.args[0].span, "not supported yet: dimension 2 (pyliggghts is 3d only)")
    if d != 3:
        raise DeckError.at(cmd.args[0].span, "Illegal dimension command: 2 or 3")
    sim.system.dimension = d


@handler("processors")
def do_processors(sim, cmd):
    """`processors Px Py Pz` (each a count or *): the grid of sub-domains under mpirun."""
    _need(cmd, 3, "three processor counts")
    ranks = getattr(getattr(sim.engine_run, "transport", None), "size", 1)
    grid = []
    for w in cmd.args[:3]:
        if w.text == "*":
            grid.append(0)
        elif w.text.isdigit() and int(w.text) > 0:
            grid.append(int(w.text))
        else:
            raise DeckError.at(w.span, f"Illegal processors command: '{w.text}' is not a positive count or *")
    fixed = [p for p in grid if p]
    product = 1
    for p in fixed:
        product *= p
    where = (f"processors {' '.join(w.text for w in cmd.args[:3])} on {ranks} "
             f"process{'es' if ranks > 1 else ''} (mpirun -np {ranks})")
    if len(fixed) == 3 and product != ranks:
        raise DeckError.at(cmd.args[0].span, f"Specified processors != physical processors (./src/comm.cpp:1952): "
                                             f"{where}")
    if ranks % product:  # LIGGGHTS's factorisation finds no grid with these counts
        raise DeckError.at(cmd.args[0].span, f"Could not create 3d grid of processors (./src/procmap.cpp:97): "
                                             f"{where}")
    sim.system.processors = tuple(grid)


@handler("timestep")
def do_timestep(sim, cmd):
    dt = _float(sim, _word(cmd, 0, "timestep value"), "timestep")
    if dt <= 0:
        raise DeckError.at(cmd.args[0].span, f"the time step must be > 0, got {cmd.args[0].text}")
    # elapsed time is kept per timestep segment (thermo `time` = atime + (step - atimestep)·dt)
    sim.atime = sim.atime + (sim.system.step - sim.atimestep) * sim.system.dt
    sim.atimestep = sim.system.step
    sim.system.dt = dt
    sim.dt_set = True


@handler("reset_timestep")
def do_reset_timestep(sim, cmd):
    """Sets the step only: LIGGGHTS 3.8 keeps the elapsed-time origin, so `time` jumps [obs]."""
    n = _int(_word(cmd, 0, "reset_timestep N"), "timestep")
    if n < 0:
        raise DeckError.at(cmd.args[0].span, "Timestep must be >= 0")
    old = sim.system.step
    sim.system.step = n
    for dump in sim.dumps.values():
        dump.next_step = None
    for fix in sim.system.fixes:  # fixes that keep step numbers (insert/stream) shift them
        shift = getattr(fix, "reset_timestep", None)
        if shift is not None:
            shift(sim.system, n, old)


@handler("compute_modify")
def do_compute_modify(sim, cmd):
    """`compute_modify ID extra N | dynamic yes|no | thermo yes|no` (3.8's three keywords)."""
    cid = _word(cmd, 0, "compute_modify ID keyword value").text
    comp = sim.computes.get(cid)
    if comp is None:
        raise DeckError.at(cmd.args[0].span, f"Could not find compute_modify ID '{cid}'{did_you_mean(cid, sim.computes)}")
    rest = cmd.args[1:]
    if not rest:
        raise DeckError.at(cmd.span, "Illegal compute_modify command: keyword/value pairs expected")
    if cid == "thermo_temp":
        sim.out.both(logout.warning_line("Changing thermo_temp compute object. This object is deprecated and will "
                                         "be removed in the future.", "./src/compute.cpp:161"))
    settings = {}
    for k in range(0, len(rest), 2):
        key = rest[k]
        if key.text not in ("extra", "dynamic", "thermo"):
            raise DeckError.at(key.span, f"Illegal compute_modify command: unknown keyword '{key.text}' "
                                         f"(LIGGGHTS 3.8 has extra, dynamic, thermo)")
        if k + 1 >= len(rest):
            raise DeckError.at(key.span, f"Illegal compute_modify command: '{key.text}' needs a value")
        value = rest[k + 1]
        if key.text == "extra":
            settings["extra_dof"] = _int(value, "extra degrees of freedom")
        else:
            flag = _choice(value, ("yes", "no"), f"compute_modify {key.text} value") == "yes"
            if key.text == "dynamic":
                settings["dynamic"] = flag
    for name, value in settings.items():
        setattr(comp, name, value)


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
        if key in ("delay", "every"):
            sim.neigh_modify_span = cmd.span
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
