"""Logical lines, substitution and the grammar: spans stay exact through joins and $-refs."""

import pytest

from pyliggghts.deck.commands import (
    Command,
    DumpCommand,
    FixCommand,
    FixPropertyGlobal,
    FixWallGran,
    IncludeCommand,
    PairCoeff,
    PairStyle,
    RunCommand,
    VariableCommand,
)
from pyliggghts.deck.errors import DeckError
from pyliggghts.deck.parser import grammar, grammar_text, parse_deck, parse_line, substitute
from pyliggghts.deck.source import read_deck


def lines(text):
    return read_deck("in.s", text)


def test_continuation_joins_lines_and_keeps_word_positions():
    (line,) = lines("pair_style gran model &\n    hertz tangential history\n")
    assert line.text == "pair_style gran model      hertz tangential history"
    assert line.span.line == 1
    cmd = parse_line(line)
    hertz = cmd.args[2]
    assert (hertz.text, hertz.span.line, hertz.span.column, hertz.span.end_column) == ("hertz", 2, 5, 10)
    assert hertz.span.text == "    hertz tangential history"


def test_every_word_of_a_long_continued_command_shows_its_own_physical_line():
    n = 2000
    (line,) = lines("# header\nprint " + " &\n".join(f"w{k}" for k in range(n)) + "\n")
    cmd = parse_line(line)
    assert len(cmd.args) == n
    for k in (0, 1, n // 2, n - 1):
        span = cmd.args[k].span
        expected = ("print " if k == 0 else "") + f"w{k}" + (" &" if k < n - 1 else "")
        assert (span.line, span.text) == (k + 2, expected)
    assert line.source_text(1) == line.span.text          # a line outside the command: its first line


def test_comment_after_ampersand_ends_the_continuation():
    out = lines("print a & # not a continuation\nprint b\n")
    assert [l.text.strip() for l in out] == ["print a &", "print b"]


def test_leading_hash_comments_out_the_whole_joined_command():
    assert [l.text for l in lines("# comment &\nrun 10\nrun 20\n")] == ["run 20"]


def test_hash_and_dollar_inside_quotes_are_kept():
    (line,) = lines('print "a # b $x" # real comment\n')
    assert line.text == 'print "a # b $x" '
    assert substitute(line, lambda name: 1 / 0).text == line.text  # nothing to look up
    cmd = parse_line(line)
    assert (cmd.args[0].text, cmd.args[0].quoted) == ("a # b $x", True)


def test_blank_and_comment_lines_are_dropped_with_line_numbers_kept():
    out = lines("\n# c\n   \nunits si\n\nrun 1\n")
    assert [(l.span.line, l.text) for l in out] == [(4, "units si"), (6, "run 1")]


def test_unterminated_quote_is_a_deck_error_at_the_quote():
    with pytest.raises(DeckError) as info:
        lines("units si\nprint 'oops\n")
    d = info.value.diagnostics[0]
    assert (d.line, d.column) == (2, 7)


def test_dangling_ampersand_at_end_of_file():
    with pytest.raises(DeckError) as info:
        lines("run 10 &   \n")
    assert info.value.diagnostics[0].message == "the last line ends with '&' but no line follows to continue it"


def test_binary_file_is_refused(tmp_path):
    path = tmp_path / "in.bin"
    path.write_bytes(b"units si\n\x00\x01\x02")
    with pytest.raises(DeckError) as info:
        read_deck(path)
    assert "is not a text file" in info.value.diagnostics[0].message


def test_missing_file_is_a_deck_error(tmp_path):
    with pytest.raises(DeckError) as info:
        read_deck(tmp_path / "nope")
    assert info.value.diagnostics[0].message.startswith("cannot read deck")


VALUES = {"x": "5", "name": "0.25", "$(2*3)": "6"}


def test_substitution_of_all_three_forms_and_caret_on_the_reference():
    (line,) = lines("variable a equal $x+${name}*$(2*3) $xx\n")
    out = substitute(line, VALUES.__getitem__)
    assert out.text == "variable a equal 5+0.25*6 5x"
    cmd = parse_line(out)
    word = cmd.args[2]
    assert word.text == "5+0.25*6"
    # from the first reference to the last one (a one-character value marks only its `$`)
    assert (word.span.column, word.span.end_column) == (18, 30)


def test_undefined_variable_points_at_its_reference():
    (line,) = lines("run ${steps}\n")
    with pytest.raises(DeckError) as info:
        substitute(line, VALUES.__getitem__)
    d = info.value.diagnostics[0]
    assert (d.message, d.line, d.column, d.span.end_column) == ("undefined variable 'steps'", 1, 5, 13)


@pytest.mark.parametrize("text, message", [
    ("run ${steps\n", "'${' without a closing '}'"),
    ("run $(1+2\n", "'$(' without a closing ')'"),
    ("run $ 1\n", "a '$' must be followed by a variable name"),
])
def test_malformed_references(text, message):
    (line,) = lines(text)
    with pytest.raises(DeckError) as info:
        substitute(line, VALUES.__getitem__)
    assert info.value.diagnostics[0].message == message


def test_typed_commands_from_their_grammar_rules():
    deck = ("pair_style gran model hertz\npair_coeff * *\n"
            "fix m all property/global kn peratomtypepair 1 2e4\n"
            "fix w all wall/gran/hertz/history primitive type 1 zplane 0\n"
            "fix i all nve/sphere\nfix\nrun 10\ndump d all custom 10 dump.txt id x\n"
            "variable a equal 2\ninclude in.more\nthermo 10\n")
    cmds = [parse_line(l) for l in lines(deck)]
    assert [type(c) for c in cmds] == [PairStyle, PairCoeff, FixPropertyGlobal, FixWallGran, FixCommand,
                                       FixCommand, RunCommand, DumpCommand, VariableCommand, IncludeCommand,
                                       Command]
    assert [c.name for c in cmds] == ["pair_style", "pair_coeff", "fix", "fix", "fix", "fix", "run", "dump",
                                      "variable", "include", "thermo"]
    assert cmds[6].steps.text == "10"
    assert (cmds[7].style.text, cmds[7].every.text, cmds[7].file.text, [w.text for w in cmds[7].columns]) == (
        "custom", "10", "dump.txt", ["id", "x"])
    assert (cmds[8].var_name.text, cmds[8].var_style.text) == ("a", "equal")
    assert cmds[9].file.text == "in.more" and cmds[10].args[0].span.column == 8
    prop = cmds[2]
    assert (prop.property_name.text, prop.property_style.text, [w.text for w in prop.values]) == (
        "kn", "peratomtypepair", ["1", "2e4"])
    assert cmds[3].style.text == "wall/gran/hertz/history" and cmds[0].style.text == "gran"
    assert cmds[4].fix_id.text == "i" and cmds[5].args == ()


def test_a_line_starting_with_a_quote_is_a_deck_error_not_a_lark_error():
    (line,) = lines('"units" si\n')
    with pytest.raises(DeckError) as info:
        parse_line(line)
    assert info.value.diagnostics[0].message == "a command must start with its name, not with '\"units\"'"
    assert info.value.diagnostics[0].column == 1


def test_grammar_is_built_once_and_loaded_from_the_grammars_folder():
    assert grammar() is grammar()
    assert "fix_property_global" in grammar_text()


def test_parse_deck_reads_a_whole_file_statically(tmp_path):
    path = tmp_path / "in.x"
    path.write_text("variable n equal 10\nrun ${n}\n")
    cmds = parse_deck(path)
    assert [c.name for c in cmds] == ["variable", "run"]
    assert cmds[1].args[0].text == "${n}"
