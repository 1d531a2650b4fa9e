"""The regression suite: every reference_outputs/*/case.json run through pyliggghts and compared
with the real LIGGGHTS 3.8 output committed next to it.

- `test_case_matches_reference`: runs the case's deck with pyliggghts in a scratch directory
  (`interp.interpreter.run_file`) and compares every dump of the reference (matched by step and
  atom id; VTK files and the fixes' own files, manifest "files", byte for byte) and the thermo
  table. Anything above the case tolerance (1e-12 normalised for the
  exact cases) fails, naming the case, the options it exercises and the first step/column.
  A 2.x-syntax deck (manifest field "reference") is compared with the 3.x case it names.
- `test_reference_is_current` (marked `liggghts`, skipped without the binary): re-runs the real
  program and checks the committed dumps are bit-identical and the thermo tables equal.
- the manifest tests check the committed references themselves and need neither program.
"""

from __future__ import annotations

import io
import json
import pathlib
import shutil
import subprocess
import sys

import pytest

from pyliggghts.io.dump import DumpFormatError
from pyliggghts.tools.compare import compare_dumps, compare_logs, is_vtk_file, same_vtk_bytes

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFS = ROOT / "reference_outputs"
MANIFESTS = sorted(REFS.glob("*/case.json"))
LOG_RTOL = 2e-7   # thermo values are printed with 8 significant digits


def load(path: pathlib.Path) -> dict:
    return json.loads(path.read_text())


CASES = [load(p) for p in MANIFESTS]
IDS = [c["case"] for c in CASES]


def reference_of(case: dict) -> tuple[pathlib.Path, dict]:
    """Folder and manifest of the LIGGGHTS output this case must reproduce."""
    name = case.get("reference") or case["case"]
    return REFS / name, load(REFS / name / "case.json")


def same_text_bytes(ref: pathlib.Path, ours: pathlib.Path) -> bool:
    """A single dump file (gzipped or not in the references) equal to ours byte for byte."""
    import gzip

    if "*" in ref.name or not ref.exists():
        return False
    data = gzip.decompress(ref.read_bytes()) if ref.suffix == ".gz" else ref.read_bytes()
    return data == ours.read_bytes()


def scratch_copy(case: dict, tmp_path: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path]:
    deck = ROOT / case["deck"]
    work = tmp_path / case["case"]
    shutil.copytree(deck.parent, work)
    return work, work / deck.name


# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_case_matches_reference(case, tmp_path):
    from pyliggghts.deck.errors import DeckError
    from pyliggghts.interp.interpreter import run_file

    ref_dir, ref = reference_of(case)
    tol = float(ref["tolerance"])
    work, deck = scratch_copy(case, tmp_path)
    what = f"case {case['case']} ({case['exercises']})"
    try:
        run_file(deck.name, cwd=str(work), log_file=str(work / "log.liggghts"), screen=io.StringIO())
    except DeckError as exc:
        pytest.fail(f"{what}: pyliggghts rejected the deck:\n{exc}")

    problems = []
    for name in ref["dumps"]:
        ours = work / name.removesuffix(".gz")
        if not ours.exists():
            problems.append(f"dump {ours.name} was not written")
            continue
        if is_vtk_file(name):  # VTK files: byte for byte
            if not same_vtk_bytes(ref_dir / name, ours):
                problems.append(f"VTK file {ours.name} differs from LIGGGHTS 3.8's bytes")
            continue
        if same_text_bytes(ref_dir / name, ours):  # identical: within any tolerance (xyz, element columns)
            continue
        try:
            rep = compare_dumps(ref_dir / name, ours, rtol=tol, atol=0.0)
        except DumpFormatError as exc:  # not a dump of numbers (xyz, element names): its bytes differ
            problems.append(f"dump {ours.name} differs from LIGGGHTS 3.8's bytes ({exc})")
            continue
        if not rep.ok:
            problems.append(f"dump {ours.name} differs from LIGGGHTS 3.8 above {tol:g}:\n" + rep.table())
    for name in ref.get("files", []):  # the fixes' own files (ave/*, print): byte for byte
        ours = work / name
        if not ours.exists():
            problems.append(f"fix output file {name} was not written")
        elif ours.read_bytes() != (ref_dir / name).read_bytes():
            problems.append(f"fix output file {name} differs from LIGGGHTS 3.8's bytes")
    log = work / "log.liggghts"
    if log.exists():
        rep = compare_logs(ref_dir / ref["log"], log, rtol=max(tol, LOG_RTOL))
        if not rep.ok:
            problems.append("thermo table differs:\n" + rep.table())
    else:
        problems.append("log.liggghts was not written")
    assert not problems, what + "\n" + "\n\n".join(problems)


