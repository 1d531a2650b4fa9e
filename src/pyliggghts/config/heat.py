"""The per-type tables of heat conduction, read at each run from `fix property/global`
(thermalConductivity, thermalCapacity; youngsModulus, poissonsRatio and youngsModulusOriginal
for the area correction), with the checks of 3.8's FixHeatGranCond::init."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pyliggghts.physics.heat import overlap_ratio_table


@dataclass(eq=False)
class HeatTables:
    """Per-type data of a run."""

    conductivity: np.ndarray  # float64[n_types]: thermalConductivity
    capacity: np.ndarray  # float64[n_types]: thermalCapacity
    overlap_ratio: np.ndarray  # float64[n_types, n_types]: area correction (ones without it)


def peratomtype_values(properties: dict, name: str, n_types: int) -> np.ndarray | None:
    """float64[n_types] of `fix property/global NAME peratomtype v1 ...`, None if there is none."""
    cmd = properties.get(name)
    if cmd is None or len(cmd.args) < 5 + n_types or cmd.args[4].text != "peratomtype":
        return None
    return np.array([float(w.text) for w in cmd.args[5:5 + n_types]])


def heat_material_tables(properties: dict, n_types: int, pair, caller: str, area_correction: bool):
    """HeatTables, or the message 3.8 stops with (a missing property, a negative conductivity,
    no granular pair style). `pair`: the pair's ContactSpec (its normal model gives the
    stress–strain exponent of the area correction: 3/2 for hertz, 1 for hooke)."""
    if pair is None:
        return f"Fix {caller}: needs a granular pair style to be used"
    names = ["thermalConductivity", "thermalCapacity"]
    if area_correction:
        names += ["youngsModulus", "poissonsRatio", "youngsModulusOriginal"]
    tables = {}
    for name in names:
        tables[name] = peratomtype_values(properties, name, n_types)
        if tables[name] is None:
            return f"Could not locate a fix/property storing value(s) for {name} as requested by {caller}."
    if (tables["thermalConductivity"] < 0.0).any():
        return f"Fix {caller}: Thermal conductivity must not be < 0"
    ratio = np.ones((n_types, n_types))
    if area_correction:
        exponent = 1.5 if str(pair.normal).startswith("hertz") else 1.0
        ratio = np.array(overlap_ratio_table(tables["youngsModulus"], tables["poissonsRatio"],
                                             tables["youngsModulusOriginal"], exponent))
    return HeatTables(tables["thermalConductivity"], tables["thermalCapacity"], ratio)
