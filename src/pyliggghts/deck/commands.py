"""Syntax-level commands: what the user wrote, with spans, not yet validated.

Every deck line becomes a `Command` (name + words). Commands whose structure matters get a
typed subclass from the grammar (see transform.py); the interpreter dispatches on `name`.
"""

from __future__ import annotations

from dataclasses import dataclass

from pyliggghts.deck.errors import SourceSpan


@dataclass(frozen=True)
class Word:
    """One argument word after variable substitution. `quoted` is True for "..." / '...'
    arguments (their quotes removed); `span` points at the word in the original line."""

    text: str
    span: SourceSpan
    quoted: bool = False

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class Command:
    """A generic command line: `name arg arg ...`."""

    name: str
    args: tuple[Word, ...]
    span: SourceSpan  # span of the command name

    def arg_texts(self) -> list[str]:
        return [a.text for a in self.args]
