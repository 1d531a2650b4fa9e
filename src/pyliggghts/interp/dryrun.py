"""What the interpreter keeps when it reads a deck without running it (`pyliggghts --check`).

An `Interpreter` built with `dry_run=True` carries one `DryRun`; every handler runs as usual,
except that nothing is written (log, dumps, data and restart files), no shell command is
run, each `jump` is taken once, and `run` validates and builds everything the engine would get
(materials, contact models, wall setup) but runs no step. After a run of N > 0 steps the
atoms' positions, velocities and forces, compute results and run-time thermo keywords are
UNKNOWN (pyliggghts.variables): formulas propagate it instead of guessing a value.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pyliggghts.deck.errors import Diagnostic


@dataclass
class DryRun:
    runs: int = 0  # `run` commands validated
    atoms_unknown: bool = False  # a run of N > 0 steps has "happened": atom data is not known
    warnings: list[Diagnostic] = field(default_factory=list)  # what the real run would warn about
    written: set[str] = field(default_factory=set)  # restart files the deck would have written
    maybe_defined: set[str] = field(default_factory=set)  # variables of `if` branches not taken or taken
    jumps_taken: set[tuple] = field(default_factory=set)  # (file, line) of each `jump` followed once

    def clear(self) -> None:
        """`clear`: a fresh box and fresh atoms (the count of runs is kept)."""
        self.atoms_unknown = False


def warn(sim, diagnostic: Diagnostic) -> None:
    """A warning of the dry run (validation warnings the real run does not print)."""
    if sim.dry is not None:
        sim.dry.warnings.append(diagnostic)
