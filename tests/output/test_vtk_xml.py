"""`dump custom/vtk` and `dump mesh/vtk` in 3.8's other forms (.vtp, .vtu, .pvtp, .pvtu; ASCII,
binary, zlib; binary legacy .vtk) and `dump custom/vtm` (particles + box as a .vtm multiblock): byte-identical to LIGGGHTS 3.8's files (data/vtk_xml_ref and
data/mesh_dumps/ref_xml, written by `liggghts -in in.vtk_xml` and `liggghts -in in.mesh_xml`),
and the numbers VTK's readers, meshio and OVITO read from ours equal the dump's values (each
reader skipped when its package is absent; a reader is tried on the forms it opens)."""

from __future__ import annotations

import io
import pathlib
import re
import shutil

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file
from pyliggghts.io.dump import read_dump
from pyliggghts.output.vtk_xml import number_text

DATA = pathlib.Path(__file__).parent / "data"
REF = DATA / "vtk_xml_ref"
MESH = DATA / "mesh_dumps"
MESH_REF = MESH / "ref_xml"
# VTK names the box's coordinate arrays by their address, which differs in every run
ADDRESS = re.compile(rb'Name="Array 0x[0-9a-f]+"')


def _masked(path: pathlib.Path) -> bytes:
    return ADDRESS.sub(b'Name="Array"', path.read_bytes())


def _run(folder: pathlib.Path, deck: pathlib.Path, text: str | None = None) -> pathlib.Path:
    (folder / "post").mkdir(exist_ok=True)
    for stl in deck.parent.glob("*.stl"):
        shutil.copy(stl, folder)
    (folder / deck.name).write_text(text if text is not None else deck.read_text())
    run_file(deck.name, cwd=str(folder), log_file=str(folder / "log.liggghts"), screen=io.StringIO())
    return folder


@pytest.fixture(scope="module")
def ours(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("vtkxml"), DATA / "in.vtk_xml")


@pytest.fixture(scope="module")
def mesh_ours(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("meshxml"), MESH / "in.mesh_xml") / "post"


@pytest.fixture(scope="module")
def dumped(ours):
    """The text dump of the same snapshot (%.17g), sorted by id."""
    frame = read_dump(ours / "dump.txt")[-1].sorted_by_id()
    return {c: frame.column(c) for c in frame.columns}


@pytest.mark.parametrize("name", sorted(str(p.relative_to(REF)) for p in REF.rglob("*") if p.is_file()))
def test_particle_files_are_bit_identical_to_liggghts(ours, name):
    assert _masked(ours / name) == _masked(REF / name)


@pytest.mark.parametrize("name", sorted(p.name for p in MESH_REF.iterdir()))
def test_mesh_files_are_bit_identical_to_liggghts(mesh_ours, name):
    assert _masked(mesh_ours / name) == _masked(MESH_REF / name)


def test_a_process_without_particles_writes_no_piece(ours):
    assert not (ours / "ep_20_0.vtu").exists()
    assert b"<Piece" not in (ours / "ep_20.pvtu").read_bytes()
    assert b'<Piece Source="pu_20_0.vtu"/>' in (ours / "pu_20.pvtu").read_bytes()


@pytest.mark.parametrize("x, text", [(0.3, "0.3"), (-4.999999873689376e-05, "-0.00004999999873689376"),
                                     (1e-7, "1e-7"), (1e-6, "0.000001"), (1e299, "1e+299"), (-0.0, "0"),
                                     (123.0, "123"), (1e21, "1e+21"), (0.012841259971548278, "0.012841259971548278")])
def test_numbers_are_printed_as_vtk_prints_them(x, text):
    assert number_text(x) == text


@pytest.mark.parametrize("name, message", [
    ("a_*.vti", "Could not find allowed filetype for serial writing"),
    ("a_*.pvtr", "Could not find allowed filetype for parallel writing"),
])
def test_suffixes_3_8_refuses(tmp_path, name, message):
    text = (DATA / "in.vtk_xml").read_text().replace("p_*.vtp", name)
    with pytest.raises(DeckError) as info:
        _run(tmp_path, DATA / "in.vtk_xml", text)
    assert message in str(info.value)


def test_mesh_pvtp_needs_output_original(tmp_path):
    text = (MESH / "in.mesh_xml").read_text().replace("par*.pvtp output original", "par*.pvtp")
    with pytest.raises(DeckError) as info:
        _run(tmp_path, MESH / "in.mesh_xml", text)
    assert "Parallel writing does not allow interpolation" in str(info.value)


