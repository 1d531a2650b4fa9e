"""`dump custom` text files open in OVITO's Python module (`pip install ovito`; skipped without it)."""

from __future__ import annotations

import io
import pathlib

import numpy as np
import pytest

from pyliggghts.interp.interpreter import run_file

DATA = pathlib.Path(__file__).parent / "data"
COLUMNS = "id type x y z vx vy vz fx fy fz omegax omegay omegaz radius mass"


def test_ovito_opens_dump_custom(tmp_path):
    ovito_io = pytest.importorskip("ovito.io")
    text = (DATA / "in.vtk_dump").read_text().replace("\nrun 20", f"\ndump t all custom 10 dump.txt {COLUMNS}\nrun 20")
    deck = tmp_path / "in.vtk_dump"
    deck.write_text(text)
    run_file(str(deck), cwd=str(tmp_path), log_file=str(tmp_path / "log.liggghts"), screen=io.StringIO())
    pipeline = ovito_io.import_file(str(tmp_path / "dump.txt"))
    assert pipeline.source.num_frames == 3
    data = pipeline.compute(2)
    assert data.attributes["Timestep"] == 20
    p = data.particles
    assert p.count == 30
    for name in ("Particle Identifier", "Particle Type", "Position", "Velocity", "Force", "Angular Velocity",
                 "Radius", "Mass"):
        assert name in p.keys()
    assert sorted(np.asarray(p["Particle Identifier"]).tolist()) == list(range(1, 31))
    np.testing.assert_allclose(np.asarray(p["Radius"]), 0.005, rtol=1e-7)  # OVITO stores float32
    np.testing.assert_allclose(np.asarray(p["Velocity"])[:, 2], -0.501962, rtol=1e-6)
    # the lowest layer starts at z = 0.012 and falls for 20 steps of 5e-4 s at 0.5 m/s (%g: 6 digits)
    np.testing.assert_allclose(np.asarray(p["Position"])[:, 2].min(), 0.0118998, rtol=1e-6)
    np.testing.assert_allclose(np.asarray(data.cell[...])[:, 3], [-0.05, -0.05, 0.0])
    np.testing.assert_allclose(np.diag(np.asarray(data.cell[...])[:, :3]), [0.1, 0.1, 0.15])
