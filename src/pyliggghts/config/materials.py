"""Material table: the `fix property/global` values of a deck as named numpy arrays.

Per-type properties are float64[n_types]; per-type-pair properties float64[n_types, n_types]
(0-based inside, 1-based in every message). Derived pair tables (Y*, G*, beta) are computed
once here with the operation order of LIGGGHTS 3.8, so kernels only index them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pyliggghts.config.registry import PROPERTIES


def effective_youngs_modulus(youngs: np.ndarray, poisson: np.ndarray) -> np.ndarray:
    """Y*_ij = 1 / ((1 - nu_i^2)/Y_i + (1 - nu_j^2)/Y_j), nu^2 as pow(nu, 2)."""
    n = len(youngs)
    out = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            a = (1.0 - math.pow(poisson[i], 2)) / youngs[i]
            b = (1.0 - math.pow(poisson[j], 2)) / youngs[j]
            out[i, j] = 1.0 / (a + b)
    return out


def effective_shear_modulus(youngs: np.ndarray, poisson: np.ndarray) -> np.ndarray:
    """G*_ij = 1 / ((2(2 - nu_i)(1 + nu_i))/Y_i + (2(2 - nu_j)(1 + nu_j))/Y_j)."""
    n = len(youngs)
    out = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            a = ((2.0 * (2.0 - poisson[i])) * (1.0 + poisson[i])) / youngs[i]
            b = ((2.0 * (2.0 - poisson[j])) * (1.0 + poisson[j])) / youngs[j]
            out[i, j] = 1.0 / (a + b)
    return out


def damping_ratio(restitution: np.ndarray) -> np.ndarray:
    """beta = ln(e) / sqrt(ln(e)^2 + pi^2); negative for e < 1, zero for e = 1."""
    out = np.empty_like(restitution)
    for idx, e in np.ndenumerate(restitution):
        log_e = math.log(e)
        out[idx] = log_e / math.sqrt(math.pow(log_e, 2) + math.pow(math.pi, 2))
    return out


@dataclass(frozen=True)
class MaterialTable:
    """Named material arrays for `n_types` atom (and wall) types.

    `values` maps the physics field name (see registry.PROPERTIES, e.g. 'youngs_modulus',
    'restitution', 'friction') to its array (scalar properties are 0-d arrays).
    Only the properties the deck defines are present; `get` returns None otherwise.
    """

    n_types: int
    values: dict[str, np.ndarray] = field(default_factory=dict)

    @classmethod
    def from_properties(cls, n_types: int, properties: dict[str, np.ndarray]) -> "MaterialTable":
        """Build from deck names → arrays already shaped (n,), (n, n) or ()."""
        values = {}
        for name, array in properties.items():
            spec = PROPERTIES.get(name)
            values[spec.field if spec else name] = np.asarray(array, dtype=np.float64)
        return cls(n_types, values)

    def get(self, field_name: str) -> np.ndarray | None:
        return self.values.get(field_name)

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.__dict__["values"][name]
        except KeyError:
            raise AttributeError(name) from None

    # derived pair tables -------------------------------------------------------------
    @property
    def y_eff(self) -> np.ndarray:
        return effective_youngs_modulus(self.values["youngs_modulus"], self.values["poisson_ratio"])

    @property
    def g_eff(self) -> np.ndarray:
        return effective_shear_modulus(self.values["youngs_modulus"], self.values["poisson_ratio"])

    @property
    def beta(self) -> np.ndarray:
        return damping_ratio(self.values["restitution"])
