"""The serial per-atom loops of the simple fixes (gravity, freeze, viscous, wall/reflect; the
fix classes are in engine/fixes.py and call them through `run.ops`) and the blow-up scans of
the loop. wall/gran is driven by engine/kernels.WallKernel.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def add_gravity(f, rmass, mask, groupbit, n, gx, gy, gz):
    """f_k += m·a_k for the group atoms (a = g·ĝ precomputed)."""
    for i in range(n):
        if mask[i] & groupbit:
            m = rmass[i]
            f[i, 0] += m * gx
            f[i, 1] += m * gy
            f[i, 2] += m * gz


@njit(cache=True, error_model="numpy")
def freeze(f, torque, mask, groupbit, n):
    """fix freeze: zero force and torque of the group atoms (so their velocity never changes)."""
    for i in range(n):
        if mask[i] & groupbit:
            for k in range(3):
                f[i, k] = 0.0
                torque[i, k] = 0.0


@njit(cache=True, error_model="numpy")
def add_viscous(f, v, mask, groupbit, n, gamma):
    """fix viscous: f −= γ·v."""
    for i in range(n):
        if mask[i] & groupbit:
            for k in range(3):
                f[i, k] -= gamma * v[i, k]


@njit(cache=True, error_model="numpy")
def wall_reflect(x, v, mask, groupbit, n, axis, side_hi, coord):
    """fix wall/reflect (post-integrate): a crossing atom is mirrored back, x = c + (c − x) at a
    lo face or x = c − (x − c) at a hi face, and its velocity component flips."""
    for i in range(n):
        if mask[i] & groupbit:
            if side_hi:
                if x[i, axis] > coord:
                    x[i, axis] = coord - (x[i, axis] - coord)
                    v[i, axis] = -v[i, axis]
            else:
                if x[i, axis] < coord:
                    x[i, axis] = coord + (coord - x[i, axis])
                    v[i, axis] = -v[i, axis]


@njit(cache=True, error_model="numpy")
def nonfinite_scan(f, torque, nlocal):
    """First owned atom with a non-finite force or torque component; −1 if none."""
    for i in range(nlocal):
        for k in range(3):
            if not (np.isfinite(f[i, k]) and np.isfinite(torque[i, k])):
                return i
    return -1


@njit(cache=True, error_model="numpy")
def blowup_scan(x, f, torque, radius, nlocal, first, neighbors):
    """After the forces of a step: first atom with a non-finite f or τ (out[0]) and the first pair
    (out[1], out[2]) whose overlap (R_i + R_j) − r exceeds the smaller radius; −1 if none."""
    out = np.full(3, -1, np.int64)
    for i in range(nlocal):
        for k in range(3):
            if not (np.isfinite(f[i, k]) and np.isfinite(torque[i, k])):
                out[0] = i
                break
        if out[0] >= 0:
            break
    for i in range(nlocal):
        for p in range(first[i], first[i + 1]):
            j = neighbors[p]
            dx = x[i, 0] - x[j, 0]
            dy = x[i, 1] - x[j, 1]
            dz = x[i, 2] - x[j, 2]
            # (R_i + R_j) − r > min(R_i, R_j)  ⟺  r < max(R_i, R_j): no square root needed
            rbig = max(radius[i], radius[j])
            if dx * dx + dy * dy + dz * dz < rbig * rbig:
                out[1] = i
                out[2] = j
                return out
    return out


@njit(cache=True)
def deep_overlap_scan(x, radius, nlocal, first, neighbors, owner, skip):
    """The first pair (i, j) of the half list, in list order, whose overlap exceeds the smaller
    radius and neither of whose atoms `skip` leaves out (bool over owned atoms; a ghost counts
    as its owner `owner[j − nlocal]`); (−1, −1) if none."""
    out = np.full(2, -1, np.int64)
    for i in range(nlocal):
        for p in range(first[i], first[i + 1]):
            j = neighbors[p]
            oj = j if j < nlocal else owner[j - nlocal]
            if skip[i] or skip[oj]:
                continue
            dx = x[i, 0] - x[j, 0]
            dy = x[i, 1] - x[j, 1]
            dz = x[i, 2] - x[j, 2]
            rbig = max(radius[i], radius[j])
            if dx * dx + dy * dy + dz * dz < rbig * rbig:
                out[0] = i
                out[1] = j
                return out
    return out
