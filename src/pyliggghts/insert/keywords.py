"""A small cursor over a fix command's argument words, so every insertion fix reports bad
input the same way: a DeckError at the offending word, naming the keyword."""

from __future__ import annotations

from pyliggghts.deck.commands import Command, Word
from pyliggghts.deck.errors import DeckError, did_you_mean

EXAMPLE_PRIMES = "15485863, 15485867, 32452843, 32452867, 49979687, 49979693, 67867967, 67867979"


def is_prime(n: int) -> bool:
    if n < 2:
        return False
    if n % 2 == 0:
        return n == 2
    k = 3
    while k * k <= n:
        if n % k == 0:
            return False
        k += 2
    return True


class ArgReader:
    """Reads `command.args` from position `start`; `what` names the fix in messages."""

    def __init__(self, command: Command, start: int, what: str) -> None:
        self.command = command
        self.args = command.args
        self.pos = start
        self.what = what

    # ---- position ----------------------------------------------------------------------
    def more(self) -> bool:
        return self.pos < len(self.args)

    def peek(self) -> str | None:
        return self.args[self.pos].text if self.more() else None

    def _span(self, word: Word | None = None):
        if word is not None:
            return word.span
        return self.args[-1].span if self.args else self.command.span

    def error(self, message: str, word: Word | None = None, hint: str | None = None) -> DeckError:
        return DeckError.at(self._span(word), f"{self.what}: {message}", hint)

    def next(self, keyword: str) -> Word:
        """The next word, which is a value of `keyword`."""
        if not self.more():
            raise self.error(f"missing value after '{keyword}'")
        word = self.args[self.pos]
        self.pos += 1
        return word

    # ---- typed values ------------------------------------------------------------------
    def float_(self, keyword: str) -> float:
        word = self.next(keyword)
        try:
            return float(word.text)
        except ValueError:
            raise self.error(f"'{keyword}' expects a number, got '{word.text}'", word) from None

    def int_(self, keyword: str, minimum: int | None = None) -> int:
        word = self.next(keyword)
        try:
            value = int(word.text)
        except ValueError:
            raise self.error(f"'{keyword}' expects an integer, got '{word.text}'", word) from None
        if minimum is not None and value < minimum:
            raise self.error(f"'{keyword}' must be >= {minimum}, got {value}", word)
        return value

    def positive(self, keyword: str) -> float:
        word = self.args[self.pos] if self.more() else None
        value = self.float_(keyword)
        if not value > 0.0:
            raise self.error(f"'{keyword}' must be > 0, got {value:g}", word)
        return value

    def yes_no(self, keyword: str) -> bool:
        word = self.next(keyword)
        if word.text not in ("yes", "no"):
            raise self.error(f"'{keyword}' expects yes or no, got '{word.text}'", word)
        return word.text == "yes"

    def choice(self, keyword: str, choices: tuple[str, ...]) -> str:
        word = self.next(keyword)
        if word.text not in choices:
            raise self.error(
                f"'{keyword}' expects one of {', '.join(choices)}, got '{word.text}'"
                + did_you_mean(word.text, choices),
                word,
            )
        return word.text

    def seed(self, keyword: str = "seed") -> int:
        """A generator seed: LIGGGHTS requires a prime > 10000."""
        word = self.args[self.pos] if self.more() else None
        value = self.int_(keyword)
        if value <= 10000 or not is_prime(value):
            raise self.error(
                f"random seed {value} must be a prime number > 10000",
                word,
                hint=f"valid seeds are e.g. {EXAMPLE_PRIMES}",
            )
        return value

    def unknown(self, word: Word, keywords) -> DeckError:
        return self.error(f"unknown keyword '{word.text}'" + did_you_mean(word.text, keywords), word)
