"""The thermo table (`thermo_style custom ...`, `thermo N`, `thermo_modify`), LIGGGHTS 3.8 layout.

Header cells are `%8s ` for integer keywords and `%14s ` for the rest; row cells `%8d ` and
`%14.8g ` (as LIGGGHTS 3.8 prints them), so every line ends in a space. `c_ID`, `v_name` and
`f_ID[i]` columns are headed without their prefix, by the first 8 characters of the rest. The default style of LIGGGHTS 3.8 is
`step atoms ke cpu` [obs].

Kinetic energy: LIGGGHTS 3.8's `ke` keyword reads a `compute ke` on group all, not the LAMMPS
temperature route [src thermo.cpp, compute_ke.cpp; obs]:

    KinEng = (Σ_i m_i·((v_x² + v_y²) + v_z²)) · (0.5·mvv2e)        (÷ N with `norm yes`)

summed over the owned atoms in local storage order (the order the spatial sort, insertion and
lost atoms leave them in). No degrees of freedom, no k_B, no dimension enter: going through
T·(½·dof·k_B) rounds differently in about one value in three [obs, random 5..300-atom decks].
LIGGGHTS 3.8 has no `temp`, `press`, `pe`, `etotal` or energy-tally keywords: `thermo_style
custom step temp` is "Invalid keyword in thermo_style custom command" [obs].
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DEFAULT_KEYWORDS = ("step", "atoms", "ke", "cpu")

INT_KEYWORDS = frozenset({"step", "elapsed", "elaplong", "atoms"})

# every keyword LIGGGHTS 3.8's `thermo_style custom` accepts [obs: each one tried with the binary];
# HEADERS below holds the ones pyliggghts computes
LIGGGHTS_KEYWORDS = frozenset("""
step elapsed elaplong dt time cpu tpcpu spcpu cpuremain part cu atoms ke erotate vol density lx ly lz
xlo xhi ylo yhi zlo zhi xy xz yz xlat ylat zlat fmax fnorm cella cellb cellc cellalpha cellbeta cellgamma
""".split())

HEADERS = {
    "step": "Step", "elapsed": "Elapsed", "elaplong": "Elaplong", "dt": "Dt", "time": "Time",
    "cpu": "CPU", "tpcpu": "T/CPU", "spcpu": "S/CPU", "atoms": "Atoms", "ke": "KinEng",
    "vol": "Volume", "lx": "Lx", "ly": "Ly", "lz": "Lz", "xlo": "Xlo", "xhi": "Xhi", "ylo": "Ylo",
    "yhi": "Yhi", "zlo": "Zlo", "zhi": "Zhi",
}

# keywords that are divided by the atom count with `thermo_modify norm yes` (c_ID columns follow
# their compute's extensive flag instead)
EXTENSIVE = frozenset({"ke"})

# Boltzmann constant and mv²→energy factor per unit system (LAMMPS update.cpp); LIGGGHTS's pair
# gran accepts only si, cgs, lj, micro, nano and electron [obs]
BOLTZ = {"si": 1.3806504e-23, "cgs": 1.3806504e-16, "lj": 1.0, "metal": 8.617343e-5,
         "real": 0.0019872067, "micro": 1.3806504e-8, "nano": 0.013806503, "electron": 3.16681534e-6}
MVV2E = {"si": 1.0, "cgs": 1.0, "lj": 1.0, "metal": 1.0364269e-4, "real": 48.88821291 * 48.88821291,
         "micro": 1.0, "nano": 1.0, "electron": 1.06657236}


def header_cell(keyword: str) -> str:
    if keyword.startswith(("c_", "v_", "f_")):
        name = keyword[2:10]  # 3.8 heads the column with at most 8 characters of `ID[i]`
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


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def translational_ke(v: np.ndarray, rmass: np.ndarray, units: str, dimension: int = 3) -> float:
    """Thermo `ke` (see module docstring): KinEng = Σ m·v² · (0.5·mvv2e), no `norm` division.

    v: float64[n, 3], rmass: float64[n] in local storage order. `dimension` is accepted for the
    callers' sake and does not enter (compute ke sums all three components in 2-d too).
    """
    from pyliggghts.output.reductions import mass_speed_squared_sum  # numba: only when a value is asked for

    pfactor = 0.5 * MVV2E.get(units, 1.0)
    return float(mass_speed_squared_sum(_f64(v), _f64(rmass)) * pfactor)


def group_ke(v: np.ndarray, rmass: np.ndarray, mask: np.ndarray, groupbit: int, units: str) -> float:
    """`compute ke` on a group: the thermo formula restricted to `mask & groupbit` atoms."""
    from pyliggghts.output.reductions import mass_speed_squared_sum_masked

    pfactor = 0.5 * MVV2E.get(units, 1.0)
    mask = np.ascontiguousarray(mask, dtype=np.int32)
    return float(mass_speed_squared_sum_masked(_f64(v), _f64(rmass), mask, np.int32(groupbit)) * pfactor)


def group_temperature(v: np.ndarray, rmass: np.ndarray, mask: np.ndarray, groupbit: int, dof: float,
                      units: str) -> float:
    """`compute temp` on a group: Σ m·((vx² + vy²) + vz²) (storage order) · mvv2e/(dof·k_B), 0 for
    dof ≤ 0; dof = dimension·N − (extra + fix dof) as the compute counts it."""
    from pyliggghts.output.reductions import mass_speed_squared_sum_masked

    mask = np.ascontiguousarray(mask, dtype=np.int32)
    total = mass_speed_squared_sum_masked(_f64(v), _f64(rmass), mask, np.int32(groupbit))
    tfactor = MVV2E.get(units, 1.0) / (dof * BOLTZ.get(units, 1.0)) if dof > 0.0 else 0.0
    return float(total * tfactor)


def group_ke_tensor(v: np.ndarray, rmass: np.ndarray, mask: np.ndarray, groupbit: int, units: str) -> np.ndarray:
    """`compute temp`'s vector: [Σ m·vx·vx, yy, zz, xy, xz, yz] · mvv2e over the group."""
    from pyliggghts.output.reductions import mass_velocity_tensor_masked

    mask = np.ascontiguousarray(mask, dtype=np.int32)
    return mass_velocity_tensor_masked(_f64(v), _f64(rmass), mask, np.int32(groupbit)) * MVV2E.get(units, 1.0)


def temperature(v: np.ndarray, rmass: np.ndarray, units: str, dimension: int = 3) -> float:
    """LAMMPS-style T = Σ m·v² · mvv2e/(dof·k_B) with dof = dimension·N (kept for callers; LIGGGHTS
    3.8 itself has no `temp` keyword, so nothing here is checked against it)."""
    from pyliggghts.output.reductions import mass_speed_squared_sum

    n = len(rmass)
    dof = dimension * n
    tfactor = MVV2E.get(units, 1.0) / (dof * BOLTZ.get(units, 1.0)) if dof > 0 else 0.0
    return float(mass_speed_squared_sum(_f64(v), _f64(rmass)) * tfactor)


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
