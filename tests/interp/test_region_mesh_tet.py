"""`region mesh/tet`: the VTK reader, placement (scale, move, rotate) and the inside test, against
LIGGGHTS 3.8. The numbers of lattice atoms `create_atoms` makes in each region of CASES are what
the binary printed for the same deck (data/mesh_tet: a unit cube cut into six tetrahedra around
its diagonal, so many lattice points lie on shared faces and edges, and the mesh_tet tutorial's
cylinder). A point on a face, edge or node of a tetrahedron is outside it."""

from __future__ import annotations

import io
import pathlib
import re
import shutil
import subprocess

import numpy as np
import pytest

from pyliggghts.checker.analyse import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.geometry.tet_mesh import TetMesh, place_points, signed_volume
from pyliggghts.interp.interpreter import run_file
from pyliggghts.io.tet_mesh import TetMeshFormatError, read_tet_mesh

DATA = pathlib.Path(__file__).parent / "data" / "mesh_tet"

CASES = [
    # mesh, scale, move, rotate (degrees), side, lattice spacing, lattice origin
    ("cube.vtk", 1.0, (0, 0, 0), (0, 0, 0), "in", 0.25, (0, 0, 0)),
    ("cube.vtk", 1.0, (0, 0, 0), (0, 0, 0), "in", 0.25, (0.5, 0.5, 0.5)),
    ("cube.vtk", 1.0, (0, 0, 0), (0, 0, 0), "in", 0.1, (0, 0, 0)),
    ("cube.vtk", 1.0, (0, 0, 0), (0, 0, 0), "out", 0.25, (0, 0, 0)),
    ("cube.vtk", 0.5, (-1, -1, -1), (0, 0, 0), "in", 0.125, (0, 0, 0)),
    ("cube.vtk", 1.3, (0.1, -0.7, 0.2), (0, 0, 45), "in", 0.1, (0.25, 0, 0.5)),
    ("cube.vtk", 1.0, (-0.5, -0.5, -0.5), (30, 20, 10), "in", 0.07, (0, 0, 0)),
    ("cylinder.vtk", 1.0, (0, 0, 0), (0, 0, 0), "in", 0.05, (0, 0, 0)),
    ("cylinder.vtk", 1.0, (0, 0, 0), (0, 0, 0), "in", 0.075, (0, 0, 0)),
    ("cylinder.vtk", 1.0, (0, 0, 0), (0, 0, 0), "in", 0.05, (0.5, 0.5, 0.5)),
    ("cylinder.vtk", 1.0, (0, 0, 0), (0, 0, 0), "out", 0.1, (0, 0, 0)),
    ("cylinder.vtk", 0.8, (0.1, 0.05, -0.5), (15, -40, 72), "in", 0.06, (0.3, 0.1, 0.7)),
    ("cylinder.vtk", 1.5, (0, 0, -0.5), (90, 0, 0), "in", 0.125, (0, 0, 0)),
]


def deck_text(cases=CASES) -> str:
    lines = ["atom_style granular", "atom_modify map array", "boundary f f f", "newton off",
             "communicate single vel yes", "units si", "region box block -2 2 -2 2 -2 2 units box", "create_box 1 box"]
    for k, (mesh, scale, move, rot, side, a, origin) in enumerate(cases):
        lines.append(f"region m{k} mesh/tet file {mesh} scale {scale} move {move[0]} {move[1]} {move[2]} "
                     f"rotate {rot[0]} {rot[1]} {rot[2]} side {side} units box")
        lines.append(f"lattice sc {a} origin {origin[0]} {origin[1]} {origin[2]}")
        lines.append(f"create_atoms 1 region m{k}")
    return "\n".join(lines) + "\n"


# "Created N atoms" of LIGGGHTS 3.8 for deck_text(), in CASES order
BINARY_COUNTS = [6, 24, 504, 4090, 6, 2106, 2922, 13121, 3929, 13904, 62407, 4126, 2731]


def run_deck(tmp_path, text: str) -> str:
    for f in DATA.iterdir():
        shutil.copy(f, tmp_path / f.name)
    (tmp_path / "in.deck").write_text(text)
    screen = io.StringIO()
    run_file(str(tmp_path / "in.deck"), log_file=None, screen=screen, cwd=str(tmp_path))
    return screen.getvalue()


def created(text: str) -> list[int]:
    return [int(n) for n in re.findall(r"^Created (\d+) atoms$", text, re.M)]


def test_lattice_atoms_in_tet_regions_as_liggghts(tmp_path):
    out = run_deck(tmp_path, deck_text())
    assert created(out) == BINARY_COUNTS
    # the cube and the cylinder hold other cells (a quad, a triangle; triangles): 3.8's warning
    assert out.count("WARNING: VTK file contains other types than tetrahedra") == len(CASES)
    assert out.count("Note: Skipping empty line in VTK mesh file") == 39  # as the binary printed: 3 per file


