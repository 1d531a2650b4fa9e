"""Pair contact history carried across neighbour rebuilds.

Between rebuilds the history lives in an array aligned with the neighbour list. At a rebuild
the histories of flagged pairs (touched since the last build) are saved as per-tag partner
lists; an owned partner also gets the negated copy in its own list, as LIGGGHTS's per-atom
partner lists do ("newton flag 1"). The new list looks each overlapping pair up in the list
of tag_i for tag_j: so a pair whose (i, j) order flipped after a sort finds the exact
negation (of the columns that change sign with the pair's orientation: a shear vector, not a
maximum overlap), and every other pair starts from zeros with an unset flag. A ghost's tag is its
owner's, so each side of a periodic pair keeps its own history.

Two layouts of the same store: keyed by tag (`save_pair_history`, kept between runs and in
restart files) and keyed by local index (`save_pair_history_by_atom`, for the rebuilds inside a
run: the old list itself plus an index of its reverse entries, so nothing is copied and the
restore reads memory in atom order instead of at scattered tag positions). Both restore
identical histories; `restore_from_store` takes either.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def save_pair_history(first, neighbors, history, touch, tag, nlocal, signs=None):
    """Store of the flagged pairs as per-tag partner lists (CSR over tags, in list order):
    (row_start: int64[max_tag + 2], partner_tag: int64[s], values: float64[s, history_size]).
    The partners of tag t are partner_tag[row_start[t]:row_start[t + 1]]. signs: float64[size],
    −1 for the columns the partner's copy negates (a shear vector), +1 for symmetric ones (a
    maximum overlap); None negates every column."""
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
                        if signs is None or signs[c] < 0.0:
                            values[m, c] = -history[k, c]
                        else:
                            values[m, c] = history[k, c]
    return row_start, partner, values


@njit(cache=True, error_model="numpy")
def restore_pair_history(first, neighbors, x, radius, tag, nlocal, row_start, partner, values,
                         history, touch, contact_factor=1.0):
    """Fill `history` (float64[m, size]) and `touch` (uint8[m]) for a freshly built list: a saved
    history comes back only if the pair is within the contact distance now,
    r² < ((R_i + R_j)·f)² (f = 1: it overlaps); the rest is zero."""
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
                radsum = (radius[i] + radius[j]) * contact_factor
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


def save_pair_history_by_atom(first, neighbors, history, touch, tag, nlocal):
    """The store of `save_pair_history` keyed by local index, for a rebuild inside a run, made
    without copying a history value. Row i of the tag-keyed store is, in order, the reverse
    entries (negated) of the touched pairs (i′, i) from lists of i′ < i, which are scanned
    before i's own list, then the touched entries of i's own list; so the old list itself holds
    the second part, and only the reverse part is indexed here.

    Returns (first, neighbors, history, touch: the old list, kept as it is; tag: int64[ntotal]
    a copy of the tags at saving; rev_start: int64[nlocal + 1], rev_pair: int64[r] the old
    pair index of each reverse entry of row i in rev_pair[rev_start[i]:rev_start[i + 1]], and
    rev_partner: int64[r] its partner's tag). Item 2 is the history array, as in the tag-keyed
    store, so store[2].shape[1] is the history width in both layouts."""
    rev_start, rev_pair, rev_partner = _reverse_entries(first, neighbors, touch, tag, nlocal)
    return first, neighbors, history, touch, tag.copy(), rev_start, rev_pair, rev_partner


@njit(cache=True, error_model="numpy")
def _reverse_entries(first, neighbors, touch, tag, nlocal):
    """CSR over owned atoms j of the touched pairs (i, j < nlocal) in scan order: (start, pair
    index k, tag of i)."""
    rev_start = np.zeros(nlocal + 1, np.int64)
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            if touch[k] and neighbors[k] < nlocal:
                rev_start[neighbors[k] + 1] += 1
    for i in range(nlocal):
        rev_start[i + 1] += rev_start[i]
    fill = rev_start[:-1].copy()
    rev_pair = np.empty(rev_start[nlocal], np.int64)
    rev_partner = np.empty(rev_start[nlocal], np.int64)
    for i in range(nlocal):
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            if touch[k] and j < nlocal:
                q = fill[j]
                fill[j] = q + 1
                rev_pair[q] = k
                rev_partner[q] = tag[i]
    return rev_start, rev_pair, rev_partner


@njit(cache=True, error_model="numpy")
def _rows_of_tags(row_tag, tag, nlocal):
    """For each owned atom the saved row with its tag (−1 if none; the last such row if tags
    repeat), through a max_tag table, or a binary search when the tags are sparse enough
    to make that table large. Returns (row: int64[nlocal], repeated tags among the rows)."""
    n_rows = len(row_tag)
    row_of_atom = np.full(nlocal, -1, np.int64)
    duplicates = 0
    max_tag = 0
    for r in range(n_rows):
        max_tag = max(max_tag, row_tag[r])
    if max_tag <= 4 * n_rows + 65536:
        row_of_tag = np.full(max_tag + 1, -1, np.int64)
        for r in range(n_rows):
            t = row_tag[r]
            if t >= 0:
                if row_of_tag[t] >= 0:
                    duplicates += 1
                row_of_tag[t] = r
        for i in range(nlocal):
            if 0 <= tag[i] <= max_tag:
                row_of_atom[i] = row_of_tag[tag[i]]
        return row_of_atom, duplicates
    order = np.argsort(row_tag, kind="mergesort")  # stable: equal tags keep their row order
    sorted_tags = row_tag[order]
    for q in range(1, n_rows):
        if sorted_tags[q] == sorted_tags[q - 1] and sorted_tags[q] >= 0:
            duplicates += 1
    for i in range(nlocal):
        if tag[i] >= 0:
            q = np.searchsorted(sorted_tags, tag[i], side="right") - 1
            if q >= 0 and sorted_tags[q] == tag[i]:
                row_of_atom[i] = order[q]
    return row_of_atom, duplicates


@njit(cache=True, error_model="numpy")
def restore_pair_history_by_atom(first, neighbors, x, radius, tag, nlocal, old_first, old_neighbors,
                                 old_history, old_touch, old_tag, rev_start, rev_pair, rev_partner,
                                 history, touch, signs=None, contact_factor=1.0):
    """`restore_pair_history` from a `save_pair_history_by_atom` store: the row of atom i is that
    of the old atom with tag[i] (`_rows_of_tags`); tag[j] is looked up first among the row's
    reverse entries (whose value is the negated old history), then among the touched entries
    of the old atom's own list: the order of the tag-keyed row, so the same first match. Same
    overlap rule; `signs` as in save_pair_history. Returns the number of old atoms whose tag an
    earlier one already had (0 unless tags repeat, when the tag-keyed store would have merged
    their rows)."""
    size = history.shape[1]
    old_nlocal = len(old_first) - 1
    row_of_atom, duplicates = _rows_of_tags(old_tag[:old_nlocal], tag, nlocal)
    for i in range(nlocal):
        r = row_of_atom[i]
        for k in range(first[i], first[i + 1]):
            j = neighbors[k]
            found = -1
            negate = False
            if r >= 0:
                dx = x[i, 0] - x[j, 0]
                dy = x[i, 1] - x[j, 1]
                dz = x[i, 2] - x[j, 2]
                rsq = dx * dx + dy * dy + dz * dz
                radsum = (radius[i] + radius[j]) * contact_factor
                if rsq < radsum * radsum:
                    tj = tag[j]
                    for q in range(rev_start[r], rev_start[r + 1]):
                        if rev_partner[q] == tj:
                            found = rev_pair[q]
                            negate = True
                            break
                    if found < 0:
                        for kk in range(old_first[r], old_first[r + 1]):
                            if old_touch[kk] and old_tag[old_neighbors[kk]] == tj:
                                found = kk
                                break
            if found >= 0:
                touch[k] = 1
                if negate:
                    for c in range(size):
                        if signs is None or signs[c] < 0.0:
                            history[k, c] = -old_history[found, c]
                        else:
                            history[k, c] = old_history[found, c]
                else:
                    for c in range(size):
                        history[k, c] = old_history[found, c]
            else:
                touch[k] = 0
                for c in range(size):
                    history[k, c] = 0.0
    return duplicates


def restore_from_store(first, neighbors, x, radius, tag, nlocal, store, history, touch, signs=None,
                       contact_factor: float = 1.0) -> None:
    """`restore_pair_history` from either layout: a tag-keyed store (3 arrays, from
    `save_pair_history` or `empty_store`, signed when saved) or a by-atom store (8 arrays, from
    `save_pair_history_by_atom`, signed here with `signs`). Both restore the same values."""
    if len(store) != 3:
        restore_pair_history_by_atom(first, neighbors, x, radius, tag, nlocal, *store, history, touch, signs,
                                     float(contact_factor))
    else:
        restore_pair_history(first, neighbors, x, radius, tag, nlocal, *store, history, touch,
                             float(contact_factor))


def empty_store(size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.zeros(2, np.int64), np.empty(0, np.int64), np.empty((0, size))


def renumber_owners(store, new_of_old: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A tag-keyed store whose owners got new tags (`new_of_old[t]`, −1 for a deleted atom),
    while the partner tags stay the old ones: LIGGGHTS's per-atom partner lists move with
    their atom when `delete_atoms` renumbers the IDs, and still name the old partners."""
    row_start, partner, values = store
    counts = np.diff(row_start)
    owners = np.repeat(np.arange(len(counts)), counts)
    mapped = np.where(owners < len(new_of_old), new_of_old[np.minimum(owners, len(new_of_old) - 1)], -1)
    keep = mapped >= 0
    order = np.argsort(mapped[keep], kind="stable")
    owner_new = mapped[keep][order]
    max_tag = int(new_of_old.max()) if len(new_of_old) else 0
    new_start = np.zeros(max(max_tag, 0) + 2, np.int64)
    np.add.at(new_start, owner_new + 1, 1)
    return np.cumsum(new_start), partner[keep][order], values[keep][order]
