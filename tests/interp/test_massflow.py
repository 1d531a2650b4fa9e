"""fix massflow/mesh: the particle file equals LIGGGHTS 3.8's byte for byte (the thermo table
and the dumps of the same case are checked by tests/regression), and its lines are the
particles the fix counted."""

from __future__ import annotations

import io
import pathlib
import shutil

from pyliggghts.interp.interpreter import run_file

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_massflow_file_equals_liggghts(tmp_path):
    work = tmp_path / "case"
    shutil.copytree(ROOT / "inputs" / "mesh_massflow", work)
    sim = run_file("in.mesh_massflow", cwd=str(work), log_file=None, screen=io.StringIO())
    ours = (work / "flow.txt").read_bytes()
    assert ours == (ROOT / "reference_outputs" / "mesh_massflow" / "flow.txt").read_bytes()
    counted = len(ours.decode().splitlines()) - 1  # minus the header
    mass, particles = next(f for f in sim.system.fixes if f.id == "mf").global_vector()[:2]
    assert particles == counted == 842
    assert abs(mass - 87.0155715197418) < 1e-12
