"""`write_restart file` and `read_restart file`: pyliggghts's own, self-contained restart
(io/restart.py holds the file format).

What is stored: the whole System (units, box, boundaries, particles, groups, pair style,
materials, the fixes in deck order with their state, dt, step, neighbour and sort settings),
the engine's carried data (neighbour list, pair histories aligned with it and the tag-keyed
store, wall histories, hold positions and radii, rebuild counters, the last forces and
torques in the particle arrays), every other `saved` field of `interp.state.DeckState`
(regions, computes, insertion templates, distributions and inserters with their generators,
`fix property/global` commands and their fix ids, pair command, lattice, the elapsed-time
origin, ...) and the variables (a variable the new deck already defined keeps its new value).
Not stored, as in LIGGGHTS: dumps, thermo settings, the log, the `restart` command itself.
The file is not LIGGGHTS 3.8's binary layout (3.8 cannot read it); `write_restart` says so in
the log ("Writing restart file F: pyliggghts's own format, ..."), where 3.8 prints nothing.

LIGGGHTS 3.8's own restart file keeps far less: after its read_restart the deck must define
the fixes again (`unfix` of a property/global fix is "Could not find fix ID to delete"), and
the timestep is the unit system's default again.
`restart N file [file2]` writes the same files every N steps during runs (LIGGGHTS's naming).

Exactness: after `read_restart`, `run N pre no` continues the stored engine state without a
new setup, so N + restart + N steps equal 2N steps bit for bit (dumps identical). A plain
`run N` re-does the setup (forces recomputed from the full-step velocities, as the real program
does after its read_restart), which is not bit-identical to the uninterrupted run.
"""

from __future__ import annotations

import dataclasses
import os

from pyliggghts.deck.errors import DeckError
from pyliggghts.io import restart as fmt

from pyliggghts.engine.restart_check import fresh_run_state, system_problem
from pyliggghts.engine.runstate import RunState
from pyliggghts.engine.system import System
from pyliggghts.interp.liggghts_restart import read_liggghts
from pyliggghts.interp.state import RestartSchedule, restart_fields
from pyliggghts.io.liggghts_restart import is_liggghts_restart
from pyliggghts.variables import UnknownValue, Variable
from pyliggghts.interp.words import _int, _need, _word, handler


def _rebuild_kernels(system) -> None:
    from pyliggghts.engine.numba_context import load_numba_context

    load_numba_context()
    from pyliggghts.engine import loop

    loop.reattach_kernels(system)


def write_restart(sim, path: str) -> None:
    """The System (its run state as the end of a run leaves it) under "system", the other
    saved DeckState fields under "sim", the variables under "variables"."""
    from pyliggghts.engine.multisphere import find_clumps

    if find_clumps(sim.system) is not None:  # as in 3.8's public version
        raise fmt.RestartError("Multisphere write_restart is not available (fix multisphere holds clumps)")
    run_state = sim.system.run_state.for_restart(sim.system.state, in_run=sim.in_run)
    system = dataclasses.replace(sim.system, run_state=run_state)
    root = {"system": system, "sim": {name: getattr(sim, name) for name in restart_fields() if name != "system"},
            "variables": sim.variables.variables}
    fmt.save(path, root, sim=sim)


def _same_kind(value, current) -> bool:
    """A stored field has the type the interpreter keeps there (numbers may be int or float)."""
    if value is None or current is None:
        return True
    numbers = (int, float)
    if type(value) in numbers and type(current) in numbers:
        return True
    return isinstance(value, type(current)) or isinstance(current, type(value))


def read_restart(sim, path: str) -> None:
    """Everything is checked before any of it replaces the interpreter's state."""
    root = fmt.load(path, sim=sim)
    if set(root) != {"system", "sim", "variables"} or not isinstance(root["sim"], dict) \
            or not isinstance(root["variables"], dict):
        raise fmt.RestartError(f"{path}: the restart file's contents are not what write_restart writes")
    system = root["system"]
    if isinstance(system, System) and isinstance(system.run_state, RunState):
        system = dataclasses.replace(system, run_state=fresh_run_state(system.run_state))
    problem = system_problem(system)
    if problem is not None:
        raise fmt.RestartError(f"{path} is damaged: {problem}")
    saved = set(restart_fields())
    for name, value in root["sim"].items():
        if name not in saved:
            raise fmt.RestartError(f"the file stores '{name}', which this pyliggghts does not keep")
        current = getattr(sim, name)
        if not _same_kind(value, current):
            raise fmt.RestartError(f"{path} is damaged: '{name}' is a {type(value).__name__}, "
                                   f"expected a {type(current).__name__}")
    for name, var in root["variables"].items():
        if not isinstance(var, Variable) or not isinstance(name, str):
            raise fmt.RestartError(f"{path} is damaged: variable '{name}' is not a variable")
    if sim.dry is None:  # a dry run compiles no kernel
        try:
            _rebuild_kernels(system)
        except (TypeError, ValueError, AttributeError, KeyError, IndexError, ArithmeticError) as exc:
            # an edited material value (say a Poisson ratio of 1e300) overflows the mixing rules
            raise fmt.RestartError(f"{path} is damaged: its fixes cannot be set up again ({exc})") from None
    sim.system = system
    for name, value in root["sim"].items():
        setattr(sim, name, value)
    for name, var in root["variables"].items():
        sim.variables.variables.setdefault(name, var)


