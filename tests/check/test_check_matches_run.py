"""--check and the run give one verdict per deck: the same line and message, or both accept it.

Each deck in data/ names what it expects (`# expect: OK` or `# expect: LINE: message`) and what
LIGGGHTS 3.8 does with it (`# liggghts: OK`, `ERROR`, or the start of its error message), which
the liggghts-marked test checks with the real program.
"""

from __future__ import annotations

import io
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pyliggghts.checker import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file, run_text
from pyliggghts.variables import VariableStore, evaluate_formula

DATA = Path(__file__).parent / "data"
DECKS = sorted(DATA.glob("*.in"))


def header(path: Path, key: str) -> str:
    for line in path.read_text().splitlines():
        if line.startswith(f"# {key}: "):
            return line[len(f"# {key}: "):]
    raise AssertionError(f"{path.name} has no '# {key}:' line")


def in_folder(path: Path, tmp_path: Path) -> Path:
    shutil.copy(DATA / "base.include", tmp_path)
    shutil.copy(path, tmp_path)
    return tmp_path / path.name


def check_verdict(deck: Path) -> str:
    errors = analyse(deck.name, cwd=str(deck.parent)).errors
    return "OK" if not errors else f"{errors[0].span.line}: {errors[0].message}"


def run_verdict(deck: Path) -> str:
    try:
        run_file(deck.name, cwd=str(deck.parent), log_file=None, screen=io.StringIO())
    except DeckError as exc:
        d = exc.diagnostics[0]
        return f"{d.span.line}: {d.message}"
    return "OK"


@pytest.mark.parametrize("path", DECKS, ids=lambda p: p.stem)
def test_check_and_run_agree(path, tmp_path):
    deck = in_folder(path, tmp_path)
    expected = header(path, "expect")
    assert check_verdict(deck) == expected
    before = sorted(p.name for p in tmp_path.iterdir())
    assert before == sorted(["base.include", path.name])  # --check wrote nothing
    assert run_verdict(deck) == expected


def test_the_run_makes_what_the_deck_asks_for(tmp_path):
    run_verdict(in_folder(DATA / "dump_new_folder.in", tmp_path))
    frames = (tmp_path / "new" / "deeper" / "dump.txt").read_text().count("ITEM: TIMESTEP")
    assert frames == 3  # steps 0, 5, 10
    run_verdict(in_folder(DATA / "shell.in", tmp_path))
    assert (tmp_path / "made_by_shell").is_dir()
    run_verdict(in_folder(DATA / "restart_reset_timestep.in", tmp_path))
    assert sorted(p.name for p in tmp_path.glob("r.*")) == ["r.105", "r.110"]


def test_round_is_floor_of_x_plus_half():
    store = VariableStore()
    assert [evaluate_formula(f"round({x})", store, None) for x in (2.5, -2.5, 3.5, -0.5, 2.4999)] == \
        [3.0, -2.0, 4.0, 0.0, 2.0]


def atom_values(text: str) -> list[str]:
    screen = io.StringIO()
    run_text((DATA / "base.include").read_text() + text, screen=screen)
    return [line[2:] for line in screen.getvalue().splitlines() if line.startswith("v ")]


def test_atom_values_by_id_in_equal_style_formulas():
    lines = atom_values('create_atoms 1 single 0 0.05 0.02 units box\n'
                        'variable a equal 0.1-z[1]\nvariable b equal z[2]\nvariable c equal z[9]\n'
                        'variable d equal fz[1]\nvariable e equal r[1]\nvariable g equal type[2]\n'
                        'print "v ${a} ${b} ${c} ${d} ${e} ${g}"\n')
    # atom 2 is new (radius 0.5, type 1); a missing ID reads 0 as in LIGGGHTS 3.8
    assert lines == ["0.05 0.02 0 0 0.005 1"]


@pytest.mark.parametrize("formula, message", [
    ("x[0]", "Index between variable brackets must be positive"),
    ("x[-1]", "Non digit character between brackets in variable"),
    ("x[1.5]", "Non digit character between brackets in variable"),
    ("density[1]", "Invalid atom vector in variable formula ('density[1]')"),
])
def test_atom_value_errors_are_liggghts_s(formula, message):
    with pytest.raises(DeckError) as err:
        atom_values(f'variable a equal {formula}\nprint "v ${{a}}"\n')
    assert err.value.diagnostics[0].message == message


def liggghts_output(deck: Path) -> str:
    # error->one aborts MPI before stdio is flushed: unbuffered output keeps its ERROR line
    result = subprocess.run(["stdbuf", "-o0", "-e0", "liggghts", "-in", deck.name, "-log", "none"],
                            cwd=deck.parent, capture_output=True, timeout=300, stdin=subprocess.DEVNULL)
    return (result.stdout + result.stderr).decode("utf-8", "replace")


needs_liggghts = pytest.mark.skipif(shutil.which("liggghts") is None or shutil.which("stdbuf") is None,
                                    reason="needs Debian's liggghts binary")


@pytest.mark.liggghts
@needs_liggghts
@pytest.mark.parametrize("path", DECKS, ids=lambda p: p.stem)
def test_liggghts_verdict(path, tmp_path):
    deck = in_folder(path, tmp_path)
    output = liggghts_output(deck)
    errors = [line.split(": ", 1)[1] for line in output.splitlines() if line.startswith("ERROR")]
    verdict = header(path, "liggghts")
    if verdict == "OK":
        assert errors == [] and "Loop time" in output, output[-2000:]
    elif verdict == "ERROR":
        assert errors, output[-2000:]
    else:
        assert errors and errors[0].startswith(verdict), output[-2000:]


@pytest.mark.liggghts
@needs_liggghts
def test_liggghts_computes_the_same_formula_values(tmp_path):
    text = ('create_atoms 1 single 0 0.05 0.02 units box\n'
            'variable a equal 0.1-z[1]\nvariable b equal z[2]\n'
            'variable d equal round(2.5)\nvariable e equal round(-2.5)\nvariable g equal r[1]\n'
            'print "v ${a} ${b} ${d} ${e} ${g}"\n')
    deck = tmp_path / "in.values"
    deck.write_text((DATA / "base.include").read_text() + text)
    theirs = [line[2:] for line in liggghts_output(deck).splitlines() if line.startswith("v ")]
    assert theirs == atom_values(text) == ["0.05 0.02 3 -2 0.005"]


@pytest.mark.parametrize("deck", ["in.packing", "in.conveyor", "in.hysteresis"])
def test_check_of_a_tutorial_loads_no_numba(deck):
    # templates, insertion, computes, thermo formulas: all read without the engine's modules
    folder = Path(__file__).parents[1] / "deck" / "data"
    src = Path(__file__).resolve().parents[2] / "src"
    code = ("import sys; from pyliggghts.checker import analyse; analyse(sys.argv[1]); "
            "print(sorted(m for m in sys.modules if m == 'numba' or m.startswith('pyliggghts.engine.kernels')))")
    result = subprocess.run([sys.executable, "-c", code, deck], cwd=folder, capture_output=True, text=True,
                            env={"PYTHONPATH": str(src), "PATH": "/usr/bin:/bin"}, timeout=120)
    assert result.stdout.strip() == "[]", result.stderr
