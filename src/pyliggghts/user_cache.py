"""The per-user cache directory pyliggghts keeps derived files in (the deck parser's tables).

    cache_dir() -> Path | None

`$PYLIGGGHTS_CACHE_DIR` if set, else `$XDG_CACHE_HOME/pyliggghts`, else
`~/.cache/pyliggghts`; None when it cannot be created (a read-only home): callers then
build what they wanted to cache. Files in it are named by a hash of everything they
derive from, so a stale file is never read, only left behind. numba's compiled kernels are
not kept here but beside the sources (numba's own cache, `$NUMBA_CACHE_DIR`).
"""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path | None:
    env = os.environ.get("PYLIGGGHTS_CACHE_DIR")
    if env:
        path = Path(env)
    else:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        path = Path(base) / "pyliggghts"
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return path if os.access(path, os.W_OK | os.R_OK) else None


def write_atomically(path: Path, data: bytes) -> bool:
    """Write `data` to `path` through a temporary file and a rename, so a process reading
    the file meanwhile sees the old one or the whole new one; False when it cannot."""
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
        return True
    except OSError:
        try:
            tmp.unlink()
        except OSError:
            pass
        return False
