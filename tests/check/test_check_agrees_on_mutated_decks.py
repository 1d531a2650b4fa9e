"""On decks broken at random (a line deleted, duplicated, swapped, a word replaced, a command
inserted), --check's first error is the run's error: same line, same message; a deck --check
accepts gets through every run's setup. Seeded, so the decks are the same on every run."""

from __future__ import annotations

import io
import random
import re
from pathlib import Path

import pytest

from pyliggghts.checker import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file

INPUTS = Path(__file__).resolve().parents[2] / "inputs"
DECKS = ["hertz_e1", "wall_hertz", "hooke_history", "freeze", "two_runs_pre_no", "three_particles_wall"]
WORDS = ["1e", "nan", "-1", "0", "'", "$", "${x}", "$(1/0)", "v_x", "c_none[3]", "SELF", "*", "2*", "all",
         "zplane", "peratomtypepair", "z[1]", "fz[9]", "round(2.5)", "units", "run", "-0", "1e300"]
COMMANDS = ["units", "region", "create_box", "create_atoms", "set", "timestep", "neighbor", "neigh_modify",
            "fix", "unfix", "compute", "thermo_style", "dump", "run", "variable", "jump", "if", "print",
            "pair_style", "pair_coeff", "communicate", "newton", "read_data", "clear", "comm_modify",
            "reset_timestep", "restart", "shell"]


class _NoSteps:
    """The engine replaced by one that runs nothing: only the setup is compared."""

    loop_time = 0.0


def _no_engine(system, nsteps, pre=True, on_step=None):
    return _NoSteps()


def mutated(rng: random.Random) -> str:
    text = next((INPUTS / rng.choice(DECKS)).glob("in.*")).read_text()
    lines = re.sub(r"(?m)^(\s*run\s+)\d+", r"\g<1>10", text).splitlines()
    for _ in range(rng.randint(1, 2)):
        k = rng.randrange(len(lines))
        kind = rng.choice(["delete", "duplicate", "swap", "word", "insert"])
        if kind == "delete":
            del lines[k]
        elif kind == "duplicate":
            lines.insert(k, lines[k])
        elif kind == "swap":
            j = rng.randrange(len(lines))
            lines[k], lines[j] = lines[j], lines[k]
        elif kind == "word":
            words = lines[k].split() or [""]
            words[rng.randrange(len(words))] = rng.choice(WORDS)
            lines[k] = " ".join(words)
        else:
            lines.insert(k, " ".join([rng.choice(COMMANDS)] + rng.choices(WORDS, k=rng.randint(0, 4))))
    return "\n".join(lines) + "\n"


def verdicts(text: str, folder: Path) -> tuple[str, str]:
    deck = folder / "in.mutated"
    deck.write_text(text)
    errors = analyse(deck, cwd=str(folder)).errors
    check = "OK" if not errors else f"{errors[0].span.line}: {errors[0].message}"
    try:
        run_file(deck, cwd=str(folder), log_file=None, screen=io.StringIO(), engine_run=_no_engine)
        run = "OK"
    except DeckError as exc:
        d = exc.diagnostics[0]
        run = f"{d.span.line if d.span else '-'}: {d.message}"
    return check, run


@pytest.mark.parametrize("seed", range(8))
def test_check_and_run_agree_on_broken_decks(seed, tmp_path):
    rng = random.Random(seed)
    failed = 0
    for k in range(25):
        text = mutated(rng)
        folder = tmp_path / str(k)
        folder.mkdir()
        check, run = verdicts(text, folder)
        assert check == run, text
        failed += check != "OK"
    assert failed >= 3  # the mutations do break decks
