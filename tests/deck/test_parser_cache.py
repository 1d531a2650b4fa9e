"""The deck parser's tables stored in the user cache folder: built once, then read back."""

from __future__ import annotations

import lark

from pyliggghts import user_cache
from pyliggghts.deck import parser as P

LINES = ["pair_style gran model hertz tangential history", "fix m1 all property/global youngsModulus peratomtype 5.e6",
         "region reg block -0.05 0.05 -0.05 0.05 0. 0.15 units box", "variable v equal 3*${x}+1"]


def _tokens(tree):
    return [(t.type, str(t), t.line, t.column, t.end_column, t.start_pos)
            for t in tree.scan_values(lambda v: isinstance(v, lark.Token))]


def test_a_stored_parser_parses_as_a_fresh_one(tmp_path):
    text = P.grammar_text()
    fresh = P.build_parser(text, None)
    assert list(tmp_path.iterdir()) == []
    P.build_parser(text, tmp_path)
    (stored,) = tmp_path.iterdir()
    assert stored.name == f"lark-{P.parser_key(text)}.pickle"
    loaded = P.build_parser(text, tmp_path)
    for line in LINES:
        a, b = fresh.parse(line), loaded.parse(line)
        assert a == b and _tokens(a) == _tokens(b)
        assert (a.meta.line, a.meta.column, a.meta.end_column) == (b.meta.line, b.meta.column, b.meta.end_column)


def test_the_key_follows_the_grammar_text():
    text = P.grammar_text()
    assert P.parser_key(text) == P.parser_key(text)
    assert P.parser_key(text) != P.parser_key(text + "\n// changed\n")


def test_a_damaged_file_is_built_again(tmp_path):
    text = P.grammar_text()
    path = tmp_path / f"lark-{P.parser_key(text)}.pickle"
    path.write_bytes(b"not a parser")
    parser = P.build_parser(text, tmp_path)
    assert parser.parse(LINES[0]) == P.build_parser(text, None).parse(LINES[0])
    assert path.read_bytes() != b"not a parser"  # replaced by the rebuilt tables


def test_cache_dir_from_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("PYLIGGGHTS_CACHE_DIR", str(tmp_path / "c"))
    assert user_cache.cache_dir() == tmp_path / "c" and (tmp_path / "c").is_dir()
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("PYLIGGGHTS_CACHE_DIR", str(blocker / "c"))  # under a file: cannot be made
    assert user_cache.cache_dir() is None
    monkeypatch.delenv("PYLIGGGHTS_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert user_cache.cache_dir() == tmp_path / "xdg" / "pyliggghts"
