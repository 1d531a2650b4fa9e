"""numba's compiler context, made ready once before the engine's first kernel, without scipy.

    load_numba_context()

numba reads its typing and lowering tables the first time any kernel is compiled or loaded
from its cache. On the way it imports scipy.linalg to learn whether BLAS is there, which
(with numpy 2's lazy submodules that scipy touches) costs more than the rest of a small
deck's start-up. No kernel here calls BLAS, so the tables are loaded with scipy.linalg hidden:
numba then takes BLAS to be absent, which changes only compiled `np.convolve` /
`np.correlate` (a plain loop instead of the BLAS dot); `np.dot` and `np.linalg` still find
scipy when something compiles them. A process that has already imported scipy.linalg keeps it.
"""

from __future__ import annotations

import importlib.abc
import sys

_READY = False


class _HideScipyLinalg(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "scipy.linalg" or name.startswith("scipy.linalg."):
            raise ModuleNotFoundError(f"No module named {name!r} (hidden while numba loads its tables)",
                                      name=name)
        return None


def load_numba_context() -> None:
    """Load numba's CPU target tables now (once per process)."""
    global _READY
    if _READY:
        return
    from numba.core.registry import cpu_target

    finder = _HideScipyLinalg() if "scipy.linalg" not in sys.modules else None
    if finder is not None:
        sys.meta_path.insert(0, finder)
    try:
        cpu_target.target_context.refresh()
    finally:
        if finder is not None:
            sys.meta_path.remove(finder)
    _READY = True
