"""Bad meshes and mesh walls: --check and the run stop at the same line with the same message
(LIGGGHTS 3.8's where it has one; where 3.8 aborts without one, ours names file and line)."""

from __future__ import annotations

import io

import pytest

from pyliggghts.checker import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file

BASE = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.5 1.5 -0.5 1.5 -0.5 1.5 units box
create_box 1 reg
neighbor 0.02 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.7
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.00001
create_atoms 1 single 0.5 0.5 0.5
set atom 1 diameter 0.1 density 2500
"""
FACET = " facet normal 0 0 1\n  outer loop\n   vertex {}\n   vertex {}\n   vertex {}\n  endloop\n endfacet\n"


def stl(*tris) -> str:
    return "solid t\n" + "".join(FACET.format(*t) for t in tris) + "endsolid t\n"


SQUARE = [("0 0 0", "1 0 0", "1 1 0"), ("0 0 0", "1 1 0", "0 1 0")]
FILES = {
    "square.stl": stl(*SQUARE),
    "dup.stl": stl(SQUARE[0], SQUARE[1], SQUARE[0]),
    "far.stl": stl(SQUARE[0], ("0 0 0", "1 1 0", "0 5 0")),
    "bad.stl": stl(*SQUARE).replace("vertex 1 0 0", "vertx 1 0 0", 1),
    "empty.stl": "solid t\nendsolid t\n",
}
WALL = "fix w all wall/gran model hertz tangential history mesh n_meshes 1 meshes {}\n"

CASES = {
    "missing file": ("fix cad all mesh/surface file nothere.stl type 1\n", 20, "file not found"),
    "malformed line": ("fix cad all mesh/surface file bad.stl type 1\n", 20,
                       "bad.stl:8: Corrupt or unknown STL file: Number of vertices not equal to three"),
    "duplicate triangles": ("fix cad all mesh/surface file dup.stl type 1\n", 20,
                            "elements 0 and 2 (lines 2 and 16) are duplicate"),
    "outside the box": ("fix cad all mesh/surface file far.stl type 1\n", 20,
                        "1 mesh elements have been lost / left the domain"),
    "no triangles": ("fix cad all mesh/surface file empty.stl type 1\n", 20, "empty"),
    "type beyond the box's types": ("fix cad all mesh/surface file square.stl type 2\n", 20,
                                    "Please increase the number of atom types in the 'create_box' command"),
    "curvature out of range": ("fix cad all mesh/surface file square.stl type 1 curvature 70\n", 20,
                               "Fix mesh/surface (id cad): 0° < curvature < 60° required"),
    "keyword order": ("fix cad all mesh/surface file square.stl type 1 curvature 5 scale 2\n", 20,
                      "unknown keyword or wrong keyword order: scale"),
    "meshes names a fix that is not a mesh": ("fix cad all mesh/surface file square.stl type 1\n" + WALL.format("m1"),
                                              21, "the fix belonging to the id you provided is not of type mesh"),
    "meshes names no fix": ("fix cad all mesh/surface file square.stl type 1\n" + WALL.format("xx"), 21,
                            "could not find fix mesh id you provided"),
    "too few mesh IDs": ("fix cad all mesh/surface file square.stl type 1\n"
                         "fix w all wall/gran model hertz tangential history mesh n_meshes 2 meshes cad\n", 21,
                         "'meshes' needs 2 mesh IDs, got 1"),
    "unfix a dumped mesh": ("fix cad all mesh/surface file square.stl type 1\n"
                            "dump d all mesh/stl 10 post/m*.stl cad\nunfix cad\n", 22,
                            "can not unfix while dump command is active on mesh"),
}


def _write(tmp_path, body: str):
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "in.deck").write_text(BASE + body + "run 10\n")
    return tmp_path / "in.deck"


@pytest.mark.parametrize("name", sorted(CASES))
def test_check_and_run_stop_at_the_same_line(name, tmp_path):
    body, line, message = CASES[name]
    deck = _write(tmp_path, body)
    errors = analyse(deck.name, cwd=str(tmp_path)).errors
    assert errors, name
    assert errors[0].span.line == line and message in errors[0].message, errors[0].message
    with pytest.raises(DeckError) as exc:
        run_file(deck.name, cwd=str(tmp_path), log_file=None, screen=io.StringIO())
    d = exc.value.diagnostics[0]
    assert d.span.line == line and d.message == errors[0].message


def test_a_good_mesh_deck_checks_clean_and_summarises_its_walls(tmp_path):
    deck = _write(tmp_path, "fix cad all mesh/surface file square.stl type 1\n" + WALL.format("cad"))
    report = analyse(deck.name, cwd=str(tmp_path))
    assert not report.errors
    assert any("mesh cad: 2 triangles" in line for line in report.summary)
