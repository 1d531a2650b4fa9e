"""Per-contact values of the pair law outside the force step: the contacts `compute
pair/gran/local` reports and the per-atom virial `compute stress/atom` reads.

Both walk the run's half neighbour list in its order and call the force kernel's own
per-contact function (`kernels.pair_response`), so a contact's ΔF and Δτ_i are the kernel's
numbers; neither writes a history, a force or a touch flag.

- `touching_contacts`: LIGGGHTS's re-evaluation for pair/gran/local at output time, with the
  current positions and velocities and the histories used but not advanced.
- `contact_heat_flux`: fix heat/gran/conduction's flux through each reported contact, with
  its loop's arithmetic (engine/heat_kernels.conduct_pairs).
- `tally_pair_virial`: run just before the step's own force evaluation (same inputs, same
  history update flag), each contact adds ½·d⊗ΔF (d = x_i − x_j) to its owned atoms, in list
  order, i before j, as Pair::ev_tally_xyz does with newton off.
"""

from __future__ import annotations

import math

import numpy as np
from numba import literally, njit

from pyliggghts.engine.kernels import (
    JIT,
    _entry_point,
    pair_response,
    read_history,
    type_pair_parameters,
    write_history,
)
from pyliggghts.physics import heat as heat_laws
from pyliggghts.physics.jit import compile_physics

compile_physics()  # physics/heat.py's laws are numba dispatchers from here on


@njit(**JIT)
def touching_contacts(model, c,
                      x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                      history, dt, update_history, rows, force, torque, history_out):
    """The touching pairs, r² < (R_i + R_j)², in list order: rows[q] = list position k,
    force[q] = ΔF on i, torque[q] = Δτ_i, history_out[q] = the contact's history after the
    call. rows: int64[m]; force, torque: float64[m, 3]; history_out: float64[m, history_size].
    Returns the number of contacts q."""
    literally(model)
    q = 0
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            d = (x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2])
            rsq = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
            radsum = radius[i] + radius[j]
            if not rsq < radsum * radsum:
                continue
            state = read_history(model, history, k)
            df, dti, dtj, state = pair_response(
                model, type_pair_parameters(c, type_[i], type_[j]),
                d, rsq, radius[i], radius[j], rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0,
                (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]),
                (omega[i, 0], omega[i, 1], omega[i, 2]), (omega[j, 0], omega[j, 1], omega[j, 2]),
                state, dt, update_history)
            write_history(model, history_out, q, state)
            rows[q] = k
            for a in range(3):
                force[q, a] = df[a]
                torque[q, a] = dti[a]
            q += 1
    return q


@njit(**JIT)
def tally_pair_virial(model, c,
                      x, v, omega, radius, rmass, type_, frozen, nlocal, first, neighbors,
                      history, dt, update_history, vatom):
    """vatom: float64[nlocal, 6] (xx, yy, zz, xy, xz, yz), zeroed here, then per touching
    contact ½·(d_x F_x, d_y F_y, d_z F_z, d_x F_y, d_x F_z, d_y F_z) added to i and, when owned,
    to j."""
    literally(model)
    vatom[:, :] = 0.0
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            d = (x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2])
            rsq = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
            radsum = radius[i] + radius[j]
            if not rsq < radsum * radsum:
                continue
            state = read_history(model, history, k)
            df, dti, dtj, state = pair_response(
                model, type_pair_parameters(c, type_[i], type_[j]),
                d, rsq, radius[i], radius[j], rmass[i], rmass[j], frozen[i] != 0, frozen[j] != 0,
                (v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]),
                (omega[i, 0], omega[i, 1], omega[i, 2]), (omega[j, 0], omega[j, 1], omega[j, 2]),
                state, dt, update_history)
            w0 = d[0] * df[0]
            w1 = d[1] * df[1]
            w2 = d[2] * df[2]
            w3 = d[0] * df[1]
            w4 = d[0] * df[2]
            w5 = d[1] * df[2]
            vatom[i, 0] += 0.5 * w0
            vatom[i, 1] += 0.5 * w1
            vatom[i, 2] += 0.5 * w2
            vatom[i, 3] += 0.5 * w3
            vatom[i, 4] += 0.5 * w4
            vatom[i, 5] += 0.5 * w5
            if j < nlocal:
                vatom[j, 0] += 0.5 * w0
                vatom[j, 1] += 0.5 * w1
                vatom[j, 2] += 0.5 * w2
                vatom[j, 3] += 0.5 * w3
                vatom[j, 4] += 0.5 * w4
                vatom[j, 5] += 0.5 * w5


@njit(**JIT)
def contact_heat_flux(x, radius, type_, temperature, pair_i, pair_j, conductivity, overlap_ratio, area_mode,
                      fixed_area, area_correction, flux):
    """flux[q] = (T_j − T_i)·h of contact (pair_i[q], pair_j[q]) (indices over owned atoms
    and ghosts; temperature over both); area_mode 0 overlap, 1 constant, 2 projection."""
    for q in range(len(pair_i)):
        i = pair_i[q]
        j = pair_j[q]
        delx = x[i, 0] - x[j, 0]
        dely = x[i, 1] - x[j, 1]
        delz = x[i, 2] - x[j, 2]
        rsq = delx * delx + dely * dely + delz * delz
        radi = radius[i]
        radj = radius[j]
        radsum = radi + radj
        r = math.sqrt(rsq)
        ti, tj = type_[i], type_[j]
        if area_mode == 0:
            if area_correction:
                r = heat_laws.corrected_distance(r, radsum, overlap_ratio[ti, tj])
            area = heat_laws.overlap_contact_area(r, radi, radj)
        elif area_mode == 1:
            area = fixed_area
        else:
            area = heat_laws.projection_contact_area(radi, radj)
        hc = heat_laws.contact_conductance(conductivity[ti], conductivity[tj], area)
        flux[q] = (temperature[j] - temperature[i]) * hc


_ENTRIES: dict = {}


def _call(kernel, function, args: tuple):
    cache = _ENTRIES.setdefault((function.__name__, kernel.plan.code), {})
    return _entry_point(function, kernel._literals, kernel._fixed, args, cache)(
        *kernel._literals, *kernel._fixed, *args)


def pair_contacts(kernel, arrays: tuple, nlocal: int, first, neighbors, history, dt: float):
    """The touching contacts of the list (touching_contacts, histories not advanced):
    (rows int64[q], force float64[q, 3], torque float64[q, 3], history float64[q, size]).
    arrays: (x, v, omega, radius, rmass, type, frozen) over owned atoms and ghosts."""
    m = int(first[nlocal])
    rows = np.empty(m, np.int64)
    force = np.empty((m, 3))
    torque = np.empty((m, 3))
    history_out = np.empty((m, history.shape[1]))
    q = _call(kernel, touching_contacts, (*arrays, int(nlocal), first, neighbors, history, float(dt), False,
                                          rows, force, torque, history_out))
    return rows[:q], force[:q], torque[:q], history_out[:q]


def pair_virial(kernel, arrays: tuple, nlocal: int, first, neighbors, history, dt: float,
                update_history: bool) -> np.ndarray:
    """The per-atom pair virial float64[nlocal, 6] of the force evaluation these inputs give."""
    vatom = np.empty((int(nlocal), 6))
    _call(kernel, tally_pair_virial, (*arrays, int(nlocal), first, neighbors, history, float(dt),
                                      bool(update_history), vatom))
    return vatom
