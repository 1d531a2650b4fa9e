"""The rebuild kernels as they were before the speed pass (commit c791254), kept verbatim as
the reference the faster engine/neighbor.py, history.py and sort.py must equal bit for bit."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def coord_to_bin(xk, lo, hi, nbin, bininv):
    """Bin of one coordinate: inside [lo, hi) min(trunc((x−lo)·inv), n−1); at or above hi
    trunc((x−hi)·inv) + n; below lo trunc((x−lo)·inv) − 1 (ghosts get bins outside the box)."""
    if xk >= hi:
        return int((xk - hi) * bininv) + nbin
    if xk >= lo:
        ib = int((xk - lo) * bininv)
        return min(ib, nbin - 1)
    return int((xk - lo) * bininv) - 1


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


def ref_build_half_list(x, radius, nlocal, ntotal, lo, hi, nbin, bininv, stencil, skin, max_bins):
    """Granular half list, newton off: for each owned i in index order, for each stencil offset,
    for each atom j of that bin in increasing index, keep j if j > i and
    (dx·dx + dy·dy) + dz·dz ≤ ((R_i + R_j) + skin)².

    `x`: float64[ntotal, 3] (owned then ghosts). Returns (first: int64[nlocal + 1],
    neighbors: int64[m], nbins_used); nbins_used < 0 means the bin grid would exceed max_bins.
    """
    capacity = max(64, 8 * nlocal)
    while True:
        first, neighbors, m, nb = _ref_build_half_list(x, radius, nlocal, ntotal, lo, hi, nbin, bininv,
                                                       stencil, skin, max_bins, capacity)
        if m >= 0 or nb < 0:
            return first, neighbors[: max(m, 0)].copy(), nb
        capacity *= 4


@njit(cache=True, error_model="numpy")
def _ref_build_half_list(x, radius, nlocal, ntotal, lo, hi, nbin, bininv, stencil, skin, max_bins, capacity):
    """The build into a fixed `capacity`; returns m = −1 if it does not fit (the caller retries:
    a growable array inside the hot loop would cost numba reference counting per pair)."""
    first = np.zeros(nlocal + 1, np.int64)
    neighbors = np.empty(capacity, np.int64)
    if ntotal == 0:
        return first, neighbors, 0, 0
    # grid over the occupied bins, padded by the stencil reach so no offset needs a bounds test
    reach = np.zeros(3, np.int64)
    for s in range(stencil.shape[0]):
        for k in range(3):
            reach[k] = max(reach[k], abs(stencil[s, k]))
    bins = np.empty((ntotal, 3), np.int64)
    bmin = np.zeros(3, np.int64)
    bmax = np.zeros(3, np.int64)
    for i in range(ntotal):
        for k in range(3):
            b = coord_to_bin(x[i, k], lo[k], hi[k], nbin[k], bininv[k])
            bins[i, k] = b
            if i == 0 or b < bmin[k]:
                bmin[k] = b
            if i == 0 or b > bmax[k]:
                bmax[k] = b
    for k in range(3):
        bmin[k] -= reach[k]
        bmax[k] += reach[k]
    mx = bmax[0] - bmin[0] + 1
    my = bmax[1] - bmin[1] + 1
    mz = bmax[2] - bmin[2] + 1
    nb = mx * my * mz
    if nb > max_bins:
        return first, neighbors, 0, -1
    offsets = np.empty(stencil.shape[0], np.int64)
    for s in range(stencil.shape[0]):
        offsets[s] = (stencil[s, 2] * my + stencil[s, 1]) * mx + stencil[s, 0]
    head = np.full(nb, -1, np.int64)
    nxt = np.empty(ntotal, np.int64)
    home = np.empty(ntotal, np.int64)
    # pushing at the head from the last index down links each bin in increasing index order
    for i in range(ntotal - 1, -1, -1):
        lin = ((bins[i, 2] - bmin[2]) * my + (bins[i, 1] - bmin[1])) * mx + (bins[i, 0] - bmin[0])
        home[i] = lin
        nxt[i] = head[lin]
        head[lin] = i
    m = 0
    for i in range(nlocal):
        xi = x[i, 0]
        yi = x[i, 1]
        zi = x[i, 2]
        ri = radius[i]
        base = home[i]
        for s in range(offsets.shape[0]):
            j = head[base + offsets[s]]
            while j >= 0:
                if j > i:
                    dx = xi - x[j, 0]
                    dy = yi - x[j, 1]
                    dz = zi - x[j, 2]
                    rsq = dx * dx + dy * dy + dz * dz
                    cut = (ri + radius[j]) + skin
                    if rsq <= cut * cut:
                        if m == capacity:
                            return first, neighbors, -1, nb
                        neighbors[m] = j
                        m += 1
                j = nxt[j]
        first[i + 1] = m
    return first, neighbors, m, nb


@njit(cache=True, error_model="numpy")
def ref_save_pair_history(first, neighbors, history, touch, tag, nlocal):
    """Store of the flagged pairs as per-tag partner lists (CSR over tags, in list order):
    (row_start: int64[max_tag + 2], partner_tag: int64[s], values: float64[s, history_size]).
    The partners of tag t are partner_tag[row_start[t]:row_start[t + 1]]."""
    size = history.shape[1]
    max_tag = 0
    for i in range(nlocal):
        max_tag = max(max_tag, tag[i])
    row_start = np.zeros(max_tag + 2, np.int64)
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            if touch[k]:
                row_start[tag[i] + 1] += 1
                j = neighbors[k]
                if j < nlocal:
                    row_start[tag[j] + 1] += 1
    for t in range(max_tag + 1):
        row_start[t + 1] += row_start[t]
    count = row_start[max_tag + 1]
    fill = row_start[:-1].copy()
    partner = np.empty(count, np.int64)
    values = np.empty((count, size))
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            if touch[k]:
                j = neighbors[k]
                m = fill[tag[i]]
                fill[tag[i]] += 1
                partner[m] = tag[j]
                for c in range(size):
                    values[m, c] = history[k, c]
                if j < nlocal:
                    m = fill[tag[j]]
                    fill[tag[j]] += 1
                    partner[m] = tag[i]
                    for c in range(size):
                        values[m, c] = -history[k, c]
    return row_start, partner, values


@njit(cache=True, error_model="numpy")
def ref_restore_pair_history(first, neighbors, x, radius, tag, nlocal, row_start, partner, values,
                         history, touch):
    """Fill `history` (float64[m, size]) and `touch` (uint8[m]) for a freshly built list: a saved
    history comes back only if the pair overlaps now, r² < (R_i + R_j)²; the rest is zero."""
    size = history.shape[1]
    max_tag = len(row_start) - 2
    for i in range(nlocal):
        ti = tag[i]
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            found = -1
            if ti <= max_tag and row_start[ti + 1] > row_start[ti]:
                dx = x[i, 0] - x[j, 0]
                dy = x[i, 1] - x[j, 1]
                dz = x[i, 2] - x[j, 2]
                rsq = dx * dx + dy * dy + dz * dz
                radsum = radius[i] + radius[j]
                if rsq < radsum * radsum:
                    tj = tag[j]
                    for p in range(row_start[ti], row_start[ti + 1]):
                        if partner[p] == tj:
                            found = p
                            break
            if found >= 0:
                touch[k] = 1
                for c in range(size):
                    history[k, c] = values[found, c]
            else:
                touch[k] = 0
                for c in range(size):
                    history[k, c] = 0.0


@njit(cache=True, error_model="numpy")
def ref_spatial_sort_order(x, n, lo, hi, binsize, dimension):
    """Stable sort of atoms 0..n-1 by linear sort bin (z slowest): bins in increasing index,
    previous relative order kept inside a bin. Bin of atom i on axis k:
    trunc((x_k − lo_k)·bininv_k) clamped to [0, n_k − 1].

    `x`: float64[>=n, 3]. Returns int64[n], or an empty array when there is a single bin
    (LIGGGHTS then leaves the order alone).
    """
    nbin, bininv = sort_bin_grid(lo, hi, binsize, dimension)
    if nbin[0] * nbin[1] * nbin[2] == 1:
        return np.empty(0, np.int64)
    linear = np.empty(n, np.int64)
    for i in range(n):
        b = np.empty(3, np.int64)
        for k in range(3):
            ib = int((x[i, k] - lo[k]) * bininv[k])
            if ib < 0:
                ib = 0
            if ib > nbin[k] - 1:
                ib = nbin[k] - 1
            b[k] = ib
        linear[i] = (b[2] * nbin[1] + b[1]) * nbin[0] + b[0]
    # counting sort: stable by construction, O(n + bins) without a per-bin linked list
    nbins = nbin[0] * nbin[1] * nbin[2]
    if nbins > 4 * n + 4096:
        return np.argsort(linear, kind="mergesort")
    count = np.zeros(nbins + 1, np.int64)
    for i in range(n):
        count[linear[i] + 1] += 1
    for b in range(nbins):
        count[b + 1] += count[b]
    order = np.empty(n, np.int64)
    for i in range(n):
        order[count[linear[i]]] = i
        count[linear[i]] += 1
    return order


@njit(cache=True, error_model="numpy")
def ref_lost_atom_order(x, n, lo, hi):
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
