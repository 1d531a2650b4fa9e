"""Every field of the interpreter's state, declared once.

`DeckState` is what the deck has set up: `clear` replaces it by a fresh one, as LIGGGHTS's
`clear` deletes and recreates everything but the input (variables, the files being read) and
the log. Its fields made with `saved(...)` are what `write_restart` stores and `read_restart`
puts back (interp/restart.py iterates over them); the others are, as in LIGGGHTS 3.8, not in
a restart file (dumps, thermo settings, the `restart` command) or belong to one run.

`SessionState` is what survives `clear`: the working folder, the engine threads, screen and
log, the variables, the file stack and jump state, and the Python API's record of thermo rows.

The interpreter's attributes are exactly these fields (`Interpreter.__slots__`), so the
handlers read and write `sim.regions`, `sim.thermo_style`, ... and an undeclared attribute is
an AttributeError instead of a field created on the fly.

The small records the handlers share (Compute, LostRecord, ThermoKe, RestartSchedule, Frame,
QuitDeck) are defined here too, below every handler module.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

from pyliggghts.deck.commands import Command
from pyliggghts.deck.errors import SourceSpan
from pyliggghts.deck.source import LogicalLine
from pyliggghts.engine.system import System
from pyliggghts.interp.dryrun import DryRun
from pyliggghts.geometry.lattice import Lattice
from pyliggghts.geometry.regions import Region
from pyliggghts.variables import VariableStore
from pyliggghts.output.dump import DumpCustom
from pyliggghts.output.log import Output
from pyliggghts.output.thermo import Thermo

if TYPE_CHECKING:
    from pyliggghts.engine.loop import RunStats


class QuitDeck(Exception):
    """`quit`: stop reading the deck (not an error)."""


@dataclass
class Frame:
    """One file being read: its logical lines, the next one to run and the echo cursor."""

    path: str
    lines: list[LogicalLine]
    raw: list[str]
    pc: int = 0
    echoed: int = 0  # physical lines (1-based count) already echoed


@dataclass
class Compute:
    """A `compute` of the deck. For style temp: `dynamic` (recount the group's atoms at every
    evaluation), `extra_dof` (degrees of freedom taken off, None: the dimension) and `natoms`,
    the group's atom count at the last run setup (None before the first run); com and msd
    also keep the group's mass from then in `masstotal`."""

    id: str
    group: str
    style: str
    args: tuple[str, ...]
    span: SourceSpan | None = None
    dynamic: bool = False
    extra_dof: int | None = None
    natoms: int | None = None
    masstotal: float | None = None
    options: Any = None  # the style's parsed arguments (coord/atom: cutoff, type ranges, mix)


def default_computes() -> dict[str, Compute]:
    """The computes LIGGGHTS 3.8 defines before the deck: thermo_temp (temp of all) and
    thermo_kin_eng (ke of all)."""
    return {"thermo_temp": Compute("thermo_temp", "all", "temp", ()),
            "thermo_kin_eng": Compute("thermo_kin_eng", "all", "ke", ())}


@dataclass
class LostRecord:
    """Atoms lost in one run: how many, and the first and last step that lost some."""

    count: int = 0
    first_step: int | None = None
    last_step: int | None = None

    def add(self, count: int, step: int) -> None:
        if count <= 0:
            return
        self.count += count
        self.first_step = step if self.first_step is None else self.first_step
        self.last_step = step


@dataclass(frozen=True)
class ThermoKe:
    """What a formula's `ke` reads between runs: LIGGGHTS's thermo keeps its ke compute and its
    normalisation from the last thermo row, so a formula gets that row's value, stale or not.

    owner: the thermo settings whose run initialised the compute (a new thermo_style drops it);
    step: the step of the last evaluation; value: the compute's scalar, as the row divided it;
    natoms: the row's divisor (0 = no division: norm off, or no atoms).
    """

    owner: object
    step: int
    value: float
    natoms: int


@dataclass
class RestartSchedule:
    """`restart N file` (one file per write: `*` → step, else `.step` appended) and
    `restart N file1 file2` (toggling between two names); both modes may be active."""

    single: tuple[int, str] | None = None
    toggle: tuple[int, str, str] | None = None
    toggled: int = 0

    def due(self, step: int) -> list[str]:
        """The files to write at the end of run step `step` (the toggle advances)."""
        names = []
        if self.single is not None and step % self.single[0] == 0:
            name = self.single[1]
            names.append(name.replace("*", str(step)) if "*" in name else f"{name}.{step}")
        if self.toggle is not None and step % self.toggle[0] == 0:
            names.append(self.toggle[1 + self.toggled % 2])
            self.toggled += 1
        return names


def saved(default: Any = dataclasses.MISSING, *, factory: Callable | Any = dataclasses.MISSING):
    """A DeckState field that write_restart stores and read_restart restores."""
    if factory is not dataclasses.MISSING:
        return field(default_factory=factory, metadata={"restart": True})
    return field(default=default, metadata={"restart": True})


