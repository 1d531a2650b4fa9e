"""Checks of a System read from a restart file, before any of it reaches the engine.

The file is data from disk: an edited or damaged one can hold arrays of the wrong type,
shape or length, or indices past the end of the atoms (the compiled kernels do not check
bounds, so such an index would crash the process). `system_problem` returns the first thing
that is not as write_restart leaves it, as text, or None.
"""

from __future__ import annotations

import dataclasses
import functools
import types
import typing

import numpy as np

from pyliggghts.engine.runstate import RunState, WallState
from pyliggghts.engine.state import _PER_ATOM, Domain, ParticleState
from pyliggghts.engine.system import System


class _Bad(Exception):
    pass


def _array(value, what: str, dtype, ndim: int | None = None, rows: int | None = None,
           cols: int | None = None) -> np.ndarray:
    if not isinstance(value, np.ndarray):
        raise _Bad(f"{what} is not an array")
    if value.dtype != np.dtype(dtype):
        raise _Bad(f"{what} has dtype {value.dtype}, expected {np.dtype(dtype)}")
    if ndim is not None and value.ndim != ndim:
        raise _Bad(f"{what} has {value.ndim} dimensions, expected {ndim}")
    if rows is not None and value.shape[0] != rows:
        raise _Bad(f"{what} has {value.shape[0]} rows, expected {rows}")
    if cols is not None and (value.ndim < 2 or value.shape[1] != cols):
        raise _Bad(f"{what} has shape {value.shape}, expected {cols} columns")
    return value


def _indices(value, what: str, limit: int, rows: int | None = None) -> np.ndarray:
    a = _array(value, what, np.int64, 1, rows)
    if len(a) and (a.min() < 0 or a.max() >= limit):
        raise _Bad(f"{what} holds an index outside 0..{limit - 1}")
    return a


def _int(value, what: str, lo: int = 0) -> int:
    if type(value) is not int or value < lo:
        raise _Bad(f"{what} is not an integer >= {lo}")
    return value


def _finite(a: np.ndarray, what: str) -> None:
    if not np.all(np.isfinite(a)):
        raise _Bad(f"{what} holds inf or nan")


def _check_particles(state, n_types: int) -> tuple[int, int]:
    """(n, capacity) of a valid ParticleState."""
    if not isinstance(state, ParticleState):
        raise _Bad("the particles are not a particle state")
    n = _int(state.n, "the atom count")
    arrays = state.arrays
    if not isinstance(arrays, dict) or not set(_PER_ATOM) <= set(arrays):
        raise _Bad("the per-atom arrays are not the ones pyliggghts keeps")
    capacity = None
    for name, (dtype, shape) in _PER_ATOM.items():
        a = _array(arrays[name], f"per-atom array '{name}'", dtype, 1 + len(shape))
        if a.shape[1:] != shape:
            raise _Bad(f"per-atom array '{name}' has shape {a.shape}")
        capacity = len(a) if capacity is None else capacity
        if len(a) != capacity or len(a) < n:
            raise _Bad(f"per-atom array '{name}' has {len(a)} rows for {n} atoms")
    for name in set(arrays) - set(_PER_ATOM):  # a fix's own per-atom data (insert/stream)
        extra = arrays[name]
        if not isinstance(extra, np.ndarray) or extra.ndim == 0 or len(extra) != capacity:
            raise _Bad(f"per-atom array '{name}' does not match the atoms")
    for name in ("x", "v", "omega", "radius", "rmass", "density"):
        _finite(arrays[name][:n], f"per-atom array '{name}'")
    if n and (arrays["radius"][:n].min() <= 0.0 or arrays["rmass"][:n].min() <= 0.0):
        raise _Bad("an atom has a radius or mass <= 0")
    types = arrays["type"][:n]
    if n and (types.min() < 0 or types.max() >= n_types):
        raise _Bad(f"an atom type is outside 1..{n_types}")
    tags = arrays["tag"][:n]
    if n and (tags.min() < 1 or len(np.unique(tags)) != n):
        raise _Bad("atom ids are not distinct positive numbers")
    return n, capacity


