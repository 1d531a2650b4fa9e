"""The thermo table (`thermo_style custom ...`, `thermo N`, `thermo_modify`), LIGGGHTS 3.8 layout.

Header cells are `%8s ` for integer keywords and `%14s ` for the rest; row cells `%8d ` and
`%14.8g ` (spec deck_conventions §2.3), so every line ends in a space. `c_ID`, `v_name` and
`f_ID[i]` columns are headed without their prefix. The default style of LIGGGHTS 3.8 is
`step atoms ke cpu` [obs].

Kinetic energy goes through the temperature compute as in LAMMPS: t = Σ(v·v)·m, t·= mvv2e/(dof·k_B),
ke = t·(0.5·dof·k_B) with dof = 3N (LIGGGHTS removes no extra degrees of freedom: a single moving
atom has a non-zero KinEng [obs]).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DEFAULT_KEYWORDS = ("step", "atoms", "ke", "cpu")

INT_KEYWORDS = frozenset({"step", "elapsed", "elaplong", "atoms"})

HEADERS = {
    "step": "Step", "elapsed": "Elapsed", "elaplong": "Elaplong", "dt": "Dt", "time": "Time",
    "cpu": "CPU", "tpcpu": "T/CPU", "spcpu": "S/CPU", "atoms": "Atoms", "temp": "Temp",
    "press": "Press", "pe": "PotEng", "ke": "KinEng", "etotal": "TotEng", "enthalpy": "Enthalpy",
    "evdwl": "E_vdwl", "ecoul": "E_coul", "epair": "E_pair", "ebond": "E_bond", "eangle": "E_angle",
    "edihed": "E_dihed", "eimp": "E_impro", "emol": "E_mol", "elong": "E_long", "etail": "E_tail",
    "vol": "Volume", "lx": "Lx", "ly": "Ly", "lz": "Lz", "xlo": "Xlo", "xhi": "Xhi", "ylo": "Ylo",
    "yhi": "Yhi", "zlo": "Zlo", "zhi": "Zhi",
}

# keywords that are divided by the atom count with `thermo_modify norm yes`
EXTENSIVE = frozenset({"ke", "pe", "etotal", "enthalpy", "evdwl", "ecoul", "epair", "ebond",
                       "eangle", "edihed", "eimp", "emol", "elong", "etail"})

# Boltzmann constant and mv²→energy factor per unit system (LAMMPS update.cpp)
BOLTZ = {"si": 1.3806504e-23, "cgs": 1.3806504e-16, "lj": 1.0, "metal": 8.617343e-5,
         "real": 0.0019872067, "micro": 1.3806504e-8, "nano": 0.013806504}
MVV2E = {"si": 1.0, "cgs": 1.0, "lj": 1.0, "metal": 1.0364269e-4, "real": 48.88821291 * 48.88821291,
         "micro": 1.0, "nano": 1.0}


def header_cell(keyword: str) -> str:
    if keyword.startswith(("c_", "v_", "f_")):
        name = keyword[2:]
    else:
        name = HEADERS.get(keyword, keyword)
    return ("%8s " if keyword in INT_KEYWORDS else "%14s ") % name


def header_line(keywords) -> str:
    return "".join(header_cell(k) for k in keywords)


def row_line(keywords, values, float_format: str = "%14.8g", int_format: str = "%8d",
             column_formats: dict[int, str] | None = None) -> str:
    """One row; `thermo_modify format float|int|N` replace the cell formats (header unchanged)."""
    cells = []
    for col, (k, v) in enumerate(zip(keywords, values)):
        fmt = (column_formats or {}).get(col + 1)
        if fmt is None:
            fmt = int_format if k in INT_KEYWORDS else float_format
        value = int(v) if fmt[-1] in "di" else float(v)
        cells.append(fmt % value + " ")
    return "".join(cells)


def translational_ke(v: np.ndarray, rmass: np.ndarray, units: str, dimension: int = 3) -> float:
    """Thermo `ke` via the temp compute (see module docstring); v: float64[n, 3], rmass: float64[n]."""
    n = len(rmass)
    t = 0.0
    for i in range(n):
        t += (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]) * rmass[i]
    dof = dimension * n  # LIGGGHTS: no extra dof removed (one atom has a non-zero KinEng)
    boltz = BOLTZ.get(units, 1.0)
    mvv2e = MVV2E.get(units, 1.0)
    tfactor = mvv2e / (dof * boltz) if dof > 0 else 0.0
    t *= tfactor
    return t * (0.5 * dof * boltz)


def temperature(v: np.ndarray, rmass: np.ndarray, units: str, dimension: int = 3) -> float:
    n = len(rmass)
    t = 0.0
    for i in range(n):
        t += (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]) * rmass[i]
    dof = dimension * n
    tfactor = MVV2E.get(units, 1.0) / (dof * BOLTZ.get(units, 1.0)) if dof > 0 else 0.0
    return t * tfactor


@dataclass
class Thermo:
    """Thermo settings of the deck: style keywords, interval and thermo_modify options."""

    keywords: tuple[str, ...] = DEFAULT_KEYWORDS
    every: int = 0
    norm: bool | None = None  # None = the unit system's default (yes for lj only)
    lost: str = "ignore"
    modified: bool = False  # thermo_modify was used since the last thermo_style
    float_format: str = "%14.8g"
    int_format: str = "%8d"
    column_formats: dict[int, str] = field(default_factory=dict)
    rows: list[tuple[int, tuple]] = field(default_factory=list)
    last_step: int | None = None

    def normalise(self, units: str) -> bool:
        return (units == "lj") if self.norm is None else self.norm

    def due(self, step: int, first: bool, last: bool) -> bool:
        if first or last:
            return True
        return self.every > 0 and step % self.every == 0
