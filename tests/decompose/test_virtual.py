"""The domain decomposition in one process (tools/virtual.run_virtual: P sub-domains as P thread
ranks over the same comm code paths as mpirun): dumps bit-identical to LIGGGHTS 3.8's
reference_outputs for 1, 2, 3 and 7 sub-domains with uneven cuts, through sorts, rebuilds,
periodic images, wall histories and lost atoms; what it does not carry is refused."""

from __future__ import annotations

import io
import pathlib
import shutil

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.decompose import Brick, factor_grid
from pyliggghts.tools.compare import compare_dumps, compare_logs
from pyliggghts.tools.virtual import run_virtual

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFS = ROOT / "reference_outputs"


LONG = pytest.mark.skipif(__import__("os").environ.get("PYLIGGGHTS_MPI_TESTS") != "1",
                          reason="set PYLIGGGHTS_MPI_TESTS=1 for the whole-deck decomposition runs (~1 min each)")


def run_case(tmp_path, case, nsub, *, grid=None, fractions=None, steps=None):
    work = tmp_path / case
    shutil.copytree(ROOT / "inputs" / case, work)
    deck = work / f"in.{case}"
    if steps is not None:  # a shorter run: the reference's frames up to `steps` must match
        text = deck.read_text()
        last = text.rstrip().splitlines()[-1]
        assert last.split()[0] == "run"
        deck.write_text(text.rstrip()[: -len(last)] + f"run {steps}\n")
    run_virtual(deck.name, nsub, grid=grid, fractions=fractions, cwd=str(work), log_file=str(work / "log.liggghts"),
                screen=io.StringIO())
    return work


def assert_bit_identical_frames(case, work, frames):
    ref = REFS / case / f"dump.{case}"
    if not ref.exists():
        ref = ref.with_name(ref.name + ".gz")
    rep = compare_dumps(ref, work / f"dump.{case}", rtol=0.0, atol=0.0)
    assert len(rep.frames) == frames and not rep.frames_only_in_b
    for frame in rep.frames:
        assert not frame.missing_in_a and not frame.missing_in_b, frame.timestep
        assert frame.n_identical == frame.n_values, f"{case}: step {frame.timestep} differs\n{rep.table()}"


def test_two_sphere_collision_across_a_cut_equals_liggghts_for_1_and_2_subdomains(tmp_path):
    """The two spheres sit at z = 0, on an uneven cut: they pass between the sub-domains, their
    contact history (shear and rolling springs, flipped by the sort) travels with them."""
    work = run_case(tmp_path / "1", "history_sort_flip", 1, grid=(1, 1, 1), steps=1000)
    assert_bit_identical_frames("history_sort_flip", work, 11)
    work = run_case(tmp_path / "2", "history_sort_flip", 2, grid=(1, 1, 2), fractions=([], [], [0.5000001]))
    assert_bit_identical_frames("history_sort_flip", work, 31)
    assert compare_logs(REFS / "history_sort_flip" / "log.liggghts", work / "log.liggghts", rtol=2e-7).ok


def test_periodic_bed_with_a_sort_equals_liggghts_on_3_uneven_subdomains(tmp_path):
    """300 spheres, boundary p p f, two walls: images across the periodic faces, the sort at
    step 1000 renumbering the keys, rebuilds every few steps."""
    work = run_case(tmp_path, "many_periodic", 3, grid=(3, 1, 1), fractions=([0.2, 0.65], [], []), steps=1000)
    assert_bit_identical_frames("many_periodic", work, 3)


def test_cylinder_losing_atoms_equals_liggghts_on_7_subdomains(tmp_path):
    """200 spheres fall out of an open cylinder (11 lost by step 1500): the serial deletion
    order is replayed on the keys; cylinder-wall histories move with their atoms."""
    work = run_case(tmp_path, "many_cylinder_lost", 7, grid=(7, 1, 1),
                    fractions=([0.3, 0.4, 0.45, 0.5, 0.55, 0.7], [], []), steps=1500)
    assert_bit_identical_frames("many_cylinder_lost", work, 7)


def test_packing_tutorial_growing_radii_equals_liggghts_on_3_uneven_subdomains(tmp_path):
    """insert/pack, then fix adapt growing every radius every 40 steps (evaluated on the
    gathered state, ghosts refreshed from their owners) and a relaxation run: the grown radii
    reach beyond the setup's neighbour cutoff, so the ghosts are taken by the current ones."""
    work = run_case(tmp_path, "tutorial_packing", 3, grid=(1, 3, 1), fractions=([], [0.3, 0.52], []), steps=200)
    assert_bit_identical_frames("tutorial_packing", work, 8)


@LONG
def test_six_walls_and_mixed_models_equal_liggghts_on_2_by_2_subdomains(tmp_path):
    work = run_case(tmp_path, "many_mixed_options", 4, grid=(2, 2, 1), fractions=([0.45], [0.6], []), steps=1000)
    assert_bit_identical_frames("many_mixed_options", work, 3)


def test_insertion_over_two_runs_equals_liggghts_on_3_subdomains(tmp_path):
    """insert/pack of two templates in a `run 1`, then a freeze and a second run: one random
    stream for all ranks, the new atoms kept where they fall."""
    work = run_case(tmp_path, "insert_template_groups", 3, grid=(3, 1, 1), fractions=([0.3, 0.5], [], []),
                    steps=1000)
    assert_bit_identical_frames("insert_template_groups", work, 2)


