"""Property-based fuzzing (hypothesis): random mutations of the inputs/ decks and generated
command lines. `--check` and a run (in-process, runs capped at 30 steps) never raise anything
but a DeckError/RunError, every dump frame written is whole and the log ends with a whole line.
Bounded for CI: derandomized, a fixed number of examples, no deadline."""

import io
import tempfile
from pathlib import Path

import pytest

pytest.importorskip("hypothesis")  # in the [test] extras

from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from pyliggghts.checker import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.engine.errors import RunError
from pyliggghts.interp.interpreter import Interpreter, run_file

from .hostile import DECKS, assert_clean_exit, assert_outputs_whole, cap_runs, deck_text, main

HOSTILE = ["1e", "nan", "inf", "-inf", "-0", "0", "-1", "1e-300", "1e300", "'", '"', '"""', "&", "$", "${x}",
           "$(1/0)", "$(v_nope)", "#", "all", "yes", "no", "SELF", "*", "1*2", "*0", "2*", "v_x", "c_none[3]",
           "units", "run", "\t", "é", "region", "zplane", "peratomtypepair", "-1e-308", "9" * 30]
COMMANDS = ["units", "atom_style", "boundary", "region", "create_box", "create_atoms", "set", "group",
            "velocity", "timestep", "neighbor", "neigh_modify", "fix", "unfix", "compute", "thermo",
            "thermo_style", "thermo_modify", "dump", "dump_modify", "undump", "run", "variable", "next",
            "jump", "label", "if", "print", "include", "pair_style", "pair_coeff", "communicate", "newton",
            "read_data", "write_data", "clear", "soft_particles", "hard_particles", "reset_timestep"]
TEXTS = {name: deck_text(name) for name in DECKS}

word = st.one_of(st.sampled_from(HOSTILE), st.from_regex(r"[a-z_/]{1,12}", fullmatch=True),
                 st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers(-10, 10**6).map(str))
command = st.builds(lambda name, args: " ".join([name, *args]), st.sampled_from(COMMANDS),
                    st.lists(word, max_size=8))


@st.composite
def mutated_deck(draw):
    lines = TEXTS[draw(st.sampled_from(DECKS))].splitlines()
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "duplicate", "swap", "word", "insert", "truncate"]))
        k = draw(st.integers(0, len(lines) - 1)) if lines else 0
        if not lines:
            lines.append(draw(command))
        elif kind == "delete":
            del lines[k]
        elif kind == "duplicate":
            lines.insert(k, lines[k])
        elif kind == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[k], lines[j] = lines[j], lines[k]
        elif kind == "word":
            words = lines[k].split() or [""]
            words[draw(st.integers(0, len(words) - 1))] = draw(word)
            lines[k] = " ".join(words)
        elif kind == "insert":
            lines.insert(k, draw(command))
        else:
            text = "\n".join(lines)
            lines = text[: draw(st.integers(0, len(text)))].splitlines()
    return cap_runs("\n".join(lines) + draw(st.sampled_from(["\n", ""])))


# no explain phase: a failure is reported with its shrunk deck, without minutes of tracing
PHASES = [Phase.explicit, Phase.generate, Phase.shrink]
FUZZ = settings(max_examples=500, deadline=None, derandomize=True, database=None, phases=PHASES,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@FUZZ
@given(mutated_deck())
def test_mutated_decks_never_crash_and_leave_whole_outputs(text):
    saved, Interpreter.max_jumps = Interpreter.max_jumps, 20
    try:
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "in.fuzz"
            path.write_text(text)
            report = analyse(str(path))  # --check: diagnostics only, never an exception
            assert all(d.span is None or d.span.line >= 1 for d in report.diagnostics)
            try:
                run_file("in.fuzz", cwd=folder, screen=io.StringIO(), log_file="log.liggghts")
            except (DeckError, RunError) as exc:
                diag = exc.diagnostics[0] if getattr(exc, "diagnostics", None) else None
                assert diag is None or diag.span is None or diag.span.line >= 1
                assert (Path(folder) / "log.liggghts").read_text().splitlines()[-1].startswith("ERROR: ")
            assert_outputs_whole(Path(folder))
    finally:
        Interpreter.max_jumps = saved


@settings(max_examples=300, deadline=None, derandomize=True, database=None, phases=PHASES,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(command, min_size=1, max_size=6))
def test_generated_commands_after_a_valid_head_never_crash(commands):
    head = TEXTS["hertz_e1"].split("run ")[0]
    text = cap_runs(head + "\n".join(commands) + "\nrun 5\n")
    saved, Interpreter.max_jumps = Interpreter.max_jumps, 20
    try:
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "in.gen"
            path.write_text(text)
            analyse(str(path))
            try:
                run_file("in.gen", cwd=folder, screen=io.StringIO(), log_file="log.liggghts")
            except (DeckError, RunError):
                pass
            assert_outputs_whole(Path(folder))
    finally:
        Interpreter.max_jumps = saved


@pytest.mark.parametrize("name", DECKS[:3])
def test_cli_subprocess_style_exit_codes_on_a_broken_deck(tmp_path, monkeypatch, name):
    """The CLI front door on a deck with one broken word: exit 2 and a located message."""
    text = TEXTS[name].replace("pair_coeff * *", "pair_coeff * * 1e")
    (tmp_path / "in.deck").write_text(text)
    monkeypatch.chdir(tmp_path)
    for mode in (["--check", "in.deck"], ["-in", "in.deck", "-screen", "none"]):
        rc, out, err = main(mode)
        assert rc == 2 and err.startswith("in.deck:")
        assert_clean_exit(rc, err)
