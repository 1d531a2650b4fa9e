"""pyliggghts: run LIGGGHTS granular (DEM) decks with a numba contact engine.

Public entry points (imported lazily, so `import pyliggghts` and `pyliggghts.check` never
load numba):
- `check(path)` → list of Diagnostic, what `pyliggghts --check` prints;
- `Simulation`, `run_file` — run decks and inspect the state from Python;
- `read_dump(path)`, `read_log(path)` — dump files / `*` series / `.gz` / custom/vtk files, and thermo tables.
- `sweep(deck, cases, executor=None)` → SweepResult, `run_case(case)` → CaseResult — many runs
  of one deck on a local pool, Dask or MPI (docs/sweep.md).
"""

__version__ = "0.1.0"

_LAZY = {
    "check": ("pyliggghts.checker", "check"),
    "Diagnostic": ("pyliggghts.deck.errors", "Diagnostic"),
    "DeckError": ("pyliggghts.deck.errors", "DeckError"),
    "Simulation": ("pyliggghts.api", "Simulation"),
    "run_file": ("pyliggghts.api", "run_file"),
    "read_dump": ("pyliggghts.io.dump", "read_dump"),
    "read_log": ("pyliggghts.io.dump", "read_log"),
    "sweep": ("pyliggghts.tools.sweep", "sweep"),
    "run_case": ("pyliggghts.tools.sweep_case", "run_case"),
}

__all__ = sorted(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'pyliggghts' has no attribute {name!r}")
