"""Local atom order: LIGGGHTS's default spatial sort and the lost-atom deletion.

Both only compute a permutation `order` (new atom k is old atom order[k]); the loop applies it
to `ParticleState` and to every per-atom engine array (wall histories), so per-atom data travel
with their atoms.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def sort_bin_grid(lo, hi, binsize, dimension):
    """Sort bins of `atom_modify sort`: n_k = trunc(L_k·(1/binsize)) (≥ 1) and the inverse bin
    width n_k/L_k (one process: the bins span the box).

    Returns (nbin: int64[3], bininv: float64[3]).
    """
    nbin = np.ones(3, np.int64)
    bininv = np.empty(3)
    inv = 1.0 / binsize
    for k in range(3):
        length = hi[k] - lo[k]
        m = int(length * inv)
        if k == 2 and dimension == 2:
            m = 1
        if m <= 0:
            m = 1
        nbin[k] = m
        bininv[k] = m / length
    return nbin, bininv


@njit(cache=True, error_model="numpy")
def _sort_bin(xk, lo, bininv, nbin):
    """trunc((x − lo)·bininv) clamped to [0, nbin − 1]."""
    ib = int((xk - lo) * bininv)
    if ib < 0:
        ib = 0
    if ib > nbin - 1:
        ib = nbin - 1
    return ib


@njit(cache=True, error_model="numpy")
def spatial_sort_order(x, n, lo, hi, binsize, dimension):
    """Stable sort of atoms 0..n-1 by linear sort bin (z slowest): bins in increasing index,
    previous relative order kept inside a bin. Bin of atom i on axis k:
    trunc((x_k − lo_k)·bininv_k) clamped to [0, n_k − 1].

    `x`: float64[>=n, 3]. Returns int64[n], or an empty array when there is a single bin
    (LIGGGHTS then leaves the order alone).
    """
    nbin, bininv = sort_bin_grid(lo, hi, binsize, dimension)
    if nbin[0] * nbin[1] * nbin[2] == 1:
        return np.empty(0, np.int64)
    nx, ny, nz = nbin[0], nbin[1], nbin[2]
    linear = np.empty(n, np.int64)
    lmin = 0
    lmax = 0
    for i in range(n):  # scalars only: a per-atom temporary array costs a heap allocation
        ix = _sort_bin(x[i, 0], lo[0], bininv[0], nx)
        iy = _sort_bin(x[i, 1], lo[1], bininv[1], ny)
        iz = _sort_bin(x[i, 2], lo[2], bininv[2], nz)
        b = (iz * ny + iy) * nx + ix
        linear[i] = b
        if i == 0 or b < lmin:
            lmin = b
        if i == 0 or b > lmax:
            lmax = b
    # counting sort over the occupied bin range: stable by construction, O(n + bins); a merge
    # sort (also stable, so the same order) only when that range dwarfs the atom count
    nbins = lmax - lmin + 1
    if nbins > 16 * n + 65536:
        return np.argsort(linear, kind="mergesort")
    count = np.zeros(nbins + 1, np.int64)
    for i in range(n):
        count[linear[i] - lmin + 1] += 1
    for b in range(nbins):
        count[b + 1] += count[b]
    order = np.empty(n, np.int64)
    for i in range(n):
        b = linear[i] - lmin
        order[count[b]] = i
        count[b] += 1
    return order


@njit(cache=True, error_model="numpy")
def lost_atom_order(x, n, lo, hi):
    """Delete atoms outside [lo, hi) the way one-process LIGGGHTS does at reneighbouring:
    dimension by dimension (x, y, z), scanning in order; a deleted slot is filled by the current
    last atom, which is then checked in that slot. Periodic coordinates were wrapped before and
    shrink-wrapped boxes contain every atom, so only fixed dimensions lose atoms in practice.

    Returns (order: int64[kept] of surviving old indices, lost: int64[n_lost] old indices in the
    order they were removed).
    """
    perm = np.arange(n)
    lost = np.empty(n, np.int64)
    nlost = 0
    nlocal = n
    for d in range(3):
        i = 0
        while i < nlocal:
            xi = x[perm[i], d]
            if xi < lo[d] or xi >= hi[d]:
                lost[nlost] = perm[i]
                nlost += 1
                perm[i] = perm[nlocal - 1]
                nlocal -= 1
            else:
                i += 1
    return perm[:nlocal].copy(), lost[:nlost].copy()
