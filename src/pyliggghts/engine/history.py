"""Pair contact history carried across neighbour rebuilds (spec §2.4, §11.2).

Between rebuilds the history lives in an array aligned with the neighbour list. At a rebuild
the histories of flagged (touching) pairs are saved in a store keyed by (own tag, partner
tag); an owned partner also gets the negated copy under (partner tag, own tag), as LIGGGHTS's
per-atom partner lists do ("newton flag 1"). The new list looks each overlapping pair up
under (tag_i, tag_j): so a pair whose (i, j) order flipped after a sort finds the exact
negation, and every other pair starts from zeros with an unset flag. A ghost's tag is its
owner's, so each side of a periodic pair keeps its own history.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# tags are < 2**31, so (tag_i << 31) | tag_j is a unique int64 key
_TAG_BITS = 31


@njit(cache=True, error_model="numpy")
def pair_key(tag_i, tag_j):
    return (np.int64(tag_i) << _TAG_BITS) | np.int64(tag_j)


@njit(cache=True, error_model="numpy")
def save_pair_history(first, neighbors, history, touch, tag, nlocal):
    """Store of the flagged pairs: (keys: int64[s] sorted, values: float64[s, history_size])."""
    size = history.shape[1]
    count = 0
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            if touch[k]:
                count += 1
                if neighbors[k] < nlocal:
                    count += 1
    keys = np.empty(count, np.int64)
    values = np.empty((count, size))
    m = 0
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            if touch[k]:
                j = neighbors[k]
                keys[m] = pair_key(tag[i], tag[j])
                for c in range(size):
                    values[m, c] = history[k, c]
                m += 1
                if j < nlocal:
                    keys[m] = pair_key(tag[j], tag[i])
                    for c in range(size):
                        values[m, c] = -history[k, c]
                    m += 1
    order = np.argsort(keys, kind="mergesort")
    return keys[order], values[order]


@njit(cache=True, error_model="numpy")
def restore_pair_history(first, neighbors, x, radius, tag, nlocal, keys, values, history, touch):
    """Fill `history` (float64[m, size]) and `touch` (uint8[m]) for a freshly built list: a saved
    history comes back only if the pair overlaps now, r² < (R_i + R_j)²; the rest is zero."""
    size = history.shape[1]
    nstore = len(keys)
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            found = -1
            if nstore > 0:
                dx = x[i, 0] - x[j, 0]
                dy = x[i, 1] - x[j, 1]
                dz = x[i, 2] - x[j, 2]
                rsq = dx * dx + dy * dy + dz * dz
                radsum = radius[i] + radius[j]
                if rsq < radsum * radsum:
                    key = pair_key(tag[i], tag[j])
                    p = np.searchsorted(keys, key)
                    if p < nstore and keys[p] == key:
                        found = p
            if found >= 0:
                touch[k] = 1
                for c in range(size):
                    history[k, c] = values[found, c]
            else:
                touch[k] = 0
                for c in range(size):
                    history[k, c] = 0.0


def empty_store(size: int) -> tuple[np.ndarray, np.ndarray]:
    return np.empty(0, np.int64), np.empty((0, size))
