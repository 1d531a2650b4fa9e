"""The compiled loops of heat conduction (fix heat/gran/conduction, its transport equation and
wall heat): loaded by engine/heat.py only when a deck has a heat fix, so other decks neither
compile nor import them. The per-contact laws are physics/heat.py's."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pyliggghts.engine.kernels import wall_gap
from pyliggghts.physics import heat as laws
from pyliggghts.physics.jit import compile_physics

JIT = dict(cache=True, error_model="numpy")
compile_physics()  # physics/heat.py's laws are numba dispatchers from here on

# contact area modes (literal in the loop's branch, the same numbers as the fix's field)
AREA_OVERLAP, AREA_CONSTANT, AREA_PROJECTION = 0, 1, 2


@njit(**JIT)
def conduct_pairs(x, radius, type_, mask, groupbit, nlocal, first, neighbors, temperature, conductivity,
                  overlap_ratio, area_mode, fixed_area, area_correction, heat_flux, directional_flux):
    """Add each touching pair's conduction to heat_flux (and half the directional flux to both
    partners), in the half list's order as 3.8 does; a ghost partner j ≥ nlocal gets nothing.

    x: float64[ntotal, 3]; radius, temperature: float64[ntotal]; type_: int32[ntotal] (0-based);
    mask: int32[ntotal]; conductivity: float64[n_types]; overlap_ratio: float64[n_types, n_types];
    heat_flux: float64[nlocal]; directional_flux: float64[nlocal, 3]."""
    for i in range(nlocal):
        xi0, xi1, xi2 = x[i, 0], x[i, 1], x[i, 2]
        radi = radius[i]
        in_i = (mask[i] & groupbit) != 0
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            if not in_i and (mask[j] & groupbit) == 0:
                continue
            delx = xi0 - x[j, 0]
            dely = xi1 - x[j, 1]
            delz = xi2 - x[j, 2]
            rsq = delx * delx + dely * dely + delz * delz
            radj = radius[j]
            radsum = radi + radj
            if rsq >= radsum * radsum:
                continue
            r = math.sqrt(rsq)
            ti, tj = type_[i], type_[j]
            if area_mode == AREA_OVERLAP:
                if area_correction:
                    r = laws.corrected_distance(r, radsum, overlap_ratio[ti, tj])
                area = laws.overlap_contact_area(r, radi, radj)
            elif area_mode == AREA_CONSTANT:
                area = fixed_area
            else:
                area = laws.projection_contact_area(radi, radj)
            hc = laws.contact_conductance(conductivity[ti], conductivity[tj], area)
            flux = (temperature[j] - temperature[i]) * hc
            dx, dy, dz = flux * delx, flux * dely, flux * delz
            heat_flux[i] += flux
            directional_flux[i, 0] += 0.50 * dx
            directional_flux[i, 1] += 0.50 * dy
            directional_flux[i, 2] += 0.50 * dz
            if j < nlocal:
                heat_flux[j] -= flux
                directional_flux[j, 0] += 0.50 * dx
                directional_flux[j, 1] += 0.50 * dy
                directional_flux[j, 2] += 0.50 * dz


@njit(**JIT)
def advance_temperature(temperature, heat_flux, heat_source, rmass, type_, mask, groupbit, n, dt, capacity):
    """T_i += (Q̇_i + Q̇_source,i)·dt/(m_i·c_type) for the group's atoms (physics/heat.py)."""
    for i in range(n):
        if mask[i] & groupbit:
            temperature[i] = laws.temperature_step(temperature[i], heat_flux[i], heat_source[i], dt, rmass[i],
                                                   capacity[type_[i]])


@njit(**JIT)
def thermal_energy(temperature, rmass, type_, n, capacity):
    """Σ c_type·m_i·T_i over the atoms in storage order (3.8's f_ID of heat/gran)."""
    total = 0.0
    for i in range(n):
        total += capacity[type_[i]] * rmass[i] * temperature[i]
    return total


@njit(**JIT)
def wall_heat(x, temperature, heat_flux, radius, type_, in_group, atoms, geometry_kind, axis, position,
              cylinder_radius, center_b, center_c, wall_temperature, wall_type, conductivity, overlap_ratio,
              use_ratio):
    """Heat from a primitive wall at fixed temperature into each touching atom of the wall's
    visited atoms (`atoms`, the wall kernel's list): Q̇_i += (T_wall − T_i)·h, with h from the
    sphere–wall contact area of the overlap δ = −gap (physics/heat.py), after the wall force."""
    for q in range(len(atoms)):
        i = atoms[q]
        if in_group[i] == 0:
            continue
        xi = (x[i, 0], x[i, 1], x[i, 2])
        gap, _ = wall_gap(geometry_kind, axis, position, cylinder_radius, center_b, center_c, xi, radius[i])
        if gap > 0.0:
            continue
        ti = type_[i]
        delta = -gap
        if use_ratio:
            delta = delta * overlap_ratio[ti, wall_type]
        area = laws.wall_contact_area(radius[i], delta)
        hc = laws.wall_conductance(conductivity[ti], conductivity[wall_type], area)
        heat_flux[i] += (wall_temperature - temperature[i]) * hc


def as_float_array(values) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=np.float64)
