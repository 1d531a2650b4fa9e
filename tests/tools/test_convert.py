"""`pyliggghts convert`: a text dump and a legacy custom/vtk series (3.8's own files) become
.vtp/.vtu files plus a .pvd; VTK's readers, meshio and OVITO read back the dump's numbers."""

from __future__ import annotations

import pathlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from pyliggghts.io.dump import read_dump
from pyliggghts.tools.cli import main as cli_main
from pyliggghts.tools.convert import convert_main

ROOT = pathlib.Path(__file__).resolve().parents[2]
TEXT_DUMP = ROOT / "tests" / "output" / "data" / "dump.exact.txt"     # 3 spheres, %.17g, unsorted
LEGACY = ROOT / "reference_outputs" / "vtk_forms" / "legacy_*.vtk"     # 3.8's binary legacy series


def _pvd(path: pathlib.Path) -> list[tuple[str, str]]:
    return [(d.get("timestep"), d.get("file")) for d in ET.parse(path).getroot().iter("DataSet")]


def _vtk_points_and_arrays(path: pathlib.Path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    reader = (vtk.vtkXMLPolyDataReader if path.suffix == ".vtp" else vtk.vtkXMLUnstructuredGridReader)()
    reader.SetFileName(str(path))
    reader.Update()
    data = reader.GetOutput()
    pd = data.GetPointData()
    arrays = {pd.GetArrayName(k): vtk_to_numpy(pd.GetArray(k)) for k in range(pd.GetNumberOfArrays())}
    return vtk_to_numpy(data.GetPoints().GetData()), arrays, data.GetNumberOfCells()


def test_text_dump_to_vtu_read_by_vtk_and_meshio(tmp_path):
    assert convert_main([str(TEXT_DUMP), "-o", str(tmp_path / "run.pvd"), "--format", "vtu", "--dt", "1e-5"]) == 0
    assert _pvd(tmp_path / "run.pvd") == [("0", "run_0.vtu")]
    frame = read_dump(TEXT_DUMP)[0]
    xyz = np.stack([frame.column(c) for c in "xyz"], axis=1)
    points, arrays, ncells = _vtk_points_and_arrays(tmp_path / "run_0.vtu")
    assert ncells == 3
    np.testing.assert_array_equal(points, xyz.astype(np.float32))
    assert sorted(arrays) == ["id", "mass", "omega", "radius", "type", "v"]
    assert arrays["id"].dtype == np.int32 and arrays["id"].tolist() == [3, 2, 1]
    np.testing.assert_array_equal(arrays["v"], np.stack([frame.column(c) for c in ("vx", "vy", "vz")], axis=1))
    np.testing.assert_array_equal(arrays["radius"], frame.column("radius"))
    meshio = pytest.importorskip("meshio")
    mesh = meshio.read(tmp_path / "run_0.vtu")
    np.testing.assert_array_equal(mesh.points, xyz.astype(np.float32))
    np.testing.assert_array_equal(mesh.point_data["omega"][:, 2], frame.column("omegaz"))


def test_legacy_series_to_vtp_and_pvd(tmp_path):
    out = tmp_path / "stack.pvd"
    assert cli_main(["convert", str(LEGACY), "-o", str(out), "--binary", "--dt", "1e-6"]) == 0
    assert _pvd(out) == [("0", "stack_0.vtp"), ("0.001", "stack_1000.vtp"), ("0.002", "stack_2000.vtp")]
    frames = read_dump(LEGACY)
    for frame in frames:
        points, arrays, ncells = _vtk_points_and_arrays(tmp_path / f"stack_{frame.timestep}.vtp")
        assert ncells == 3
        np.testing.assert_array_equal(points, np.stack([frame.column(c) for c in "xyz"], axis=1).astype(np.float32))
        np.testing.assert_array_equal(arrays["v"][:, 2], frame.column("vz"))
        np.testing.assert_array_equal(arrays["radius"], frame.column("radius"))
    # the converted frames read back as the same dump, bit for bit
    again = read_dump(tmp_path / "stack_*.vtp")
    assert [f.timestep for f in again] == [0, 1000, 2000]
    for a, b in zip(frames, again):
        assert a.columns == b.columns and np.array_equal(a.data, b.data)


def test_ovito_opens_the_pvd(tmp_path):
    ovito_io = pytest.importorskip("ovito.io")
    assert convert_main([str(LEGACY), "-o", str(tmp_path / "stack.pvd"), "--binary"]) == 0
    pipeline = ovito_io.import_file(str(tmp_path / "stack.pvd"))
    assert pipeline.source.num_frames == 3
    last = read_dump(LEGACY)[-1].sorted_by_id()
    p = pipeline.compute(2).particles
    order = np.argsort(np.asarray(p["Particle Identifier"]))
    np.testing.assert_array_equal(np.asarray(p["Particle Identifier"])[order], last.column("id"))
    np.testing.assert_allclose(np.asarray(p["Position"])[order][:, 2], last.column("z"), rtol=2e-7)


def test_bad_input_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / "dump.txt"
    bad.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
                   "ITEM: ATOMS id vx\n1 0.5\n")
    assert convert_main([str(bad)]) == 2
    assert "has no positions" in capsys.readouterr().err
    ours = tmp_path / "p_5.vtp"
    assert convert_main([str(TEXT_DUMP), "-o", str(tmp_path / "p.pvd")]) == 0
    assert convert_main([str(tmp_path / "p_*.vtp"), "-o", str(tmp_path / "p.pvd")]) == 2
    assert "would overwrite an input" in capsys.readouterr().err
    assert not ours.exists()
