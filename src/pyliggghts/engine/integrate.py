"""fix nve/sphere: velocity Verlet for translation and rotation.

dtf = 0.5·dt and dtfrot = dtf/I_factor (I = 0.4·m·R² in 3-D, 0.5 in 2-D). The scalar factors
are formed first and then multiply f or τ, exactly as LIGGGHTS does.
"""

from __future__ import annotations

import numpy as np
from numba import njit


def inertia_factor(dimension: int) -> float:
    return 0.4 if dimension == 3 else 0.5


@njit(cache=True, error_model="numpy")
def nve_sphere_initial(x, v, omega, f, torque, radius, rmass, mask, groupbit, n, dt, inertia,
                       drift_sq_limit, report):
    """First half-kick and drift of the group atoms:
    v += (dtf/m)·f; x += dt·v; ω += (dtfrot/((R·R)·m))·τ.

    Also screens for a blow-up: `report` (int64[2]) receives the first atom with a non-finite
    x or v (report[0]) and the first whose drift (dt·v)² exceeds drift_sq_limit (report[1]),
    −1 when there is none.
    """
    dtf = 0.5 * dt
    dtfrot = dtf / inertia
    for i in range(n):
        if mask[i] & groupbit:
            dtfm = dtf / rmass[i]
            v[i, 0] += dtfm * f[i, 0]
            v[i, 1] += dtfm * f[i, 1]
            v[i, 2] += dtfm * f[i, 2]
            dx = dt * v[i, 0]
            dy = dt * v[i, 1]
            dz = dt * v[i, 2]
            x[i, 0] += dx
            x[i, 1] += dy
            x[i, 2] += dz
            dtirotate = dtfrot / ((radius[i] * radius[i]) * rmass[i])
            omega[i, 0] += dtirotate * torque[i, 0]
            omega[i, 1] += dtirotate * torque[i, 1]
            omega[i, 2] += dtirotate * torque[i, 2]
            if report[0] < 0:
                for k in range(3):
                    if not (np.isfinite(x[i, k]) and np.isfinite(v[i, k])):
                        report[0] = i
            if report[1] < 0 and dx * dx + dy * dy + dz * dz > drift_sq_limit:
                report[1] = i


@njit(cache=True, error_model="numpy")
def nve_sphere_final(v, omega, f, torque, radius, rmass, mask, groupbit, n, dt, inertia):
    """Second half-kick: v += (dtf/m)·f; ω += (dtfrot/((R·R)·m))·τ."""
    dtf = 0.5 * dt
    dtfrot = dtf / inertia
    for i in range(n):
        if mask[i] & groupbit:
            dtfm = dtf / rmass[i]
            v[i, 0] += dtfm * f[i, 0]
            v[i, 1] += dtfm * f[i, 1]
            v[i, 2] += dtfm * f[i, 2]
            dtirotate = dtfrot / ((radius[i] * radius[i]) * rmass[i])
            omega[i, 0] += dtirotate * torque[i, 0]
            omega[i, 1] += dtirotate * torque[i, 1]
            omega[i, 2] += dtirotate * torque[i, 2]