def write_periodic(sim, step: int) -> None:
    """`restart N ...`: the files due at the end of run step `step`, after its dumps."""
    for name in sim.periodic_restart.due(step):
        write_restart(sim, name)


@handler("write_restart")
def do_write_restart(sim, cmd):
    name = _word(cmd, 0, "write_restart file")
    if sim.system.domain is None:
        raise DeckError.at(cmd.span, "Write_restart command before simulation box is defined")
    if len(cmd.args) > 1:
        raise DeckError.at(cmd.args[1].span, "write_restart takes one file name (no keywords in pyliggghts)")
    path = sim._path(name.text.replace("*", str(sim.system.step)))
    if sim.dry is not None:  # a dry run writes nothing
        sim.dry.written.add(path)
        return
    if getattr(sim.engine_run, "quiet", False):  # under mpirun rank 0 writes it
        return
    try:
        write_restart(sim, path)
    except fmt.RestartError as exc:
        raise DeckError.at(cmd.span, f"write_restart: {exc}") from None
    except OSError as exc:
        raise DeckError.at(name.span, f"Cannot open restart file {path}: {exc.strerror}") from None
    # 3.8 prints nothing here; the file is not 3.8's binary layout, so say which it is
    sim.out.both(f"Writing restart file {os.path.basename(path)}: pyliggghts's own format, step {sim.system.step}, "
                 f"{sim.system.state.n} atoms (pyliggghts reads it back; LIGGGHTS 3.8 cannot)\n")


@handler("read_restart")
def do_read_restart(sim, cmd):
    _need(cmd, 1, "read_restart file")
    name = cmd.args[0]
    if sim.system.domain is not None:
        raise DeckError.at(cmd.span, "Cannot read_restart after simulation box is defined")
    path = sim._path(name.text)
    if "*" in name.text:  # the file with the largest step
        folder, pattern = os.path.split(path)
        head, tail = pattern.split("*", 1)
        steps = []
        for entry in os.listdir(folder or "."):
            middle = entry[len(head): len(entry) - len(tail)] if tail else entry[len(head):]
            if entry.startswith(head) and entry.endswith(tail) and middle.isdigit():
                steps.append(int(middle))
        if not steps:
            raise DeckError.at(name.span, f"Found no restart file matching {name.text}")
        path = os.path.join(folder, f"{head}{max(steps)}{tail}")
    if sim.dry is not None and path in sim.dry.written:
        raise UnknownValue(f"{path} is written by this deck")  # a dry run did not write it
    if is_liggghts_restart(path):  # a file of LIGGGHTS 3.8 itself
        read_liggghts(sim, path, name.span)
        return
    try:
        read_restart(sim, path)
    except fmt.RestartError as exc:
        raise DeckError.at(name.span, str(exc)) from None
    s = sim.system
    sim.out.both(f"Reading restart file {os.path.basename(path)}: step {s.step}, {s.state.n} atoms, "
                 f"{len(s.fixes)} fixes\n")


@handler("restart")
def do_restart(sim, cmd):
    _need(cmd, 1, "restart N file [file2]")
    every = _int(cmd.args[0], "restart interval")
    periodic = sim.periodic_restart or RestartSchedule()
    if every == 0:
        sim.periodic_restart = None
        return
    if every < 0 or len(cmd.args) not in (2, 3):
        raise DeckError.at(cmd.span, "Illegal restart command: restart N file [file2] with N > 0 "
                                     "(or restart 0)")
    names = [sim._path(w.text) for w in cmd.args[1:]]
    if len(names) == 1:
        periodic.single = (every, names[0])
    else:
        periodic.toggle, periodic.toggled = (every, names[0], names[1]), 0
    sim.periodic_restart = periodic
