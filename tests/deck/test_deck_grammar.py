"""The grammar's whole-file entry point and the line reader agree command for command.

`parse_deck` lexes a file with the grammar (comments, continuations, blank lines, quotes);
`read_deck` + `parse_line` joins and cuts lines by hand first. Two independent readings
that must give the same commands, words and spans.
"""

from pathlib import Path

import pytest

from deck_helpers import BASE_DECK
from pyliggghts.deck.parser import parse_deck, parse_line
from pyliggghts.deck.source import read_deck

EXAMPLES = Path("/usr/share/doc/liggghts/examples")
DATA = Path(__file__).parent / "data"

TRICKY = """\
# header comment &
run 1000
units si   # trailing comment
  pair_style gran &
      model hertz &   
      tangential history # comment ends the command
print "a # not a comment" 'b $x' c#comment
print done & # a comment after '&' ends the continuation
fix m all property/global kn peratomtypepair 1 &

  2e4
variable v equal ${a}*$(2*3)+$b

"""


def key(cmd):
    return (type(cmd).__name__, cmd.name, str(cmd.span), cmd.span.end_column,
            [(w.text, w.quoted, str(w.span), w.span.end_column, w.span.text) for w in cmd.args])


def both(path, text=None):
    by_grammar = [key(c) for c in parse_deck(path, text)]
    by_lines = [key(parse_line(line)) for line in read_deck(path, text)]
    return by_grammar, by_lines


def test_tricky_deck_reads_the_same_both_ways():
    by_grammar, by_lines = both("in.tricky", TRICKY)
    assert by_grammar == by_lines
    # '&' joins exactly the next line, here a blank one: '2e4' stands alone (as in LIGGGHTS)
    assert [c[1] for c in by_grammar] == ["units", "pair_style", "print", "print", "fix", "2e4", "variable"]
    pair = by_grammar[1]
    assert [w[0] for w in pair[4]] == ["gran", "model", "hertz", "tangential", "history"]
    assert pair[4][2][2] == "in.tricky:5:13"
    assert [w[0] for w in by_grammar[2][4]] == ["a # not a comment", "b $x", "c"]
    assert [w[0] for w in by_grammar[3][4]] == ["done", "&"]
    assert [w[0] for w in by_grammar[4][4]][-1] == "1"


def test_base_deck_reads_the_same_both_ways():
    by_grammar, by_lines = both("in.base", BASE_DECK)
    assert by_grammar == by_lines and len(by_grammar) == 22


@pytest.mark.parametrize("path", sorted(DATA.glob("in.*")), ids=lambda p: p.name)
def test_committed_decks_read_the_same_both_ways(path):
    by_grammar, by_lines = both(path)
    assert by_grammar == by_lines


@pytest.mark.skipif(not EXAMPLES.is_dir(), reason="Debian's liggghts-doc examples are not installed")
def test_every_installed_example_reads_the_same_both_ways():
    paths = sorted(p for p in EXAMPLES.rglob("in.*") if p.is_file())
    assert len(paths) >= 20
    for path in paths:
        by_grammar, by_lines = both(path)
        assert by_grammar == by_lines, path
