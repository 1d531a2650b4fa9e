"""The deep-overlap stop leaves out pairs with an atom whose motion a fix prescribes."""

import numpy as np

from pyliggghts.engine import fix_kernels as fx


def _scan(skip, owner=np.empty(0, np.int64)):
    # atoms 0-1 overlap by more than the smaller radius, 2-3 too; 4 is a ghost image of atom 1
    x = np.array([[0.0, 0, 0], [0.004, 0, 0], [1.0, 0, 0], [1.003, 0, 0], [0.004, 0, 0]])
    radius = np.full(5, 0.005)
    first = np.array([0, 1, 1, 2, 2], np.int64)
    neighbors = np.array([1, 3], np.int64)
    return fx.deep_overlap_scan(x, radius, 4, first, neighbors, owner, np.asarray(skip)).tolist()


def test_the_first_deep_pair_in_list_order():
    assert _scan([False] * 4) == [0, 1]
    assert fx.blowup_scan(np.array([[0.0, 0, 0], [0.004, 0, 0]]), np.zeros((2, 3)), np.zeros((2, 3)),
                          np.full(2, 0.005), 2, np.array([0, 1, 1], np.int64),
                          np.array([1], np.int64)).tolist() == [-1, 0, 1]


def test_a_pair_with_one_prescribed_atom_is_left_out():
    assert _scan([False, True, False, False]) == [2, 3]
    assert _scan([False, False, True, False]) == [0, 1]
    assert _scan([True, False, False, True]) == [-1, -1]


def test_a_ghost_counts_as_its_owner():
    x = np.array([[0.0, 0, 0], [0.5, 0, 0], [0.004, 0, 0]])  # atom 2 (a ghost) is an image of atom 1
    first = np.array([0, 1, 1], np.int64)
    args = (x, np.full(3, 0.005), 2, first, np.array([2], np.int64), np.array([1], np.int64))
    assert fx.deep_overlap_scan(*args, np.array([False, True])).tolist() == [-1, -1]
    assert fx.deep_overlap_scan(*args, np.array([False, False])).tolist() == [0, 2]
