"""Property-based fuzzing of the mesh/tet reader (hypothesis): random edits of a good ASCII VTK
unstructured grid never give anything but TetMeshFormatError, and what it accepts has every
tetrahedron's point indices in range. Derandomized, a fixed number of examples, no deadline."""

import tempfile
from pathlib import Path

import pytest

pytest.importorskip("hypothesis")  # in the [test] extras

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from pyliggghts.io.tet_mesh import TetMeshFormatError, read_tet_mesh  # noqa: E402

GOOD = (Path(__file__).parents[1] / "interp" / "data" / "mesh_tet" / "cube.vtk").read_text()
TOKENS = ["nan", "inf", "-1", "0", "8", "1e400", "-0", "1e", "99999999999999999999", "#", "\x00", "\xe9", "\r",
          "\t", "&", "10", "9", "POINTS", "CELLS", "CELL_TYPES", "ASCII", "", "\n", "4 0 1 2 3", "POINTS 9 float"]


@st.composite
def edited(draw):
    lines = GOOD.split("\n")
    for _ in range(draw(st.integers(1, 4))):
        k = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["delete", "duplicate", "word", "insert", "cut"]))
        if kind == "delete":
            del lines[k]
        elif kind == "duplicate":
            lines.insert(k, lines[k])
        elif kind == "word":
            words = lines[k].split(" ")
            words[draw(st.integers(0, len(words) - 1))] = draw(st.sampled_from(TOKENS))
            lines[k] = " ".join(words)
        elif kind == "insert":
            lines.insert(k, draw(st.sampled_from(TOKENS)))
        else:
            text = "\n".join(lines)
            lines = text[: draw(st.integers(0, len(text)))].split("\n")
        if not lines:
            lines = [""]
    return "\n".join(lines)


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(edited(), st.sampled_from(["utf-8", "latin-1"]))
def test_edited_mesh_files_give_only_reader_errors(text, encoding):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "mesh.vtk"
        path.write_bytes(text.encode(encoding, errors="replace"))
        try:
            mesh = read_tet_mesh(str(path))
        except TetMeshFormatError as exc:
            assert str(exc).startswith(str(path))
            return
        assert mesh.points.shape[1] == 3 and mesh.tets.shape[1] == 4
        if len(mesh.tets):
            assert 0 <= mesh.tets.min() and mesh.tets.max() < len(mesh.points)