@pytest.mark.liggghts
def test_binary_counts_are_current(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.skip("liggghts not installed")
    for f in DATA.iterdir():
        shutil.copy(f, tmp_path / f.name)
    (tmp_path / "in.deck").write_text(deck_text())
    res = subprocess.run(["liggghts", "-in", "in.deck", "-log", "none"], cwd=tmp_path, capture_output=True, text=True)
    assert created(res.stdout) == BINARY_COUNTS


def test_points_on_shared_faces_and_edges_are_outside():
    nodes = place_points(read_tet_mesh(str(DATA / "cube.vtk")).points, 1.0, (0, 0, 0), (0, 0, 0))
    mesh = TetMesh.from_nodes(nodes[read_tet_mesh(str(DATA / "cube.vtk")).tets])
    assert len(mesh.nodes) == 6 and mesh.total_volume == pytest.approx(1.0, rel=1e-15)
    assert (mesh.volume > 0).all()  # the two tetrahedra written with negative volume were flipped
    pts = np.array([[0.5, 0.5, 0.5],      # on the diagonal (an edge of all six)
                    [0.5, 0.5, 0.25],     # on the plane x = y (a face shared by two)
                    [0.5, 0.25, 0.5],     # on x = z
                    [0.6, 0.3, 0.1],      # strictly inside one
                    [1.0, 0.3, 0.1],      # on the cube's face
                    [0.0, 0.0, 0.0]])     # a node
    assert mesh.inside(pts).tolist() == [False, False, False, True, False, False]


def test_rotation_is_rz_ry_rx_in_degrees():
    p = place_points(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), 2.0, (1.0, 0.0, 0.0), (0.0, 0.0, 90.0))
    # (p + move)·scale = (4, 0, 0) and (2, 2, 0), then 90° about z
    assert p[0] == pytest.approx([0.0, 4.0, 0.0], abs=1e-15) and p[1] == pytest.approx([-2.0, 2.0, 0.0], abs=1e-15)
    q = place_points(np.array([[0.0, 1.0, 0.0]]), 1.0, (0, 0, 0), (90.0, 0.0, 0.0))
    assert q[0] == pytest.approx([0.0, 0.0, 1.0], abs=1e-15)


def test_signed_volume_orientation():
    v = np.eye(3)
    # ((v3 − v1) × (v2 − v1)) · (v0 − v1) / 6
    assert signed_volume(np.zeros(3), v[0], v[1], v[2]) == 1 / 6
    assert signed_volume(v[2], v[0], v[1], np.zeros(3)) == -1 / 6


# ---- malformed files: file:line errors ---------------------------------------------------

GOOD = (DATA / "cube.vtk").read_text().splitlines()


def broken(tmp_path, edit) -> str:
    lines = list(GOOD)
    edit(lines)
    path = tmp_path / "bad.vtk"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(TetMeshFormatError) as exc:
        read_tet_mesh(str(path))
    return str(exc.value)


@pytest.mark.parametrize("edit, message", [
    (lambda L: L.__setitem__(2, "BINARY"), "bad.vtk:3: expected 'ASCII'"),
    (lambda L: L.__setitem__(4, "DATASET POLYDATA"), "bad.vtk:5: expected 'DATASET UNSTRUCTURED_GRID'"),
    (lambda L: L.__setitem__(5, "POINTS many double"), "bad.vtk:6: expected the number of points"),
    (lambda L: L.__setitem__(5, "POINTS 1000000000 double"), "bad.vtk:6: declares 1000000000 points, more than"),
    (lambda L: L.__setitem__(7, "1 0"), "bad.vtk:8: expected 3 values for each point"),
    (lambda L: L.__setitem__(7, "1 zero 0"), "bad.vtk:8: 'zero' is not a number"),
    (lambda L: L.__setitem__(10, "0 0 1 1 0 1 0 1 1 1 1 1 2 2 2"), "bad.vtk:11: more than the 8 points"),
    (lambda L: L.__setitem__(11, "CELLZ 8 39"), "bad.vtk:12: expected the 'CELLS n size' section"),
    (lambda L: L.__setitem__(12, "4 0 1 3 8"), "bad.vtk:13: point index '8' is not one of the 8 points"),
    (lambda L: L.__setitem__(12, "4 0 1 3"), "bad.vtk:13: cell 0 has type 10 (tetrahedron, line 22)"),
    (lambda L: L.__setitem__(20, "CELL_TYPES 7"), "bad.vtk:21: CELL_TYPES declares 7 cells, CELLS 8"),
    (lambda L: L.__setitem__(21, "10 10"), "bad.vtk:22: expected one cell type per line"),
    (lambda L: L.__setitem__(11, "CELLS 0 0"), "bad.vtk:12: VTK mesh file containing no tet cell"),
    (lambda L: L.__delitem__(slice(24, None)), "bad.vtk:24: the file ends before all cell types are read (3 of 8)"),
    (lambda L: L.__delitem__(slice(9, None)), "bad.vtk:9: the file ends before all points are read (3 of 8)"),
])
def test_malformed_files_name_file_and_line(tmp_path, edit, message):
    assert message in broken(tmp_path, edit)


