"""The LIGGGHTS tutorial decks (inputs/tutorials/, unmodified) with shortened run lengths
against the real program's last dump frame and log (reference_outputs/tutorials_<name>/):
bit-identical frames, and the bed measures (count, highest particle, centre of mass, packing
fraction) within 1 % as the floor."""

from __future__ import annotations

import importlib.util
import pathlib
import shutil

import pytest

from pyliggghts.tools.compare import compare_logs

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFS = ROOT / "reference_outputs"
_spec = importlib.util.spec_from_file_location("run_tutorials", ROOT / "scripts" / "run_tutorials.py")
tut = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tut)

# at the last committed frame, from the real program's run
EXPECTED_COUNT = {"newModels": 1800, "cohesion": 500, "packing": 338, "insert_stream": 600, "mesh_tet": 13121}


def test_tutorial_decks_are_the_shipped_ones():
    shipped = pathlib.Path("/usr/share/doc/liggghts/examples/LIGGGHTS/Tutorials_public")
    if not shipped.is_dir():
        pytest.skip("liggghts-doc not installed")
    for name, (folder, deck, _, _) in tut.DECKS.items():
        for path in (deck, *tut.EXTRA_FILES.get(name, ())):
            assert (ROOT / "inputs/tutorials" / folder / path).read_bytes() == (shipped / folder / path).read_bytes()


@pytest.mark.parametrize("name", sorted(tut.DECKS))
def test_short_tutorial_equals_liggghts(name, tmp_path):
    deck = tut.prepare(name, True, tmp_path)
    tut.run_pyliggghts(deck)
    ref = REFS / f"tutorials_{name}"
    ok, lines = tut.compare(name, tmp_path / "post", ref / "post")
    report = "\n".join(lines)
    assert ok, report
    assert "bit-identical" in lines[0], report
    (step, ref_frame), = tut.frames(ref / "post", tut.DECKS[name][3]).items()
    frame = tut.read_legacy_vtk(ref_frame)
    assert len(frame["points"]) == EXPECTED_COUNT[name]
    box = ref / "post" / f"{tut.DECKS[name][3]}boundingBox_{step}.vtk"
    assert (tmp_path / "post" / box.name).read_bytes() == box.read_bytes()
    rep = compare_logs(ref / "log.liggghts", tmp_path / "log.liggghts", rtol=2e-7)
    assert rep.ok, rep.table()


def test_bed_measures_of_a_known_frame():
    frame = tut.read_legacy_vtk(REFS / "tutorials_packing/post/packing_2800.vtk.gz")
    m = tut.bed_measures(frame, tut.DECKS["packing"][2])
    # the packing tutorial grows its bed towards a volume fraction of 0.67
    assert m["particles"] == 338
    assert 0.6 < m["packing fraction"] < 0.7
    assert m["highest top"] == pytest.approx(0.1534660704, rel=1e-9)


@pytest.mark.liggghts
@pytest.mark.parametrize("name", sorted(tut.DECKS))
def test_tutorial_references_are_current(name, tmp_path):
    if shutil.which("liggghts") is None:
        pytest.skip("liggghts not installed")
    deck = tut.prepare(name, True, tmp_path)
    tut.run_liggghts(deck)
    ref = REFS / f"tutorials_{name}" / "post"
    (step, ref_frame), = tut.frames(ref, tut.DECKS[name][3]).items()
    assert tut.read_text(tmp_path / "post" / ref_frame.name.removesuffix(".gz")) == tut.read_text(ref_frame)
