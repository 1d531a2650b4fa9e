"""Binned neighbour list: same pairs as brute force, LIGGGHTS's stencil and in-bin order."""

import numpy as np

from pyliggghts.engine.neighbor import (brute_force_pairs, build_half_list, make_stencil,
                                        neighbor_bin_grid, neighbor_cutoff)
from pyliggghts.engine.periodic import fill_ghosts, find_ghosts


def _list(x, radius, nlocal, lo, hi, skin, binsize=None):
    ntotal = len(x)
    cut = neighbor_cutoff(radius[:nlocal], np.zeros(nlocal, np.int32), 1, skin)
    nbin, width, bininv = neighbor_bin_grid(lo, hi, binsize or 0.5 * cut, 3)
    stencil = make_stencil(width, cut, 3)
    first, neighbors, _ = build_half_list(x, radius, nlocal, ntotal, lo, hi, nbin, bininv, stencil,
                                          skin, 1 << 27)
    return first, neighbors


def _pairs(first, neighbors):
    return {(i, int(j)) for i in range(len(first) - 1) for j in neighbors[first[i]:first[i + 1]]}


def test_binned_list_has_exactly_the_brute_force_pairs_polydisperse():
    rng = np.random.default_rng(3)
    n = 400
    lo, hi = np.array([-0.1, -0.05, 0.0]), np.array([0.1, 0.05, 0.07])
    x = rng.uniform(lo, hi, (n, 3))
    radius = rng.uniform(0.002, 0.006, n)
    first, neighbors = _list(x, radius, n, lo, hi, 0.002)
    expected = {tuple(p) for p in brute_force_pairs(x, radius, n, n, 0.002).tolist()}
    got = _pairs(first, neighbors)
    assert len(got) == len(neighbors)  # no duplicates
    assert got == expected
    assert len(expected) > 200


def test_binned_list_with_periodic_ghosts_matches_brute_force():
    rng = np.random.default_rng(5)
    n = 200
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([0.06, 0.05, 0.08])
    x = np.zeros((4 * n, 3))
    radius = np.zeros(4 * n)
    x[:n] = rng.uniform(lo, hi, (n, 3))
    radius[:n] = rng.uniform(0.002, 0.004, n)
    skin = 0.001
    cut = neighbor_cutoff(radius[:n], np.zeros(n, np.int32), 1, skin)
    periodic = np.array([True, True, False])
    owner, shift = find_ghosts(x, radius, n, lo, hi, periodic, 0.5 * cut + 0.5 * skin)
    ng = len(owner)
    assert 0 < ng < 3 * n
    dummy3 = np.zeros((4 * n, 3))
    fill_ghosts(x, dummy3, dummy3.copy(), radius, np.zeros(4 * n), np.zeros(4 * n, np.int32),
                np.zeros(4 * n, np.int64), np.zeros(4 * n, np.uint8), n, owner, shift, lo, hi)
    xt, rt = x[: n + ng].copy(), radius[: n + ng].copy()
    first, neighbors = _list(xt, rt, n, lo, hi, skin)
    expected = {tuple(p) for p in brute_force_pairs(xt, rt, n, n + ng, skin).tolist()}
    assert _pairs(first, neighbors) == expected
    assert any(j >= n for _, j in expected)
    # every pair across a periodic face is seen from both sides (each owner lists the other's ghost)
    across = {(i, int(owner[j - n])) for i, j in expected if j >= n}
    assert all((j, i) in across for i, j in across)


def test_stencil_is_dk_outer_di_inner_and_keeps_offsets_closer_than_cutoff():
    width = np.array([0.004, 0.005, 0.003])
    cut = 0.009
    st = make_stencil(width, cut, 3)
    # independent construction
    s = []
    for k in range(3):
        sk = int(cut * (1.0 / width[k]))
        s.append(sk + 1 if sk * width[k] < cut else sk)

    def d(o, w):
        return 0.0 if o == 0 else (abs(o) - 1) * w

    expected = [(i, j, k) for k in range(-s[2], s[2] + 1) for j in range(-s[1], s[1] + 1)
                for i in range(-s[0], s[0] + 1)
                if d(i, width[0]) ** 2 + d(j, width[1]) ** 2 + d(k, width[2]) ** 2 < cut * cut]
    assert [tuple(r) for r in st.tolist()] == expected
    assert (3, 0, 0) in expected and (3, 2, 3) not in expected
    assert len(expected) < (2 * s[0] + 1) * (2 * s[1] + 1) * (2 * s[2] + 1)


def test_list_order_is_stencil_order_then_increasing_index_inside_a_bin():
    lo, hi = np.zeros(3), np.full(3, 0.1)
    r = 0.004
    skin = 0.002
    # cut = 0.01, bins of 0.005 → 20 per axis. Atom 0 in bin (10, 10, 10).
    x = np.array([
        [0.0525, 0.0525, 0.0525],   # 0
        [0.0575, 0.0525, 0.0525],   # 1: bin +x
        [0.0525, 0.0525, 0.0475],   # 2: bin −z (earlier in the stencil than +x)
        [0.0535, 0.0530, 0.0520],   # 3: same bin as 0
        [0.0510, 0.0510, 0.0510],   # 4: same bin as 0
        [0.0525, 0.0475, 0.0525],   # 5: bin −y (after −z, before the own bin)
    ])
    radius = np.full(len(x), r)
    first, neighbors = _list(x, radius, len(x), lo, hi, skin)
    assert neighbors[first[0]:first[1]].tolist() == [2, 5, 3, 4, 1]
    # j > i only; atom 5's bin (0, −1, 0) comes before atom 3's own bin
    assert neighbors[first[3]:first[4]].tolist() == [5, 4]
    assert neighbors[first[5]:first[6]].tolist() == []
