"""Mutated decks never crash the checker: every problem is a Diagnostic, never a traceback."""

import random
from pathlib import Path

from deck_helpers import BASE_DECK
from pyliggghts.checker import analyse

WORDS = ["", "1e", "nan", "-1", "0", "3", "*", "model", "hertz", "type", "zplane", "&", "#", '"', "'", "$",
         "${x}", "$(1/0)", "peratomtypepair", "primitive", "off", "on", "gran", "run", "fix", "1e400", "2.5"]


def mutate(text: str, rng: random.Random) -> str:
    lines = text.splitlines()
    for _ in range(rng.randint(1, 4)):
        i = rng.randrange(len(lines))
        words = lines[i].split(" ")
        j = rng.randrange(len(words))
        op = rng.random()
        if op < 0.4:
            words[j] = rng.choice(WORDS)
        elif op < 0.7:
            del words[j]
        else:
            words.insert(j, rng.choice(WORDS))
        lines[i] = " ".join(words)
    return "\n".join(lines) + "\n"


def test_mutated_decks_give_diagnostics_not_exceptions():
    decks = [BASE_DECK] + [p.read_text() for p in sorted((Path(__file__).parent / "data").glob("in.*"))]
    rng = random.Random(20261213)
    broken = 0
    for _ in range(300):
        report = analyse("in.fuzz", text=mutate(rng.choice(decks), rng))
        broken += not report.ok
        for d in report.diagnostics:
            assert d.span is None or d.span.line >= 1
    assert broken > 100  # the mutations do break decks, and each break was reported
