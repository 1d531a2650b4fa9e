"""Periodic boundaries as LIGGGHTS does them on one process: wrapping only at
reneighbouring, ghost images made by the granular border rule, ghosts refreshed every step.

Ghosts live in the capacity of the ParticleState arrays right after the n owned atoms (index
n + g), so the pair kernel sees one contiguous float64[ntotal, 3] array. Ghost g is described
by its owner (an owned index) and an integer shift per axis (−1, 0, +1 box lengths).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def wrap_positions(x, image, n, lo, hi, periodic):
    """Remap into the box along periodic axes: if x < lo: x += L; then if x ≥ hi: x −= L and
    x = max(x, lo) (the second test also catches x + L rounding up to hi). Image flags follow."""
    for i in range(n):
        for k in range(3):
            if periodic[k]:
                length = hi[k] - lo[k]
                if x[i, k] < lo[k]:
                    x[i, k] += length
                    image[i, k] -= 1
                if x[i, k] >= hi[k]:
                    x[i, k] -= length
                    image[i, k] += 1
                    if x[i, k] < lo[k]:
                        x[i, k] = lo[k]


def find_ghosts(x, radius, n, lo, hi, periodic, half_slab):
    """Ghost images (see `_find_ghosts`): (owner: int64[ng], shift: int64[ng, 3])."""
    capacity = max(64, n)
    while True:
        owner, shift, ng = _find_ghosts(x, radius, n, lo, hi, periodic, half_slab, capacity)
        if ng >= 0:
            return owner[:ng].copy(), shift[:ng].copy()
        capacity *= 4


@njit(cache=True, error_model="numpy")
def _find_ghosts(x, radius, n, lo, hi, periodic, half_slab, capacity):
    """Ghost images of the granular border rule, per periodic axis k in x, y, z order:
    candidates are the owned atoms plus the ghosts of earlier axes (index order);
    pass 1 gives a +L_k image to every candidate with x_k ≤ (lo_k + h) + R, pass 2 a −L_k image
    to every candidate with x_k ≥ (hi_k − h) − R (both passes over the same candidates);
    h = half_slab = cutghost/2 + skin/2.

    Fills fixed-capacity arrays in creation order; ng = −1 when they are too small.
    """
    owner = np.empty(capacity, np.int64)
    shift = np.zeros((capacity, 3), np.int64)
    ng = 0
    for k in range(3):
        if not periodic[k]:
            continue
        ncand = n + ng
        for side in range(2):
            for c in range(ncand):
                o = c if c < n else owner[c - n]
                # a ghost of an earlier axis has its owner's coordinate along k
                xk = x[o, k]
                if side == 0:
                    take = xk <= (lo[k] + half_slab) + radius[o]
                else:
                    take = xk >= (hi[k] - half_slab) - radius[o]
                if not take:
                    continue
                if ng == capacity:
                    return owner, shift, -1
                owner[ng] = o
                if c >= n:
                    for a in range(3):
                        shift[ng, a] = shift[c - n, a]
                else:
                    for a in range(3):
                        shift[ng, a] = 0
                shift[ng, k] = 1 if side == 0 else -1
                ng += 1
    return owner, shift, ng


@njit(cache=True, error_model="numpy")
def fill_ghosts(x, v, omega, radius, rmass, type_, tag, frozen, n, owner, shift, lo, hi):
    """Write ghost n + g as a copy of its owner, position shifted by one double addition per
    shifted axis (x_owner + s·L), as LIGGGHTS's border communication does."""
    update_ghosts(x, v, omega, n, owner, shift, lo, hi)
    for g in range(len(owner)):
        o = owner[g]
        d = n + g
        radius[d] = radius[o]
        rmass[d] = rmass[o]
        type_[d] = type_[o]
        tag[d] = tag[o]
        frozen[d] = frozen[o]


@njit(cache=True, error_model="numpy")
def update_ghosts(x, v, omega, n, owner, shift, lo, hi):
    """Per-step refresh of ghost positions and velocities from their owners (same shifts)."""
    for g in range(len(owner)):
        o = owner[g]
        d = n + g
        for k in range(3):
            if shift[g, k] != 0:
                x[d, k] = x[o, k] + shift[g, k] * (hi[k] - lo[k])
            else:
                x[d, k] = x[o, k]
            v[d, k] = v[o, k]
            omega[d, k] = omega[o, k]
