"""Every name of LIGGGHTS 3.8's manual index (tests/interp/data/liggghts_index.txt, written by
scripts/extract_command_index.py) is either accepted by pyliggghts or refused as "not supported
yet" (with the alternative vocabulary.ALTERNATIVES names); none is ever "unknown".

Each name is tried as the one line a deck would use it in, after a small granular setup, in a
dry run (no numba, nothing written). Accepted means the name reached its handler: the line
ran, or failed on its arguments, never on the name.
"""

from __future__ import annotations

import io
import pathlib

import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import Interpreter
from pyliggghts.interp.vocabulary import ALTERNATIVES

INDEX = pathlib.Path(__file__).parent / "data" / "liggghts_index.txt"
ENTRIES = [tuple(line.split(" ", 1)) for line in INDEX.read_text().splitlines() if line.strip()]

SETUP = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block 0 1 0 1 0 1 units box
create_box 2 box
"""

# the deck line that uses a name of each kind, and where its verdict comes from
LINES = {
    "command": "{name}",
    "fix": "fix probe all {name}",
    "compute": "compute probe all {name}",
    "dump": "dump probe all {name} 10 probe.out",
    "region": "region probe {name}",
    "pair_style": "pair_style {name}",
    "bond_style": "bond_style {name}",
}


def verdict(kind: str, name: str) -> str:
    """'' when the line ran, else its error message (all diagnostics joined)."""
    sim = Interpreter(log_file=None, screen=io.StringIO(), echo="none", dry_run=True)
    text = f"atom_style {name}\n" if kind == "atom_style" else SETUP + LINES[kind].format(name=name) + "\n"
    try:
        sim.commands(text)
    except DeckError as exc:
        return " | ".join(d.message for d in exc.diagnostics)
    finally:
        sim.close()
    return ""


def refused_name(kind: str, name: str, message: str) -> bool:
    """Whether `message` refuses the name itself (not the arguments after it)."""
    if kind == "command":
        return message.startswith(("unknown command", f"not supported yet: {name}"))
    words = {"atom_style": "atom style", "pair_style": "pair style"}.get(kind, kind)
    return message.startswith((f"unknown {words}", f"not supported yet: {words} {name}",
                               f"not supported yet: {kind}"))


@pytest.mark.parametrize("kind,name", ENTRIES, ids=[f"{k}:{n}" for k, n in ENTRIES])
def test_every_name_of_the_manual_index_is_accepted_or_not_supported_yet(kind, name):
    message = verdict(kind, name)
    if not refused_name(kind, name, message):
        return  # accepted: the line ran or its handler judged the arguments
    assert message.startswith("not supported yet"), message
    what = name if kind == "command" else f"{kind.replace('_', ' ')} {name}"
    alternative = ALTERNATIVES.get(what)
    if alternative is not None:
        assert f"use {alternative}" in message, message


def test_the_index_is_the_manuals(tmp_path):
    """The committed list is what the extraction script reads from the installed manual."""
    import importlib.util

    doc = pathlib.Path("/usr/share/doc/liggghts/doc")
    if not (doc / "Section_commands.txt.gz").exists() and not (doc / "Section_commands.txt").exists():
        pytest.skip("LIGGGHTS 3.8's manual is not installed")
    script = pathlib.Path(__file__).parents[2] / "scripts" / "extract_command_index.py"
    spec = importlib.util.spec_from_file_location("extract_command_index", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    entries = module.index_entries(doc)
    assert [f"{k} {n}" for k, n in entries] == INDEX.read_text().splitlines()
    assert len(entries) > 200 and ("fix", "wall/gran") in entries and ("command", "run") in entries
