"""Particle state as structure-of-arrays, plus the mutable `System` the interpreter builds
and the engine loop advances.

Conventions (shared by every module):
- per-atom arrays have length `n` (the live atoms, local storage order = LIGGGHTS's
  local order, which the spatial sort changes); capacity may be larger;
- `type` is 0-based; deck messages print type + 1;
- `tag` is the 1-based atom id LIGGGHTS prints;
- `mask` is an int32 group bit mask (bit 0 = group 'all').
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

_PER_ATOM = {
    # name: (dtype, trailing shape)
    "tag": (np.int64, ()),
    "type": (np.int32, ()),
    "mask": (np.int32, ()),
    "x": (np.float64, (3,)),
    "v": (np.float64, (3,)),
    "omega": (np.float64, (3,)),
    "f": (np.float64, (3,)),
    "torque": (np.float64, (3,)),
    "radius": (np.float64, ()),
    "rmass": (np.float64, ()),
    "density": (np.float64, ()),
    "image": (np.int32, (3,)),
}


@dataclass
class ParticleState:
    """Spheres as arrays. Read `state.x[: state.n]` etc.; grow with `append`."""

    n: int = 0
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    # per-atom properties of fixes (fix property/atom): array name → the value a new atom gets
    defaults: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.arrays:
            self.arrays = {k: np.zeros((0, *shape), dtype=dt) for k, (dt, shape) in _PER_ATOM.items()}

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays")
        if arrays is not None and name in arrays:
            return arrays[name][: self.__dict__["n"]]
        raise AttributeError(name)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(_PER_ATOM)

    def reserve(self, capacity: int, *, exact: bool = False) -> None:
        """Room for `capacity` atoms. Growth doubles (amortised appends) unless `exact`, which
        allocates just `capacity` (a bulk load that knows its size)."""
        current = len(self.arrays["tag"])
        if capacity <= current:
            return
        if not exact:
            capacity = max(capacity, 2 * current, 16)
        for k, a in self.arrays.items():
            grown = np.zeros((capacity, *a.shape[1:]), dtype=a.dtype)
            grown[: self.n] = a[: self.n]
            self.arrays[k] = grown

    def append(self, count: int, *, exact: bool = False, **values) -> slice:
        """Append `count` atoms; `values` give per-atom data (broadcast). Returns their slice.
        `exact` sizes any growth to fit, see `reserve`."""
        self.reserve(self.n + count, exact=exact)
        sl = slice(self.n, self.n + count)
        for k, a in self.arrays.items():
            a[sl] = values.get(k, self.defaults.get(k, 0))
        self.n += count
        return sl

    def add_property(self, name: str, default: np.ndarray) -> None:
        """A per-atom float64 array `name` (shape of `default` per atom), every atom at `default`."""
        default = np.asarray(default, dtype=np.float64)
        self.arrays[name] = np.empty((len(self.arrays["tag"]), *default.shape))
        self.arrays[name][:] = default
        self.defaults[name] = default

    def drop_property(self, name: str) -> None:
        self.arrays.pop(name, None)
        self.defaults.pop(name, None)

    def take(self, order: np.ndarray) -> None:
        """Reorder (or select) atoms: new atom k is old atom order[k]."""
        m = len(order)
        for k, a in self.arrays.items():
            a[:m] = a[: self.n][order]
        self.n = m

    def max_tag(self) -> int:
        return int(self.tag.max()) if self.n else 0


@dataclass
class Domain:
    """Orthogonal box. `boundary[k]` is the (lo, hi) style pair of axis k: 'p', 'f', 'm', 's'."""

    lo: np.ndarray
    hi: np.ndarray
    boundary: tuple[tuple[str, str], tuple[str, str], tuple[str, str]] = (("f", "f"),) * 3

    @property
    def periodic(self) -> np.ndarray:
        return np.array([b[0] == "p" for b in self.boundary])

    @property
    def length(self) -> np.ndarray:
        return self.hi - self.lo

    @property
    def shrink_wrapped(self) -> bool:
        return any(s in ("m", "s") for b in self.boundary for s in b)


def group_flags(mask: np.ndarray, bits) -> np.ndarray:
    """uint8[n]: 1 for atoms in any of the groups with these bit indices."""
    out = np.zeros(len(mask), np.uint8)
    for bit in bits:
        out |= ((mask & np.int32(1 << bit)) != 0).astype(np.uint8)
    return out
