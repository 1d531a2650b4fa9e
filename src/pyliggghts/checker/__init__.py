"""`pyliggghts --check`: the interpreter's dry run over a deck, every problem collected.

    analyse(path, variables=None, text=None, cwd=None) -> CheckReport   (diagnostics + summary)
    check(path, variables=None) -> list[Diagnostic]

Nothing here knows a command: the lines go through the interpreter's own handlers in its
dry-run mode (interp.dryrun), so --check accepts what a run accepts and refuses it at the same
line with the same message. This package adds only the collection (go on after an error), a
few advisory warnings and the summary of a clean deck.
"""

from pyliggghts.checker.analyse import CheckReport, analyse, check

__all__ = ["CheckReport", "analyse", "check"]
