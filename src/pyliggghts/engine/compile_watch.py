"""Notice numba compiling during a run (not loading from its on-disk cache).

    with CompileWatch(on_start=lambda: print("compiling ...")) as watch:
        loop.run(...)
    watch.spans   # [(clock at start, seconds)] of each outermost compile

numba signals "numba:compile" only on a cache miss, around the compile of one dispatcher
(nested compiles of the functions it calls are nested events), so a warm cache reports
nothing and costs nothing: the listener is called only while compiling.
"""

from __future__ import annotations

import time
from typing import Callable

from numba.core import event


class _Listener(event.Listener):
    def __init__(self, watch: "CompileWatch"):
        self.watch = watch

    def on_start(self, ev) -> None:
        self.watch._enter()

    def on_end(self, ev) -> None:
        self.watch._leave()


class CompileWatch:
    """Context manager: `on_start()` at the first compile, `on_end(seconds)` after each
    outermost compile; `spans` and `seconds` say when and how long."""

    def __init__(self, on_start: Callable[[], None] | None = None,
                 on_end: Callable[[float], None] | None = None):
        self.on_start = on_start
        self.on_end = on_end
        self.spans: list[tuple[float, float]] = []
        self._depth = 0
        self._t0 = 0.0
        self._scope = None

    @property
    def seconds(self) -> float:
        return sum(s for _, s in self.spans)

    def seconds_after(self, clock: float) -> float:
        """Compile seconds of the compiles that began at or after `clock`."""
        return sum(s for t, s in self.spans if t >= clock)

    def _enter(self) -> None:
        if self._depth == 0:
            self._t0 = time.perf_counter()
            if not self.spans and self.on_start is not None:
                self.on_start()
        self._depth += 1

    def _leave(self) -> None:
        self._depth -= 1
        if self._depth == 0:
            seconds = time.perf_counter() - self._t0
            self.spans.append((self._t0, seconds))
            if self.on_end is not None:
                self.on_end(seconds)

    def __enter__(self) -> "CompileWatch":
        self._scope = event.install_listener("numba:compile", _Listener(self))
        self._scope.__enter__()
        return self

    def __exit__(self, *exc) -> bool:
        scope, self._scope = self._scope, None
        scope.__exit__(*exc)
        return False
