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


# ---- typed commands (built by deck/transform.py from their own grammar rules) ------------
# They are `Command`s (name "pair_style", "fix", ...; args = every word after the name), with
# named views of the words whose position matters. Nothing is validated here.


@dataclass(frozen=True)
class PairStyle(Command):
    """`pair_style STYLE args...`."""

    @property
    def style(self) -> Word | None:
        return self.args[0] if self.args else None

    @property
    def style_args(self) -> tuple[Word, ...]:
        return self.args[1:]


@dataclass(frozen=True)
class PairCoeff(Command):
    """`pair_coeff I J [args]` (granular styles take `pair_coeff * *`)."""


@dataclass(frozen=True)
class FixCommand(Command):
    """`fix ID GROUP STYLE args...`."""

    @property
    def fix_id(self) -> Word | None:
        return self.args[0] if len(self.args) > 0 else None

    @property
    def group(self) -> Word | None:
        return self.args[1] if len(self.args) > 1 else None

    @property
    def style(self) -> Word | None:
        return self.args[2] if len(self.args) > 2 else None

    @property
    def style_args(self) -> tuple[Word, ...]:
        return self.args[3:]


@dataclass(frozen=True)
class FixPropertyGlobal(FixCommand):
    """`fix ID GROUP property/global NAME STYLE values...`."""

    @property
    def property_name(self) -> Word | None:
        return self.args[3] if len(self.args) > 3 else None

    @property
    def property_style(self) -> Word | None:
        return self.args[4] if len(self.args) > 4 else None

    @property
    def values(self) -> tuple[Word, ...]:
        return self.args[5:]


@dataclass(frozen=True)
class FixWallGran(FixCommand):
    """`fix ID GROUP wall/gran[/<2.x style>] args...`."""


@dataclass(frozen=True)
class RunCommand(Command):
    """`run N [keyword value ...]`."""

    @property
    def steps(self) -> Word | None:
        return self.args[0] if self.args else None

    @property
    def keywords(self) -> tuple[Word, ...]:
        return self.args[1:]


@dataclass(frozen=True)
class DumpCommand(Command):
    """`dump ID GROUP STYLE N FILE columns...`."""

    def _arg(self, k: int) -> Word | None:
        return self.args[k] if len(self.args) > k else None

    @property
    def dump_id(self) -> Word | None:
        return self._arg(0)

    @property
    def group(self) -> Word | None:
        return self._arg(1)

    @property
    def style(self) -> Word | None:
        return self._arg(2)

    @property
    def every(self) -> Word | None:
        return self._arg(3)

    @property
    def file(self) -> Word | None:
        return self._arg(4)

    @property
    def columns(self) -> tuple[Word, ...]:
        return self.args[5:]


@dataclass(frozen=True)
class VariableCommand(Command):
    """`variable NAME STYLE args...`."""

    @property
    def var_name(self) -> Word | None:
        return self.args[0] if self.args else None

    @property
    def var_style(self) -> Word | None:
        return self.args[1] if len(self.args) > 1 else None

    @property
    def values(self) -> tuple[Word, ...]:
        return self.args[2:]


@dataclass(frozen=True)
class IncludeCommand(Command):
    """`include FILE`."""

    @property
    def file(self) -> Word | None:
        return self.args[0] if self.args else None
