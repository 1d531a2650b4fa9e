"""dump mesh/stl and mesh/vtk against the files LIGGGHTS 3.8 wrote for data/mesh_dumps/in.mesh_static
(run 0), in.mesh_moving (a move/mesh linear mesh beside a static one, run 2) and in.mesh_stress
(a mesh/surface/stress mesh under falling spheres, run through pyliggghts), byte for byte.

The meshes are built from the same files (io.mesh + geometry.mesh.TriMesh); `scale 0.001` is the
nodes times 0.001 per component, a linear move/mesh adds v·dt to the nodes at each step.
"""

from __future__ import annotations

import io
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.geometry.mesh import TriMesh
from pyliggghts.interp.interpreter import Interpreter
from pyliggghts.io.mesh import read_mesh_file
from pyliggghts.output.mesh import DumpMeshSTL, DumpMeshVTK

DATA = Path(__file__).parent / "data" / "mesh_dumps"
REF = DATA / "ref"
VEL = np.array([0.1, 0.7, -0.3])
DT = 0.00001


def mesh_of(name: str, scale: float | None = None) -> TriMesh:
    f = read_mesh_file(str(DATA / name))
    nodes = f.triangles if scale is None else f.triangles * scale
    return TriMesh(nodes, f.line)


def static_meshes() -> dict[str, TriMesh]:
    return {"m": mesh_of("mesh.stl"), "f": mesh_of("face.stl"), "b": mesh_of("binary.stl"),
            "s": mesh_of("mesh.stl", 0.001)}


def moving_meshes(steps: int) -> dict[str, TriMesh]:
    m, f = mesh_of("mesh.stl"), mesh_of("face.stl")
    for _ in range(steps):
        m.nodes += VEL * DT
    m.has_velocity = True  # from the run's setup on, with zeros there
    if steps:
        m.node_velocity[:] = VEL
    return {"m": m, "f": f}


def written(tmp_path: Path, dump, step: int) -> bytes:
    dump.write(step)
    return (tmp_path / dump.path.rsplit("/", 1)[1].replace("*", str(step))).read_bytes()


def stl(tmp_path, meshes, ids, **kw):
    return DumpMeshSTL("d", "all", 1, str(tmp_path / "out*.stl"), lambda: [(i, meshes[i]) for i in ids], **kw)


def vtk(tmp_path, meshes, ids, keywords, containers=(), **kw):
    return DumpMeshVTK("v", "all", 1, str(tmp_path / "out*.vtk"), lambda: [(i, meshes[i]) for i in ids],
                       keywords=frozenset(keywords), containers=containers, **kw)


@pytest.mark.parametrize("ref, ids, binary", [
    ("mesh0.stl", "m", False),          # dump d all mesh/stl 1 post/mesh*.stl m
    ("bin0.stl", "mf", True),           # ... m f binary
    ("all0.stl", "mfbs", False),        # no IDs: every mesh fix in creation order
    ("scaled0.stl", "s", False),        # the mesh with scale 0.001
])
def test_mesh_stl_bytes(tmp_path, ref, ids, binary):
    ours = written(tmp_path, stl(tmp_path, static_meshes(), ids, binary=binary), 0)
    assert ours == (REF / ref).read_bytes()


@pytest.mark.parametrize("ref, ids, keywords, containers, output", [
    ("mesh0.vtk", "m", {"vel", "id", "area"}, (), "face"),       # a static mesh has no v
    ("binary0.vtk", "b", {"id"}, (), "face"),
    ("scaled0.vtk", "s", {"area"}, (), "face"),
    # deck order: owner index surfaceNorm stress areaAcc edgeLen id f m
    ("cont0.vtk", "fm", {"owner", "index", "stress", "id"}, ("surfaceNorm", "areaAcc", "edgeLen"), "face"),
    ("interp0.vtk", "mf", {"id", "area"}, ("surfaceNorm",), "interpolate"),
])
def test_mesh_vtk_static_bytes(tmp_path, ref, ids, keywords, containers, output):
    dump = vtk(tmp_path, static_meshes(), ids, keywords, containers, output=output)
    assert written(tmp_path, dump, 0) == (REF / ref).read_bytes()


def test_moving_mesh_stl_bytes(tmp_path):
    assert written(tmp_path, stl(tmp_path, moving_meshes(2), "mf"), 2) == (REF / "moving2.stl").read_bytes()


