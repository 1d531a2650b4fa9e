"""The live progress line of a run on a terminal: steps, particle-steps per second, atoms, ETA.

    stream = progress_stream("auto", screen)      # None: no progress at all
    meter = ProgressMeter(first, last)            # one per `run`
    if meter.due(now): out.progress(meter.line(step, natoms, now))

Only a terminal ever sees it, never the log or a screen redirected to a file, so a log stays
line for line LIGGGHTS 3.8's. Modes (`-progress`): `no`; `auto` (the default) shows it when
the screen is a terminal; `yes` also when the screen is redirected, on stderr or /dev/tty if
one of them is a terminal. The line is built here without a progress library: it must share
the terminal with the thermo rows, which clear it before they are printed (output/log.py).
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from typing import TextIO

MODES = ("no", "yes", "auto")
# seconds between two redraws, and before the first (a short run shows nothing);
# $PYLIGGGHTS_PROGRESS_INTERVAL overrides it (0: every step, for tests)
INTERVAL = 0.5


def redraw_interval() -> float:
    try:
        return max(0.0, float(os.environ.get("PYLIGGGHTS_PROGRESS_INTERVAL", INTERVAL)))
    except ValueError:
        return INTERVAL


def is_terminal(stream) -> bool:
    try:
        return bool(stream is not None and stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def progress_stream(mode: str, screen: TextIO | None) -> TextIO | None:
    """Where the progress line goes for `mode` and this screen: a terminal or None."""
    if mode not in MODES:
        raise ValueError(f"progress mode must be one of {', '.join(MODES)}, not {mode!r}")
    if mode == "no":
        return None
    if is_terminal(screen):
        return screen
    if mode == "auto":
        return None
    if is_terminal(sys.stderr):
        return sys.stderr
    try:
        tty = open("/dev/tty", "w")
    except OSError:
        return None
    return tty


def _duration(seconds: float) -> str:
    seconds = max(0.0, seconds)
    if seconds < 60.0:
        return f"{seconds:.1f} s"
    minutes, secs = divmod(int(seconds + 0.5), 60)
    if minutes < 60:
        return f"{minutes}:{secs:02d}"
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}"


def _rate(particle_steps_per_s: float) -> str:
    for scale, unit in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if particle_steps_per_s >= scale:
            return f"{particle_steps_per_s / scale:.2f} {unit}"
    return f"{particle_steps_per_s:.0f} "


def progress_line(step: int, first: int, last: int, natoms: int, elapsed: float,
                  particle_steps: float) -> str:
    """'step 1200/5000  24% [####      ] 10000 atoms  4.52 M particle-steps/s  3.1 s, ETA 9.8 s'."""
    total = max(last - first, 1)
    done = min(max(step - first, 0), total)
    frac = done / total
    bar = "#" * int(20 * frac)
    rate = particle_steps / elapsed if elapsed > 0 else 0.0
    eta = elapsed / frac - elapsed if frac > 0 else 0.0
    return (f"step {done}/{total} {100 * frac:3.0f}% [{bar:<20s}] {natoms} atoms  "
            f"{_rate(rate)}particle-steps/s  {_duration(elapsed)}, ETA {_duration(eta)}")


@dataclass
class ProgressMeter:
    """The counters of one run's progress line. `due(now)` is the cheap per-step test; the
    particle-steps are summed between redraws from the atom count seen at each redraw."""

    first: int
    last: int
    started: float  # the clock when the steps began (after the setup)
    next_draw: float = field(default=0.0)
    particle_steps: float = 0.0
    interval: float = field(default_factory=redraw_interval)
    _step: int = 0
    _natoms: int = 0

    def __post_init__(self) -> None:
        self.next_draw = self.started + self.interval
        self._step = self.first

    def restart(self, now: float, natoms: int) -> None:
        """The steps begin now (the setup, with any compile, is over)."""
        self.started = now
        self.next_draw = now + self.interval
        self._step, self._natoms = self.first, natoms

    def skip(self, seconds: float, now: float) -> None:
        """Leave `seconds` (a kernel compile during the steps) out of the rate and the ETA."""
        self.started += seconds
        self.next_draw = now + self.interval

    def due(self, now: float) -> bool:
        return now >= self.next_draw

    def line(self, step: int, natoms: int, now: float) -> str:
        # atoms that change between redraws (insertion, lost atoms) are counted at their mean
        self.particle_steps += 0.5 * (natoms + (self._natoms or natoms)) * (step - self._step)
        self._step, self._natoms = step, natoms
        self.next_draw = now + self.interval
        return progress_line(step, self.first, self.last, natoms, now - self.started, self.particle_steps)


def compile_notice() -> str:
    return "compiling kernels for this deck, first run only ... (numba caches them for later runs)"


def compiled_line(seconds: float) -> str:
    return f"kernels compiled in {_duration(seconds)} (not counted in Loop time)"


__all__ = ["INTERVAL", "MODES", "ProgressMeter", "compile_notice", "compiled_line", "is_terminal",
           "progress_line", "progress_stream"]
