"""pyliggghts's own restart files: one `.npz` holding a JSON description and the numpy arrays.

    save(path, root: dict, *, sim=None) -> None      root: name → value (the Simulation's parts)
    load(path, *, sim=None) -> dict

Unlike LIGGGHTS's binary restart (after which the deck redefines its styles and fixes) the
file is self-contained: the caller stores the whole System (settings, particles incl. ghost
slots, materials, pair style, fixes in deck order, groups, the engine's run state: neighbour
list, pair and wall contact histories, hold positions, rebuild counters) and the interpreter's
regions, computes, insertion objects with
their random-generator states, `fix property/global` commands and variables.

Encoding (no pickle): JSON for plain values (floats through repr, so exact; inf/nan as JSON's
Infinity/NaN), `{"__nd__": k}` for array k of the npz (dtype and shape kept), tuples, dicts with
any keys, IntEnums, numpy scalars, and objects of pyliggghts's own classes as
`{"__obj__": "module:Class", "state": {...}}`, rebuilt on load without calling `__init__` (so
frozen dataclasses too). An object or array met twice is stored once and referenced
(`{"__ref__": n}`), so shared state (a region used by an inserter and by `sim.regions`, a
template's generator) stays shared. The interpreter (`sim`) is a marker, relinked on load.
Only classes whose module starts with `pyliggghts.` are rebuilt; anything else (a file, a
function, a numba kernel) is refused with its path in the object graph, and kernels are rebuilt
by the caller. SCHEMA is bumped when the layout changes; older files are refused with a message.
"""

from __future__ import annotations

import enum
import importlib
import io
import json
import os
import zipfile
import zlib
from typing import Any

import numpy as np

SCHEMA = 2  # 2: the engine run state is a RunState (was a dict with an _Engine)
MAGIC = "pyliggghts-restart"


class RestartError(Exception):
    """A restart file that cannot be written or read (message says what and where)."""


class _Encoder:
    def __init__(self, sim):
        self.sim = sim
        self.arrays: dict[str, np.ndarray] = {}
        self.memo: dict[int, int] = {}  # id(obj) → reference number
        self.keep: list = []  # keeps memoised objects alive while encoding (ids stay unique)

    def _remember(self, obj) -> int | None:
        ref = self.memo.get(id(obj))
        if ref is None:
            self.memo[id(obj)] = len(self.memo)
            self.keep.append(obj)
        return ref

    def encode(self, obj, path: str):
        if obj is None or isinstance(obj, (bool, str)):
            return obj
        if isinstance(obj, enum.Enum):
            return {"__enum__": _class_name(type(obj)), "v": obj.value}
        if isinstance(obj, (int, float)) and type(obj) in (int, float):
            return obj
        if isinstance(obj, np.generic):
            return {"__np__": obj.dtype.str, "v": obj.item()}
        if self.sim is not None and obj is self.sim:
            return {"__sim__": 1}
        if isinstance(obj, np.ndarray):
            if obj.dtype == object:
                raise RestartError(f"cannot store {path}: an object array")
            ref = self._remember(obj)
            if ref is not None:
                return {"__ref__": ref}
            key = f"a{len(self.arrays)}"
            self.arrays[key] = obj
            return {"__nd__": key, "id": self.memo[id(obj)]}
        if isinstance(obj, list):
            return [self.encode(v, f"{path}[{k}]") for k, v in enumerate(obj)]
        if isinstance(obj, tuple) and type(obj) is tuple:
            return {"__tuple__": [self.encode(v, f"{path}[{k}]") for k, v in enumerate(obj)]}
        if isinstance(obj, (set, frozenset)):
            return {"__set__": [self.encode(v, f"{path}{{}}") for v in sorted(obj, key=repr)],
                    "frozen": isinstance(obj, frozenset)}
        if type(obj) is dict:
            return {"__dict__": [[self.encode(k, f"{path} key"), self.encode(v, f"{path}[{k!r}]")]
                                 for k, v in obj.items()]}
        cls = type(obj)
        if not cls.__module__.startswith("pyliggghts.") or callable(obj) and not hasattr(obj, "__dict__"):
            raise RestartError(f"cannot store {path}: a {cls.__module__}.{cls.__qualname__}")
        ref = self._remember(obj)
        if ref is not None:
            return {"__ref__": ref}
        number = self.memo[id(obj)]
        state = _object_state(obj)
        if isinstance(obj, tuple):  # a NamedTuple
            state = {"__items__": list(obj)}
        return {"__obj__": _class_name(cls), "id": number,
                "state": {k: self.encode(v, f"{path}.{k}") for k, v in state.items()}}


def _object_state(obj) -> dict:
    state = dict(getattr(obj, "__dict__", {}))
    for klass in type(obj).__mro__:
        for slot in getattr(klass, "__slots__", ()):
            if slot not in ("__dict__", "__weakref__") and hasattr(obj, slot):
                state[slot] = getattr(obj, slot)
    return state


def _class_name(cls) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