def _check_domain(domain) -> None:
    if domain is None:
        return
    if not isinstance(domain, Domain):
        raise _Bad("the box is not a box")
    lo = _array(domain.lo, "the box lower bounds", np.float64, 1, 3)
    hi = _array(domain.hi, "the box upper bounds", np.float64, 1, 3)
    _finite(lo, "the box")
    _finite(hi, "the box")
    if np.any(lo >= hi):
        raise _Bad("the box has a lower bound >= its upper bound")


def _check_walls(walls, n: int) -> None:
    if not isinstance(walls, dict):
        raise _Bad("the wall states are not a table")
    for fid, wall in walls.items():
        if not isinstance(wall, WallState):
            raise _Bad(f"wall '{fid}' has no wall state")
        atoms = _indices(wall.atoms, f"wall '{fid}' atoms", n)
        _array(wall.history, f"wall '{fid}' history", np.float64, 2, len(atoms))
        _array(wall.in_group, f"wall '{fid}' group flags", np.uint8, 1)
        if len(wall.in_group) < n:
            raise _Bad(f"wall '{fid}' group flags cover {len(wall.in_group)} of {n} atoms")


def _check_tag_rows(store, what: str) -> None:
    if not isinstance(store, dict):
        raise _Bad(f"{what} is not a table")
    for fid, pair in store.items():
        if not isinstance(pair, tuple) or len(pair) != 2:
            raise _Bad(f"{what} of '{fid}' is not (tags, rows)")
        tags = _array(pair[0], f"{what} tags of '{fid}'", np.int64, 1)
        _array(pair[1], f"{what} rows of '{fid}'", np.float64, 2, len(tags))


def _check_run_state(rs, n: int, capacity: int) -> None:
    if not isinstance(rs, RunState):
        raise _Bad("the engine state is not a run state")
    nghost = len(_indices(rs.ghost_owner, "the ghost atoms' owners", n))
    _array(rs.ghost_shift, "the ghost atoms' shifts", np.int64, 2, nghost, 3)
    if n + nghost > capacity:
        raise _Bad(f"{nghost} ghost atoms do not fit the per-atom arrays")
    _array(rs.frozen, "the frozen flags", np.uint8, 1)
    _array(rs.report, "the blow-up report", np.int64, 1, 2)
    for name in ("ago", "nextsort", "builds", "dangerous", "list_nlocal"):
        _int(getattr(rs, name), f"the run counter '{name}'")
    if rs.xhold is not None:
        xhold = _array(rs.xhold, "the positions at the last build", np.float64, 2, cols=3)
        if len(xhold) < n:
            raise _Bad(f"the positions at the last build cover {len(xhold)} of {n} atoms")
    if rs.rhold is not None:
        _array(rs.rhold, "the radii at the last build", np.float64, 1)
    list_atoms = n + nghost
    if rs.list_tags is not None:
        list_atoms = len(_array(rs.list_tags, "the neighbour list's atom ids", np.int64, 1))
        if rs.list_nlocal > list_atoms:
            raise _Bad("the neighbour list has more owned atoms than atoms")
    if rs.first is not None or rs.neighbors is not None:
        first = _array(rs.first, "the neighbour list offsets", np.int64, 1)
        neighbors = _indices(rs.neighbors, "the neighbour list", max(list_atoms, 0))
        owned = rs.list_nlocal if rs.list_tags is not None else n
        if (len(first) != owned + 1 or first[0] != 0 or np.any(np.diff(first) < 0)
                or first[-1] != len(neighbors)):
            raise _Bad("the neighbour list offsets do not match the list")
        if rs.valid and rs.list_tags is not None and list_atoms > capacity:
            raise _Bad("the neighbour list has more atoms than the per-atom arrays")
        if rs.history is not None:
            _array(rs.history, "the pair contact histories", np.float64, 2, len(neighbors))
        if rs.touch is not None:
            _array(rs.touch, "the pair contact flags", np.uint8, 1, len(neighbors))
    if rs.tags_end is not None:
        _array(rs.tags_end, "the atom ids at the end of the run", np.int64, 1)
    _check_walls(rs.walls, n)
    _check_tag_rows(rs.wall_store, "the stored wall histories")
    for name in ("bin_grid", "box_hold", "box0", "box_set"):
        value = getattr(rs, name)
        if value is not None:
            if not isinstance(value, tuple) or not all(isinstance(v, np.ndarray) for v in value):
                raise _Bad(f"the run state's '{name}' is not a tuple of arrays")
            for k, v in enumerate(value):
                if v.shape != (3,) or v.dtype.kind not in "if":
                    raise _Bad(f"the run state's '{name}' part {k} has shape {v.shape}")
                _finite(v, f"the run state's '{name}'")