def test_continuation_comments_and_empty_lines(tmp_path):
    text = (DATA / "cube.vtk").read_text().replace("1 1 0\n", "1 1 &\n0  # the fourth point\n\n", 1)
    (tmp_path / "c.vtk").write_text(text)
    mesh = read_tet_mesh(str(tmp_path / "c.vtk"))
    assert mesh.points.shape == (8, 3) and mesh.tets.shape == (6, 4) and mesh.empty_lines == 4


@pytest.mark.parametrize("region, message", [
    ("region m mesh/tet file cube.vtk scale 1 move 0 0 0 rotate 0 0 0 units lattice",
     "Lattice scaling not implemented for region mesh/tet, please use 'units box'"),
    ("region m mesh/tet file cube.vtk scale 1 move 0 0 0 rotate 0 0", "Illegal region mesh/tet command"),
    ("region m mesh/tet file cube.vtk scale 1 offset 0 0 0 rotate 0 0 0", "expecting keyword 'move'"),
    ("region m mesh/tet file cube.vtk scale 3 move 0 0 0 rotate 0 0 0",
     "VTK mesh file is incompatible with simulation box: One or more vertices outside simulation box"),
    ("region m mesh/tet file none.vtk scale 1 move 0 0 0 rotate 0 0 0", "Cannot open mesh file none.vtk"),
])
def test_region_errors_in_run_and_check(tmp_path, region, message):
    text = deck_text([]).replace("-2 2 -2 2 -2 2", "-1 2 -1 2 -1 2") + region + "\n"
    with pytest.raises(DeckError) as exc:
        run_deck(tmp_path, text)
    assert message in str(exc.value)
    report = analyse(tmp_path / "in.deck", cwd=str(tmp_path))
    assert [message in d.message for d in report.errors] == [True]


def test_insertion_into_a_tet_region_is_refused(tmp_path):
    # 3.8 draws insertion positions tetrahedron by tetrahedron: not reproduced yet, so refused
    text = deck_text([]) + """region m mesh/tet file cube.vtk scale 1 move 0 0 0 rotate 0 0 0 units box
fix pts all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.01
fix pdd all particledistribution/discrete 15485867 1 pts 1.0
fix ins all insert/pack seed 32452843 distributiontemplate pdd insert_every once overlapcheck yes &
    region m particles_in_region 10 ntry_mc 1000
"""
    with pytest.raises(DeckError) as exc:
        run_deck(tmp_path, text)
    assert "insertion into mesh/tet regions is not supported yet" in str(exc.value)


def test_a_duplicated_tetrahedron_is_refused_as_by_liggghts(tmp_path):
    # the cube with tetrahedron 2 (0 2 3 7) written again as 7 3 2 0 after it: LIGGGHTS 3.8 stops
    # with "duplicate elements 3 and 2 in tet for region m"
    text = (DATA / "cube.vtk").read_text().replace("CELLS 8 39\n", "CELLS 9 44\n")
    text = text.replace("4 0 2 3 7\n", "4 0 2 3 7\n4 7 3 2 0\n").replace("CELL_TYPES 8\n", "CELL_TYPES 9\n10\n")
    (tmp_path / "dup.vtk").write_text(text)
    deck = deck_text([]) + "region m mesh/tet file dup.vtk scale 1 move 0 0 0 rotate 0 0 0 units box\n"
    with pytest.raises(DeckError) as exc:
        run_deck(tmp_path, deck)
    assert "duplicate elements 3 and 2 in tet for region m" in str(exc.value)


@pytest.mark.parametrize("side, message", [
    ("in", "Mesh error - root causes: (a) mesh empty or (b) dimensions too small"),
    ("out", None),  # 3.8 builds no surface for side out: no check, and every point is outside the mesh
])
def test_a_mesh_without_tetrahedra(tmp_path, side, message):
    text = (DATA / "cube.vtk").read_text().replace("10\n10\n10\n10\n10\n10\n", "9\n9\n9\n9\n9\n9\n")
    (tmp_path / "notet.vtk").write_text(text)
    deck = deck_text([]) + (f"region m mesh/tet file notet.vtk scale 1 move 0 0 0 rotate 0 0 0 side {side} "
                            "units box\nlattice sc 0.5\ncreate_atoms 1 region m\n")
    if message is None:
        assert created(run_deck(tmp_path, deck)) == [512]  # the binary: every lattice point of the box
        return
    with pytest.raises(DeckError) as exc:
        run_deck(tmp_path, deck)
    assert message in str(exc.value)
