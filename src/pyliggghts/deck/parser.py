"""Logical line → Command through the Lark grammar, and textual variable substitution.

The grammar (grammars/liggghts.lark) is loaded once, lazily, from the installed package
(`pyliggghts/grammars/`, see pyproject's force-include) or, in the source layout, from the
repository's top-level `grammars/`. Any Lark exception becomes a DeckError with a span.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.resources
import io
import os
import sys
from pathlib import Path
from typing import Callable

import lark
from lark import Lark
from lark.lexer import PatternRE
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from pyliggghts.deck.commands import Command
from pyliggghts.deck.errors import DeckError, SourceSpan
from pyliggghts.deck.source import LogicalLine, read_deck, read_text
from pyliggghts.deck.transform import deck_commands, to_command
from pyliggghts.user_cache import cache_dir, write_atomically

GRAMMAR_NAME = "liggghts.lark"


def grammar_text() -> str:
    """The grammar source: package data first, then <repo>/grammars/ (PYTHONPATH=src layout)."""
    try:
        resource = importlib.resources.files("pyliggghts") / "grammars" / GRAMMAR_NAME
        if resource.is_file():
            return resource.read_text(encoding="utf-8")
    except (FileNotFoundError, ModuleNotFoundError, NotADirectoryError):
        pass
    repo = Path(__file__).resolve().parents[3] / "grammars" / GRAMMAR_NAME
    return repo.read_text(encoding="utf-8")


PARSER_OPTIONS = dict(parser="lalr", lexer="contextual", propagate_positions=True)


def parser_key(text: str) -> str:
    """What a stored parser was built from: the grammar, the options, Lark's and Python's versions."""
    stamp = f"{text}\0{sorted(PARSER_OPTIONS.items())}\0{lark.__version__}\0{sys.version_info[:2]}"
    return hashlib.sha256(stamp.encode("utf-8")).hexdigest()[:24]


def _stored_parser(path: Path) -> Lark | None:
    try:
        with open(path, "rb") as f:
            return Lark.load(f)
    except Exception:  # none yet, or a truncated or foreign file: build the parser again
        return None


def build_parser(text: str, folder: Path | None) -> Lark:
    """The LALR parser of `text`, read from `folder` when built there before (building the
    tables takes longer than a small deck's whole run), else built and stored there."""
    path = None if folder is None else folder / f"lark-{parser_key(text)}.pickle"
    if path is not None:
        parser = _stored_parser(path)
        if parser is not None:
            return parser
    parser = Lark(text, **PARSER_OPTIONS)
    if path is not None:
        data = io.BytesIO()
        parser.save(data)
        write_atomically(path, data.getvalue())
    return parser


@functools.lru_cache(maxsize=1)
def grammar() -> Lark:
    """The LALR parser for one logical line (built on first use, then reused)."""
    return build_parser(grammar_text(), cache_dir())


def parse_line(line: LogicalLine) -> Command:
    """Grammar parse of one (substituted) logical line → Command or typed subclass."""
    try:
        tree = grammar().parse(line.text)
    except UnexpectedInput as exc:
        offset = getattr(exc, "pos_in_stream", None) or 0
        if isinstance(exc, UnexpectedToken) and exc.token is not None and exc.token.start_pos is not None:
            offset = exc.token.start_pos
            text = str(exc.token)
        elif isinstance(exc, UnexpectedCharacters):
            offset = exc.pos_in_stream
            text = line.text[offset:offset + 1]
        else:
            text = line.text[offset:offset + 1]
        if offset == len(line.text) - len(line.text.lstrip()):
            message = f"a command must start with its name, not with {text!r}"
        else:
            message = f"cannot read {text!r} here"
        raise DeckError.at(line.span_at(offset, offset + max(1, len(text))), message) from None
    except LarkError as exc:  # pragma: no cover - any other lark failure still gets a span
        raise DeckError.at(line.span, f"cannot parse this line ({exc.__class__.__name__})") from None
    return to_command(tree, line)


def _reference_end(text: str, k: int, span_of) -> tuple[int, str]:
    """For a '$' at text[k]: (index after the reference, lookup key)."""
    if k + 1 >= len(text) or text[k + 1].isspace():
        raise DeckError.at(span_of(k, k + 1), "a '$' must be followed by a variable name")
    nxt = text[k + 1]
    if nxt == "{":
        close = text.find("}", k + 2)
        if close < 0:
            raise DeckError.at(span_of(k, len(text)), "'${' without a closing '}'")
        name = text[k + 2:close]
        if not name or "$" in name or "{" in name:
            raise DeckError.at(span_of(k, close + 1), f"invalid variable name {name!r} in '${{...}}'")
        return close + 1, name
    if nxt == "(":
        depth = 0
        for j in range(k + 1, len(text)):
            if text[j] == "(":
                depth += 1
            elif text[j] == ")":
                depth -= 1
                if depth == 0:
                    return j + 1, "$(" + text[k + 2:j] + ")"
        raise DeckError.at(span_of(k, len(text)), "'$(' without a closing ')'")
    return k + 2, nxt


def substitute(line: LogicalLine, lookup: Callable[[str], str]) -> LogicalLine:
    """Replace $x, ${name} and $(expr) outside quotes (LIGGGHTS's parsing rules).

    One left-to-right pass; the inserted text is not scanned again. `lookup(name)` returns
    the replacement or raises KeyError (→ DeckError "undefined variable 'name'");
    `$(expr)` calls lookup("$(" + expr + ")"). Inserted characters take the position of the
    `$` they replace, so carets still point into the original file.
    """
    text = line.text
    if "$" not in text:
        return line
    out: list[str] = []
    positions: list[tuple[int, int]] = []
    quote = None
    k = 0
    while k < len(text):
        ch = text[k]
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "$":
            end, name = _reference_end(text, k, line.span_at)
            try:
                value = lookup(name)
            except KeyError:
                hint = (None if name.startswith("$(") else
                        f"define it in the deck ('variable {name} index VALUE') or give it on the command "
                        f"line: -var {name} VALUE")
                raise DeckError.at(line.span_at(k, end), f"undefined variable '{name}'", hint) from None
            where = line.position(k)
            out.append(value)
            positions.extend([where] * len(value))
            if len(value) > 1:  # so a word made of the value spans the whole reference
                positions[-1] = line.position(end - 1)
            k = end
            continue
        out.append(ch)
        positions.append(line.position(k))
        k += 1
    return LogicalLine("".join(out), line.span, tuple(positions), line.sources)


# In a whole file a word also ends at '#' (a comment starts there, even inside a word) and
# before an '&' that ends its line (a continuation), as LIGGGHTS cuts them before splitting.
DECK_WORD = r"""[^\s"'#](?:[^\s#&]|&(?![ \t]*\r?\n))*"""


def _deck_terminals(terminal) -> None:
    if terminal.name == "WORD":
        terminal.pattern = PatternRE(DECK_WORD)


@functools.lru_cache(maxsize=1)
def deck_grammar() -> Lark:
    """The LALR parser for a whole file (entry point `deck`)."""
    return Lark(grammar_text(), parser="lalr", lexer="contextual", propagate_positions=True,
                start="deck", edit_terminals=_deck_terminals)


def parse_deck(path: str | os.PathLike, text: str | None = None) -> list[Command]:
    """Every command of a file, parsed statically by the grammar's `deck` entry point (no
    substitution, `include` not followed). Gives the same commands and spans as
    `read_deck` + `parse_line` without substitution (tests/deck check this on real decks)."""
    file = os.fspath(path)
    if text is None:
        text = read_text(file)
    read_deck(file, text)  # the same DeckErrors (quotes, dangling '&', binary) as the line reader
    sources = text.splitlines() or [""]
    try:
        tree = deck_grammar().parse(text + "\n")
    except UnexpectedInput as exc:
        line = getattr(exc, "line", 1) or 1
        column = getattr(exc, "column", 1) or 1
        where = SourceSpan(file, line, column, line, column + 1, sources[min(line, len(sources)) - 1])
        raise DeckError.at(where, "cannot read this line") from None
    return deck_commands(tree, file, sources)