# ---- readers --------------------------------------------------------------------------------

def _vtk_read(path: pathlib.Path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    readers = {".vtp": vtk.vtkXMLPolyDataReader, ".vtu": vtk.vtkXMLUnstructuredGridReader,
               ".pvtp": vtk.vtkXMLPPolyDataReader, ".pvtu": vtk.vtkXMLPUnstructuredGridReader,
               ".vtk": vtk.vtkPolyDataReader}
    reader = readers[path.suffix]()
    reader.SetFileName(str(path))
    reader.Update()
    data = reader.GetOutput()
    pd, cd = data.GetPointData(), data.GetCellData()
    arrays = {pd.GetArrayName(k): vtk_to_numpy(pd.GetArray(k)) for k in range(pd.GetNumberOfArrays())}
    cells = {cd.GetArrayName(k): vtk_to_numpy(cd.GetArray(k)) for k in range(cd.GetNumberOfArrays())}
    points = vtk_to_numpy(data.GetPoints().GetData()) if data.GetPoints() else np.zeros((0, 3))
    return points, arrays, cells, data.GetNumberOfCells()


def _check_particles(points, arrays, dumped, names):
    xyz = np.stack([dumped["x"], dumped["y"], dumped["z"]], axis=1)
    order = np.argsort(arrays["id"]) if "id" in arrays else slice(None)
    np.testing.assert_array_equal(points[order], xyz.astype(np.float32))
    triples = {"v": ("vx", "vy", "vz"), "f": ("fx", "fy", "fz"), "i": ("ix", "iy", "iz")}
    for name in names:
        want = np.stack([dumped[c] for c in triples[name]], axis=1) if name in triples else dumped[name]
        np.testing.assert_array_equal(arrays[name][order], want)


@pytest.mark.parametrize("name, arrays", [
    ("p_20.vtp", ("id", "type", "v", "f", "radius", "i", "xs")),   # ASCII PolyData
    ("u_20.vtu", ("id", "type", "v", "radius", "i")),             # binary UnstructuredGrid
    ("pp_20.pvtp", ("id", "v", "radius")),                        # zlib parallel PolyData
    ("pu_20.pvtu", ("id", "type", "f")),                          # ASCII parallel UnstructuredGrid
    ("lb_20.vtk", ("id", "type", "v", "radius", "i")),            # binary legacy
])
def test_vtk_reads_each_form(ours, dumped, name, arrays):
    points, read, _, ncells = _vtk_read(ours / name)
    assert len(points) == ncells == 30
    _check_particles(points, read, dumped, arrays)


def test_vtk_reads_the_multiblock(ours, dumped):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    reader = vtk.vtkXMLMultiBlockDataReader()
    reader.SetFileName(str(ours / "m_20.vtm"))
    reader.Update()
    blocks = reader.GetOutput()
    assert blocks.GetNumberOfBlocks() == 2
    particles, box = blocks.GetBlock(0), blocks.GetBlock(1)
    assert box.GetBounds() == (-0.05, 0.05, -0.05, 0.05, 0.0, 0.15)
    pd = particles.GetPointData()
    arrays = {pd.GetArrayName(k): vtk_to_numpy(pd.GetArray(k)) for k in range(pd.GetNumberOfArrays())}
    _check_particles(vtk_to_numpy(particles.GetPoints().GetData()), arrays, dumped, ("id", "type", "radius"))


def test_vtk_reads_an_empty_frame(ours):
    points, arrays, _, ncells = _vtk_read(ours / "e_20.vtp")
    assert len(points) == ncells == 0 and sorted(arrays) == ["id", "radius", "type", "v"]


def test_vtk_reads_the_box(ours):
    vtk = pytest.importorskip("vtk")
    reader = vtk.vtkXMLRectilinearGridReader()
    reader.SetFileName(str(ours / "u_boundingBox_20.vtr"))
    reader.Update()
    assert reader.GetOutput().GetBounds() == (-0.05, 0.05, -0.05, 0.05, 0.0, 0.15)


@pytest.mark.parametrize("name", ["face2.vtp", "interpolate2.vtp", "original2.vtp", "par2.pvtp", "legacy2.vtk"])
def test_vtk_reads_mesh_forms(mesh_ours, name):
    points, point_arrays, cell_arrays, ncells = _vtk_read(mesh_ours / name)
    _, _, legacy_cells, _ = _vtk_read(mesh_ours / "legacy2.vtk")
    assert ncells == 5 and len(points) == 15
    arrays = {**point_arrays, **cell_arrays}
    assert "area" in arrays and "meshid" in arrays
    if name != "interpolate2.vtp":  # interpolate spreads the cell values over the nodes
        for key in ("area", "meshid"):
            np.testing.assert_array_equal(cell_arrays[key], legacy_cells[key])
        assert cell_arrays["area"].min() > 0


@pytest.mark.parametrize("name", ["u_20.vtu", "pu_20_0.vtu"])
def test_meshio_reads_vtu(ours, dumped, name):
    meshio = pytest.importorskip("meshio")
    mesh = meshio.read(ours / name)
    assert mesh.cells[0].type == "vertex" and len(mesh.cells[0].data) == 30
    _check_particles(mesh.points, mesh.point_data, dumped, [n for n in ("id", "type", "v", "f", "radius", "i")
                                                           if n in mesh.point_data])


def test_ovito_reads_vtp_series(ours, dumped):
    ovito_io = pytest.importorskip("ovito.io")
    pipeline = ovito_io.import_file(str(ours / "p_*.vtp"))
    assert pipeline.source.num_frames == 2
    p = pipeline.compute(1).particles
    order = np.argsort(np.asarray(p["Particle Identifier"]))
    np.testing.assert_array_equal(np.asarray(p["Particle Identifier"])[order], dumped["id"])
    # OVITO keeps single precision (and parses ASCII to about 7 digits)
    np.testing.assert_allclose(np.asarray(p["Velocity"])[order][:, 2], dumped["vz"], rtol=2e-7)
    np.testing.assert_allclose(np.asarray(p["Radius"])[order], dumped["radius"], rtol=2e-7)
    np.testing.assert_allclose(np.asarray(p["Position"])[order][:, 2], dumped["z"], rtol=2e-7)


@pytest.mark.parametrize("name", ["face2.vtp", "interpolate2.vtp"])  # ASCII, binary
def test_ovito_reads_a_mesh_vtp(mesh_ours, name):
    ovito_io = pytest.importorskip("ovito.io")
    mesh = next(o for o in ovito_io.import_file(str(mesh_ours / name)).compute().objects
                if hasattr(o, "faces"))
    assert mesh.faces.count == 5 and mesh.vertices.count == 15


@pytest.mark.parametrize("modify, message", [
    ("dump_modify p1 compressor lz4", "not supported yet: dump_modify compressor lz4"),
    ("dump_modify lb compressor zlib", "not supported yet: compressor with a legacy .vtk dump"),
    ("dump_modify t binary yes", "applies to dump custom/vtk and mesh/vtk only"),
    ("dump_modify p1 binary maybe", "Illegal dump_modify command [binary]"),
    ("dump_modify lb vtk_legacy 4.2", "binary legacy .vtk files of version 4.2"),
])
def test_dump_modify_encoding_errors(tmp_path, modify, message):
    text = (DATA / "in.vtk_xml").read_text().replace("\nrun 20", f"\n{modify}\nrun 20")
    with pytest.raises(DeckError) as info:
        _run(tmp_path, DATA / "in.vtk_xml", text)
    assert message in str(info.value)


@pytest.mark.parametrize("line, message", [
    ("dump m2 all custom/vtm 20 n_*.vtm particle_properties id x y z", "Only one dump custom/vtm is allowed"),
])
def test_custom_vtm_errors(tmp_path, line, message):
    text = (DATA / "in.vtk_xml").read_text().replace("\nrun 20", f"\n{line}\nrun 20")
    with pytest.raises(DeckError) as info:
        _run(tmp_path, DATA / "in.vtk_xml", text)
    assert message in str(info.value)


@pytest.mark.parametrize("words, message", [
    ("meshes all", "not supported yet: dump custom/vtm meshes"),
    ("particle_properties id x y z write_pvd_file yes", "LIGGGHTS 3.8 crashes writing it"),
    ("particle_properties id x y z write_pv_config maybe", 'requires either "yes" or "no"'),
    ("particle_properties id x y z meshes all", "not supported yet: dump custom/vtm meshes"),
    ("id x y z", "Unknown keyword in dump custom/vtm"),
])
def test_custom_vtm_keywords(tmp_path, words, message):
    text = (DATA / "in.vtk_xml").read_text()
    text = text.replace("custom/vtm 20 m_*.vtm particle_properties id type x y z omegax omegay omegaz radius",
                        f"custom/vtm 20 m_*.vtm {words}")
    with pytest.raises(DeckError) as info:
        _run(tmp_path, DATA / "in.vtk_xml", text)
    assert message in str(info.value)
