"""Mesh files as `fix mesh/surface file F` reads them in LIGGGHTS 3.8 (pyliggghts.io.mesh)."""

from __future__ import annotations

import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

from pyliggghts.io.mesh import MeshFileError, logical_lines, read_mesh_file, split_words

DATA = Path(__file__).parent / "data" / "meshes"
TUTORIALS = Path("/usr/share/doc/liggghts/examples/LIGGGHTS/Tutorials_public")

FACET = "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n      vertex 0 1 0\n" \
        "    endloop\n  endfacet\n"


def write(tmp_path: Path, name: str, content) -> str:
    path = tmp_path / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    return str(path)


def binary_stl(triangles, count=None, header=b"made by a test") -> bytes:
    out = [header.ljust(80, b" ")[:80], struct.pack("<I", len(triangles) if count is None else count)]
    for t in triangles:
        out.append(struct.pack("<12fH", 0.0, 0.0, 0.0, *np.ravel(t), 0))
    return b"".join(out)


# ---- ASCII and binary STL -------------------------------------------------------------------


def test_binary_and_ascii_of_the_same_geometry_are_identical():
    """binary.stl holds float32-exact coordinates; binary_twin.stl the same numbers as text."""
    binary = read_mesh_file(str(DATA / "binary.stl"))
    ascii_ = read_mesh_file(str(DATA / "binary_twin.stl"))
    assert (binary.format, ascii_.format) == ("stl-binary", "stl-ascii")
    assert binary.triangles.dtype == np.float64 and binary.triangles.shape == (2, 3, 3)
    assert np.array_equal(binary.triangles, ascii_.triangles)
    assert binary.triangles[0].tolist() == [[0.5, -0.25, 1.0], [1.75, 0.125, -0.5], [-1.5, 0.0625, 0.375]]
    assert binary.line.tolist() == [1, 2]        # the 1-based facet index
    assert ascii_.line.tolist() == [2, 9]        # the line of each `facet`


def test_binary_float32_values_are_widened_exactly(tmp_path):
    tri = np.array([[[0.1, -1e-3, 3.3], [1e6, 2.5, -0.7], [0.3, 0.2, 0.1]]], dtype=np.float32)
    mesh = read_mesh_file(write(tmp_path, "f.stl", binary_stl(tri)))
    assert np.array_equal(mesh.triangles, tri.astype(np.float64))
    assert mesh.triangles[0, 0, 0] == 0.10000000149011612


def test_ascii_values_are_the_nearest_double(tmp_path):
    text = "solid x\nfacet normal 9 9 9\nouter loop\nvertex 0.1 -1.5e-1 1E+2\nvertex .5 +2. 0x1.8p1\n" \
           "vertex 1.23456789012345678 0 -0\nendloop\nendfacet\nendsolid\n"
    mesh = read_mesh_file(write(tmp_path, "v.stl", text))
    assert mesh.triangles[0].tolist() == [[0.1, -0.15, 100.0], [0.5, 2.0, 3.0], [1.2345678901234568, 0.0, -0.0]]
    assert np.signbit(mesh.triangles[0, 2, 2])


def test_lines_blank_comment_continuation(tmp_path):
    """Blank and comment lines count; a line ending in `&` joins the next as one line."""
    mesh = read_mesh_file(str(DATA / "lines.stl"))
    assert mesh.line.tolist() == [3, 11, 18]
    assert mesh.triangles[1].tolist() == [[0.5, 0, 0], [1, 0.5, 0], [0, 1, 0.5]]


def test_crlf_several_solids_unknown_words_no_final_newline(tmp_path):
    text = ("solid a\r\n" + FACET.replace("\n", "\r\n") + "endsolid a\r\n\r\nsolid b\n"
            "facet normal 0 0 1\nouter loop\ncolor 1 0 0\nvertex 2 2 2 7\nvertex 3 2 2 # c\nvertex 2 3 2\n"
            "endloop\nendfacet\nendsolid b")
    mesh = read_mesh_file(write(tmp_path, "two.stl", text))
    assert mesh.n == 2 and mesh.line.tolist() == [2, 12]
    assert mesh.triangles[1].tolist() == [[2, 2, 2], [3, 2, 2], [2, 3, 2]]