@dataclass
class DeckState:
    """What the deck has defined; `clear` makes a fresh one (see the module docstring)."""

    # ---- stored in a restart file ----------------------------------------------------------
    system: System = saved(factory=System)  # units, box, atoms, groups, pair, fixes, dt, step, engine data
    boundary: tuple[tuple[str, str], ...] = saved((("p", "p"),) * 3)  # until `boundary`, LAMMPS's p p p
    comm_cutoff: float = saved(0.0)  # `comm_modify cutoff`
    regions: dict[str, Region] = saved(factory=dict)
    computes: dict[str, Compute] = saved(factory=default_computes)
    properties: dict[str, Command] = saved(factory=dict)  # `fix property/global` commands by property name
    property_fix_ids: dict[str, str] = saved(factory=dict)  # property/global fix id → its property name
    insert_objects: dict[str, object] = saved(factory=dict)  # particle templates, distributions, inserters by fix id
    wall_spans: dict[str, SourceSpan] = saved(factory=dict)  # `fix wall/gran` lines by fix id (material errors)
    pair_command: Command | None = saved(None)
    pair_coeffs: set[tuple[int, int]] = saved(factory=set)  # type pairs (i <= j) given a pair_coeff
    lattice: Lattice | None = saved(None)
    soft_particles: bool = saved(False)
    hard_particles: bool = saved(False)
    dt_set: bool = saved(False)  # a `timestep` was given: `units` no longer resets dt
    atime: float = saved(0.0)  # elapsed time at the last timestep change (time = atime + (step - atimestep)·dt)
    atimestep: int = saved(0)
    has_run: bool = saved(False)  # LIGGGHTS's first_update: the first run always does its setup

    # ---- not in a restart file (as in LIGGGHTS 3.8) ------------------------------------------
    dumps: dict[str, DumpCustom] = field(default_factory=dict)
    thermo_style: Thermo = field(default_factory=Thermo)  # thermo, thermo_style, thermo_modify
    units_span: SourceSpan | None = None  # the `units` style word (for the granular-units error)
    neigh_modify_span: SourceSpan | None = None  # the `neigh_modify` that set delay/every
    periodic_restart: RestartSchedule | None = None  # `restart N file [file2]`
    foreign_restart: Any = None  # io.liggghts_restart.PendingRestart: a LIGGGHTS file's fix state, until the first run

    # ---- one run's bookkeeping -----------------------------------------------------------------
    lost: LostRecord = field(default_factory=LostRecord)
    run_bounds_steps: tuple[int, int] = (0, 0)  # first and last step of the current/last run
    run_ramp_steps: tuple[int, int] = (0, 0)  # what ramp() spans: the run, or its `start`/`stop`
    run_started: float = 0.0  # perf_counter at the run's start (thermo cpu)
    in_run: bool = False
    in_thermo_row: bool = False  # a thermo row is being evaluated (part of the run)
    last_stats: RunStats | None = None
    compute_invoked: dict[str, tuple] = field(default_factory=dict)  # id → (compute, step, value, extensive)
    thermo_ke: ThermoKe | None = None
    thermo_per_cpu: dict[str, tuple[float, float]] = field(default_factory=dict)  # tpcpu/spcpu: (value, cpu) last seen


@dataclass
class SessionState:
    """What survives `clear` (LIGGGHTS keeps its input and log across a clear)."""

    cwd: str  # relative file names in the deck resolve against it
    threads: int  # engine threads (-threads N)
    out: Output  # screen, log file and echo mode
    variables: VariableStore  # also written to restart files: read_restart adds those the deck lacks
    engine_run: Callable | None = None  # replaces engine.loop.run (tests)
    dry: DryRun | None = None  # --check: read and validate every line, run and write nothing
    frames: list[Frame] = field(default_factory=list)  # the files being read, innermost last
    skip_jump: bool = False  # `next` exhausted a variable: skip the next `jump`
    jumps: dict[tuple, int] = field(default_factory=dict)  # jump line -> times taken since its loop last ended
    current_span: SourceSpan | None = None  # the command being executed
    parsed_files: dict[tuple, tuple] = field(default_factory=dict)  # (path, mtime, size) → (lines, raw)
    thermo_rows: list[tuple] = field(default_factory=list)  # (run index, keywords, values) of each row
    run_count: int = 0  # runs started (the API's thermo table numbers them)


def restart_fields() -> tuple[str, ...]:
    """Names of the DeckState fields a restart file holds, in declaration order."""
    return tuple(f.name for f in dataclasses.fields(DeckState) if f.metadata.get("restart"))


def state_fields() -> tuple[str, ...]:
    """Every declared field: the interpreter's attributes."""
    return tuple(f.name for cls in (SessionState, DeckState) for f in dataclasses.fields(cls))