@pytest.mark.parametrize("ref, step, ids, keywords, output", [
    ("face0.vtk", 0, "mf", {"vel", "id", "area"}, "face"),       # v is zeros at the setup
    ("face2.vtk", 2, "mf", {"vel", "id", "area"}, "face"),       # the static mesh gets v = 0
    ("interpolate2.vtk", 2, "mf", {"vel", "id", "area"}, "interpolate"),
    ("original2.vtk", 2, "mf", {"vel", "id", "area"}, "original"),
    ("alone0.vtk", 0, "m", {"vel"}, "face"),
    ("alone2.vtk", 2, "m", {"vel"}, "face"),
])
def test_moving_mesh_vtk_bytes(tmp_path, ref, step, ids, keywords, output):
    dump = vtk(tmp_path, moving_meshes(step), ids, keywords, output=output)
    assert written(tmp_path, dump, step) == (REF / ref).read_bytes()


def test_topology_counts_and_negative_zero(tmp_path):
    """active_edges/active_corners/nneighs count the flags and neighbours; -0 stays in cell data."""
    face = mesh_of("face.stl")
    face.edge_active[:] = [[True, True, False], [True, False, True]]
    face.corner_active[:] = [[False, True, False], [True, True, True]]
    face.neigh_faces[:, 0] = [1, 0]
    text = written(tmp_path, vtk(tmp_path, {"f": face}, "f", {"aedges", "acorners", "nneighs"},
                                 ("surfaceNorm",)), 0).decode()
    assert text.endswith("FIELD FieldData 4\nactive_edges 1 2 int\n2 2 \nactive_corners 1 2 int\n1 3 \n"
                         "nneighs 1 2 int\n1 1 \nsurfaceNorm 3 2 double\n-0 -0 -1 0 0 -1 \n")


# ---- the deck commands --------------------------------------------------------------------

HEAD = (DATA / "in.mesh_static").read_text().split("fix m all mesh/surface")[0]


@pytest.fixture
def sim(tmp_path):
    s = Interpreter(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    s.commands(HEAD)
    s.system.meshes.update(static_meshes())  # what the mesh/surface fixes hold
    yield s
    s.close()


def test_deck_dumps_write_the_reference_files(sim, tmp_path):
    sim.commands("region r block 0.32 2 -2 2 -2 2 units box\n"  # keeps 4 of the 5 centroids
                 "dump dr all mesh/stl 1 post/region*.stl region r m f\n"
                 "dump_modify dr pad 4\n"
                 "dump d all mesh/stl 1 post/mesh*.stl m\n"
                 "dump da all mesh/stl 1 post/all*.stl\n"
                 "dump db all mesh/stl 1 post/bin*.stl m f binary\n"
                 "dump vc all mesh/vtk 1 post/cont*.vtk owner index surfaceNorm stress areaAcc edgeLen id f m\n"
                 "dump vi all mesh/vtk 1 post/interp*.vtk output interpolate id area surfaceNorm m f\n"
                 "run 0\n")
    for name in ("region0000.stl", "mesh0.stl", "all0.stl", "bin0.stl", "cont0.vtk", "interp0.vtk"):
        assert (tmp_path / "post" / name).read_bytes() == (REF / name).read_bytes(), name
    assert sim.dumps["vc"].mesh_ids == ("f", "m")
    assert sim.dumps["da"].mesh_ids == ("m", "f", "b", "s")


@pytest.mark.parametrize("command, message", [
    ("dump d all mesh/stl 1 post/m.stl", "You should use a filename like 'dump*.stl'"),
    ("dump d all mesh/stl 1 post/m*.stl integr", "fix 'integr' is not a mesh fix"),
    ("dump d all mesh/stl 1 post/m*.stl nosuch", "Illegal dump mesh/stl command, unknown keyword or mesh"),
    ("dump d all mesh/stl 1 post/m*.stl region", "not enough arguments"),
    ("dump d all mesh/stl 1 post/m*.stl region nosuch", "region ID does not exist"),
    ("dump d all mesh/stl 1 post/m*.stl region reg", None),
    ("dump d all mesh/stl 1 post/m*.stl.gz", "not supported yet"),
    ("dump d all mesh/stl 1 post/m*.stl all local ghost binaryx", None),
    ("dump v all mesh/vtk 1 post/m*.vtk", "Dump mesh/vtk: No dump quantity selected"),
    ("dump v all mesh/vtk 1 post/m*.vtk m", "Dump mesh/vtk: No dump quantity selected"),
    ("dump v all mesh/vtk 1 post/m*.vtk foo", "Illegal dump mesh/vtk command, unknown keyword or mesh"),
    ("dump v all mesh/vtk 1 post/m*.vtk output", "not enough arguments for 'interpolate'"),
    ("dump v all mesh/vtk 1 post/m*.vtk output cells id", "wrong argument for 'output'"),
    ("dump v all mesh/vtk 1 post/m*.vtu id", "Could not find allowed filetype for serial writing"),
    ("dump v all mesh/vtk 1 post/m*.pvtp id", "Parallel writing does not allow interpolation"),
    ("dump v all mesh/vtk 1 post/m*.vtk id stress wear temp", None),
    ("dump v all mesh/vtk 1 post/m*.vtk sigma_n", "unknown keyword or mesh"),  # a plain mesh has no stress
])
def test_mesh_dump_command_errors(sim, command, message):
    if message is None:
        sim.command(command)
        return
    with pytest.raises(DeckError, match=message.replace("(", r"\(").replace("*", r"\*").replace(".", r"\.")):
        sim.command(command)


def test_mesh_vtk_needs_a_mesh(tmp_path):
    s = Interpreter(log_file=None, screen=io.StringIO(), cwd=str(tmp_path))
    s.commands(HEAD)
    with pytest.raises(DeckError, match="No mesh was added to the dump"):
        s.command("dump v all mesh/vtk 1 m*.vtk id")
    s.command("dump d all mesh/stl 1 m*.stl")  # a warning only: the files have no facets
    s.close()


def test_stress_mesh_dumps_through_a_run(tmp_path):
    """in.mesh_stress: a mesh/surface/stress mesh with wear under falling spheres for 6000 steps;
    stress, stresscomponents, wear and the f/sigma_n/wear_step containers as 3.8 writes them."""
    from pyliggghts.api import run_file

    for name in ("stress_mesh.stl", "in.mesh_stress"):
        shutil.copy(DATA / name, tmp_path / name)
    run_file(str(tmp_path / "in.mesh_stress"), cwd=str(tmp_path), log_file=str(tmp_path / "log"),
             screen=io.StringIO())
    for name in ("stress2000.vtk", "stress6000.vtk", "stressinterp6000.vtk", "stress6000.stl"):
        assert (tmp_path / "post" / name).read_bytes() == (REF / name).read_bytes(), name


# ---- regenerating the references with the real program -------------------------------------


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts")
@pytest.mark.parametrize("deck", ["in.mesh_static", "in.mesh_moving", "in.mesh_stress"])
def test_references_are_what_liggghts_writes(tmp_path, deck):
    for name in ("mesh.stl", "face.stl", "binary.stl", "stress_mesh.stl", deck):
        shutil.copy(DATA / name, tmp_path / name)
    subprocess.run(["liggghts", "-in", deck, "-screen", "/dev/null", "-log", "log"], cwd=tmp_path, check=True,
                   timeout=120)
    made = {p.name for p in (tmp_path / "post").iterdir()}
    for ref in REF.iterdir():
        if ref.name in made:
            assert (tmp_path / "post" / ref.name).read_bytes() == ref.read_bytes(), ref.name


TUTORIALS = Path("/usr/share/doc/liggghts/examples/LIGGGHTS/Tutorials_public")
TUTORIAL_MESHES = {"c": "chute_wear/meshes/simple_chute.stl", "b": "movingMeshGran/meshes/bucket.stl",
                   "g": "meshGran/meshes/mesh.stl", "f": "insert_stream/meshes/face.stl"}


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None or not TUTORIALS.is_dir(),
                    reason="needs Debian's liggghts and liggghts-doc's tutorials")