def _find_class(name: str):
    module, _, qualname = name.partition(":")
    if not module.startswith("pyliggghts."):
        raise RestartError(f"restart file names a class outside pyliggghts: {name}")
    try:
        obj = importlib.import_module(module)
        for part in qualname.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError):
        raise RestartError(f"restart file needs {name}, which this pyliggghts does not have") from None
    return obj


class _Decoder:
    def __init__(self, arrays, sim):
        self.arrays, self.sim = arrays, sim
        self.refs: dict[int, Any] = {}

    def decode(self, data):
        if isinstance(data, list):
            return [self.decode(v) for v in data]
        if not isinstance(data, dict):
            return data
        if "__nd__" in data:
            value = np.array(self.arrays[data["__nd__"]])
            self.refs[data["id"]] = value
            return value
        if "__ref__" in data:
            return self.refs[data["__ref__"]]
        if "__tuple__" in data:
            return tuple(self.decode(v) for v in data["__tuple__"])
        if "__set__" in data:
            items = [self.decode(v) for v in data["__set__"]]
            return frozenset(items) if data["frozen"] else set(items)
        if "__dict__" in data:
            return {self._key(k): self.decode(v) for k, v in data["__dict__"]}
        if "__enum__" in data:
            return _find_class(data["__enum__"])(data["v"])
        if "__np__" in data:
            return np.dtype(data["__np__"]).type(data["v"])
        if "__sim__" in data:
            return self.sim
        if "__obj__" in data:
            cls = _find_class(data["__obj__"])
            if issubclass(cls, tuple):
                value = cls(*[self.decode(v) for v in data["state"]["__items__"]])
                self.refs[data["id"]] = value
                return value
            obj = object.__new__(cls)
            self.refs[data["id"]] = obj
            for k, v in data["state"].items():
                object.__setattr__(obj, k, self.decode(v))
            return obj
        raise RestartError(f"restart file: unknown entry {sorted(data)}")

    def _key(self, k):
        value = self.decode(k)
        return tuple(value) if isinstance(value, list) else value


def save(path: str, root: dict, *, sim=None) -> None:
    enc = _Encoder(sim)
    body = {name: enc.encode(value, name) for name, value in root.items()}
    meta = json.dumps({"magic": MAGIC, "schema": SCHEMA, "root": body}, allow_nan=True)
    buffer = io.BytesIO()
    np.savez(buffer, __meta__=np.frombuffer(meta.encode(), dtype=np.uint8), **enc.arrays)
    write_atomically(path, buffer.getvalue())


def write_atomically(path: str, data: bytes) -> None:
    """The file appears whole or not at all: written under a hidden temporary name in the
    same folder, then renamed (a full disk leaves no cut file that `read_restart r.*` would
    pick). OSError as open/write give it; the temporary file is removed."""
    folder, name = os.path.split(path)
    temporary = os.path.join(folder, f".{name}.partial-{os.getpid()}")
    try:
        with open(temporary, "wb") as f:
            f.write(data)
        os.replace(temporary, path)
    except BaseException:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise


NOT_OURS = "is neither a pyliggghts restart file nor one of LIGGGHTS 3.8"


def load(path: str, *, sim=None) -> dict:
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise RestartError(f"Cannot open restart file {path}") from None
    except IsADirectoryError:
        raise RestartError(f"Cannot open restart file {path}: it is a folder") from None
    except PermissionError:
        raise RestartError(f"Cannot open restart file {path}: permission denied") from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error, KeyError):
        # numpy's own text (pickles, magic strings) would only confuse: one line instead
        if os.path.isfile(path) and os.path.getsize(path) == 0:
            raise RestartError(f"{path} is empty (not a pyliggghts restart file)") from None
        raise RestartError(f"{path} {NOT_OURS}") from None
    if "__meta__" not in arrays:
        raise RestartError(f"{path} is not a pyliggghts restart file (no description)")
    try:
        meta = json.loads(arrays.pop("__meta__").tobytes().decode())
    except (ValueError, UnicodeDecodeError, RecursionError):
        raise RestartError(f"{path}: the restart file's description is damaged") from None
    if not isinstance(meta, dict) or meta.get("magic") != MAGIC:
        raise RestartError(f"{path} is not a pyliggghts restart file")
    if meta.get("schema") != SCHEMA:
        raise RestartError(f"{path} has restart schema {meta.get('schema')}; this pyliggghts reads schema {SCHEMA}")
    if not isinstance(meta.get("root"), dict):
        raise RestartError(f"{path}: the restart file's description is damaged (no contents)")
    dec = _Decoder(arrays, sim)
    try:
        return {name: dec.decode(value) for name, value in meta["root"].items()}
    except RestartError as exc:
        raise RestartError(f"{path}: {exc}") from None
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, RecursionError, OverflowError):
        # an edited description: entries of the wrong kind, missing arrays or references
        raise RestartError(f"{path}: the restart file's description is damaged (edited by hand?)") from None
