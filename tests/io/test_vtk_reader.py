"""Reading `dump custom/vtk` particle files back (legacy .vtk 5.1 and 4.2, .gz, `*` series; the
XML forms, read without meshio) and comparing them with `pyliggghts compare`."""

from __future__ import annotations

import gzip
import pathlib
import sys

import numpy as np
import pytest

from pyliggghts.io.dump import DumpFormatError, read_dump
from pyliggghts.output.vtk import legacy_text, vtk_fields, vtu_text
from pyliggghts.tools.compare_cli import compare_main

REFS = pathlib.Path(__file__).resolve().parents[2] / "reference_outputs"
COLUMNS = ("id", "type", "x", "y", "z", "vx", "vy", "vz", "radius", "c_f")
POINTS = np.array([[0.125, -0.5, 1e-3], [0.25, 0.75, -2.5], [1.0, 2.0, 3.0]])
VALUES = {"id": [3, 1, 2], "type": [1, 2, 1], "vx": [0.1, -0.2, 0.3], "vy": [1e-12, 0.0, -0.0],
          "vz": [5.0, 6.0, 7.0], "radius": [0.005, 0.004, 0.0035], "c_f": [1.0 / 3.0, 2.0, -1.5]}


def arrays():
    return [(field, np.column_stack([VALUES[c] for c in field.columns])) for field in vtk_fields(COLUMNS)]


@pytest.mark.parametrize("version", ["5.1", "4.2"])
def test_legacy_particle_file_reads_back_as_dump_columns(tmp_path, version):
    path = tmp_path / "particles_300.vtk"
    path.write_text(legacy_text(POINTS, arrays(), version))
    (frame,) = read_dump(path)
    assert frame.timestep == 300 and frame.natoms == 3
    assert frame.columns == ("id", "type", "x", "y", "z", "vx", "vy", "vz", "radius", "c_f")
    assert frame.column("x").tolist() == POINTS[:, 0].astype(np.float32).tolist()
    assert frame.column("id").tolist() == [3, 1, 2]
    assert frame.column("vx").tolist() == [0.1, -0.2, 0.3]
    assert frame.column("c_f").tolist() == [float("%.11g" % (1 / 3)), 2.0, -1.5]


def test_real_programs_vtk_series_compares_bit_identical_with_itself_and_finds_a_change(tmp_path, capsys):
    ref = REFS / "tutorials_packing" / "post" / "packing_2800.vtk.gz"
    text = gzip.decompress(ref.read_bytes()).decode()
    (tmp_path / "packing_2800.vtk").write_text(text)
    assert compare_main([str(ref), str(tmp_path / "packing_2800.vtk")]) == 0
    assert "result: OK (bit-identical)" in capsys.readouterr().out
    changed = text.replace("\nradius 1 338 double\n", "\nradius 1 338 double\n0.5 ", 1).split("\n")
    radius_at = changed.index("radius 1 338 double") + 1
    changed[radius_at] = changed[radius_at].split(" ", 2)[0] + " " + changed[radius_at].split(" ", 2)[2]
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "packing_2800.vtk").write_text("\n".join(changed))
    assert compare_main([str(tmp_path / "packing_*.vtk"), str(tmp_path / "b" / "packing_*.vtk")]) == 1
    out = capsys.readouterr().out
    assert "column radius: 1 values above tolerance, first at step 2800" in out


def test_bounding_box_file_is_not_a_particle_file(capsys):
    box = REFS / "tutorials_packing" / "post" / "packing_boundingBox_2800.vtk"
    with pytest.raises(DumpFormatError, match="DATASET RECTILINEAR_GRID is not a particle file"):
        read_dump(box)
    assert compare_main([str(box), str(box)]) == 2
    assert "is not a particle file" in capsys.readouterr().err


def test_vtu_reads_back(tmp_path):
    path = tmp_path / "particles_40.vtu"
    path.write_text(vtu_text(POINTS, arrays()))
    (frame,) = read_dump(path)
    assert frame.timestep == 40 and frame.column("vz").tolist() == [5.0, 6.0, 7.0]
    assert frame.column("y").tolist() == POINTS[:, 1].astype(np.float32).tolist()


def test_vtu_reads_without_meshio(tmp_path, monkeypatch, capsys):
    path = tmp_path / "particles_40.vtu"
    path.write_text(vtu_text(POINTS, arrays()))
    monkeypatch.setitem(sys.modules, "meshio", None)  # import fails as if it were not installed
    assert compare_main([str(path), str(path)]) == 0
    assert "bit-identical" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["p_20.vtp", "u_20.vtu", "pp_20.pvtp", "pu_20.pvtu"])
def test_xml_forms_of_liggghts_read_back(name):
    """3.8's .vtp (ASCII), .vtu (binary), .pvtp (zlib) and .pvtu give the same particles."""
    ref = pathlib.Path(__file__).parents[1] / "output" / "data" / "vtk_xml_ref"
    frame = read_dump(ref / name)[0].sorted_by_id()
    base = read_dump(ref / "p_20.vtp")[0].sorted_by_id()
    assert frame.timestep == 20 and frame.natoms == 30
    for column in ("id", "x", "y", "z"):
        assert frame.column(column).tolist() == base.column(column).tolist()
    if "vz" in frame.columns:
        assert frame.column("vz").tolist() == base.column("vz").tolist()
