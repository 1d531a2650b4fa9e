"""Pair history store: kept for touching pairs, restored only when overlapping, negated on an
(i, j) order flip, keyed by the partner's tag."""

import numpy as np

from pyliggghts.engine.history import restore_pair_history, save_pair_history


def _one_pair_list(j=1, nlocal=2):
    first = np.array([0, 1] + [1] * (nlocal - 1), np.int64)
    return first, np.array([j], np.int64)


def test_touching_pair_history_is_saved_for_both_partners_and_negated_on_flip():
    first, neighbors = _one_pair_list()
    history = np.array([[1.5e-4, -2.0e-5, 3.0e-6, 7.0, -8.0, 9.0]])
    tag = np.array([10, 20], np.int64)
    store = save_pair_history(first, neighbors, history, np.array([1], np.uint8), tag, 2)
    assert len(store[1]) == 2
    x = np.array([[0.0, 0.0, 0.0], [0.0079, 0.0, 0.0]])
    radius = np.array([0.004, 0.004])
    # same order
    h = np.zeros((1, 6))
    t = np.zeros(1, np.uint8)
    restore_pair_history(first, neighbors, x, radius, tag, 2, *store, h, t)
    assert (h == history).all() and t[0] == 1
    # flipped: tag 20 is now atom 0
    restore_pair_history(first, neighbors, x, radius, tag[::-1].copy(), 2, *store, h, t)
    assert (h == -history).all() and t[0] == 1


def test_history_is_dropped_for_pairs_not_overlapping_at_the_rebuild():
    first, neighbors = _one_pair_list()
    history = np.array([[1.0, 2.0, 3.0]])
    tag = np.array([1, 2], np.int64)
    store = save_pair_history(first, neighbors, history, np.array([1], np.uint8), tag, 2)
    radius = np.array([0.004, 0.004])
    x = np.array([[0.0, 0.0, 0.0], [0.008, 0.0, 0.0]])  # exactly touching: r² = (R_i + R_j)², not <
    h = np.full((1, 3), 9.0)
    t = np.ones(1, np.uint8)
    restore_pair_history(first, neighbors, x, radius, tag, 2, *store, h, t)
    assert (h == 0.0).all() and t[0] == 0


def test_untouched_pairs_are_not_saved_and_ghost_partners_keep_one_side():
    # atom 0 with owned 1 (not touching) and with ghost 2 (owner tag 2, touching)
    first = np.array([0, 2, 2], np.int64)
    neighbors = np.array([1, 2], np.int64)
    history = np.array([[5.0], [6.0]])
    tag = np.array([1, 2, 2], np.int64)
    row_start, partner, values = save_pair_history(first, neighbors, history, np.array([0, 1], np.uint8),
                                                   tag, 2)
    assert len(partner) == 1  # the ghost's owner gets no negated copy: it keeps its own side
    assert values[0, 0] == 6.0
    assert partner[row_start[1]:row_start[2]].tolist() == [2]  # in the list of tag 1
    assert row_start[2] == row_start[3]  # tag 2 has none