def test_tutorial_meshes_dump_as_liggghts(tmp_path):
    """1822 triangles of four tutorial meshes: STL and VTK (area, normals, edge lengths, their
    running area sum at 11 digits) byte for byte."""
    fixes = []
    for mid, name in TUTORIAL_MESHES.items():
        shutil.copy(TUTORIALS / name, tmp_path / f"{mid}.stl")
        fixes.append(f"fix {mid} all mesh/surface file {mid}.stl type 1")
    deck = (HEAD.replace("block -2 2 -2 2 -2 2", "block -600 600 -600 1300 -600 800") + "\n".join(fixes)
            + "\ndump d all mesh/stl 1 post/all*.stl\n"
              "dump v all mesh/vtk 1 post/all*.vtk id area surfaceNorm edgeLen areaAcc\nrun 0\n")
    (tmp_path / "in.tutorials").write_text(deck)
    subprocess.run(["liggghts", "-in", "in.tutorials", "-screen", "/dev/null", "-log", "log"], cwd=tmp_path,
                   check=True, timeout=120)
    meshes = {mid: TriMesh(read_mesh_file(str(tmp_path / f"{mid}.stl")).triangles,
                           read_mesh_file(str(tmp_path / f"{mid}.stl")).line) for mid in TUTORIAL_MESHES}
    ours = tmp_path / "ours"
    ours.mkdir()
    assert written(ours, stl(ours, meshes, "cbgf"), 0) == (tmp_path / "post" / "all0.stl").read_bytes()
    dump = vtk(ours, meshes, "cbgf", {"id", "area"}, ("surfaceNorm", "edgeLen", "areaAcc"))
    assert written(ours, dump, 0) == (tmp_path / "post" / "all0.vtk").read_bytes()
