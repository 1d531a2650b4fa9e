"""Screen and log file, shaped like LIGGGHTS 3.8's (manual: thermo_style.html, log.html).

`Output` holds the two streams and the echo setting; messages go to both (`both`), to the
screen only (`screen_only`: LIGGGHTS prints e.g. "Setting atom values ..." there but not in
the log) or follow the echo setting (`echo`). The run summary (loop line, timing block,
histograms, neighbour counters) is built by `run_summary`.
"""

from __future__ import annotations

import errno
import os
import stat
import sys
import time
from dataclasses import dataclass, field
from typing import TextIO

VERSION = "Version LIGGGHTS-PUBLIC 3.8.0, pyliggghts 0.1.0"
BANNER = f"LIGGGHTS ({VERSION})"


def ctime(t: float | None = None) -> str:
    """C ctime() text without the newline ('Sun Dec 13 07:12:43 2026')."""
    return time.ctime(time.time() if t is None else t)


class OutputFileError(OSError):
    """An output file that cannot be opened or written; the message names it and the reason."""


def describe_os_error(exc: OSError) -> str:
    """One line for a failed file operation: OutputFileError's own text, else path and reason."""
    if isinstance(exc, OutputFileError):
        return exc.strerror
    return f"cannot open '{exc.filename}': {exc.strerror}" if exc.filename else (exc.strerror or str(exc))


def write_output(handle, text: str, path: str, what: str, step: int) -> None:
    """Write and flush `text`; OutputFileError naming the file and the step on failure."""
    try:
        handle.write(text)
        handle.flush()
    except OSError as exc:
        raise OutputFileError(exc.errno, f"cannot write {what} '{path}' at step {step}: {exc.strerror}") from None


def same_file(a: str, b: str) -> bool:
    """True when the two paths name one file (an output about to overwrite an input)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def discard(handle) -> None:
    """Close a file whose write failed, dropping what it could not write."""
    try:
        handle.close()
    except OSError:
        pass


def open_output(path: str, mode: str, what: str):
    """open(path, mode) for an output file; OutputFileError naming `what` and the path."""
    try:
        return open(path, mode)
    except OSError as exc:
        raise OutputFileError(exc.errno, f"cannot open {what} '{path}': {exc.strerror}") from None


def open_exclusive(path: str, mode: str, what: str):
    """open_output for a file one run keeps writing (a dump): it is locked while open, so a
    second run writing the same file, in another process or a second dump of this deck, is
    refused instead of interleaving its frames. Opened for appending first, so that a refused
    open does not truncate the other run's file."""
    handle = open_output(path, "a", what)
    try:
        import fcntl
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except (BlockingIOError, PermissionError):
        handle.close()
        raise OutputFileError(errno.EBUSY, f"cannot write {what} '{path}': another run is writing it "
                                           "(two runs, or two dumps of one deck, given one file name)") from None
    except (ImportError, OSError):  # no locks here (another OS, some network file systems)
        pass
    if mode == "w" and stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
        handle.truncate(0)
    return handle


