"""How the physics modules get compiled: plain Python until the engine asks for numba.

The sub-model modules are read by `pyliggghts --check` (their declarations are the vocabulary),
which must not import numba. So their laws are marked with `@law` (a plain function, callable
from Python as it is) and become numba dispatchers (`njit(cache=True, error_model="numpy")`)
when the engine calls `compile_physics()`: every marked function bound in a loaded
`pyliggghts.physics` module is replaced, in that module's namespace, by its one dispatcher. A
law calling another law by its global name then calls the dispatcher, and each law keeps its
own on-disk cache. `step_function` compiles a sub-model's per-contact step (a closure built by
`make_step`, compiled as part of the kernel that calls it).
"""

from __future__ import annotations

import sys
import types

LAW_OPTIONS = dict(cache=True, error_model="numpy")
_COMPILED: dict = {}  # law function -> its dispatcher


def law(fn):
    """Mark a pure scalar law for numba (compiled by compile_physics)."""
    fn.__law__ = True
    return fn


def _dispatcher(fn):
    if fn not in _COMPILED:
        from numba import njit  # only the engine gets here: --check never imports numba

        _COMPILED[fn] = njit(**LAW_OPTIONS)(fn)
    return _COMPILED[fn]


def compile_physics() -> None:
    """Bind the dispatcher of every marked law in every loaded pyliggghts.physics module."""
    for name, module in list(sys.modules.items()):
        if module is None or not (name == "pyliggghts.physics" or name.startswith("pyliggghts.physics.")):
            continue
        for attr, value in list(vars(module).items()):
            if isinstance(value, types.FunctionType) and getattr(value, "__law__", False) is True:
                setattr(module, attr, _dispatcher(value))


def step_function(fn):
    """A per-contact step or helper closure, compiled into the kernel that calls it."""
    from numba import njit

    return njit(error_model="numpy")(fn)
