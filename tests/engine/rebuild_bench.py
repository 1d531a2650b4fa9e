"""Rebuild timing (issue 7), not a test: each rebuild piece and the whole rebuild, interleaved in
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
from pyliggghts.interp.interpreter import Simulation  # noqa: E402

deck, nsteps, reps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
sim = Simulation.from_deck(os.path.abspath(deck), until_run=True, cwd=os.path.dirname(os.path.abspath(deck)),
                           log_file=None)
system = sim.system
sim.command("run %d" % nsteps)
eng = system.engine["loop"]; st = system.state; a = st.arrays; n = st.n; ntotal = n + eng.nghost
lo = np.ascontiguousarray(system.domain.lo, float); hi = np.ascontiguousarray(system.domain.hi, float)
tag = a["tag"][:ntotal]; x = a["x"][:ntotal]; rad = a["radius"][:ntotal]
binsize = 0.5 * eng.cutneighmax
nbin, width, bininv = nbm.neighbor_bin_grid(lo, hi, binsize, system.dimension)
stencil = nbm.make_stencil(width, eng.cutneighmax, system.dimension)
skin = system.neighbor.skin
def tag_restore(first, neighbors, x, radius, tag, nlocal, *rest):
    hm.restore_from_store(first, neighbors, x, radius, tag, nlocal, rest[:-2], *rest[-2:])
def by_atom_save(*args):
    if sys._getframe(1).f_code.co_name == "_reneighbor":
        return hm.save_pair_history_by_atom(*args)
    return hm.save_pair_history(*args)
MODES = {
    "old": dict(build_half_list=ref.ref_build_half_list, save_pair_history=ref.ref_save_pair_history,
                restore_pair_history=ref.ref_restore_pair_history, lost_atom_order=ref.ref_lost_atom_order,
                spatial_sort_order=ref.ref_spatial_sort_order),
    "new": dict(build_half_list=nbm.build_half_list, save_pair_history=hm.save_pair_history,
                restore_pair_history=hm.restore_pair_history, lost_atom_order=sm.lost_atom_order,
                spatial_sort_order=sm.spatial_sort_order),
    "wired": dict(build_half_list=nbm.build_half_list, save_pair_history=by_atom_save,
                  restore_pair_history=tag_restore, lost_atom_order=sm.lost_atom_order,
                  spatial_sort_order=sm.spatial_sort_order),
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
    for mode, fns in MODES.items():
        for name, fn in fns.items():
            setattr(loop, name, fn)
        first0, nb0, h0, t0_ = eng.first, eng.neighbors, eng.history, eng.touch
        t = time.perf_counter(); store = (hm.save_pair_history_by_atom if mode == "wired" else fns["save_pair_history"])(first0, nb0, h0, t0_, tag, n); rec(("save", mode), time.perf_counter() - t)
        t = time.perf_counter(); fns["lost_atom_order"](a["x"], n, lo, hi); rec(("lost atoms", mode), time.perf_counter() - t)
        t = time.perf_counter(); fns["spatial_sort_order"](a["x"], n, lo, hi, binsize, system.dimension); rec(("sort order", mode), time.perf_counter() - t)
        t = time.perf_counter(); first, neighbors, _ = fns["build_half_list"](x, rad, n, ntotal, lo, hi, nbin, bininv, stencil, skin, loop._MAX_BINS); rec(("build list", mode), time.perf_counter() - t)
        hh = np.zeros((len(neighbors), h0.shape[1])); tch = np.zeros(len(neighbors), np.uint8)
        t = time.perf_counter()
        if mode == "wired":
            hm.restore_pair_history_by_atom(first, neighbors, x, rad, tag, n, *store, hh, tch)
        else:
            fns["restore_pair_history"](first, neighbors, x, rad, tag, n, *store, hh, tch)
        rec(("restore", mode), time.perf_counter() - t)
        eng.nextsort = 10 ** 9
        t = time.perf_counter(); loop._reneighbor(system, eng, loop.RunStats(), setup=False); rec(("whole rebuild in a run", mode), time.perf_counter() - t)
        t = time.perf_counter(); loop._reneighbor(system, eng, loop.RunStats(), setup=True); rec(("whole rebuild with sort", mode), time.perf_counter() - t)
        a = st.arrays; x = a["x"][:ntotal]; rad = a["radius"][:ntotal]; tag = a["tag"][:ntotal]
print("n=%d pairs=%d touched=%d reps=%d" % (n, len(eng.neighbors), int(eng.touch.sum()), reps))
print("%-26s %-7s %9s %9s" % ("piece", "mode", "min ms", "median"))
for (piece, mode), v in res.items():
    print("%-26s %-7s %9.2f %9.2f" % (piece, mode, min(v), np.median(v)))
