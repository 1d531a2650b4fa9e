"""`write_restart file` and `read_restart file`: pyliggghts's own, self-contained restart
(io/restart.py holds the file format).

What is stored: the whole System (units, box, boundaries, particles, groups, pair style,
materials, the fixes in deck order with their state, dt, step, neighbour and sort settings),
the engine's carried data (neighbour list, pair histories aligned with it and the tag-keyed
store, wall histories, hold positions and radii, rebuild counters, the last forces and
torques in the particle arrays), and the interpreter's regions, computes, insertion templates,
distributions and inserters (with their generators), `fix property/global` commands, pair
command, lattice and variables (a variable the new deck already defined keeps its new value).
Not stored, as in LIGGGHTS: dumps, thermo settings, the log, the `restart` command itself.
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

from pyliggghts.interp.variables import UnknownValue
from pyliggghts.interp.words import _int, _need, _word, handler

# interpreter attributes stored besides `system` (all plain data or pyliggghts objects)
SIM_FIELDS = ("boundary", "comm_cutoff", "regions", "computes", "properties", "insert_objects",
              "pair_command", "lattice", "soft_particles", "hard_particles", "dt_set", "atime",
              "atimestep", "has_run")


def _engine_for_saving(system, in_run: bool) -> dict:
    """The engine dict without callbacks and compiled kernels (rebuilt by `_rebuild_kernels`).
    Written during a run (`restart N`), the copy gets what the loop's end of run would keep
    (the pair list with its atoms' tags, wall histories by tag, atom tags, valid), so that `run N pre no`
    continues it exactly; the live engine is not touched."""
    out = {}
    for key, value in system.engine.items():
        if callable(value):
            continue
        if key == "loop" and value is not None:
            eng = value
            extra = {}
            if in_run:
                st = system.state
                tags = st.tag.copy()
                extra = {"tags_end": tags, "valid": True,
                         "wall_store": {w.fix.id: w.by_tag(tags) for w in eng.walls}}
                if eng.first is not None and eng.pair_kernel is not None:
                    # as the loop's end of run: the list and its tags; the next setup makes the store
                    extra.update(list_tags=st.arrays["tag"][: st.n + eng.nghost].copy(), list_nlocal=st.n,
                                 store=None)
            value = dataclasses.replace(eng, pair_kernel=None, pair_token=None, ops=None, chunk_plan=None,
                                        walls=[dataclasses.replace(w, kernel=None) for w in eng.walls], **extra)
        out[key] = value
    return out


def _rebuild_kernels(system) -> None:
    from pyliggghts.engine import loop

    eng = system.engine.get("loop")
    if eng is None:
        return
    if system.pair is not None and system.materials is not None:
        eng.pair_kernel = loop.make_pair_kernel(system.pair, system.materials)
        eng.pair_token = (system.pair, id(system.materials))
    for wall in eng.walls:
        wall.kernel = loop.make_wall_kernel(wall.fix, wall.materials or system.materials)


def write_restart(sim, path: str) -> None:
    system = dataclasses.replace(sim.system, engine=_engine_for_saving(sim.system, bool(getattr(sim, "in_run", False))))
    root = {"system": system, "sim": {name: getattr(sim, name) for name in SIM_FIELDS if hasattr(sim, name)},
            "variables": sim.variables.variables}
    fmt.save(path, root, sim=sim)


def read_restart(sim, path: str) -> None:
    root = fmt.load(path, sim=sim)
    system = root["system"]
    if sim.dry is None:  # a dry run compiles no kernel
        _rebuild_kernels(system)
    sim.system = system
    for name, value in root["sim"].items():
        setattr(sim, name, value)
    for name, var in root["variables"].items():
        sim.variables.variables.setdefault(name, var)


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
    try:
        write_restart(sim, path)
    except fmt.RestartError as exc:
        raise DeckError.at(cmd.span, f"write_restart: {exc}") from None
    except OSError as exc:
        raise DeckError.at(name.span, f"Cannot open restart file {path}: {exc.strerror}") from None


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
    try:
        read_restart(sim, path)
    except fmt.RestartError as exc:
        raise DeckError.at(name.span, str(exc)) from None
    s = sim.system
    sim.out.both(f"Reading restart file {os.path.basename(path)}: step {s.step}, {s.state.n} atoms, "
                 f"{len(s.fixes)} fixes\n")


@dataclasses.dataclass
class PeriodicRestart:
    """`restart N file` (one file per write: `*` → step, else `.step` appended) and
    `restart N file1 file2` (toggling between two names); both modes may be active."""

    single: tuple[int, str] | None = None
    toggle: tuple[int, str, str] | None = None
    toggled: int = 0

    def write_due(self, sim, step: int) -> None:
        """Called at the end of every run step (not the setup step), after the dumps."""
        if self.single is not None and step % self.single[0] == 0:
            name = self.single[1]
            write_restart(sim, name.replace("*", str(step)) if "*" in name else f"{name}.{step}")
        if self.toggle is not None and step % self.toggle[0] == 0:
            write_restart(sim, self.toggle[1 + self.toggled % 2])
            self.toggled += 1


@handler("restart")
def do_restart(sim, cmd):
    _need(cmd, 1, "restart N file [file2]")
    every = _int(cmd.args[0], "restart interval")
    periodic = getattr(sim, "periodic_restart", None) or PeriodicRestart()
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
