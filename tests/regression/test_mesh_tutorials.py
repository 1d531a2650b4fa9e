"""The LIGGGHTS mesh tutorials (meshGran, movingMeshGran, conveyor, chute_wear, hydrogel,
insert_stream_reset_timestep), decks and meshes unmodified, with shortened runs
(scripts/mesh_tutorials.py): every file the real program wrote — particle frames, bounding
boxes, mesh STL and VTK dumps with stress and wear, a piston force averaged by fix ave/time,
the stream continued from LIGGGHTS's own restart file — is reproduced byte for byte, and the
thermo table value for value."""

from __future__ import annotations

import importlib.util
import pathlib

import pytest

from pyliggghts.tools.compare import compare_logs

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHIPPED = pathlib.Path("/usr/share/doc/liggghts/examples/LIGGGHTS/Tutorials_public")
_spec = importlib.util.spec_from_file_location("mesh_tutorials", ROOT / "scripts" / "mesh_tutorials.py")
tut = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tut)

# files LIGGGHTS wrote for each shortened run (so a missing reference folder fails loudly)
EXPECTED_FILES = {"meshGran": 21, "movingMeshGran": 108, "conveyor": 54, "chute_wear": 90,
                  "hydrogel_multicontact": 181, "insert_stream_reset_timestep": 52}


@pytest.mark.parametrize("name", sorted(tut.SHORTEN))
def test_mesh_tutorial_equals_liggghts_file_by_file(name, tmp_path):
    ref = tut.REFS / f"tutorials_{name}"
    assert len(list((ref / "post").iterdir())) == EXPECTED_FILES[name]
    work = tmp_path / name
    tut.run_pyliggghts(name, work)
    assert tut.compare(name, work) == []
    rep = compare_logs(ref / "log.liggghts", work / "log.liggghts", rtol=0.0)
    assert rep.ok, rep.table()


@pytest.mark.parametrize("name", sorted(tut.SHORTEN))
def test_mesh_tutorial_inputs_are_the_shipped_ones(name):
    if not SHIPPED.is_dir():
        pytest.skip("liggghts-doc not installed")
    ours = tut.TUTORIALS / tut.folder(name)
    shipped = SHIPPED / tut.folder(name)
    for f in sorted(p for p in shipped.rglob("*") if p.is_file() and "post" not in p.parts
                    and (p.name.startswith("in.") or p.parent.name in ("meshes", "data"))):
        if f.name.startswith("in.") and f.name != tut.SHORTEN[name][0]:
            continue
        assert (ours / f.relative_to(shipped)).read_bytes() == f.read_bytes()


def test_the_restart_tutorial_reads_a_file_of_liggghts_and_its_uninitialised_velocities_are_masked_only():
    """The restart file is LIGGGHTS's (its version string), and the only reference values read
    as 0 are the subnormal release velocities of the atoms the restart left unreleased: whole
    velocity vectors (three per atom), fewer in each frame as they are released, and none in
    the bounding-box files."""
    name = "insert_stream_reset_timestep"
    assert tut.read_output(tut.restart_reference(name))[8:27] == b"Version LIGGGHTS-PU"
    post = tut.REFS / f"tutorials_{name}" / "post"
    masked = {f.name: len(tut._SUBNORMAL.findall(tut.read_output(f))) for f in sorted(post.iterdir())}
    frames = [masked[k] for k in sorted(masked, key=lambda k: int(k.split("_")[-1].split(".")[0]))
              if "boundingBox" not in k]
    assert all(m % 3 == 0 for m in frames) and frames[0] > 0
    assert all(a >= b for a, b in zip(frames, frames[1:]))
    assert not any(masked[k] for k in masked if "boundingBox" in k)


def test_an_insertion_deep_into_a_passing_atom_goes_on_as_in_liggghts(tmp_path):
    """At step 70000 the stream inserts an atom deep into one that passes through the volume;
    the new atom's motion is the stream's until its release, so the run does not stop on that
    overlap (LIGGGHTS goes on) and every later thermo row and frame equals LIGGGHTS's."""
    name = "insert_stream_reset_timestep"
    work = tmp_path / name
    tut.run_pyliggghts(name, work)
    assert (work / "post" / "stream_70400.vtk").is_file()
    assert tut.compare(name, work) == []