@dataclass
class Output:
    """Screen + log + echo mode ('none' | 'screen' | 'log' | 'both').

    A screen that cannot be written (a closed pipe such as `| head`, stdout on a full disk) is
    dropped and the run goes on writing its files; `screen_error` keeps the first such error.
    A log that cannot be written is closed (what it holds stays) and OutputFileError is raised."""

    screen: TextIO | None = None
    log: TextIO | None = None
    echo_mode: str = "log"
    log_path: str | None = None
    screen_error: OSError | None = None
    # the terminal of the progress line (output/progress.py), None for no progress
    progress_to: TextIO | None = None
    _owned_log: bool = field(default=False, repr=False)
    _progress_shown: bool = field(default=False, repr=False)
    _progress_text: str | None = field(default=None, repr=False)
    _noted: set = field(default_factory=set, repr=False)

    @classmethod
    def open(cls, log_file: str | None, screen: TextIO | None, echo: str = "log") -> "Output":
        has_log = bool(log_file and log_file != "none")
        log = open_output(log_file, "w", "log file") if has_log else None
        return cls(screen=screen, log=log, echo_mode=echo, log_path=log_file if has_log else None,
                   _owned_log=log is not None)

    def _to_screen(self, text: str, flush: bool = False) -> None:
        if self.screen is None:
            return
        try:
            self.screen.write(text)
            if flush:
                self.screen.flush()
        except OSError as exc:  # BrokenPipeError, ENOSPC, EIO: the reader or the disk is gone
            self.screen_error = self.screen_error or exc
            self.screen = None
        except ValueError:  # a screen the caller has closed
            if text:
                raise

    def _to_log(self, text: str) -> None:
        if self.log is None:
            return
        try:
            self.log.write(text)
        except OSError as exc:
            self._log_failed(exc)

    def _log_failed(self, exc: OSError) -> None:
        log, self.log = self.log, None
        if log is not None:
            discard(log)
        self._owned_log = False
        raise OutputFileError(exc.errno, f"cannot write log file '{self.log_path}': {exc.strerror}") from None

    def _to_progress(self, text: str) -> None:
        target = self.progress_to if self.progress_to is not None else self.screen
        if target is self.screen:
            self._to_screen(text, flush=True)
            return
        try:
            target.write(text)
            target.flush()
        except (OSError, ValueError):  # the terminal went away: no more progress
            self.progress_to = None

    def _clear_progress(self) -> None:
        if self._progress_shown:
            self._progress_shown = False
            self._to_progress("\r\033[K")

    def _hide_progress(self) -> bool:
        """Clear the progress line before screen text when both share the terminal."""
        if not self._progress_shown or (self.progress_to is not None and self.progress_to is not self.screen):
            return False
        self._clear_progress()
        return True

    def _show_progress(self) -> None:
        if self._progress_text is not None:
            self._to_progress("\r" + self._progress_text + "\033[K")
            self._progress_shown = True

    def progress(self, text: str) -> None:
        """Overwrite one status line on the terminal (`progress_to`, else the screen); never
        written to the log. Screen text clears it and draws it again below itself."""
        if self.progress_to is not None or self.screen is not None:
            self._progress_text = text
            self._show_progress()

    def end_progress(self) -> None:
        """The run is over: its progress line is cleared for good."""
        self._clear_progress()
        self._progress_text = None

    def progress_note(self, text: str) -> None:
        """A line kept on the progress terminal (the progress line is cleared first)."""
        if self.progress_to is not None:
            self._clear_progress()
            self._to_progress(text.rstrip("\n") + "\n")
            self._show_progress()

    def terminal_note(self, text: str) -> None:
        """A line on the progress terminal, else on a terminal screen; never on a screen
        redirected to a file (it stays LIGGGHTS's) nor in the log."""
        if self.progress_to is not None:
            self.progress_note(text)
        elif self.screen_is_terminal():
            self._to_screen(text.rstrip("\n") + "\n", flush=True)

    def terminal_note_once(self, text: str) -> None:
        """`terminal_note(text)` the first time this session asks for it."""
        if text not in self._noted:
            self._noted.add(text)
            self.terminal_note(text)

    def screen_is_terminal(self) -> bool:
        try:
            return bool(self.screen is not None and self.screen.isatty())
        except (AttributeError, ValueError):
            return False

    def both(self, text: str) -> None:
        shown = self._hide_progress()
        self._to_screen(text)
        self._to_log(text)
        if shown:
            self._show_progress()

    def screen_only(self, text: str) -> None:
        shown = self._hide_progress()
        self._to_screen(text)
        if shown:
            self._show_progress()

    def log_only(self, text: str) -> None:
        self._to_log(text)

    def echo(self, line: str) -> None:
        """Copy one input line to the streams the echo mode names."""
        text = line.rstrip("\n") + "\n"
        shown = self._hide_progress()
        if self.echo_mode in ("screen", "both"):
            self._to_screen(text)
        if self.echo_mode in ("log", "both"):
            self._to_log(text)
        if shown:
            self._show_progress()

    def switch_log(self, path: str | None, append: bool = False) -> None:
        """`log file [append]` / `log none`."""
        self.close_log()
        if path and path != "none":
            self.log = open_output(path, "a" if append else "w", "log file")
            self.log_path = path
            self._owned_log = True

    def flush(self) -> None:
        self._to_screen("", flush=True)
        if self.log is not None:
            try:
                self.log.flush()
            except ValueError:
                pass
            except OSError as exc:
                self._log_failed(exc)

    def close_log(self) -> None:
        if self.log is not None and self._owned_log:
            try:
                self.log.close()
            except OSError as exc:
                self._log_failed(exc)
        self.log = None
        self._owned_log = False

    def close(self) -> None:
        try:
            self.end_progress()
            self.flush()
        finally:
            self.close_log()
            tty, self.progress_to = self.progress_to, None
            if tty is not None and tty is not self.screen and tty not in (sys.stdout, sys.stderr):
                discard(tty)  # /dev/tty, opened for `-progress yes`


