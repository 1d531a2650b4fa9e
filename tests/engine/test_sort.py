"""Spatial sort (stable by bin, z slowest) and lost-atom deletion order, as LIGGGHTS 3.8 orders them."""

import numpy as np

from pyliggghts.engine.sort import lost_atom_order, spatial_sort_order


def test_sort_is_a_stable_sort_by_linear_bin_with_z_slowest():
    rng = np.random.default_rng(11)
    lo, hi = np.array([-0.1, -0.05, 0.0]), np.array([0.1, 0.05, 0.13])
    x = rng.uniform(lo, hi, (500, 3))
    x[:50] = x[50:100]  # duplicates: equal bins must keep their previous order
    binsize = 0.013
    order = spatial_sort_order(x, len(x), lo, hi, binsize, 3)
    # independent: n_k = trunc(L·(1/b)), bin = trunc((x − lo)·(n/L)) clamped
    n = np.array([int((hi[k] - lo[k]) * (1.0 / binsize)) for k in range(3)])
    inv = n / (hi - lo)
    b = np.clip(((x - lo) * inv).astype(np.int64), 0, n - 1)
    linear = (b[:, 2] * n[1] + b[:, 1]) * n[0] + b[:, 0]
    expected = sorted(range(len(x)), key=lambda i: (linear[i], i))
    assert order.tolist() == expected
    assert n.tolist() == [15, 7, 10]


def test_sort_clamps_atoms_outside_the_box_to_the_edge_bins():
    lo, hi = np.zeros(3), np.ones(3)
    x = np.array([[0.9, 0.5, 0.5], [1.2, 0.5, 0.5], [-0.3, 0.5, 0.5], [0.1, 0.5, 0.5]])
    order = spatial_sort_order(x, 4, lo, hi, 0.5, 3)
    assert order.tolist() == [2, 3, 0, 1]


def test_single_sort_bin_leaves_the_order_alone():
    x = np.random.default_rng(1).uniform(0, 1, (10, 3))
    assert len(spatial_sort_order(x, 10, np.zeros(3), np.ones(3), 2.0, 3)) == 0


def test_lost_atoms_are_deleted_dimension_by_dimension_with_last_atom_fill():
    lo, hi = np.zeros(3), np.ones(3)
    x = np.full((6, 3), 0.5)
    x[1, 0] = 1.0    # hi is excluded: lost in x
    x[5, 0] = -0.1   # lost in x, moved into slot 1 first and checked there
    x[2, 1] = 1.5    # lost in y
    x[4, 2] = -1e-9  # lost in z
    kept, lost = lost_atom_order(x, 6, lo, hi)
    # x pass: slot 1 (atom 1) ← atom 5, lost too ← atom 4; then y: atom 2 (slot 2) ← atom 3;
    # z: atom 4 sits in slot 1 → ← last (atom 3)
    assert lost.tolist() == [1, 5, 2, 4]
    assert kept.tolist() == [0, 3]
