"""Parse tree of one logical line → `Command` (or a typed subclass), with spans.

The transformer only records what the user wrote: words, whether they were quoted, and
where each one sits in the original file. Meaning is given later (config/validate.py,
the interpreter).
"""

from __future__ import annotations

from typing import Callable

from lark import Token, Tree

from pyliggghts.deck.commands import (
    Command,
    DumpCommand,
    FixCommand,
    IncludeCommand,
    FixPropertyGlobal,
    FixWallGran,
    PairCoeff,
    PairStyle,
    RunCommand,
    VariableCommand,
    Word,
)
from pyliggghts.deck.errors import DeckError, SourceSpan
from pyliggghts.deck.source import LogicalLine

# grammar rule → (command name, class); `command` takes its name from its first word
RULE_COMMANDS: dict[str, tuple[str, type[Command]]] = {
    "pair_style": ("pair_style", PairStyle),
    "pair_coeff": ("pair_coeff", PairCoeff),
    "fix_property_global": ("fix", FixPropertyGlobal),
    "fix_wall_gran": ("fix", FixWallGran),
    "fix": ("fix", FixCommand),
    "run": ("run", RunCommand),
    "dump": ("dump", DumpCommand),
    "variable": ("variable", VariableCommand),
    "include": ("include", IncludeCommand),
}


QUOTED = ("DQ_STRING", "SQ_STRING")


def _tokens(tree: Tree) -> list[Token]:
    out: list[Token] = []
    for child in tree.children:
        out.extend(_tokens(child) if isinstance(child, Tree) else [child])  # wall_gran_style wraps one
    return out


def _words(tree: Tree, span_of: Callable[[Token], SourceSpan]) -> list[Word]:
    out = []
    previous = None
    for token in _tokens(tree):
        quoted = token.type in QUOTED
        if previous is not None and previous.type in QUOTED and token.start_pos == previous.end_pos:
            # LIGGGHTS 3.8 wants a blank after a closing quote ("""...""" is LAMMPS-only)
            raise DeckError.at(span_of(token), "Input line quote not followed by whitespace",
                               'triple quotes """...""" are LAMMPS-only; LIGGGHTS 3.8 quotes with "..." or \'...\'')
        text = str(token)[1:-1] if quoted else str(token)
        out.append(Word(text, span_of(token), quoted))
        previous = token
    return out


def _build(tree: Tree, words: list[Word], name_span: Callable[[str], SourceSpan]) -> Command:
    rule = tree.data
    if rule == "command":
        name = words[0]
        return Command(name.text, tuple(words[1:]), name.span)
    name, cls = RULE_COMMANDS[rule]
    return cls(name, tuple(words), name_span(name))


def to_command(tree: Tree, line: LogicalLine) -> Command:
    """The Command for one parsed logical line."""
    words = _words(tree, lambda token: line.span_at(token.start_pos, token.end_pos))
    lead = len(line.text) - len(line.text.lstrip())
    return _build(tree, words, lambda name: line.span_at(lead, lead + len(name)))


def deck_commands(tree: Tree, file: str, sources: list[str]) -> list[Command]:
    """The Commands of a whole-file parse (grammar entry point `deck`)."""

    def span_of(token: Token) -> SourceSpan:
        end_line = token.end_line if token.end_line == token.line else None
        end_column = token.end_column if end_line is not None else None
        return SourceSpan(file, token.line, token.column, end_line, end_column, sources[token.line - 1])

    def name_span(meta, name: str) -> SourceSpan:
        return SourceSpan(file, meta.line, meta.column, meta.line, meta.column + len(name),
                          sources[meta.line - 1])

    out = []
    for child in tree.children:
        words = _words(child, span_of)
        out.append(_build(child, words, lambda name, meta=child.meta: name_span(meta, name)))
    return out
