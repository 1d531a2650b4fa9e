"""The faster rebuild kernels give exactly what the kernels before the speed pass gave
(kept in rebuild_reference.py): the same pairs in the same order, the same sort permutation,
the same restored histories bit for bit, on random, dense bed-like and periodic configurations,
and with pairs whose (i, j) order flipped."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import rebuild_reference as ref
from engine_helpers import make_system, random_gas
from pyliggghts.engine import history as hm
from pyliggghts.engine import loop
from pyliggghts.engine import neighbor as nbm
from pyliggghts.engine import sort as sm
from pyliggghts.engine.periodic import fill_ghosts, find_ghosts

MAX_BINS = 1 << 27


def same(a, b) -> bool:
    """Equal dtype, shape and bytes (so -0.0 differs from 0.0)."""
    a = np.asarray(a)
    b = np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def bed(n_side: int, seed: int, radius: float = 1.0e-3, spacing: float = 1.9e-3):
    """A dense jittered lattice (overlapping neighbours, ~0.25 atoms per neighbour bin like the
    bench bed) in random atom order, and its box."""
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(*(np.arange(n_side),) * 3, indexing="ij"), -1).reshape(-1, 3)
    x = g * spacing + rng.uniform(-0.2 * spacing, 0.2 * spacing, g.shape)
    x = np.ascontiguousarray(x[rng.permutation(len(x))])
    r = radius * rng.uniform(0.9, 1.1, len(x))
    lo = np.full(3, -0.5 * spacing)  # a periodic box continues the lattice
    hi = np.full(3, (n_side - 0.5) * spacing)
    return x, r, lo, hi


def with_ghosts(x, r, lo, hi, periodic, skin):
    """Owned atoms followed by their periodic ghost images (LIGGGHTS's border rule)."""
    n = len(x)
    cut = nbm.neighbor_cutoff(r, np.zeros(n, np.int32), 1, skin)
    owner, shift = find_ghosts(x, r, n, lo, hi, np.array(periodic), 0.5 * cut + 0.5 * skin)
    ntot = n + len(owner)
    xa = np.zeros((ntot, 3))
    ra = np.zeros(ntot)
    xa[:n] = x
    ra[:n] = r
    tag = np.zeros(ntot, np.int64)
    tag[:n] = np.arange(1, n + 1)
    fill_ghosts(xa, np.zeros((ntot, 3)), np.zeros((ntot, 3)), ra, np.zeros(ntot), np.zeros(ntot, np.int32),
                tag, np.zeros(ntot, np.uint8), n, owner, shift, lo, hi)
    return xa, ra, tag, cut


def grid(lo, hi, cut, binsize=None, dimension=3):
    nbin, width, bininv = nbm.neighbor_bin_grid(lo, hi, binsize or 0.5 * cut, dimension)
    return nbin, bininv, nbm.make_stencil(width, cut, dimension)


def both_lists(x, r, nlocal, lo, hi, cut, skin, binsize=None, dimension=3, max_bins=MAX_BINS):
    nbin, bininv, stencil = grid(lo, hi, cut, binsize, dimension)
    args = (x, r, nlocal, len(x), lo, hi, nbin, bininv, stencil, skin, max_bins)
    return ref.ref_build_half_list(*args), nbm.build_half_list(*args)


def assert_same_list(old, new):
    assert old[2] == new[2]
    assert same(old[0], new[0]) and same(old[1], new[1])


# ---- neighbour list ----------------------------------------------------------------------

@pytest.mark.parametrize("scale", [0.5, 0.37, 1.0, 1.6, 0.1])  # 0.1: rows too wide for the skip table
def test_bed_list_equals_the_reference_pair_for_pair_for_any_bin_size(scale):
    x, r, lo, hi = bed(14, seed=1)
    skin = 4.0e-4
    cut = nbm.neighbor_cutoff(r, np.zeros(len(x), np.int32), 1, skin)
    old, new = both_lists(x, r, len(x), lo, hi, cut, skin, binsize=scale * cut)
    assert_same_list(old, new)
    assert len(new[1]) > 3 * len(x)  # dense: ~3 neighbours per atom
    # spatially sorted, then moved: most stencil rows below an atom hold only lower indices
    order = sm.spatial_sort_order(x, len(x), lo, hi, 0.5 * cut, 3)
    xs = np.ascontiguousarray(x[order] + np.random.default_rng(2).uniform(-3e-4, 3e-4, x.shape))
    old, new = both_lists(xs, r[order].copy(), len(x), lo, hi, cut, skin, binsize=scale * cut)
    assert_same_list(old, new)


def test_list_of_atoms_outside_the_box_and_in_2d_equals_the_reference():
    rng = np.random.default_rng(7)
    n = 600
    lo, hi = np.array([-0.1, -0.05, 0.0]), np.array([0.1, 0.05, 0.07])
    x = rng.uniform(lo - 0.01, hi + 0.01, (n, 3))  # some atoms beyond every face
    r = rng.uniform(0.002, 0.006, n)
    cut = nbm.neighbor_cutoff(r, np.zeros(n, np.int32), 1, 0.002)
    for dimension in (3, 2):
        old, new = both_lists(x, r, n, lo, hi, cut, 0.002, dimension=dimension)
        assert_same_list(old, new)
        assert len(new[1]) > 200


@pytest.mark.parametrize("periodic", [(True, True, False), (True, True, True)])
def test_list_with_periodic_ghosts_equals_the_reference(periodic):
    x, r, lo, hi = bed(9, seed=2)
    skin = 4.0e-4
    xa, ra, _, cut = with_ghosts(x, r, lo, hi, periodic, skin)
    assert len(xa) > len(x)
    old, new = both_lists(xa, ra, len(x), lo, hi, cut, skin)
    assert_same_list(old, new)
    assert (new[1] >= len(x)).sum() > 100  # owned-ghost pairs


def test_overfull_list_retries_and_too_many_bins_is_reported_as_the_reference_does():
    rng = np.random.default_rng(4)
    n = 300
    x = rng.uniform(0.0, 0.01, (n, 3))  # every pair within the cutoff: > 8 partners per atom
    r = np.full(n, 0.009)  # cutoff 0.019 > the box diagonal
    lo, hi = np.zeros(3), np.full(3, 0.01)
    cut = nbm.neighbor_cutoff(r, np.zeros(n, np.int32), 1, 0.001)
    old, new = both_lists(x, r, n, lo, hi, cut, 0.001)
    assert_same_list(old, new)
    assert len(new[1]) == n * (n - 1) // 2
    x[0] = [50.0, 0.0, 0.0]
    old, new = both_lists(x, r, n, lo, hi, cut, 0.001, binsize=0.001, max_bins=10_000)
    assert old[2] < 0 and new[2] < 0


def test_stencil_rows_cover_the_stencil_in_order():
    width = np.array([0.004, 0.005, 0.003])
    stencil = nbm.make_stencil(width, 0.009, 3)
    mx, my = 40, 30
    rows = nbm.stencil_rows(stencil, mx, my)
    linear = (stencil[:, 2] * my + stencil[:, 1]) * mx + stencil[:, 0]
    expanded = np.concatenate([np.arange(a, b + 1) for a, b in rows])
    assert np.array_equal(expanded, linear)
    assert len(rows) < len(stencil) // 3


# ---- spatial sort and lost atoms -----------------------------------------------------------

def test_sort_permutation_equals_the_reference():
    x, r, lo, hi = bed(14, seed=3)
    n = len(x)
    binsize = 0.5 * nbm.neighbor_cutoff(r, np.zeros(n, np.int32), 1, 4.0e-4)
    rng = np.random.default_rng(3)
    x_out = x + rng.uniform(-0.01, 0.01, x.shape)  # beyond the box: clamped bins
    for pos in (x, x_out, x[np.argsort(x[:, 2])]):
        for dimension in (3, 2):
            for bs in (binsize, 3 * binsize, 1e-5):  # 1e-5: a huge sparse grid (merge-sort path)
                old = ref.ref_spatial_sort_order(pos, n, lo, hi, bs, dimension)
                new = sm.spatial_sort_order(pos, n, lo, hi, bs, dimension)
                assert same(old, new)
    assert len(sm.spatial_sort_order(x, n, lo, hi, 1.0, 3)) == 0  # one bin: order left alone
    assert not np.array_equal(sm.spatial_sort_order(x, n, lo, hi, binsize, 3), np.arange(n))


def test_lost_atom_order_equals_the_reference():
    rng = np.random.default_rng(5)
    x = rng.uniform(-1.2, 1.2, (500, 3))
    lo, hi = -np.ones(3), np.ones(3)
    old = ref.ref_lost_atom_order(x, 500, lo, hi)
    new = sm.lost_atom_order(x, 500, lo, hi)
    assert same(old[0], new[0]) and same(old[1], new[1])
    assert len(new[1]) > 100


# ---- pair history across a rebuild ---------------------------------------------------------

def _touched_list(x, r, tag, nlocal, lo, hi, cut, skin, seed, size=6):
    """A list with random histories and random touch flags (some pairs touched, then apart)."""
    nbin, bininv, stencil = grid(lo, hi, cut)
    first, neighbors, _ = ref.ref_build_half_list(x, r, nlocal, len(x), lo, hi, nbin, bininv, stencil,
                                                  skin, MAX_BINS)
    rng = np.random.default_rng(seed)
    history = rng.standard_normal((len(neighbors), size))
    history[rng.random(len(neighbors)) < 0.1] = 0.0  # zeros, whose negation is -0.0
    touch = (rng.random(len(neighbors)) < 0.8).astype(np.uint8)
    return first, neighbors, history, touch


def _restore_both(store_old, store_new, x, r, tag, nlocal, lo, hi, cut, skin):
    nbin, bininv, stencil = grid(lo, hi, cut)
    first, neighbors, _ = nbm.build_half_list(x, r, nlocal, len(x), lo, hi, nbin, bininv, stencil, skin,
                                              MAX_BINS)
    size = store_old[2].shape[1]
    h_ref, t_ref = np.full((len(neighbors), size), 7.0), np.full(len(neighbors), 9, np.uint8)
    ref.ref_restore_pair_history(first, neighbors, x, r, tag, nlocal, *store_old, h_ref, t_ref)
    h_tag, t_tag = np.full_like(h_ref, 7.0), np.full_like(t_ref, 9)
    hm.restore_pair_history(first, neighbors, x, r, tag, nlocal, *store_old, h_tag, t_tag)
    h_atom, t_atom = np.full_like(h_ref, 7.0), np.full_like(t_ref, 9)
    duplicates = hm.restore_pair_history_by_atom(first, neighbors, x, r, tag, nlocal, *store_new, h_atom, t_atom)
    assert duplicates == 0
    assert same(h_ref, h_tag) and same(t_ref, t_tag)
    assert same(h_ref, h_atom) and same(t_ref, t_atom)
    return h_ref, t_ref


def _perturb(x, rng, amount):
    return np.ascontiguousarray(x + rng.uniform(-amount, amount, x.shape))


@pytest.mark.parametrize("spacing", [3, 1000])  # 1000: tags sparse enough for the sorted lookup
def test_by_atom_store_restores_the_reference_history_after_a_sort_with_flipped_pairs(spacing):
    x, r, lo, hi = bed(12, seed=6)
    n = len(x)
    skin = 4.0e-4
    tag = np.arange(1, n + 1, dtype=np.int64) * spacing + 1  # gaps between tags
    cut = nbm.neighbor_cutoff(r, np.zeros(n, np.int32), 1, skin)
    first, neighbors, history, touch = _touched_list(x, r, tag, n, lo, hi, cut, skin, seed=6)
    store_old = ref.ref_save_pair_history(first, neighbors, history, touch, tag, n)
    assert all(same(a, b) for a, b in zip(store_old, hm.save_pair_history(first, neighbors, history, touch, tag, n)))
    store_new = hm.save_pair_history_by_atom(first, neighbors, history, touch, tag, n)
    # the atoms move a little, then the spatial sort reorders them (and their tags)
    rng = np.random.default_rng(6)
    x2 = _perturb(x, rng, 1.0e-4)
    order = sm.spatial_sort_order(x2, n, lo, hi, 0.5 * cut, 3)
    x2, r2, tag2 = np.ascontiguousarray(x2[order]), r[order].copy(), tag[order].copy()
    h, t = _restore_both(store_old, store_new, x2, r2, tag2, n, lo, hi, cut, skin)
    # flipped pairs: the restored value is the exact negation of the saved one
    old_at = {(int(tag[i]), int(tag[neighbors[k]])): k for i in range(n) for k in range(first[i], first[i + 1])}
    new_first, new_neighbors, _ = nbm.build_half_list(x2, r2, n, n, lo, hi, *grid(lo, hi, cut), skin, MAX_BINS)
    flipped = 0
    for i in range(n):
        for k in range(new_first[i], new_first[i + 1]):
            key = (int(tag2[new_neighbors[k]]), int(tag2[i]))
            if t[k] and key in old_at:
                assert same(h[k], -history[old_at[key]])
                flipped += 1
    assert flipped > 100
    assert t.sum() > n


@pytest.mark.parametrize("periodic", [(True, True, False), (True, True, True)])
def test_by_atom_store_with_periodic_ghosts_and_repeated_partner_tags(periodic):
    # a box so small that an atom sees an owned partner and that partner's ghost (same tag)
    x, r, lo, hi = bed(3, seed=8, spacing=1.7e-3)
    skin = 1.2e-3
    xa, ra, tag, cut = with_ghosts(x, r, lo, hi, periodic, skin)
    n = len(x)
    first, neighbors, history, touch = _touched_list(xa, ra, tag, n, lo, hi, cut, skin, seed=8, size=3)
    partner_tags = [[int(tag[j]) for j in neighbors[first[i]:first[i + 1]]] for i in range(n)]
    assert any(len(p) != len(set(p)) for p in partner_tags)
    store_old = ref.ref_save_pair_history(first, neighbors, history, touch, tag, n)
    store_new = hm.save_pair_history_by_atom(first, neighbors, history, touch, tag, n)
    rng = np.random.default_rng(8)
    x2 = _perturb(x, rng, 1.0e-4)
    perm = rng.permutation(n)  # any reorder, not only a sort
    # with_ghosts numbers the permuted owners 1..n; map them (and their ghosts) to the old tags
    xg, rg, tg, _ = with_ghosts(np.ascontiguousarray(x2[perm]), r[perm].copy(), lo, hi, periodic, skin)
    tagb = tag[:n][perm][tg - 1]
    h, t = _restore_both(store_old, store_new, xg, rg, tagb, n, lo, hi, cut, skin)
    assert t.sum() > 20


def test_by_atom_store_with_lost_and_inserted_atoms():
    x, r, lo, hi = bed(10, seed=9)
    n = len(x)
    skin = 4.0e-4
    tag = np.arange(1, n + 1, dtype=np.int64)
    cut = nbm.neighbor_cutoff(r, np.zeros(n, np.int32), 1, skin)
    first, neighbors, history, touch = _touched_list(x, r, tag, n, lo, hi, cut, skin, seed=9)
    store_old = ref.ref_save_pair_history(first, neighbors, history, touch, tag, n)
    store_new = hm.save_pair_history_by_atom(first, neighbors, history, touch, tag, n)
    rng = np.random.default_rng(9)
    keep = np.sort(rng.choice(n, n - 40, replace=False))  # 40 atoms lost
    extra = 25  # atoms inserted next to kept ones, new tags
    near = rng.choice(keep, extra, replace=False)
    x2 = np.concatenate([x[keep], x[near] + 1.5e-3 * rng.standard_normal((extra, 3)) * 0.3])
    r2 = np.concatenate([r[keep], r[near]])
    tag2 = np.concatenate([tag[keep], np.arange(n + 1, n + extra + 1)])
    x2 = np.ascontiguousarray(x2)
    _, t = _restore_both(store_old, store_new, x2, r2, tag2, len(x2), lo, hi, cut, skin)
    assert t.sum() > n


def test_empty_store_and_empty_lists():
    size = 3
    first = np.zeros(4, np.int64)
    neighbors = np.empty(0, np.int64)
    history = np.empty((0, size))
    tag = np.array([5, 6, 7], np.int64)
    store = hm.save_pair_history_by_atom(first, neighbors, history, np.empty(0, np.uint8), tag, 3)
    assert same(store[0], np.zeros(4, np.int64)) and len(store[1]) == 0 and store[2].shape == (0, size)
    x = np.zeros((3, 3))
    x[:, 0] = [0.0, 0.001, 0.002]
    r = np.full(3, 0.001)
    f2 = np.array([0, 1, 2, 2], np.int64)
    nb2 = np.array([1, 2], np.int64)
    h = np.full((2, size), 3.0)
    t = np.ones(2, np.uint8)
    assert hm.restore_pair_history_by_atom(f2, nb2, x, r, tag, 3, *store, h, t) == 0
    assert not h.any() and not t.any()


# ---- whole runs: the by-atom store wired into the rebuild as loop.py would wire it ------------

def _run_wired(system, nsteps, monkeypatch, by_atom):
    """Run `system` with loop.py's wiring (the by-atom store at every rebuild and setup), or,
    without by_atom, with the tag-keyed store put back in its place."""
    calls = {"saves": 0}
    chosen = hm.save_pair_history_by_atom if by_atom else hm.save_pair_history

    def save(first, neighbors, history, touch, tag, nlocal):
        calls["saves"] += 1
        return chosen(first, neighbors, history, touch, tag, nlocal)

    monkeypatch.setattr(loop, "save_pair_history_by_atom", save)
    stats = [loop.run(system, n) for n in nsteps]
    monkeypatch.undo()
    assert calls["saves"] >= sum(s.neighbor_builds for s in stats) > 0
    return stats


def _gas(boundary):
    x, v = random_gas(120, 0.05, 0.0025, 0.6, seed=11)
    return make_system(x, 0.0025, v, lo=(-0.025,) * 3, hi=(0.025,) * 3, boundary=boundary, skin=0.0003,
                       sort_every=25, dt=2e-6)


@pytest.mark.parametrize("boundary", [("p", "p", "p"), ("f", "f", "f")])
def test_runs_with_the_by_atom_store_equal_the_runs_with_the_tag_store(monkeypatch, boundary):
    a = _gas(boundary)
    b = _gas(boundary)
    sa = _run_wired(a, (900, 600), monkeypatch, by_atom=False)
    sb = _run_wired(b, (900, 600), monkeypatch, by_atom=True)
    assert [s.neighbor_builds for s in sa] == [s.neighbor_builds for s in sb]
    assert min(s.neighbor_builds for s in sa) > 10
    assert a.state.n == b.state.n
    for name in ("tag", "x", "v", "omega", "f", "torque"):
        assert same(getattr(a.state, name), getattr(b.state, name)), name
    ea, eb = a.run_state, b.run_state
    assert same(ea.history, eb.history) and same(ea.touch, eb.touch)
    assert ea.touch.sum() > 0 and np.abs(ea.history).sum() > 0
    assert same(ea.list_tags, eb.list_tags) and same(ea.neighbors, eb.neighbors)


@pytest.mark.parametrize("scale", [1, 10**6])  # table lookup, sorted lookup
def test_repeated_tags_are_counted_by_the_by_atom_restore(scale):
    x = np.zeros((3, 3))
    x[:, 0] = [0.0, 0.0015, 0.003]
    r = np.full(3, 0.001)
    first = np.array([0, 1, 2, 2], np.int64)
    neighbors = np.array([1, 2], np.int64)
    tag = np.array([4, 4, 9], np.int64) * scale  # two atoms share a tag
    history = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    store = hm.save_pair_history_by_atom(first, neighbors, history, np.ones(2, np.uint8), tag, 3)
    h = np.zeros((2, 3))
    t = np.zeros(2, np.uint8)
    assert hm.restore_pair_history_by_atom(first, neighbors, x, r, tag, 3, *store, h, t) == 1
    unique = np.array([4, 5, 9], np.int64) * scale
    store = hm.save_pair_history_by_atom(first, neighbors, history, np.ones(2, np.uint8), unique, 3)
    assert hm.restore_pair_history_by_atom(first, neighbors, x, r, unique, 3, *store, h, t) == 0
    assert same(h, history) and same(t, np.ones(2, np.uint8))
