"""Per-atom loops of the step on numba threads (`-threads N`), bit-identical to the serial ones.

Each function here does, per atom, exactly the arithmetic of its serial twin (named in its
docstring); an atom's result depends on that atom alone, so splitting the atoms over threads
changes no bit. Where the serial loop reports the *first* offending atom, the threaded one
takes the minimum index over all threads (a min-reduction: the same atom). They are separate
functions, not the serial ones compiled with `parallel=True`, because numba's on-disk cache
keys a function by its byte code and signature only: two builds of one function with
different flags would load each other's machine code.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

# numba's OpenMP layer first: measured here a parallel loop starts in ~2 µs with GNU OpenMP,
# ~13 µs with TBB and ~20 µs with the workqueue layer, and a process that had used TBB could
# hang in TBB's finalisation at exit. numba falls back along the list when a layer is not
# installed; NUMBA_THREADING_LAYER still wins. (Set before any parallel loop runs: this
# module is imported by engine/loop.py and engine/kernels.py.)
if numba.config.THREADING_LAYER == "default":
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]

JIT = dict(cache=True, error_model="numpy", parallel=True)


@njit(**JIT)
def zero_forces(f, torque, n):
    """f[:n] = 0 and τ[:n] = 0 (the engine's `f[:n] = 0.0` before the pair forces)."""
    for i in prange(n):
        for a in range(3):
            f[i, a] = 0.0
            torque[i, a] = 0.0


@njit(**JIT)
def nve_sphere_initial(x, v, omega, f, torque, radius, rmass, mask, groupbit, n, dt, inertia,
                       drift_sq_limit, report):
    """integrate.nve_sphere_initial on threads: v += (dtf/m)·f; x += dt·v;
    ω += (dtfrot/((R·R)·m))·τ, with the same blow-up report (first atom of each kind)."""
    dtf = 0.5 * dt
    dtfrot = dtf / inertia
    bad_value = n
    bad_drift = n
    for i in prange(n):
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
            finite = True
            for k in range(3):
                if not (np.isfinite(x[i, k]) and np.isfinite(v[i, k])):
                    finite = False
            if not finite:
                bad_value = min(bad_value, i)
            if dx * dx + dy * dy + dz * dz > drift_sq_limit:
                bad_drift = min(bad_drift, i)
    if report[0] < 0 and bad_value < n:
        report[0] = bad_value
    if report[1] < 0 and bad_drift < n:
        report[1] = bad_drift


@njit(**JIT)
def nve_sphere_final(v, omega, f, torque, radius, rmass, mask, groupbit, n, dt, inertia):
    """integrate.nve_sphere_final on threads: v += (dtf/m)·f; ω += (dtfrot/((R·R)·m))·τ."""
    dtf = 0.5 * dt
    dtfrot = dtf / inertia
    for i in prange(n):
        if mask[i] & groupbit:
            dtfm = dtf / rmass[i]
            v[i, 0] += dtfm * f[i, 0]
            v[i, 1] += dtfm * f[i, 1]
            v[i, 2] += dtfm * f[i, 2]
            dtirotate = dtfrot / ((radius[i] * radius[i]) * rmass[i])
            omega[i, 0] += dtirotate * torque[i, 0]
            omega[i, 1] += dtirotate * torque[i, 1]
            omega[i, 2] += dtirotate * torque[i, 2]


@njit(**JIT)
def add_gravity(f, rmass, mask, groupbit, n, gx, gy, gz):
    """fixes.add_gravity on threads: f_k += m·a_k for the group atoms."""
    for i in prange(n):
        if mask[i] & groupbit:
            m = rmass[i]
            f[i, 0] += m * gx
            f[i, 1] += m * gy
            f[i, 2] += m * gz


@njit(**JIT)
def max_displacement_exceeds(x, xhold, n, trigger_sq):
    """neighbor.max_displacement_exceeds on threads: any atom with
    (Δx·Δx + Δy·Δy) + Δz·Δz > trigger² since the last build."""
    count = 0
    for i in prange(n):
        dx = x[i, 0] - xhold[i, 0]
        dy = x[i, 1] - xhold[i, 1]
        dz = x[i, 2] - xhold[i, 2]
        if dx * dx + dy * dy + dz * dz > trigger_sq:
            count += 1
    return count > 0


@njit(**JIT)
def nonfinite_scan(f, torque, nlocal):
    """fixes.nonfinite_scan on threads: the first owned atom with a non-finite force or
    torque component; −1 if none."""
    first_bad = nlocal
    for i in prange(nlocal):
        finite = True
        for k in range(3):
            if not (np.isfinite(f[i, k]) and np.isfinite(torque[i, k])):
                finite = False
        if not finite:
            first_bad = min(first_bad, i)
    return first_bad if first_bad < nlocal else -1
