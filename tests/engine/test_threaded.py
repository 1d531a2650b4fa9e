"""`-threads N` gives the serial results bit for bit (engine/kernels.compute_pair_forces_threaded,
engine/threaded.py).

- kernel level: the chunked pair kernel against the serial one on a dense random packing with
  periodic ghosts, for 1, 2, 3 and 7 chunks (more chunks than threads also works): f, τ, the
  shear history, the touch flags and the first deep-overlap pair are identical;
- deck level: reference decks that exercise ghosts, lost atoms, insertion with growing radii,
  rolling + cohesion and `run N pre no`, run with 2 threads (the small-deck serial fallback
  switched off), reproduce the committed LIGGGHTS 3.8 dumps exactly, and really ran threaded.
"""

from __future__ import annotations

import io
import json
import pathlib
import shutil

import numpy as np
import pytest

from pyliggghts.tools.compare import compare_dumps
from pyliggghts.engine import loop
from pyliggghts.interp.interpreter import run_file, run_text

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFS = ROOT / "reference_outputs"

DENSE_DECK = """atom_style granular
atom_modify map array
boundary p p f
newton off
communicate single vel yes
units si
read_data dense.data
fix m1 all property/global youngsModulus peratomtype 5.e6 6.e6
fix m2 all property/global poissonsRatio peratomtype 0.45 0.4
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.6 0.6 0.7
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.4 0.4 0.3
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-6
fix integr all nve/sphere
run 5
"""


def _dense_data(path: pathlib.Path) -> None:
    """~1700 spheres of two sizes on a jittered lattice closer than a diameter (every
    neighbour overlaps), random velocities and spins; periodic in x and y."""
    rng = np.random.default_rng(11)
    spacing, side, layers = 0.00195, 12, 12
    i, j, k = np.meshgrid(np.arange(side), np.arange(side), np.arange(layers), indexing="ij")
    x = (np.stack([i.ravel(), j.ravel(), k.ravel()], 1) + 0.5) * spacing
    x += rng.uniform(-2e-5, 2e-5, x.shape)
    n = len(x)
    types = rng.integers(1, 3, n)
    diameter = np.where(types == 1, 0.002, 0.0021)
    v = rng.normal(0.0, 0.01, (n, 3))
    w = rng.normal(0.0, 5.0, (n, 3))
    box = side * spacing
    lines = ["dense test packing", "", f"{n} atoms", "2 atom types", "",
             f"0 {box!r} xlo xhi", f"0 {box!r} ylo yhi", f"0 {layers * spacing!r} zlo zhi", "", "Atoms", ""]
    lines += [f"{a + 1} {types[a]} {diameter[a]:.17g} 2500.0 {x[a, 0]:.17g} {x[a, 1]:.17g} {x[a, 2]:.17g}"
              for a in range(n)]
    lines += ["", "Velocities", ""]
    lines += [" ".join([str(a + 1)] + [f"{c:.17g}" for c in (*v[a], *w[a])]) for a in range(n)]
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def dense_system(tmp_path_factory):
    work = tmp_path_factory.mktemp("dense")
    _dense_data(work / "dense.data")
    return run_text(DENSE_DECK, cwd=str(work)).system


def test_threaded_pair_kernel_is_bit_identical_for_any_chunk_count(dense_system):
    system = dense_system
    eng = system.run_state
    st = system.state
    a = st.arrays
    n = st.n
    ntotal = n + eng.nghost
    assert eng.nghost > 0 and len(eng.neighbors) > 3 * n  # periodic ghosts, a dense list
    kernel = eng.pair_kernel

    def forces(plan):
        history = eng.history.copy()
        touch = eng.touch.copy()
        f = np.zeros((ntotal, 3))
        torque = np.zeros((ntotal, 3))
        args = (a["x"][:ntotal], a["v"][:ntotal], a["omega"][:ntotal], a["radius"][:ntotal],
                a["rmass"][:ntotal], a["type"][:ntotal], eng.frozen, n, eng.first, eng.neighbors,
                history, touch, system.dt, True, f, torque)
        if plan is None:
            kernel.compute(*args)
        else:
            kernel.compute_threaded(*args, plan)
        return f, torque, history, touch, kernel.overlap_pair.copy()

    serial = forces(None)
    assert np.abs(serial[0][:n]).max() > 0.0 and serial[3].sum() > n  # real contacts
    for nchunk in (1, 2, 3, 7):
        plan = kernel.plan_threads(eng.first, eng.neighbors, n, nchunk)
        if nchunk > 1:
            assert len(plan[2]) > 0  # there are cross-chunk pairs to reconcile
        threaded = forces(plan)
        for name, s, t in zip(("f", "torque", "history", "touch", "overlap pair"), serial, threaded):
            assert np.array_equal(s, t), f"{name} differs with {nchunk} chunks"


