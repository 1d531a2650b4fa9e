"""The small parsing vocabulary the validators share: problem collection, numbers, and the
ContactSpec of a set of chosen sub-models (used by config/validate.py and config/legacy.py).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from pyliggghts.config.contact import ContactSpec
from pyliggghts.deck.commands import Word
from pyliggghts.deck.errors import DeckError, Diagnostic, SourceSpan

# ---------------------------------------------------------------------------------------
# collecting problems
# ---------------------------------------------------------------------------------------


@dataclass
class Problems:
    """Diagnostics gathered while validating; `raise_if_any` turns them into one DeckError."""

    items: list[Diagnostic] = field(default_factory=list)

    def error(self, span: SourceSpan | None, message: str, hint: str | None = None) -> None:
        self.items.append(Diagnostic(span, message, "error", hint))

    def extend(self, error: DeckError) -> None:
        self.items.extend(error.diagnostics)

    def raise_if_any(self, warnings: list[Diagnostic] | None = None) -> None:
        """DeckError if there is any error (warnings ride along); otherwise hand the warnings
        to `warnings` when the caller collects them."""
        if any(d.severity == "error" for d in self.items):
            raise DeckError(list(self.items))
        if warnings is not None:
            warnings.extend(self.items)

    def __bool__(self) -> bool:
        return any(d.severity == "error" for d in self.items)


def not_supported(span: SourceSpan | None, what: str) -> Diagnostic:
    """The one wording for real LIGGGHTS features pyliggghts lacks."""
    return Diagnostic(span, f"not supported yet: {what}")


# ---------------------------------------------------------------------------------------
# numbers (C strtod syntax; nan/inf and partial numbers such as '1e' are refused)
# ---------------------------------------------------------------------------------------

_FLOAT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\Z")
_INT = re.compile(r"[+-]?\d+\Z")


def parse_float(word: Word, what: str) -> float:
    """float(word) or DeckError "expected a number for <what>, got '1e'"."""
    if not _FLOAT.match(word.text):
        raise DeckError.at(word.span, f"expected a number for {what}, got '{word.text}'")
    value = float(word.text)
    if not math.isfinite(value):
        raise DeckError.at(word.span, f"{what} must be finite, got '{word.text}'")
    return value


def parse_int(word: Word, what: str) -> int:
    if not _INT.match(word.text):
        raise DeckError.at(word.span, f"expected an integer for {what}, got '{word.text}'")
    return int(word.text)



def spec_from_choices(chosen: dict[str, str]) -> ContactSpec | None:
    """The ContactSpec of {family: sub-model keyword} (None without a normal model or with an
    unsupported one); absent families are off."""
    if "normal" not in chosen or "unsupported" in chosen:
        return None
    return ContactSpec(**chosen)