def histogram_block(label: str, value: float) -> str:
    """One proc: ave = max = min = value; all counts in the first of ten bins."""
    return ("%-11s%g ave %g max %g min\n" % (label + ":", value, value, value)
            + "Histogram: 1 0 0 0 0 0 0 0 0 0\n")


def loop_line(seconds: float, nsteps: int, natoms: int, procs: int = 1) -> str:
    return "Loop time of %g on %d procs for %d steps with %d atoms, finish time %s\n\n" % (
        seconds, procs, nsteps, natoms, ctime())


def run_summary(seconds: float, nsteps: int, natoms: int, *, pair_time: float = 0.0,
                neigh_time: float = 0.0, comm_time: float = 0.0, output_time: float = 0.0,
                nghost: int = 0, neighbors: int = 0, builds: int = 0, dangerous: int = 0,
                post: bool = True, procs: int = 1) -> str:
    """The text LIGGGHTS prints after a run (without `post no` it is the full block)."""
    out = [loop_line(seconds, nsteps, natoms, procs)]
    if not post:
        return "".join(out)
    other = seconds - pair_time - neigh_time - comm_time - output_time
    total = seconds if seconds > 0 else 1.0
    out.append("\n")
    for name, t in (("Pair ", pair_time), ("Neigh", neigh_time), ("Comm ", comm_time),
                    ("Outpt", output_time), ("Other", other)):
        out.append("%s time (%%) = %g (%g)\n" % (name, t, t / total * 100.0))
    out.append("\n")
    out.append(histogram_block("Nlocal", natoms))
    out.append(histogram_block("Nghost", nghost))
    out.append(histogram_block("Neighs", neighbors))
    out.append("\n")
    out.append("Total # of neighbors = %d\n" % neighbors)
    out.append("Ave neighs/atom = %g\n" % (neighbors / natoms if natoms else 0))
    out.append("Neighbor list builds = %d\n" % builds)
    out.append("Dangerous builds = %d\n" % dangerous)
    return "".join(out)


def setup_lines(memory_mbytes: float) -> str:
    return setup_start() + memory_line(memory_mbytes)


def setup_start() -> str:
    """First line of a run's setup; messages of fix setups follow, then the memory line."""
    return "Setting up run at %s\n\n" % ctime()


def memory_line(memory_mbytes: float) -> str:
    return "Memory usage per processor = %g Mbytes\n" % memory_mbytes


# run-time messages LIGGGHTS writes to the screen only, not to the log [obs]
SCREEN_ONLY_PREFIXES = ("INFO: Resetting random generator", "insertion: proc ")


def is_screen_only(line: str) -> bool:
    return line.startswith(SCREEN_ONLY_PREFIXES)


def lost_line(lost: int, first_step: int | None, last_step: int | None) -> str:
    """pyliggghts's own closing note on particles that left the domain (silent in LIGGGHTS)."""
    if lost == 0:
        return "Lost atoms: none left the domain\n"
    when = f"at step {first_step}" if first_step == last_step else f"between steps {first_step} and {last_step}"
    return f"Lost atoms: {lost} particle{'s' if lost != 1 else ''} left the domain {when}\n"


def error_line(message: str, where: str | None) -> str:
    return f"ERROR: {message}" + (f" ({where})" if where else "") + "\n"


def warning_line(message: str, where: str | None = None) -> str:
    return f"WARNING: {message}" + (f" ({where})" if where else "") + "\n"


def stdout() -> TextIO:
    return sys.stdout
