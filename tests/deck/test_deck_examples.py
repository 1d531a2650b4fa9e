"""`pyliggghts --check` on the LIGGGHTS example decks: exit 0, or only clean
"not supported yet" errors, never a traceback."""

from __future__ import annotations

import gzip
import io
import os
import shutil
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

from pyliggghts.tools.cli import main
from pyliggghts.checker import analyse

DATA = Path(__file__).parent / "data"
EXAMPLES = Path("/usr/share/doc/liggghts/examples")

# errors LIGGGHTS 3.8 itself gives for these lines (checked with the Debian binary:
# "Invalid fix style"), so reporting them is right
REJECTED_BY_LIGGGHTS = (
    "unknown fix style 'couple/pascal'",   # needs the ParScale coupling library
    "unknown fix style 'nve/superquadric'",  # superquadric package not in the Debian build
    "Fix particletemplate/sphere (id pts1): invalid radius random style",  # 3.8 has only 'constant'
    "Fix particletemplate/sphere (id pts2): invalid radius random style",
    "Cannot open restart file",  # a deck continuing the restart file of another one: run that first
    "Could not create 3d grid of processors",  # a deck for `mpirun -np 2` run on one process
)
# variables a deck documents as required on the command line
DECK_VARIABLES = {"in.particle_particle": {"blockiness1": ["2"], "blockiness2": ["2"], "angle": ["0"]}}


def example_decks() -> list[Path]:
    if not EXAMPLES.is_dir():
        return []
    decks = [p for p in EXAMPLES.rglob("in.*") if p.is_file()]
    # ParScale's pascal/in.pascal files are ParScale inputs, not LIGGGHTS decks
    return sorted(p for p in decks if p.parent.name != "pascal")


def run_check(path: Path, variables=None) -> tuple[int, str, str]:
    argv = ["--check", path.name]
    for name, values in (variables or {}).items():
        argv += ["-var", name, *values]
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(path.parent)
    try:
        with redirect_stdout(out), redirect_stderr(err):
            code = main(argv)
    finally:
        os.chdir(cwd)
    return code, out.getvalue(), err.getvalue()


def assert_clean(path: Path) -> None:
    if path.suffix == ".gz":
        text = gzip.decompress(path.read_bytes()).decode()
        report = analyse(path, DECK_VARIABLES.get(path.name), text=text, cwd=str(path.parent))
        errors = report.errors
        code = 0 if report.ok else 2
        stderr = "\n".join(d.render() for d in errors)
    else:
        code, _, stderr = run_check(path, DECK_VARIABLES.get(path.name))
        errors = analyse(path, DECK_VARIABLES.get(path.name), cwd=str(path.parent)).errors if code else []
    assert "Traceback" not in stderr
    assert code in (0, 2)
    for d in errors:
        assert d.message.startswith("not supported yet: ") or d.message.startswith(REJECTED_BY_LIGGGHTS), \
            d.render()


@pytest.mark.parametrize("path", sorted(DATA.glob("in.*")), ids=lambda p: p.name)
def test_committed_example_decks_check_cleanly(path):
    assert_clean(path)


@pytest.mark.skipif(not EXAMPLES.is_dir(), reason="Debian's liggghts-doc examples are not installed")
@pytest.mark.parametrize("path", example_decks(), ids=lambda p: str(p.relative_to(EXAMPLES)))
def test_installed_example_decks_check_cleanly(path):
    assert_clean(path)


def test_packing_tutorial_summary_reports_models_materials_and_rayleigh_fraction():
    code, out, err = run_check(DATA / "in.packing")
    assert (code, err) == (0, "")
    lines = out.splitlines()
    assert lines[0] == "in.packing: OK"
    assert "  pair_style gran: model hertz tangential history" in lines
    assert "  fix zwalls2 wall/gran (zplane 0.15, wall type 1): model hertz tangential history" in lines
    assert any(line.split() == ["youngsModulus", "5e+06"] for line in lines)
    # r = 5 mm, rho = 2500, Y = 5e6, nu = 0.45: G = Y/2.9, t_R = pi r sqrt(rho/G)/(0.1631 nu + 0.8766)
    assert lines[-1] == ("  time step 1e-05 s = 1.59 % of the Rayleigh time 0.0006296 s of the smallest "
                         "particle (r = 0.005, density 2500, type 1)")


def test_old_models_deck_maps_positional_pair_style_and_rejects_only_unsupported_parts():
    report = analyse(DATA / "in.oldModels")
    assert [(d.line, d.message) for d in report.errors] == [
        (25, "not supported yet: LAMMPS-style positional coefficients in fix wall/gran"),
        (26, "not supported yet: LAMMPS-style positional coefficients in fix wall/gran"),
        (31, "not supported yet: fix pour (use fix insert/pack, insert/rate/region or insert/stream)"),
    ]


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs Debian's liggghts binary")
def test_liggghts_also_rejects_the_fix_styles_we_call_unknown(tmp_path):
    import subprocess

    for style in ("couple/pascal", "nve/superquadric"):
        deck = tmp_path / "in.t"
        deck.write_text(f"units si\nregion r block 0 1 0 1 0 1\ncreate_box 1 r\nfix a all {style}\n")
        result = subprocess.run(["liggghts", "-in", "in.t", "-log", "none"], cwd=tmp_path,
                                capture_output=True, timeout=300)
        output = (result.stdout + result.stderr).decode("utf-8", "replace")  # 3.8 may print stray bytes
        assert f'Invalid fix style: "{style}"' in output


INPUTS = Path(__file__).resolve().parents[2] / "inputs"


# decks that read a restart file another deck writes: LIGGGHTS's own file, kept with the
# tutorial's references, is put where the deck reads it
RESTART_INPUTS = {"tutorials/insert_stream/in.insert_stream_reset_timestep": ("post/liggghts.restart",
                                                      "tutorials_insert_stream_reset_timestep/liggghts.restart.gz")}


@pytest.mark.skipif(not INPUTS.is_dir(), reason="no inputs/ folder")
def test_every_project_input_deck_is_valid(tmp_path):
    decks = sorted(INPUTS.rglob("in.*"))
    assert decks
    for path in decks:
        if path.relative_to(INPUTS).as_posix() in RESTART_INPUTS:
            target, ref = RESTART_INPUTS[path.relative_to(INPUTS).as_posix()]
            copy = tmp_path / path.parent.name
            shutil.copytree(path.parent, copy)
            (copy / target).parent.mkdir(parents=True, exist_ok=True)
            (copy / target).write_bytes(gzip.decompress((INPUTS.parent / "reference_outputs" / ref).read_bytes()))
            path = copy / path.name
        report = analyse(path, cwd=str(path.parent))  # run where the deck is, as its data files are
        assert report.ok, "\n".join(d.render() for d in report.errors)
        assert report.runs >= 1 and report.summary, path