_SCRATCH = dict(pair_kernel=None, pair_token=None, previous_walls={}, mesh_kernels={}, chunk_plan=None,
                ops=None, owned=None, on_message=None, messages=[], in_setup=False, continuing=False)


def fresh_run_state(rs: RunState) -> RunState:
    """The run state without what only a running engine holds (write_restart stores none of
    it; an edited file cannot smuggle any in)."""
    from pyliggghts.engine.fix import FixHooks

    return dataclasses.replace(rs, hooks=FixHooks(), group_bits={}, **_SCRATCH)


@functools.cache
def _hints(cls) -> dict:
    try:
        return typing.get_type_hints(cls)
    except Exception:  # an annotation naming a type only imported for checkers: no check
        return {}


def _fits(value, hint) -> bool:
    """value is of the declared type (containers by their kind, numbers int or float)."""
    if hint is typing.Any or isinstance(hint, typing.TypeVar):
        return True
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        return any(_fits(value, h) for h in typing.get_args(hint))
    if origin is not None:
        hint = origin
    if hint is type(None):
        return value is None
    if hint is float:
        return type(value) in (int, float) or isinstance(value, np.floating)
    if hint is int:
        return (type(value) is int or isinstance(value, np.integer)) and type(value) is not bool
    if hint is bool:
        return isinstance(value, (bool, np.bool_))
    if not isinstance(hint, type):
        return True  # Callable, Literal, ...: not checked
    try:
        return isinstance(value, hint)
    except TypeError:
        return True


def _check_declared(obj, where: str) -> None:
    """Every field of a pyliggghts dataclass holds a value of its declared type."""
    cls = type(obj)
    hints = _hints(cls)
    for f in dataclasses.fields(obj):
        if f.name in hints and hasattr(obj, f.name) and not _fits(getattr(obj, f.name), hints[f.name]):
            raise _Bad(f"{where}.{f.name} is a {type(getattr(obj, f.name)).__name__}, "
                       f"expected {hints[f.name]}")


def _check_every_array(value, seen: set, path: str) -> None:
    """No array anywhere in the graph holds objects or non-numeric data, and every field of
    a declared (dataclass) object has its declared type."""
    stack = [(value, path)]
    while stack:
        obj, where = stack.pop()
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        if isinstance(obj, np.ndarray):
            if obj.dtype.kind not in "biufc":
                raise _Bad(f"{where} is an array of {obj.dtype}")
        elif isinstance(obj, dict):
            stack.extend((v, f"{where}[{k!r}]") for k, v in obj.items())
        elif isinstance(obj, (list, tuple, set, frozenset)):
            stack.extend((v, f"{where}[{k}]") for k, v in enumerate(obj))
        elif hasattr(obj, "__dict__") and type(obj).__module__.startswith("pyliggghts."):
            if dataclasses.is_dataclass(obj):
                _check_declared(obj, where)
            stack.extend((v, f"{where}.{k}") for k, v in vars(obj).items())


def system_problem(system) -> str | None:
    """What is wrong with a System read from a restart file, or None."""
    try:
        if not isinstance(system, System):
            raise _Bad("it holds no simulation")
        n_types = _int(system.n_types, "the number of atom types")
        n, capacity = _check_particles(system.state, n_types)
        _check_domain(system.domain)
        if type(system.step) is not int or system.step < 0:
            raise _Bad("the step is not an integer >= 0")
        dt = system.dt
        if type(dt) not in (int, float) or not np.isfinite(dt) or dt <= 0.0:
            raise _Bad("the timestep is not a number > 0")
        if not isinstance(system.fixes, list) or not isinstance(system.groups, dict):
            raise _Bad("the fixes or groups are not lists")
        _check_run_state(system.run_state, n, capacity)
        _check_every_array(system, set(), "system")
    except _Bad as exc:
        return str(exc)
    return None
