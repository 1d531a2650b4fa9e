"""numba's compiler context, made ready once before the engine's first kernel, without the
optional modules it probes for (scipy.linalg, cffi).

    load_numba_context()

numba reads its typing and lowering tables the first time any kernel is compiled or loaded
from its cache. On the way it imports scipy.linalg to learn whether BLAS is there (which,
with numpy 2's lazy submodules that scipy touches, costs more than the rest of a small
deck's start-up) and cffi with its C parser to type cffi functions. No kernel here calls
BLAS or cffi, so the tables are loaded with both hidden: numba then takes BLAS to be absent,
which changes only compiled `np.convolve` / `np.correlate` (a plain loop instead of the BLAS
dot; `np.dot` and `np.linalg` still find scipy when something compiles them), and cannot type
cffi functions in this process. A module the process has already imported stays usable.
"""

from __future__ import annotations

import importlib.abc
import sys

HIDDEN = ("scipy.linalg", "cffi")
_READY = False


class _Hide(importlib.abc.MetaPathFinder):
    def __init__(self, names: tuple[str, ...]) -> None:
        self.names = names

    def find_spec(self, name, path=None, target=None):
        if any(name == n or name.startswith(n + ".") for n in self.names):
            raise ModuleNotFoundError(f"No module named {name!r} (hidden while numba loads its tables)",
                                      name=name)
        return None


def load_numba_context() -> None:
    """Load numba's CPU target tables now (once per process)."""
    global _READY
    if _READY:
        return
    from numba.core.registry import cpu_target

    finder = _Hide(tuple(n for n in HIDDEN if n not in sys.modules))
    sys.meta_path.insert(0, finder)
    try:
        cpu_target.target_context.refresh()
    finally:
        sys.meta_path.remove(finder)
    _READY = True
