"""`dump custom/vtk`: legacy .vtk and .vtu bit-identical to LIGGGHTS 3.8's (data/vtk_ref, written by
`liggghts -in in.vtk_dump`), the 4.2 layout, the .vtu, and both opened by VTK / meshio."""

from __future__ import annotations

import io
import pathlib
import re
import shutil

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file
from pyliggghts.output.vtk import vtk_fields

DATA = pathlib.Path(__file__).parent / "data"
REF = DATA / "vtk_ref"


def _run(tmp_path, text: str | None = None) -> pathlib.Path:
    deck = tmp_path / "in.vtk_dump"
    deck.write_text(text if text is not None else (DATA / "in.vtk_dump").read_text())
    run_file(str(deck), cwd=str(tmp_path), log_file=str(tmp_path / "log.liggghts"), screen=io.StringIO())
    return tmp_path


@pytest.fixture(scope="module")
def ours(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("vtk"))


def test_field_regrouping_order():
    names = [f.name for f in vtk_fields(("vx", "vy", "vz", "id", "x", "y", "z", "type", "type", "radius", "v_d",
                                         "omegax", "omegay", "omegaz", "ix", "iy", "c_r", "fx"))]
    assert names == ["id", "type", "ix", "iy", "v", "fx", "radius", "omega", "d", "c_r"]


@pytest.mark.parametrize("name", ["a_20.vtk", "b_20.vtk", "a_boundingBox_20.vtk", "c_20.vtu"])
def test_legacy_files_are_bit_identical_to_liggghts(ours, name):
    assert (ours / name).read_bytes() == (REF / name).read_bytes()


def test_frames_and_box_files_per_snapshot(ours):
    for stem in ("a", "b"):
        assert (ours / f"{stem}_0.vtk").exists() and (ours / f"{stem}_boundingBox_0.vtk").exists()
    assert (ours / "c_20.vtu").exists() and (ours / "c_boundingBox_20.vtr").exists()


def _vtk_poly(path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    reader = vtk.vtkPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    poly = reader.GetOutput()
    pd = poly.GetPointData()
    arrays = {pd.GetArrayName(k): vtk_to_numpy(pd.GetArray(k)) for k in range(pd.GetNumberOfArrays())}
    return vtk_to_numpy(poly.GetPoints().GetData()), poly.GetNumberOfVerts(), arrays


@pytest.mark.parametrize("version", ["5.1", "4.2"])
def test_vtk_reads_legacy_files(tmp_path, version):
    text = (DATA / "in.vtk_dump").read_text()
    if version == "4.2":
        text = text.replace("\nrun 20", "\ndump_modify d1 vtk_legacy 4.2\nrun 20")
    out = _run(tmp_path, text)
    head = (out / "a_20.vtk").read_text().splitlines()[0]
    assert head == f"# vtk DataFile Version {version}"
    points, nverts, arrays = _vtk_poly(out / "a_20.vtk")
    ref_points, _, ref_arrays = _vtk_poly(REF / "a_20.vtk")
    assert points.shape == (30, 3) and nverts == 30
    np.testing.assert_array_equal(points, ref_points)
    assert list(arrays) == list(ref_arrays) == ["id", "type", "mass", "xs", "xu", "i", "v", "f", "radius",
                                                "diameter", "omega", "tq", "density", "c_rad", "r2"]
    for name in arrays:
        np.testing.assert_array_equal(arrays[name], ref_arrays[name])
    assert arrays["id"].tolist() == list(range(1, 31))
    np.testing.assert_allclose(arrays["v"][:, 2], -0.501962, rtol=1e-12)
    np.testing.assert_allclose(arrays["r2"], 2 * arrays["radius"], rtol=0)


def test_meshio_reads_vtu(ours):
    meshio = pytest.importorskip("meshio")
    mesh = meshio.read(ours / "c_20.vtu")
    ref = meshio.read(REF / "c_20.vtu")
    assert mesh.points.shape == (30, 3)
    np.testing.assert_array_equal(mesh.points, ref.points)  # both Float32 of the same doubles
    assert sorted(mesh.point_data) == sorted(ref.point_data) == ["id", "radius", "type", "v"]
    for name in ref.point_data:
        np.testing.assert_allclose(mesh.point_data[name], ref.point_data[name], rtol=1e-15)
    assert mesh.cells[0].type == "vertex" and len(mesh.cells[0].data) == 30


@pytest.mark.parametrize("name, message", [("a.vtk", "needs a '*'"), ("a_*.vti", "Could not find allowed filetype for serial writing")])
def test_bad_file_names_are_deck_errors(tmp_path, name, message):
    text = (DATA / "in.vtk_dump").read_text().replace("a_*.vtk", name)
    with pytest.raises(DeckError) as info:
        _run(tmp_path, text)
    assert message in str(info.value) and "in.vtk_dump:31" in str(info.value)


def test_vtk_legacy_option_rejected_for_text_dumps(tmp_path):
    text = (DATA / "in.vtk_dump").read_text().replace(
        "\nrun 20", "\ndump t all custom 20 d.txt id x\ndump_modify t vtk_legacy 4.2\nrun 20")
    with pytest.raises(DeckError) as info:
        _run(tmp_path, text)
    assert "custom/vtk only" in str(info.value)
