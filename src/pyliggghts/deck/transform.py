"""Parse tree of one logical line → `Command` (or a typed subclass), with spans.

The transformer only records what the user wrote: words, whether they were quoted, and
where each one sits in the original file. Meaning is given later (config/validate.py,
the interpreter).
"""

from __future__ import annotations

from lark import Token, Tree

from pyliggghts.deck.commands import (
    Command,
    FixCommand,
    FixPropertyGlobal,
    FixWallGran,
    PairCoeff,
    PairStyle,
    Word,
)
from pyliggghts.deck.source import LogicalLine

# grammar rule → (command name, class); `command` takes its name from its first word
RULE_COMMANDS: dict[str, tuple[str, type[Command]]] = {
    "pair_style": ("pair_style", PairStyle),
    "pair_coeff": ("pair_coeff", PairCoeff),
    "fix_property_global": ("fix", FixPropertyGlobal),
    "fix_wall_gran": ("fix", FixWallGran),
    "fix": ("fix", FixCommand),
}


def _words(tree: Tree, line: LogicalLine) -> list[Word]:
    out = []
    for child in tree.children:
        if isinstance(child, Tree):  # wall_gran_style wraps its one token
            out.extend(_words(child, line))
            continue
        token: Token = child
        start, end = token.start_pos, token.end_pos
        quoted = token.type in ("DQ_STRING", "SQ_STRING")
        text = str(token)[1:-1] if quoted else str(token)
        out.append(Word(text, line.span_at(start, end), quoted))
    return out


def to_command(tree: Tree, line: LogicalLine) -> Command:
    """The Command for one parsed line."""
    words = _words(tree, line)
    rule = tree.data
    if rule == "command":
        name = words[0]
        return Command(name.text, tuple(words[1:]), name.span)
    name, cls = RULE_COMMANDS[rule]
    lead = len(line.text) - len(line.text.lstrip())
    return cls(name, tuple(words), line.span_at(lead, lead + len(name)))
