"""Diagnostics: every problem in a deck as file:line:col + message, rendered with a caret.

`DeckError` is the one exception the front end, the interpreter and the engine raise for
bad input; the CLI turns it into `file:line:col: error: message` and exit status 2 (never a
Python traceback). `--check` collects many `Diagnostic`s instead of stopping at the first.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field


@dataclass(frozen=True)
class SourceSpan:
    """Where a piece of deck text came from (1-based line and column, end exclusive)."""

    file: str
    line: int
    column: int = 1
    end_line: int | None = None
    end_column: int | None = None
    text: str = ""  # the whole source line, for the caret display

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


@dataclass(frozen=True)
class Diagnostic:
    """One message about a deck. severity: 'error' | 'warning' | 'note'."""

    span: SourceSpan | None
    message: str
    severity: str = "error"
    hint: str | None = None

    @property
    def file(self) -> str | None:
        return self.span.file if self.span else None

    @property
    def line(self) -> int | None:
        return self.span.line if self.span else None

    @property
    def column(self) -> int | None:
        return self.span.column if self.span else None

    def render(self, caret: bool = True) -> str:
        where = f"{self.span}: " if self.span else ""
        out = [f"{where}{self.severity}: {self.message}"]
        if caret and self.span and self.span.text:
            line = self.span.text.rstrip("\n")
            out.append("    " + line)
            width = 1
            if self.span.end_column and (self.span.end_line in (None, self.span.line)):
                width = max(1, self.span.end_column - self.span.column)
            out.append("    " + " " * (self.span.column - 1) + "^" + "~" * (width - 1))
        if self.hint:
            out.append(f"    hint: {self.hint}")
        return "\n".join(out)


@dataclass
class DeckError(Exception):
    """Bad input. Carries one or more diagnostics; str() is the rendered first one."""

    diagnostics: list[Diagnostic] = field(default_factory=list)

    @classmethod
    def at(cls, span: SourceSpan | None, message: str, hint: str | None = None) -> "DeckError":
        return cls([Diagnostic(span, message, "error", hint)])

    def __str__(self) -> str:
        return "\n".join(d.render() for d in self.diagnostics)


def suggest(word: str, choices, cutoff: float = 0.6) -> str | None:
    """The closest of `choices` to `word`, or None ('pair_stlye' → 'pair_style')."""
    matches = difflib.get_close_matches(word, list(choices), n=1, cutoff=cutoff)
    return matches[0] if matches else None


def did_you_mean(word: str, choices) -> str:
    """' — did you mean 'x'?' or '' (to append to a message)."""
    best = suggest(word, choices)
    return f" — did you mean '{best}'?" if best else ""
