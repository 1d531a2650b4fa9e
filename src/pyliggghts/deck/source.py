"""Deck text → logical lines: `&` continuations joined, `#` comments cut, spans kept.

LIGGGHTS reads a script line by line (manual: Section_input_script.html, 3.2 Parsing rules):
- a physical line whose last printable character is `&` is joined with the next one, so a
  `#` comment after the `&` ends the continuation;
- the joined text loses everything from its first unquoted `#`, so a leading `#` comments out
  the whole joined command;
- "..." and '...' group words and protect `#` and `$` inside them.

Variables are *not* substituted here (parser.substitute does it, at the moment the
interpreter reaches the line), and `include` is not expanded: it is a command like any other.
Every character of a logical line remembers its physical line and column, so words keep
exact carets even after joining.
"""

from __future__ import annotations

import gzip
import os
from dataclasses import dataclass

from pyliggghts.deck.errors import DeckError, SourceSpan


@dataclass(frozen=True)
class LogicalLine:
    """One command after `&` joining and comment removal (quotes respected).

    `text`: the joined text, variables not yet substituted. `span`: file + first physical
    line, column 1, with that line's original text. `positions[k]` is the (line, column) that
    character k of `text` came from; `sources` maps physical line numbers to their text.
    """

    text: str
    span: SourceSpan
    positions: tuple[tuple[int, int], ...] = ()
    sources: tuple[tuple[int, str], ...] = ()

    def source_text(self, line: int) -> str:
        # `sources` holds consecutive physical lines, so the line number indexes it directly
        # (a scan per word made a long continued command quadratic)
        if self.sources:
            k = line - self.sources[0][0]
            if 0 <= k < len(self.sources) and self.sources[k][0] == line:
                return self.sources[k][1]
        return self.span.text

    def position(self, offset: int) -> tuple[int, int]:
        """(line, column) of character `offset` of `text` (the end maps one column past the last)."""
        if self.positions:
            if offset < len(self.positions):
                return self.positions[offset]
            if self.positions:
                line, column = self.positions[-1]
                return line, column + 1
        return self.span.line, self.span.column + offset

    def span_at(self, start: int, end: int | None = None) -> SourceSpan:
        """The span of text[start:end] in the original file (end exclusive)."""
        line, column = self.position(start)
        end_line = end_column = None
        if end is not None and end > start:
            last_line, last_column = self.position(end - 1)
            if last_line == line:
                end_line, end_column = line, last_column + 1
        return SourceSpan(self.span.file, line, column, end_line, end_column, self.source_text(line))


def _decode(path: str, data: bytes) -> str:
    if b"\x00" in data:
        raise DeckError.at(None, f"'{path}' is not a text file (it contains NUL bytes)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        try:
            return data.decode("latin-1")
        except UnicodeDecodeError:  # pragma: no cover - latin-1 decodes any byte string
            raise DeckError.at(None, f"'{path}' is not a text file") from None


MAX_DECK_BYTES = 256 << 20  # a deck is a few kB; more is a device, a bomb or a wrong file


def _read_bounded(name: str, handle) -> bytes:
    """The bytes of `handle`, read in pieces: DeckError at the first NUL or past MAX_DECK_BYTES."""
    parts, total = [], 0
    while chunk := handle.read(1 << 20):
        if b"\x00" in chunk:
            raise DeckError.at(None, f"'{name}' is not a text file (it contains NUL bytes)")
        total += len(chunk)
        if total > MAX_DECK_BYTES:
            raise DeckError.at(None, f"cannot read deck '{name}': larger than {MAX_DECK_BYTES >> 20} MiB "
                                     f"(uncompressed): not an input deck")
        parts.append(chunk)
    return b"".join(parts)


def read_text(path: str | os.PathLike) -> str:
    """The text of a deck file (gzip-compressed decks are read transparently), read in bounded
    pieces so that `/dev/zero` or a gzip bomb fails at once."""
    name = os.fspath(path)
    try:
        with open(name, "rb") as handle:
            if name.endswith(".gz") or handle.peek(2)[:2] == b"\x1f\x8b":
                with gzip.GzipFile(fileobj=handle) as unpacked:
                    data = _read_bounded(name, unpacked)
            else:
                data = _read_bounded(name, handle)
    except (OSError, EOFError) as exc:
        raise DeckError.at(None, f"cannot read deck '{name}': {getattr(exc, 'strerror', None) or exc}") from None
    return _decode(name, data)


def _last_printable(text: str) -> int:
    """Index of the last non-whitespace character, -1 if none."""
    stripped = text.rstrip()
    return len(stripped) - 1


def _strip_comment(chars: list[str], positions: list[tuple[int, int]], span: SourceSpan,
                   sources: dict[int, str], file: str) -> int:
    """Length of the text before the first unquoted '#'; DeckError on an unterminated quote."""
    quote = None
    quote_at = 0
    for k, ch in enumerate(chars):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote, quote_at = ch, k
        elif ch == "#":
            return k
    if quote:
        line, column = positions[quote_at]
        where = SourceSpan(file, line, column, line, column + 1, sources[line])
        raise DeckError.at(where, f"unterminated quote {quote}: the argument that starts here "
                                  f"has no closing {quote} on this line")
    return len(chars)


def read_deck(path: str | os.PathLike, text: str | None = None) -> list[LogicalLine]:
    """Logical lines of a deck; blank and comment-only lines dropped.

    DeckError on an unterminated quote, a dangling `&` at the end of the file, or an
    unreadable or binary file. `text`, when given, is used instead of reading `path`.
    """
    file = os.fspath(path)
    if text is None:
        text = read_text(file)
    elif "\x00" in text:
        raise DeckError.at(None, f"'{file}' is not a text file (it contains NUL bytes)")
    physical = text.splitlines()
    sources = {number: line for number, line in enumerate(physical, start=1)}
    out: list[LogicalLine] = []
    k = 0
    while k < len(physical):
        first = k + 1
        chars: list[str] = []
        positions: list[tuple[int, int]] = []
        used: list[int] = []
        while True:
            number = k + 1
            line = physical[k]
            used.append(number)
            last = _last_printable(line)
            continued = last >= 0 and line[last] == "&"
            body = line[:last] if continued else line
            chars.extend(body)
            positions.extend((number, column) for column in range(1, len(body) + 1))
            k += 1
            if not continued:
                break
            if k >= len(physical):
                span = SourceSpan(file, number, last + 1, number, last + 2, line)
                raise DeckError.at(span, "the last line ends with '&' but no line follows to continue it")
            chars.append(" ")  # the '&' and the line break become one blank
            positions.append((number, last + 1))
        span = SourceSpan(file, first, 1, text=sources[first])
        end = _strip_comment(chars, positions, span, sources, file)
        joined = "".join(chars[:end])
        if not joined.strip():
            continue
        out.append(LogicalLine(
            joined,
            span,
            tuple(positions[:end]),
            tuple((number, sources[number]) for number in used),
        ))
    return out
