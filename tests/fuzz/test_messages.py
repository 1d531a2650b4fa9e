"""Error messages name only what would run: "did you mean" suggests supported names only, a
LIGGGHTS 3.8 feature pyliggghts lacks names the pyliggghts alternative where there is one, and
an undefined ${name} says how to define it, in the deck or with -var."""

from __future__ import annotations

import pytest

from fuzz.hostile import main

BOX = "atom_style granular\nregion reg block -1 1 -1 1 -1 1 units box\ncreate_box 1 reg\n"


def _error(tmp_path, monkeypatch, line: str) -> str:
    (tmp_path / "in.m").write_text(BOX + line + "\n")
    monkeypatch.chdir(tmp_path)
    rc, out, err = main(["-in", "in.m", "-log", "none"])
    assert rc == 2
    return err


@pytest.mark.parametrize("line, message", [
    ("fix p all pour 1", "not supported yet: fix pour (use fix insert/pack, insert/rate/region or insert/stream)"),
    ("fix n all nve", "not supported yet: fix nve (use fix nve/sphere)"),
    ("compute e all erotate", "not supported yet: compute erotate (use compute erotate/sphere)"),
    ("dump d all atom 1 f", "not supported yet: dump atom: the LIGGGHTS 3.8 manual lists it, but the 3.8.0 program "
                            "has none either (use dump custom with id type xs ys zs"),
    ("region r cone z 0 0 1 2 0 1", "not supported yet: region cone (use region cylinder or a mesh/tet region)"),
    ("fix a all ave/correlate 1 1 1 c_x", "not supported yet: fix ave/correlate\n"),  # no alternative: none named
])
def test_not_supported_names_the_alternative(tmp_path, monkeypatch, line, message):
    assert message in _error(tmp_path, monkeypatch, line)


@pytest.mark.parametrize("line, suggestion", [
    ("fix n all nve/sphrre", "did you mean 'nve/sphere'?"),
    ("minimise", None),  # minimize is a 3.8 command pyliggghts lacks: not suggested
    ("fix n all nvee", None),  # nve is unsupported: not suggested
    ("compute e all erotate/spher", "did you mean 'erotate/sphere'?"),
    ("dump d all atom/vkt 1 f", "did you mean 'custom/vtm'?"),  # not atom/vtk, which is unsupported
    ("region r wedgee 0 0 1", None),
])
def test_did_you_mean_suggests_only_supported_names(tmp_path, monkeypatch, line, suggestion):
    err = _error(tmp_path, monkeypatch, line)
    if suggestion is None:
        assert "did you mean" not in err
    else:
        assert suggestion in err


def test_undefined_variable_mentions_minus_var(tmp_path, monkeypatch):
    err = _error(tmp_path, monkeypatch, 'print "${nope}"')
    assert "undefined variable 'nope'" in err and "-var nope VALUE" in err
