"""Rebuild timing, not a test: each rebuild piece and the whole rebuild, interleaved in
one process (same load for all) for the kernels before the speed pass (old, rebuild_reference.py),
the current kernels as loop.py calls them (new), and the current kernels with the by-atom
history store in the in-run rebuild (wired). Prints ms, min and median over the repetitions.

Usage: PYTHONPATH=src python tests/engine/rebuild_bench.py DECK NSTEPS REPS
(the deck is read up to its first run, then `run NSTEPS` is executed before timing;
e.g. the bench bed decks in.bed10000 / in.bed100000)."""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rebuild_reference as ref  # noqa: E402
from pyliggghts.engine import history as hm  # noqa: E402
from pyliggghts.engine import loop  # noqa: E402
from pyliggghts.engine import neighbor as nbm  # noqa: E402
from pyliggghts.engine import sort as sm  # noqa: E402
from pyliggghts import Simulation  # noqa: E402

deck, nsteps, reps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
sim = Simulation.from_deck(os.path.abspath(deck), until_run=True, cwd=os.path.dirname(os.path.abspath(deck)),
                           log_file=None)
system = sim.system
sim.command("run %d" % nsteps)
eng = system.run_state; st = system.state; a = st.arrays; n = st.n; ntotal = n + eng.nghost
lo = np.ascontiguousarray(system.domain.lo, float); hi = np.ascontiguousarray(system.domain.hi, float)
tag = a["tag"][:ntotal]; x = a["x"][:ntotal]; rad = a["radius"][:ntotal]
binsize = 0.5 * eng.cutneighmax
nbin, width, bininv = nbm.neighbor_bin_grid(lo, hi, binsize, system.dimension)
stencil = nbm.make_stencil(width, eng.cutneighmax, system.dimension)
skin = system.neighbor.skin
def star_restore(restore):
    """A restore called as loop.py calls it before the wiring: (..., *eng.store, history, touch)."""
    def call(first, neighbors, x, radius, tag, nlocal, *rest):
        store, history, touch = rest[:-2], rest[-2], rest[-1]
        if len(store) == 3:
            restore(first, neighbors, x, radius, tag, nlocal, *store, history, touch)
        else:
            hm.restore_pair_history_by_atom(first, neighbors, x, radius, tag, nlocal, *store, history, touch)
    return call
def store_restore(restore):
    """The same, called as restore_from_store (after the wiring)."""
    star = star_restore(restore)
    return lambda first, neighbors, x, radius, tag, nlocal, store, history, touch: star(
        first, neighbors, x, radius, tag, nlocal, *store, history, touch)
def by_atom_save(*args):
    if sys._getframe(1).f_code.co_name == "_reneighbor":
        return hm.save_pair_history_by_atom(*args)
    return hm.save_pair_history(*args)
def mode(build, save, save_in_run, restore, lost, sort):
    # both sets of names loop.py may use: before (save/restore_pair_history) and after the wiring
    return dict(build_half_list=build, save_pair_history=save, save_pair_history_by_atom=save_in_run,
                restore_pair_history=star_restore(restore), restore_from_store=store_restore(restore),
                lost_atom_order=lost, spatial_sort_order=sort)
MODES = {
    "old": mode(ref.ref_build_half_list, ref.ref_save_pair_history, ref.ref_save_pair_history,
                ref.ref_restore_pair_history, ref.ref_lost_atom_order, ref.ref_spatial_sort_order),
    "new": mode(nbm.build_half_list, hm.save_pair_history, hm.save_pair_history, hm.restore_pair_history,
                sm.lost_atom_order, sm.spatial_sort_order),
    "wired": mode(nbm.build_half_list, by_atom_save, hm.save_pair_history_by_atom, hm.restore_pair_history,
                  sm.lost_atom_order, sm.spatial_sort_order),
}
res = {}
def rec(key, t):
    res.setdefault(key, []).append(1e3 * t)
k = eng.pair_kernel
f = a["f"][:ntotal]; tq = a["torque"][:ntotal]
for rep in range(reps):
    h, tt = eng.history.copy(), eng.touch.copy()
    t0 = time.perf_counter()
    k.compute(a["x"][:ntotal], a["v"][:ntotal], a["omega"][:ntotal], rad, a["rmass"][:ntotal], a["type"][:ntotal],
              eng.frozen, n, eng.first, eng.neighbors, h, tt, system.dt, False, f, tq)
    rec(("pair kernel, 1 step", ""), time.perf_counter() - t0)
    for mode_name, fns in MODES.items():
        for name, fn in fns.items():
            setattr(loop, name, fn)
        first0, nb0, h0, t0_ = eng.first, eng.neighbors, eng.history, eng.touch
        t = time.perf_counter(); store = fns["save_pair_history_by_atom"](first0, nb0, h0, t0_, tag, n); rec(("save", mode_name), time.perf_counter() - t)
        t = time.perf_counter(); fns["lost_atom_order"](a["x"], n, lo, hi); rec(("lost atoms", mode_name), time.perf_counter() - t)
        t = time.perf_counter(); fns["spatial_sort_order"](a["x"], n, lo, hi, binsize, system.dimension); rec(("sort order", mode_name), time.perf_counter() - t)
        t = time.perf_counter(); first, neighbors, _ = fns["build_half_list"](x, rad, n, ntotal, lo, hi, nbin, bininv, stencil, skin, loop._MAX_BINS); rec(("build list", mode_name), time.perf_counter() - t)
        hh = np.zeros((len(neighbors), h0.shape[1])); tch = np.zeros(len(neighbors), np.uint8)
        t = time.perf_counter()
        fns["restore_pair_history"](first, neighbors, x, rad, tag, n, *store, hh, tch)
        rec(("restore", mode_name), time.perf_counter() - t)
        eng.nextsort = 10 ** 9
        t = time.perf_counter(); loop._reneighbor(system, eng, loop.RunStats(), setup=False); rec(("whole rebuild in a run", mode_name), time.perf_counter() - t)
        t = time.perf_counter(); loop._reneighbor(system, eng, loop.RunStats(), setup=True); rec(("whole rebuild with sort", mode_name), time.perf_counter() - t)
        a = st.arrays; x = a["x"][:ntotal]; rad = a["radius"][:ntotal]; tag = a["tag"][:ntotal]
print("n=%d pairs=%d touched=%d reps=%d" % (n, len(eng.neighbors), int(eng.touch.sum()), reps))
print("%-26s %-7s %9s %9s" % ("piece", "mode", "min ms", "median"))
for (piece, m), v in res.items():
    print("%-26s %-7s %9.2f %9.2f" % (piece, m, min(v), np.median(v)))
