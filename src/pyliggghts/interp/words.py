"""Shared pieces of the command handlers: the `HANDLERS` table, its `handler` decorator and
the word parsers that turn a bad word into a DeckError pointing at it.
"""

from __future__ import annotations

import math

from typing import Callable

from pyliggghts.deck.commands import Command, Word
from pyliggghts.deck.errors import DeckError, did_you_mean
from pyliggghts.variables import VariableError


HANDLERS: dict[str, Callable] = {}  # command name → handler(sim, cmd)

# per unit system: default timestep and neighbour skin (LAMMPS update.cpp, neighbor.cpp)
DEFAULT_DT = {"si": 1e-8, "cgs": 1e-8, "lj": 0.005, "real": 1.0, "metal": 0.001, "micro": 2.0, "nano": 0.00045}
DEFAULT_SKIN = {"si": 0.001, "cgs": 0.1, "lj": 0.3, "real": 2.0, "metal": 2.0, "micro": 0.1, "nano": 0.1}


def handler(*names: str):
    def register(fn):
        for name in names:
            HANDLERS[name] = fn
        return fn
    return register


# ---- word helpers ---------------------------------------------------------------------


def _need(cmd: Command, count: int, usage: str) -> None:
    if len(cmd.args) < count:
        where = cmd.args[-1].span if cmd.args else cmd.span
        raise DeckError.at(where, f"{cmd.name}: expected {usage}")


def _word(cmd: Command, k: int, usage: str) -> Word:
    _need(cmd, k + 1, usage)
    return cmd.args[k]


def _float(sim, word: Word, what: str) -> float:
    text = word.text
    if text.startswith("v_"):
        try:
            return float(sim.variables.evaluate(text[2:], sim))
        except VariableError as exc:
            raise DeckError.at(word.span, str(exc)) from None
    try:
        value = float(text)
    except ValueError:
        raise DeckError.at(word.span, f"{what} must be a number, not '{text}'") from None
    if not math.isfinite(value) and not text.strip(_FLOAT_CHARS) == "":
        # 3.8 reads numbers from digits, signs, '.' and exponents only: nan and inf are refused
        raise DeckError.at(word.span, f"Expected floating point parameter in input script or data file: "
                                      f"{what} must be a finite number, not '{text}'")
    return value


_FLOAT_CHARS = "0123456789+-.eE"


def _int(word: Word, what: str) -> int:
    try:
        return int(word.text)
    except ValueError:
        raise DeckError.at(word.span, f"{what} must be an integer, not '{word.text}'") from None


def _yes_no(word: Word, what: str) -> bool:
    if word.text in ("yes", "on"):
        return True
    if word.text in ("no", "off"):
        return False
    raise DeckError.at(word.span, f"{what} must be yes or no, not '{word.text}'")


def _choice(word: Word, choices, what: str) -> str:
    if word.text not in choices:
        raise DeckError.at(word.span, f"unknown {what} '{word.text}'{did_you_mean(word.text, choices)} "
                                      f"(choices: {', '.join(choices)})")
    return word.text


def _box(sim, cmd: Command):
    if sim.system.domain is None:
        raise DeckError.at(cmd.span, f"{cmd.name.capitalize()} command before simulation box is defined",
                           "define the box first with create_box, read_data or read_restart")
    return sim.system.domain


def _group(sim, word: Word) -> str:
    if word.text not in sim.system.groups:
        raise DeckError.at(word.span, f"could not find group ID '{word.text}'"
                                      f"{did_you_mean(word.text, sim.system.groups)}")
    return word.text


def _type_range(word: Word, n_types: int) -> tuple[int, int]:
    """'2', '*', '2*', '*3', '1*4' → 1-based inclusive bounds."""
    text = word.text
    try:
        if "*" not in text:
            lo = hi = int(text)
        else:
            a, b = text.split("*", 1)
            lo = int(a) if a else 1
            hi = int(b) if b else n_types
    except ValueError:
        raise DeckError.at(word.span, f"invalid type range '{text}'") from None
    return lo, hi