# ---------------------------------------------------------------------------------------------

@pytest.mark.liggghts
@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_reference_is_current(case, tmp_path):
    binary = shutil.which("liggghts")
    if binary is None:
        pytest.skip("liggghts not installed (apt-get install liggghts)")
    work, deck = scratch_copy(case, tmp_path)
    proc = subprocess.run([binary, "-in", deck.name], cwd=work, capture_output=True, text=True,
                          errors="replace", timeout=600)
    log_text = (work / "log.liggghts").read_text(errors="replace")
    if case.get("reference"):
        assert case["liggghts_error"] in log_text + proc.stdout, "a 2.x deck must be rejected by 3.8"
        return
    assert proc.returncode == 0, f"liggghts failed on {case['deck']}:\n{proc.stdout[-2000:]}"
    assert log_text.splitlines()[0] == case["liggghts_version"]
    ref_dir = REFS / case["case"]
    for name in case["dumps"]:
        if is_vtk_file(name):
            assert same_vtk_bytes(ref_dir / name, work / name.removesuffix(".gz")), f"{case['case']}: {name} is stale"
            continue
        if same_text_bytes(ref_dir / name, work / name.removesuffix(".gz")):
            continue
        rep = compare_dumps(ref_dir / name, work / name.removesuffix(".gz"), rtol=0.0, atol=0.0)
        assert rep.ok, f"{case['case']}: committed {name} is stale; run scripts/make_references.py\n" + rep.table()
    for name in case.get("files", []):
        assert (work / name).read_bytes() == (ref_dir / name).read_bytes(), f"{case['case']}: {name} is stale"
    assert compare_logs(ref_dir / case["log"], work / "log.liggghts", rtol=0.0).ok


# ---------------------------------------------------------------------------------------------
# the committed references themselves

def test_there_are_enough_cases_in_both_syntaxes():
    three = [c for c in CASES if c["syntax"] == "3.x"]
    two = [c for c in CASES if c["syntax"] == "2.x"]
    assert len(three) >= 25 and len(two) >= 8
    assert any(c["case"].startswith("many_") for c in three)


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_manifest_is_complete(case):
    assert (ROOT / case["deck"]).is_file()
    assert case["steps"] == sum(case["runs"]) and case["steps"] >= 2000
    assert case["liggghts_version"].startswith("LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0")
    assert 0 <= case["tolerance"] <= 1e-6
    if case["syntax"] == "2.x":
        ref_dir, ref = reference_of(case)
        assert ref["syntax"] == "3.x" and ref["runs"] == case["runs"]
        assert case["liggghts_error"].startswith("ERROR:")
    else:
        assert case["dumps"], "a 3.x case must have at least one dump"
        for name in case["dumps"]:
            assert (REFS / case["case"] / name).is_file()
        log = (REFS / case["case"] / "log.liggghts").read_text(errors="replace")
        assert "ERROR" not in log and "Loop time of" in log


def test_reference_outputs_stay_small():
    total = sum(f.stat().st_size for f in REFS.rglob("*") if f.is_file())
    assert total < 20e6
    big = [f for f in REFS.rglob("dump.*") if f.suffix != ".gz" and f.stat().st_size > 250_000]
    assert not big, f"gzip these: {big}"


def test_committed_decks_are_what_make_decks_writes(tmp_path):
    """The decks scripts/make_decks.py generates must not drift from inputs/. Data files are only
    checked to exist: numpy does not promise the same random stream across versions. Decks it does
    not write (the mesh decks with their STL files, the tutorials) are written by hand and are
    their own source."""
    subprocess.run([sys.executable, str(ROOT / "scripts" / "make_decks.py"), "--out", str(tmp_path)],
                   check=True, capture_output=True)
    everything = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file())
    meshes = [p for p in everything if p.suffix == ".stl"]
    assert all((tmp_path / p).read_bytes() == (ROOT / "inputs" / p).read_bytes() for p in meshes)
    written = [p for p in everything if p.suffix != ".stl"]
    assert all(p.name.startswith(("in.", "data.")) for p in written)
    missing = [str(p) for p in written if not (ROOT / "inputs" / p).is_file()]
    assert not missing, f"make_decks.py writes decks that are not committed: {missing}"
    stale = [str(p) for p in written if p.name.startswith("in.")
             and (tmp_path / p).read_bytes() != (ROOT / "inputs" / p).read_bytes()]
    assert not stale, f"regenerate with scripts/make_decks.py: {stale}"


def test_every_deck_has_a_reference_and_the_other_way_round():
    decks = {p.parent.name for p in (ROOT / "inputs").glob("*/in.*")}
    assert decks == {c["case"] for c in CASES}