def test_chunk_plan_partitions_the_list(dense_system):
    system = dense_system
    eng = system.run_state
    n = system.state.n
    rows, chunk_cross, cross_k, cross_row, chunk_in, chunk_in_split, in_q = \
        eng.pair_kernel.plan_threads(eng.first, eng.neighbors, n, 3)[:7]
    assert rows[0] == 0 and rows[-1] == n and np.all(np.diff(rows) >= 0)
    owner = np.searchsorted(rows, np.arange(n), side="right") - 1
    # every cross pair has its two owned atoms in different chunks, listed in slot order
    j = eng.neighbors[cross_k]
    assert np.all(j < n) and np.all(owner[cross_row] != owner[j]) and np.all(np.diff(cross_k) > 0)
    assert np.array_equal(np.sort(in_q), np.arange(len(cross_k)))
    for c in range(3):
        incoming = in_q[chunk_in[c]:chunk_in[c + 1]]
        assert np.all(owner[j[incoming]] == c) and np.all(np.diff(incoming) > 0)
        before = incoming[: chunk_in_split[c] - chunk_in[c]]
        assert np.all(cross_row[before] < rows[c])
        assert np.all(cross_row[incoming[len(before):]] >= rows[c + 1])
    # the non-cross owned pairs never leave their chunk
    m = len(eng.neighbors)
    row_of = np.repeat(np.arange(n), np.diff(eng.first[: n + 1]))
    is_cross = np.zeros(m, bool)
    is_cross[cross_k] = True
    nb = eng.neighbors
    local = (~is_cross) & (nb < n)
    assert np.all(owner[row_of[local]] == owner[nb[local]])


# ghost pairs from both sides + sjkr + cdt + plane walls; a pair whose (i, j) order flips at a
# sort; `pre no`; cylinder walls inside and outside; mesh walls (corners, folds)
# (threaded loops on small decks are slow on a loaded 2-core machine, so only these four)
CASES = ["many_periodic", "history_sort_flip", "two_runs_pre_no", "cyl_three", "mesh_box_corner"]


@pytest.mark.parametrize("name", CASES)
def test_reference_deck_with_two_threads_matches_liggghts(name, tmp_path, monkeypatch):
    monkeypatch.setattr(loop, "THREADED_MIN_ATOMS", 0)
    case = json.loads((REFS / name / "case.json").read_text())
    deck = ROOT / case["deck"]
    work = tmp_path / name
    shutil.copytree(deck.parent, work)
    screen = io.StringIO()
    sim = run_file(deck.name, cwd=str(work), log_file=str(work / "log.liggghts"), screen=screen, threads=2)
    eng = sim.system.run_state
    assert eng.threads == 2 and eng.chunk_plan is not None and eng.ops is loop._THREADED
    assert "pyliggghts: 2 threads for" in screen.getvalue()
    for dump in case["dumps"]:
        rep = compare_dumps(REFS / name / dump, work / dump.removesuffix(".gz"), rtol=0.0, atol=0.0)
        assert rep.ok, f"{name} with 2 threads differs from LIGGGHTS 3.8:\n" + rep.table()


def test_small_decks_fall_back_to_the_serial_loops(tmp_path):
    case = json.loads((REFS / "history_sort_flip" / "case.json").read_text())
    deck = ROOT / case["deck"]
    work = tmp_path / "small"
    shutil.copytree(deck.parent, work)
    screen = io.StringIO()
    sim = run_file(deck.name, cwd=str(work), log_file=None, screen=screen, threads=2)
    eng = sim.system.run_state
    assert eng.threads == 2 and eng.chunk_plan is None and eng.ops is loop._SERIAL
    assert "atoms < 8000: serial loops despite -threads 2 (same results)" in screen.getvalue()
