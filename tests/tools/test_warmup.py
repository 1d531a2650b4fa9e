"""`pyliggghts warmup`: the built-in decks pass --check and run; the report says what compiled."""

from __future__ import annotations

import re

import pytest

from pyliggghts.checker import check
from pyliggghts.tools import warmup
from pyliggghts.tools.cli import main


@pytest.mark.parametrize("name", sorted(warmup.DECKS))
def test_each_warmup_deck_passes_check(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # deck files are read from the working folder, as in LIGGGHTS
    (tmp_path / "plate.stl").write_text(warmup._PLATE_STL)
    deck = tmp_path / f"in.{name}"
    deck.write_text(warmup.DECKS[name][1])
    assert [d for d in check(str(deck)) if d.severity == "error"] == []


def test_warmup_lists_and_runs_a_deck(capsys):
    assert main(["warmup", "--list"]) == 0
    listed = capsys.readouterr().out.split("\n")
    assert [line.split()[0] for line in listed if line] == list(warmup.DECKS)
    assert main(["warmup", "hertz"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"warmup hertz: (compiled in [\d.]+ s \([\d.]+ s in all\)|already cached \([\d.]+ s\))\n", out)


def test_warmup_refuses_an_unknown_deck(capsys):
    with pytest.raises(SystemExit) as exc:  # argparse's usage error
        main(["warmup", "nosuch"])
    assert exc.value.code == 2
    assert "unknown deck 'nosuch'" in capsys.readouterr().err
