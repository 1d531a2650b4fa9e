"""`mpirun -np N pyliggghts -in deck`: the decomposed engine over MPI writes the dumps of
LIGGGHTS 3.8's one-process run, bit for bit (rank 0 writes them, the other ranks nothing)."""

from __future__ import annotations

import importlib.util
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from pyliggghts.tools.compare import compare_logs

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFS = ROOT / "reference_outputs"
MPIRUN = shutil.which("mpirun")

pytestmark = [pytest.mark.mpi,
              pytest.mark.skipif(MPIRUN is None or importlib.util.find_spec("mpi4py") is None,
                                 reason="needs mpirun and mpi4py (pip install 'pyliggghts[mpi]')")]
# more ranks than the CI's two cores: each such run takes ~40 s warm, so they are opt-in
FULL = pytest.mark.skipif(os.environ.get("PYLIGGGHTS_MPI_TESTS") != "1",
                          reason="set PYLIGGGHTS_MPI_TESTS=1 for the 3- and 4-rank mpirun runs")


def mpirun(tmp_path, case, nranks, steps=None, extra=()):
    work = tmp_path / case
    shutil.copytree(ROOT / "inputs" / case, work)
    deck = work / f"in.{case}"
    if steps is not None:
        text = deck.read_text().rstrip()
        last = text.splitlines()[-1]
        deck.write_text(text[: -len(last)] + f"run {steps}\n")
    env = dict(os.environ)
    src = str(ROOT / "src")
    env["PYTHONPATH"] = src + os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else src
    cmd = [MPIRUN, "--allow-run-as-root", *extra, "-x", "PYTHONPATH", "-np", str(nranks), sys.executable, "-m",
           "pyliggghts", "-in", deck.name, "-screen", "none"]
    proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return work


def same_frames(case, work, frames):
    from test_virtual import assert_bit_identical_frames  # this folder's helper

    assert_bit_identical_frames(case, work, frames)


def test_mpirun_2_ranks_two_sphere_collision_equals_liggghts(tmp_path):
    work = mpirun(tmp_path, "history_sort_flip", 2, steps=300)
    same_frames("history_sort_flip", work, 4)
    assert sorted(p.name for p in work.iterdir()) == ["dump.history_sort_flip", "in.history_sort_flip",
                                                      "log.liggghts"]  # rank 1 wrote nothing


@FULL  # three processes starting on two cores: ~40 s
def test_mpirun_3_ranks_periodic_bed_equals_liggghts(tmp_path):
    work = mpirun(tmp_path, "many_periodic", 3, steps=500, extra=("--oversubscribe",))
    same_frames("many_periodic", work, 2)


@FULL
def test_mpirun_4_oversubscribed_ranks_on_a_2x2_grid_equal_liggghts(tmp_path):
    """The default grid of 4 ranks in the cubic box is 1×2×2: both spheres start on the y and
    z cuts and cross them."""
    work = mpirun(tmp_path, "history_sort_flip", 4, steps=600, extra=("--oversubscribe",))
    same_frames("history_sort_flip", work, 7)


@FULL
def test_mpirun_4_oversubscribed_ranks_lose_atoms_as_liggghts(tmp_path):
    work = mpirun(tmp_path, "many_cylinder_lost", 4, steps=1500, extra=("--oversubscribe",))
    same_frames("many_cylinder_lost", work, 7)


@FULL
def test_mpirun_3_ranks_packing_tutorial_insertion_and_growth_equal_liggghts(tmp_path):
    """insert/pack, fix adapt, boundary m m m, three runs: dumps and thermo of LIGGGHTS."""
    work = mpirun(tmp_path, "tutorial_packing", 3, extra=("--oversubscribe",))
    same_frames("tutorial_packing", work, 12)
    assert compare_logs(REFS / "tutorial_packing" / "log.liggghts", work / "log.liggghts", rtol=2e-7).ok