@LONG
def test_cohesion_tutorial_with_shrink_wrapped_box_equals_liggghts_on_2_subdomains(tmp_path):
    """boundary m m m (cuts move with the box), insert/pack at steps 1 and 3001, sjkr cohesion,
    a zcylinder and a zplane wall, compute erotate/sphere in thermo; 5001 steps."""
    work = run_case(tmp_path, "tutorial_cohesion", 2)
    assert_bit_identical_frames("tutorial_cohesion", work, 10)
    assert compare_logs(REFS / "tutorial_cohesion" / "log.liggghts", work / "log.liggghts", rtol=2e-7).ok


@LONG
def test_rate_region_and_pack_over_three_runs_equal_liggghts_on_2_by_2_subdomains(tmp_path):
    work = run_case(tmp_path, "insert_rate_exhausted", 4, grid=(2, 2, 1), fractions=([0.4], [0.55], []))
    assert_bit_identical_frames("insert_rate_exhausted", work, 10)
    assert compare_logs(REFS / "insert_rate_exhausted" / "log.liggghts", work / "log.liggghts", rtol=2e-7).ok


def test_default_grid_is_lammps_least_surface_factorisation():
    assert factor_grid(4, (1.0, 1.0, 1.0)) == (1, 2, 2)
    assert factor_grid(4, (4.0, 1.0, 1.0)) == (4, 1, 1)
    assert factor_grid(6, (3.0, 2.0, 1.0)) == (3, 2, 1)
    assert factor_grid(8, (1.0, 1.0, 1.0), fixed=(0, 0, 1)) == (2, 4, 1)
    with pytest.raises(ValueError):
        factor_grid(6, (1.0, 1.0, 1.0), fixed=(4, 0, 0))


def test_brick_puts_a_position_on_a_cut_in_the_upper_subdomain():
    brick = Brick((2, 1, 1), (np.array([0.25]), np.array([]), np.array([])))
    lo, hi = np.zeros(3), np.array([4.0, 1.0, 1.0])
    x = np.array([[0.999999, 0.5, 0.5], [1.0, 0.5, 0.5], [3.9, 0.9, 0.1]])
    assert brick.rank_of(x, lo, hi).tolist() == [0, 1, 1]
    sublo, subhi = brick.sub_box(1, lo, hi)
    assert sublo.tolist() == [1.0, 0.0, 0.0] and subhi.tolist() == [4.0, 1.0, 1.0]


def test_lost_atom_keys_replay_the_serial_deletion_order():
    from pyliggghts.engine.decompose_kernels import first_outside_dim, keys_after_loss
    from pyliggghts.engine.sort import lost_atom_order

    rng = np.random.default_rng(7)
    x = rng.uniform(-1.2, 1.2, (500, 3))
    lo, hi = -np.ones(3), np.ones(3)
    order, lost = lost_atom_order(x, len(x), lo, hi)
    dim = first_outside_dim(x, len(x), lo, hi)
    out = np.flatnonzero(dim >= 0)
    new_key, removed = keys_after_loss(len(x), out[::-1].copy(), dim[out[::-1]].copy())
    assert removed.tolist() == lost.tolist()
    assert np.flatnonzero(new_key >= 0)[np.argsort(new_key[new_key >= 0])].tolist() == order.tolist()


def test_an_unsupported_fix_is_refused_under_decomposition_not_run_wrongly(tmp_path):
    deck = tmp_path / "in.pack"
    deck.write_text((ROOT / "inputs" / "history_sort_flip" / "in.history_sort_flip").read_text().replace(
        "fix integr all nve/sphere", "fix integr all nve/sphere\nfix lim all nve/limit absolute 0.001"))
    with pytest.raises(Exception, match="not supported under mpirun yet"):
        run_virtual(deck.name, 2, cwd=str(tmp_path), log_file=None)


@pytest.mark.parametrize("grid, message", [
    ("3 * 1", r"Could not create 3d grid of processors \(./src/procmap.cpp:97\)"),  # 3.8's words, checked
    ("1 1 1", r"Specified processors != physical processors \(./src/comm.cpp:1952\)"),
])
def test_processors_grid_must_match_the_ranks(grid, message, tmp_path):
    deck = tmp_path / "in.procs"
    text = (ROOT / "inputs" / "history_sort_flip" / "in.history_sort_flip").read_text()
    deck.write_text(text.replace("units si", f"units si\nprocessors {grid}"))
    with pytest.raises(DeckError, match=message):
        run_virtual(deck.name, 2, cwd=str(tmp_path), log_file=None)


def test_mpirun_without_mpi4py_stops_with_the_install_advice(tmp_path, monkeypatch, capsys):
    import sys

    from pyliggghts.tools import cli

    deck = tmp_path / "in.deck"
    deck.write_text("units si\n")
    monkeypatch.setenv("OMPI_COMM_WORLD_SIZE", "2")
    monkeypatch.setenv("OMPI_COMM_WORLD_RANK", "0")
    monkeypatch.setitem(sys.modules, "mpi4py", None)  # import mpi4py raises ImportError
    assert cli.main([str(deck), "-log", "none", "-screen", "none"]) == 2
    err = capsys.readouterr().err
    assert "started by mpirun but mpi4py is not installed: pip install 'pyliggghts[mpi]'" in err


def test_a_serial_run_never_imports_mpi4py(tmp_path):
    import subprocess
    import sys

    deck = tmp_path / "in.short"
    deck.write_text((ROOT / "inputs" / "history_sort_flip" / "in.history_sort_flip").read_text().replace(
        "run 3000", "run 10"))
    code = ("import sys, io\nfrom pyliggghts.interp.interpreter import run_file\n"
            f"run_file({str(deck)!r}, cwd={str(tmp_path)!r}, log_file=None, screen=io.StringIO())\n"
            "print('mpi4py' in sys.modules)\n")
    env = dict(__import__("os").environ)
    env["PYTHONPATH"] = str(ROOT / "src")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert out.stdout.strip().splitlines()[-1] == "False", out.stderr[-2000:]
