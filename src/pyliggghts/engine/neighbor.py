"""Binned granular half neighbour list (style bin, newton off) and the rebuild decision,
in LIGGGHTS's exact order.

The list is CSR: the partners of owned atom i are neighbors[first[i]:first[i+1]], all > i
(ghosts have indices ≥ nlocal), in stencil order and, inside a bin, increasing index.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def neighbor_cutoff(radius: np.ndarray, type_: np.ndarray, n_types: int, skin: float,
                    extra=(), contact_factor: float = 1.0) -> float:
    """cutneighmax = max over type pairs (I, J) of √(((Rmax_I + Rmax_J)·f)²) + skin, Rmax_T the
    largest radius among the current atoms of type T (0 for types without atoms) and among the
    `extra` (type, radius) pairs (templates of insertion fixes), f the contact distance factor."""
    extra = list(extra)
    n_types = max(n_types, int(type_.max()) + 1 if len(type_) else 1,
                  max((t + 1 for t, _ in extra), default=1))
    rmax = np.zeros(n_types)
    if len(radius):
        np.maximum.at(rmax, type_, radius)
    for t, r in extra:
        rmax[t] = max(rmax[t], r)
    cut = 0.0
    for a in range(n_types):
        for b in range(n_types):
            s = (rmax[a] + rmax[b]) * contact_factor
            cut = max(cut, math.sqrt(s * s) + skin)
    return cut


@njit(cache=True, error_model="numpy")
def neighbor_bin_grid(lo, hi, binsize, dimension):
    """Neighbour bins: n_k = trunc(L_k·(1/binsize)) (≥ 1), width b_k = L_k/n_k, inverse 1/b_k.

    Returns (nbin: int64[3], width: float64[3], bininv: float64[3]).
    """
    nbin = np.ones(3, np.int64)
    width = np.empty(3)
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
        width[k] = length / m
        bininv[k] = 1.0 / width[k]
    return nbin, width, bininv


@njit(cache=True, error_model="numpy")
def _axis_distance(o, width):
    if o > 0:
        return (o - 1) * width
    if o < 0:
        return (o + 1) * width
    return 0.0


@njit(cache=True, error_model="numpy")
def make_stencil(width, cutneighmax, dimension):
    """Full stencil: offsets (di, dj, dk), dk outer, dj middle, di inner, each in [−s_k, s_k]
    with s_k = trunc(cut·(1/b_k)) (+1 if s_k·b_k < cut); an offset is kept if the closest
    approach of the two bins, (Δx² + Δy²) + Δz², is < cut².

    Returns int64[n_stencil, 3] (di, dj, dk).
    """
    s = np.zeros(3, np.int64)
    for k in range(3):
        sk = int(cutneighmax * (1.0 / width[k]))
        if sk * width[k] < cutneighmax:
            sk += 1
        s[k] = sk
    if dimension == 2:
        s[2] = 0
    cutsq = cutneighmax * cutneighmax
    out = np.empty(((2 * s[0] + 1) * (2 * s[1] + 1) * (2 * s[2] + 1), 3), np.int64)
    m = 0
    for dk in range(-s[2], s[2] + 1):
        for dj in range(-s[1], s[1] + 1):
            for di in range(-s[0], s[0] + 1):
                dx = _axis_distance(di, width[0])
                dy = _axis_distance(dj, width[1])
                dz = _axis_distance(dk, width[2])
                if dx * dx + dy * dy + dz * dz < cutsq:
                    out[m, 0] = di
                    out[m, 1] = dj
                    out[m, 2] = dk
                    m += 1
    return out[:m].copy()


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


def build_half_list(x, radius, nlocal, ntotal, lo, hi, nbin, bininv, stencil, skin, max_bins,
                    contact_factor=1.0):
    """Granular half list, newton off: for each owned i in index order, for each stencil offset,
    for each atom j of that bin in increasing index, keep j if j > i and
    (dx·dx + dy·dy) + dz·dz ≤ ((R_i + R_j)·f + skin)², f the contact distance factor.

    `x`: float64[ntotal, 3] (owned then ghosts). Returns (first: int64[nlocal + 1],
    neighbors: int64[m], nbins_used); nbins_used < 0 means the bin grid would exceed max_bins.
    """
    capacity = max(64, 8 * nlocal)
    while True:
        first, neighbors, m, nb = _build_half_list(x, radius, nlocal, ntotal, lo, hi, nbin, bininv,
                                                   stencil, skin, max_bins, capacity, float(contact_factor))
        if m >= 0 or nb < 0:
            return first, neighbors[: max(m, 0)].copy(), nb
        capacity *= 4


@njit(cache=True, error_model="numpy")
def stencil_rows(stencil, mx, my):
    """Runs of consecutive stencil offsets that are consecutive linear bins (same dj, dk and
    di + 1): inside a run the bins, and so their atoms, are one contiguous slice of the
    bin-sorted atoms. Returns int64[n_rows, 2]: linear offset of the first and the last bin."""
    rows = np.empty((stencil.shape[0], 2), np.int64)
    n = 0
    for s in range(stencil.shape[0]):
        off = (stencil[s, 2] * my + stencil[s, 1]) * mx + stencil[s, 0]
        if (n > 0 and stencil[s, 0] == stencil[s - 1, 0] + 1 and stencil[s, 1] == stencil[s - 1, 1]
                and stencil[s, 2] == stencil[s - 1, 2]):
            rows[n - 1, 1] = off
        else:
            rows[n, 0] = off
            rows[n, 1] = off
            n += 1
    return rows[:n]


@njit(cache=True, error_model="numpy")
def _bin_atoms(x, radius, ntotal, lo, hi, nbin, bininv, reach, max_bins):
    """Atoms counting-sorted by neighbour bin over the occupied bins padded by `reach` (so no
    stencil offset needs a bounds test): stable, so increasing index inside a bin, the order of
    LIGGGHTS's head-pushed bin lists. int32 counters: nb ≤ max_bins and ntotal < 2³¹.

    Returns (dims: int64[3] padded grid size, home: int32[ntotal] linear bin of each atom,
    bin_start: int32[nb + 1], atom: int32[ntotal] indices in bin order, xs: float64[ntotal, 3]
    and rs: float64[ntotal] positions and radii in that order, top: int32[nb] the largest
    index in each bin or −1); dims[0] = −1 when the grid would exceed max_bins.
    """
    bmin = np.zeros(3, np.int64)
    bmax = np.zeros(3, np.int64)
    for i in range(ntotal):
        for k in range(3):
            b = coord_to_bin(x[i, k], lo[k], hi[k], nbin[k], bininv[k])
            if i == 0 or b < bmin[k]:
                bmin[k] = b
            if i == 0 or b > bmax[k]:
                bmax[k] = b
    dims = np.empty(3, np.int64)
    for k in range(3):
        bmin[k] -= reach[k]
        dims[k] = bmax[k] + reach[k] - bmin[k] + 1
    nb = dims[0] * dims[1] * dims[2]
    if nb > max_bins:
        dims[0] = -1
        return (dims, np.empty(0, np.int32), np.empty(0, np.int32), np.empty(0, np.int32),
                np.empty((0, 3)), np.empty(0), np.empty(0, np.int32))
    mx = dims[0]
    my = dims[1]
    home = np.empty(ntotal, np.int32)
    bin_start = np.zeros(nb + 1, np.int32)
    top = np.full(nb, -1, np.int32)
    for i in range(ntotal):
        bx = coord_to_bin(x[i, 0], lo[0], hi[0], nbin[0], bininv[0]) - bmin[0]
        by = coord_to_bin(x[i, 1], lo[1], hi[1], nbin[1], bininv[1]) - bmin[1]
        bz = coord_to_bin(x[i, 2], lo[2], hi[2], nbin[2], bininv[2]) - bmin[2]
        lin = (bz * my + by) * mx + bx
        home[i] = lin
        bin_start[lin] += 1
        top[lin] = i  # ascending i: the last write is the largest
    for b in range(nb):  # inclusive prefix: bin_start[b] = end of bin b, bin_start[nb] = ntotal
        bin_start[b + 1] += bin_start[b]
    atom = np.empty(ntotal, np.int32)
    xs = np.empty((ntotal, 3))
    rs = np.empty(ntotal)
    # filling each bin from its end with descending indices keeps them ascending inside the
    # bin and leaves bin_start[b] at the bin's start
    for i in range(ntotal - 1, -1, -1):
        b = home[i]
        p = bin_start[b] - 1
        bin_start[b] = p
        atom[p] = i
        xs[p, 0] = x[i, 0]
        xs[p, 1] = x[i, 1]
        xs[p, 2] = x[i, 2]
        rs[p] = radius[i]
    return dims, home, bin_start, atom, xs, rs, top


@njit(cache=True, error_model="numpy")
def _row_top(top, width):
    """In place: top[b] becomes the largest atom index in bins b .. b + width (−1 if none), so a
    stencil row that starts at b and spans at most `width` further bins holds no partner j > i
    if top[b] ≤ i. Ascending b reads only entries not yet overwritten."""
    nb = len(top)
    for b in range(nb):
        t = top[b]
        for d in range(1, width + 1):
            if b + d < nb and top[b + d] > t:
                t = top[b + d]
        top[b] = t


@njit(cache=True, error_model="numpy")
def _build_half_list(x, radius, nlocal, ntotal, lo, hi, nbin, bininv, stencil, skin, max_bins, capacity,
                     contact_factor):
    """The build into a fixed `capacity`; returns m = −1 if it does not fit (the caller retries:
    a growable array inside the hot loop would cost numba reference counting per pair).

    Each stencil run of consecutive bins (`stencil_rows`) is scanned as one slice of the
    bin-sorted atoms: the same candidates in the same order as bin by bin, from contiguous
    memory; a run whose atoms all have indices ≤ i is skipped without being read."""
    first = np.zeros(nlocal + 1, np.int64)
    neighbors = np.empty(capacity, np.int64)
    if ntotal == 0:
        return first, neighbors, 0, 0
    reach = np.zeros(3, np.int64)
    for s in range(stencil.shape[0]):
        for k in range(3):
            reach[k] = max(reach[k], abs(stencil[s, k]))
    dims, home, bin_start, atom, xs, rs, top = _bin_atoms(x, radius, ntotal, lo, hi, nbin, bininv,
                                                          reach, max_bins)
    if dims[0] < 0:
        return first, neighbors, 0, -1
    nb = dims[0] * dims[1] * dims[2]
    rows = stencil_rows(stencil, dims[0], dims[1])
    width = 0
    for r in range(rows.shape[0]):
        width = max(width, rows[r, 1] - rows[r, 0])
    # the skip table costs nb·width; wide rows (a bin size far below the cutoff) go without it
    use_top = width <= 8
    if use_top:
        _row_top(top, width)
    m = 0
    for i in range(nlocal):
        xi = x[i, 0]
        yi = x[i, 1]
        zi = x[i, 2]
        ri = radius[i]
        base = home[i]
        for r in range(rows.shape[0]):
            b0 = base + rows[r, 0]
            if use_top and top[b0] <= i:
                continue
            for p in range(bin_start[b0], bin_start[base + rows[r, 1] + 1]):
                j = atom[p]
                if j > i:
                    dx = xi - xs[p, 0]
                    dy = yi - xs[p, 1]
                    dz = zi - xs[p, 2]
                    rsq = dx * dx + dy * dy + dz * dz
                    cut = (ri + rs[p]) * contact_factor + skin
                    if rsq <= cut * cut:
                        if m == capacity:
                            return first, neighbors, -1, nb
                        neighbors[m] = j
                        m += 1
        first[i + 1] = m
    return first, neighbors, m, nb


@njit(cache=True, error_model="numpy")
def max_displacement_exceeds(x, xhold, n, trigger_sq):
    """Rebuild check: any atom with (Δx·Δx + Δy·Δy) + Δz·Δz > trigger² since the last build."""
    for i in range(n):
        dx = x[i, 0] - xhold[i, 0]
        dy = x[i, 1] - xhold[i, 1]
        dz = x[i, 2] - xhold[i, 2]
        if dx * dx + dy * dy + dz * dz > trigger_sq:
            return True
    return False


@njit(cache=True, error_model="numpy")
def radius_aware_exceeds(x, xhold, radius, rhold, n, delta, deltasq):
    """Rebuild check when a fix varies radii: with Δr = R − R_at_last_build,
    rebuild if Δr² > δ² or (Δx·Δx + Δy·Δy) + Δz·Δz > (δ² − (2·Δr)·δ) + Δr² (|Δx| > δ − Δr)."""
    for i in range(n):
        dr = radius[i] - rhold[i]
        if dr * dr > deltasq:
            return True
        dx = x[i, 0] - xhold[i, 0]
        dy = x[i, 1] - xhold[i, 1]
        dz = x[i, 2] - xhold[i, 2]
        if dx * dx + dy * dy + dz * dz > deltasq - 2.0 * dr * delta + dr * dr:
            return True
    return False


@njit(cache=True, error_model="numpy")
def brute_force_pairs(x, radius, nlocal, ntotal, skin):
    """All (i, j > i) with r² ≤ ((R_i + R_j) + skin)², i owned: a test oracle, O(N²)."""
    out = np.empty((max(16, nlocal * 8), 2), np.int64)
    m = 0
    for i in range(nlocal):
        for j in range(i + 1, ntotal):
            dx = x[i, 0] - x[j, 0]
            dy = x[i, 1] - x[j, 1]
            dz = x[i, 2] - x[j, 2]
            cut = (radius[i] + radius[j]) + skin
            if dx * dx + dy * dy + dz * dz <= cut * cut:
                if m == out.shape[0]:
                    grown = np.empty((2 * m, 2), np.int64)
                    grown[:m] = out[:m]
                    out = grown
                out[m, 0] = i
                out[m, 1] = j
                m += 1
    return out[:m].copy()