def test_first_line_without_a_word_means_ascii(tmp_path):
    mesh = read_mesh_file(write(tmp_path, "b.stl", "\n# made by hand\nsolid a\n" + FACET + "endsolid\n"))
    assert mesh.format == "stl-ascii" and mesh.line.tolist() == [4]


def test_binary_keeps_repeated_vertices_and_ignores_trailing_bytes(tmp_path):
    tris = [[[0, 0, 0], [0, 0, 0], [1, 1, 1]], [[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    mesh = read_mesh_file(write(tmp_path, "r.stl", binary_stl(tris, count=1) + b"\0" * 50))
    assert mesh.n == 1 and mesh.triangles[0, 0].tolist() == mesh.triangles[0, 1].tolist()


@pytest.mark.parametrize("text, line, message", [
    ("solid a\n  facet normal 0 0 1\n outer loop\n vertex 1 2\n", 4, "expected 'vertex x y z', got 'vertex 1 2'"),
    ("solid a\n  facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertx 1 2 3\n vertex 0 1 0\n endloop\n"
     " endfacet\n", 8, "Number of vertices not equal to three (no triangle): 2 vertices (ignored: 'vertx 1 2 3')"),
    ("solid a\n  facet\n", 2, "Facet normal not defined"),
    ("solid a\n\n  facet normal\n outer loop\n vertex 0.1 0.2 0.3abc\n", 5, "'0.3abc' is not a number"),
    ("solid a\n  facet normal\n outer loop\n vertex 0.1 0.2 1e400\n", 4, "non-finite coordinate '1e400'"),
    ("solid a\n  facet normal\n outer loop\n vertex 0 0 nan\n", 4, "non-finite coordinate 'nan'"),
    ("solid a\n facet normal 0 0 1\n outer loop\n" + " vertex 0 0 0\n" * 4, 7, "more than 3 vertices"),
    ("solid a\nsolid b\n", 2, "New solid object begins without closing prior solid object"),
    ("solid a\nendsolid\nendsolid\n", 3, "End of solid object found, but no begin"),
    ("solid a\nendsolid\n facet normal 0 0 1\n", 3, "New facet begins outside solid object"),
    ("solid a\n vertex 1 2 3\n", 2, "Vertex found outside a loop"),
    ("solid a\n outer loop\n", 2, "New outer loop begins outside facet"),
    ("solid 'a b\n", 1, "Unbalanced quotes in input line"),
])
def test_malformed_ascii_stl(tmp_path, text, line, message):
    path = write(tmp_path, "bad.stl", text)
    with pytest.raises(MeshFileError) as err:
        read_mesh_file(path)
    assert err.value.line == line and err.value.path == path
    assert message in str(err.value) and str(err.value).startswith(f"{path}:{line}: ")


@pytest.mark.parametrize("content, message", [
    (b"", "empty file"),
    (b"solid a\nendsolid a\n", "no triangles"),
    (binary_stl([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], count=3), "header says 3 facets but the file (134 bytes) holds 1"),
    (binary_stl([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], count=2 ** 32 - 1), "header says 4294967295 facets"),
    (binary_stl([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], count=0), "facet count of 0"),
    (binary_stl([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]])[:-1], "holds 0"),
    (b"binary", "shorter than the 84-byte header of a binary STL: 6 bytes (read as binary STL: the first word, "
                "'binary', is not 'solid')"),
    (b"SOLID a\n" + FACET.encode() + b"ENDSOLID\n",
     "holds 0: Corrupt STL file: Error in reading binary STL file. (read as binary STL: the first word, 'SOLID', is"),
    (binary_stl([[[0, 0, 0], [1, 0, 0], [0, 1, np.inf]]]), "facet 1 has a non-finite coordinate"),
    (binary_stl([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], header=b"solid part"), "holds NUL bytes"),
    (binary_stl([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], header=b"\0" * 80), "holds NUL bytes"),
])
def test_bad_stl_files(tmp_path, content, message):
    with pytest.raises(MeshFileError) as err:
        read_mesh_file(write(tmp_path, "bad.stl", content))
    assert message in str(err.value) and err.value.line is None


@pytest.mark.parametrize("name, message", [
    ("nosuch.stl", "Cannot open mesh file"),
    (".stl", "file name too short"),
    ("mesh.obj", "need either an STL file or a VTK file"),
    ("mesh.Stl", "need either an STL file or a VTK file"),
])
def test_bad_names(tmp_path, name, message):
    if name != "nosuch.stl":
        write(tmp_path, name, "solid a\n" + FACET + "endsolid\n")
    path = str(tmp_path / name) if name != ".stl" else ".stl"
    with pytest.raises(MeshFileError, match=message):
        read_mesh_file(path)


def test_words_and_lines_as_liggghts_forms_them():
    assert split_words("  vertex\t1 2\x0b3 # 4 5") == ["vertex", "1", "2", "3"]
    assert split_words("solid 'my part' \"x # y\" z") == ["solid", "my part", "x # y", "z"]
    assert split_words("a\xa0b") == ["a\xa0b"]  # only C whitespace separates words
    assert list(logical_lines("a &\n b\r\n\nc  &")) == [(1, "a  b"), (3, ""), (4, "c  &")]


# ---- VTK ------------------------------------------------------------------------------------


def test_vtk_unstructured_grid_as_liggghts_reads_it():
    """Only cells of type 5 given by 4 words are kept; the line of each cell line is kept."""
    mesh = read_mesh_file(str(DATA / "lines.vtk"))
    assert mesh.format == "vtk"
    assert mesh.line.tolist() == [14, 16]
    assert mesh.triangles.tolist() == [[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [1, 0, 0], [0, 0, 1]]]


STANDARD_VTK = ("# vtk DataFile Version 2.0\nmesh\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 float\n0 0 0\n1 0 0\n"
                "0 1 0\nCELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n5\n")


@pytest.mark.parametrize("text, line, message", [
    (STANDARD_VTK, 4, "Expecting ASCII VTK mesh file"),  # the header line is a comment for 3.8
    (STANDARD_VTK.replace("# vtk", "vtk"), 4, "Expecting ASCII VTK unstructured grid mesh file"),
    (STANDARD_VTK.replace("# vtk", "vtk").replace("DATASET UNSTRUCTURED_GRID", '"DATASET UNSTRUCTURED_GRID"')
     .replace("1 0 0\n", "1 0\n"), 7, "Expecting 3 values for each point"),
    (STANDARD_VTK.replace("# vtk", "vtk").replace("DATASET UNSTRUCTURED_GRID", '"DATASET UNSTRUCTURED_GRID"')
     .replace("3 0 1 2", "3 0 1 7"), 10, "cell point index outside 0..2"),
    (STANDARD_VTK.replace("# vtk", "vtk").replace("DATASET UNSTRUCTURED_GRID", '"DATASET UNSTRUCTURED_GRID"')
     .replace("CELL_TYPES 1", "CELL_TYPES 2"), 11, "Inconsistency in 'CELL_TYPES'"),
    (STANDARD_VTK.replace("# vtk", "vtk").replace("DATASET UNSTRUCTURED_GRID", '"DATASET UNSTRUCTURED_GRID"')
     .replace("POINTS 3", "POINTS 99999999999"), 9, "'CELLS' is not a number"),  # 3.8 reads it as 0 0 0
    (STANDARD_VTK.replace("# vtk", "vtk").replace("DATASET UNSTRUCTURED_GRID", '"DATASET UNSTRUCTURED_GRID"')
     .replace("POINTS 3", "POINTS 99999999999").split("CELLS")[0], None,
     "the file ends inside POINTS: 3 of 99999999999"),
    (STANDARD_VTK.replace("# vtk", "vtk").replace("DATASET UNSTRUCTURED_GRID", '"DATASET UNSTRUCTURED_GRID"')
     .replace("\n5\n", "\n10\n"), None, "no triangles"),
])
def test_malformed_vtk(tmp_path, text, line, message):
    with pytest.raises(MeshFileError) as err:
        read_mesh_file(write(tmp_path, "bad.vtk", text))
    assert err.value.line == line and message in str(err.value)


# ---- the tutorials' meshes ------------------------------------------------------------------


def test_committed_tutorial_meshes():
    box, bucket = read_mesh_file(str(DATA / "box.stl")), read_mesh_file(str(DATA / "bucket.stl"))
    assert (box.n, bucket.n) == (10, 28)
    assert bucket.triangles[0].tolist() == [[10.44216, 11.31, 0.0], [0.0, 0.0, 0.0], [0.0, 150.16, 0.0]]
    assert bucket.line[:3].tolist() == [2, 9, 16]


TUTORIAL_COUNTS = {
    "chute_wear/meshes/insertion_face.stl": 2, "chute_wear/meshes/simple_chute.stl": 1616,
    "conveyor/meshes/box.stl": 10, "conveyor/meshes/conveyor.stl": 2, "conveyor/meshes/insertion_face.stl": 2,
    "hydrogel_multicontact/meshes/piston_hydrogel.stl": 2, "insert_stream/meshes/face.stl": 86,
    "meshGran/meshes/insertion_face.stl": 2, "meshGran/meshes/mesh.stl": 92, "movingMeshGran/meshes/bucket.stl": 28,
}


@pytest.mark.skipif(not TUTORIALS.is_dir(), reason="needs liggghts-doc's tutorials")
@pytest.mark.parametrize("name, count", sorted(TUTORIAL_COUNTS.items()))
def test_tutorial_meshes(name, count):
    mesh = read_mesh_file(str(TUTORIALS / name))
    assert mesh.format == "stl-ascii" and mesh.n == count and mesh.triangles.shape == (count, 3, 3)


# ---- the line numbers against the real program ----------------------------------------------

DECK = """atom_style granular
atom_modify map array sort 0 0
boundary f f f
newton off
communicate single vel yes
units si
region reg block -2 2 -2 2 -2 2 units box
create_box 1 reg
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.3
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
neigh_modify delay 0
timestep 0.00001
fix m all mesh/surface file {name} type 1 element_exclusion_list read excluded
dump d all mesh/stl 1 out*.stl
run 0
"""


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts")
@pytest.mark.parametrize("name, drop", [("lines.stl", 2), ("lines.stl", 1), ("lines.vtk", 1), ("binary.stl", 0)])
def test_liggghts_excludes_the_triangle_of_our_line_number(tmp_path, name, drop):
    """`element_exclusion_list read` drops triangles by 3.8's line number: giving it ours must
    drop exactly that triangle."""
    mesh = read_mesh_file(str(DATA / name))
    shutil.copy(DATA / name, tmp_path / name)
    (tmp_path / "excluded").write_text(f"{mesh.line[drop]}\n")
    (tmp_path / "in.lines").write_text(DECK.format(name=name))
    subprocess.run(["liggghts", "-in", "in.lines", "-screen", "/dev/null", "-log", "log"], cwd=tmp_path, check=True,
                   timeout=120)
    vertices = [[float(v) for v in line.split()[1:]] for line in (tmp_path / "out0.stl").read_text().splitlines()
                if line.strip().startswith("vertex")]
    kept = np.delete(mesh.triangles, drop, axis=0).reshape(-1, 3)
    assert np.allclose(vertices, kept, rtol=1e-5, atol=0)


@pytest.mark.parametrize("name", ["lines.stl", "lines.vtk", "binary.stl"])
def test_damaged_files_give_mesh_file_errors(tmp_path, name):
    """Bytes flipped, cut or inserted anywhere: a MeshFile or a MeshFileError, nothing else."""
    good = (DATA / name).read_bytes()
    rng = np.random.default_rng(7)
    for k in range(150):
        data = bytearray(good)
        for _ in range(int(rng.integers(1, 4))):
            at = int(rng.integers(0, len(data)))
            action = k % 3
            if action == 0:
                data[at] = int(rng.integers(0, 256))
            elif action == 1:
                del data[at:at + int(rng.integers(1, 20))]
            else:
                data[at:at] = bytes(rng.choice(list(b" \n\t&#'\"0123456789.e-+\0\xff"), int(rng.integers(1, 6))))
        path = write(tmp_path, f"d{k}.{name[-3:]}", bytes(data))
        try:
            mesh = read_mesh_file(path)
        except MeshFileError as exc:
            assert exc.path == path
        else:
            assert mesh.triangles.shape == (mesh.n, 3, 3) and np.isfinite(mesh.triangles).all()
