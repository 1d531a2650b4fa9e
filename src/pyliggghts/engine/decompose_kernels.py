"""Compiled helpers of the domain decomposition (engine/decompose.py): the global atom order
that one-process LIGGGHTS would have after a lost-atom deletion, from the lost atoms alone."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def keys_after_loss(natoms, lost_key, lost_dim):
    """One process deletes out-of-box atoms dimension by dimension (x, y, z), scanning its
    atoms in order and moving the current last atom into each freed slot (sort.lost_atom_order).
    Given the serial keys (positions) of the lost atoms and the first dimension each is
    outside of, replay that on the key sequence 0..natoms-1.

    Returns (new_key: int64[natoms], −1 for a lost atom; removed: int64[n_lost] the lost keys in
    deletion order)."""
    dim_of = np.full(natoms, -1, np.int64)
    for q in range(len(lost_key)):
        dim_of[lost_key[q]] = lost_dim[q]
    perm = np.arange(natoms)
    removed = np.empty(len(lost_key), np.int64)
    nrem = 0
    nlocal = natoms
    for d in range(3):
        i = 0
        while i < nlocal:
            if dim_of[perm[i]] == d:
                removed[nrem] = perm[i]
                nrem += 1
                perm[i] = perm[nlocal - 1]
                nlocal -= 1
            else:
                i += 1
    new_key = np.full(natoms, -1, np.int64)
    for k in range(nlocal):
        new_key[perm[k]] = k
    return new_key, removed[:nrem]


@njit(cache=True, error_model="numpy")
def first_outside_dim(x, n, lo, hi):
    """int64[n]: the first dimension (0, 1, 2) along which atom i is outside [lo, hi), −1 if
    inside (the test of sort.lost_atom_order)."""
    out = np.full(n, -1, np.int64)
    for i in range(n):
        for d in range(3):
            if x[i, d] < lo[d] or x[i, d] >= hi[d]:
                out[i] = d
                break
    return out
