"""How the physics modules get compiled: plain Python until the engine asks for numba.

The sub-model modules are read by `pyliggghts --check` (their declarations are the vocabulary),
which must not import numba. So their laws are marked with `@law` (a plain function, callable
from Python as it is) and become numba dispatchers (`njit(cache=True, error_model="numpy")`)
when the engine calls `compile_physics()`: every marked function bound in a loaded
`pyliggghts.physics` module is replaced, in that module's namespace, by its one dispatcher. A
law calling another law by its global name then calls the dispatcher, and each law keeps its
own on-disk cache. `step_function` compiles a sub-model's per-contact step (a closure built by
`make_step`, compiled as part of the kernel that calls it).

Exact and fast code. Everything above is compiled with `fastmath=False` set explicitly: numba
lets a callee inherit `fastmath` from its caller when the callee leaves it unset, and a
dispatcher keeps one compiled version per signature (the disk cache does not key on flags
either), so an exact law first reached from a fast kernel would stay fast for the whole
process and in the cache. The opt-in fast mode (`-mode fast`) therefore never calls these
dispatchers: `fast_twin` builds, for a compiled function, its twin with `fastmath=True`, the
same byte code and its globals and closure cells rebound to the twins of the compiled
functions they name. A twin's qualified name ends in FAST_SUFFIX, which gives it its own
files in numba's disk cache.
"""

from __future__ import annotations

import math
import sys
import types

LAW_OPTIONS = dict(cache=True, error_model="numpy", fastmath=False)
STEP_OPTIONS = dict(error_model="numpy", fastmath=False)
FAST_SUFFIX = "__fastmath"
_COMPILED: dict = {}  # law function -> its dispatcher
_TWINS: dict = {}  # id(dispatcher or stub) -> (it, its fast twin)


def law(fn):
    """Mark a pure scalar law for numba (compiled by compile_physics)."""
    fn.__law__ = True
    return fn


@law
def sqrt(x):
    """√x, correctly rounded (IEEE 754). Plain math.sqrt in Python; compiled, it is the CPU's
    square-root instruction (LLVM's llvm.sqrt), the same bits as the C library's sqrt for every
    input, without the library call that numba makes for math.sqrt (kept there for errno on
    x < 0, which LLVM cannot drop unless it proves x ≥ 0)."""
    return math.sqrt(x)


_PLAIN_SQRT = sqrt


def _compiled_sqrt():
    from numba import njit, types as nbtypes
    from numba.extending import intrinsic

    @intrinsic
    def llvm_sqrt(typingctx, x):
        def codegen(context, builder, signature, args):
            fn = builder.module.declare_intrinsic("llvm.sqrt", [args[0].type])
            return builder.call(fn, args)
        return nbtypes.float64(nbtypes.float64), codegen

    @njit(inline="always", **STEP_OPTIONS)
    def compiled_sqrt(x):
        return llvm_sqrt(float(x))
    return compiled_sqrt


def _dispatcher(fn):
    if fn not in _COMPILED:
        from numba import njit  # only the engine gets here: --check never imports numba

        _COMPILED[fn] = _compiled_sqrt() if fn is _PLAIN_SQRT else njit(**LAW_OPTIONS)(fn)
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

    return njit(**STEP_OPTIONS)(fn)


def register_fast_stub(stub, fast_stub) -> None:
    """Use `fast_stub` (an @overload'ed function compiled with fastmath) wherever a twinned
    function names `stub` (its exact counterpart)."""
    _TWINS[id(stub)] = (stub, fast_stub)


def fast_twin(dispatcher):
    """The fastmath twin of a numba dispatcher (memoised): same byte code, same options but
    fastmath=True, its globals and closure cells that are dispatchers (or registered stubs)
    replaced by their twins. Inline functions stay inline; cached ones are cached under the
    twin's own name. Not bit-identical to the exact code, by design."""
    import types as pytypes

    from numba import njit
    from numba.core.dispatcher import Dispatcher

    known = _TWINS.get(id(dispatcher))
    if known is not None:
        return known[1]
    fn = dispatcher.py_func
    names = dict(fn.__globals__)
    for name in fn.__code__.co_names:
        value = names.get(name)
        if isinstance(value, Dispatcher):
            names[name] = fast_twin(value)
        elif id(value) in _TWINS:
            names[name] = _TWINS[id(value)][1]
    cells = None
    if fn.__closure__ is not None:
        cells = tuple(pytypes.CellType(fast_twin(c.cell_contents) if isinstance(c.cell_contents, Dispatcher)
                                       else _TWINS[id(c.cell_contents)][1] if id(c.cell_contents) in _TWINS
                                       else c.cell_contents) for c in fn.__closure__)
    twin_fn = pytypes.FunctionType(fn.__code__, names, fn.__name__, fn.__defaults__, cells)
    twin_fn.__qualname__ = fn.__qualname__ + FAST_SUFFIX
    twin_fn.__module__ = fn.__module__
    twin_fn.__doc__ = fn.__doc__
    options = {k: v for k, v in dispatcher.targetoptions.items() if k != "nopython"}
    options["fastmath"] = True
    cache = type(dispatcher._cache).__name__ != "NullCache"
    twin = njit(cache=cache, **options)(twin_fn)
    _TWINS[id(dispatcher)] = (dispatcher, twin)
    return twin
