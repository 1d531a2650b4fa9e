"""Execute a LIGGGHTS deck command by command onto a `System` (architecture.md, run contract).

`Interpreter` is the running deck: the System plus everything the interpreter keeps around
it (variables, regions, computes, dumps, thermo, the log), declared in `interp.state`.
Lines are read with `deck.source.read_deck`, substituted with `deck.parser.substitute` when
they are reached, parsed with `deck.parser.parse_line` and dispatched through
`handlers.HANDLERS`.
Flow control (`include`, `jump`, `label`, `next`, `if`) works on a stack of files.

Output follows LIGGGHTS 3.8: every input line is echoed to the log (default `echo log`),
comments and blank lines included, with `&` continuations joined.
"""

from __future__ import annotations

import dataclasses
import io
import os
import sys
from typing import Callable, TextIO

import numpy as np

from pyliggghts.deck.commands import Command
from pyliggghts.deck.errors import DeckError, SourceSpan
from pyliggghts.deck.parser import _reference_end, parse_line, substitute
from pyliggghts.deck.source import LogicalLine, read_deck, read_text
from pyliggghts.engine.errors import RunError
from pyliggghts.engine.system import System
from pyliggghts.interp.dryrun import DryRun
from pyliggghts.interp.handlers import HANDLERS, dry_reference_value, group_function, reference_value, thermo_value
from pyliggghts.interp.runner import RunStopped
from pyliggghts.interp.state import DeckState, Frame, QuitDeck, SessionState, state_fields
from pyliggghts.variables import (UNKNOWN, UnknownValue, VariableError, VariableStore, evaluate_formula,
                                         format_immediate)
from pyliggghts.interp.vocabulary import command_problem
from pyliggghts.output import log as logout
from pyliggghts.output.progress import progress_stream
from pyliggghts.output.dump import atom_column


class Interpreter:
    """A deck being run: the System and everything the interpreter keeps around it. Its
    attributes are the fields declared in `interp.state` (DeckState: reset by `clear`;
    SessionState: kept); the public Python API (`api.Simulation`) holds one."""

    __slots__ = state_fields()

    max_jumps = 100_000  # one `jump` line taken more often in one loop: an endless loop (DeckError)
    max_include_depth = 20  # nested `include` files (as --check); deeper is a cycle or a mistake

    def __init__(self, *, variables: dict | None = None, log_file: str | None = "log.liggghts",
                 screen: TextIO | None = None, echo: str = "log", cwd: str | None = None,
                 engine_run: Callable | None = None, threads: int | None = None, dry_run: bool = False,
                 progress: str = "auto"):
        cwd = cwd or os.getcwd()
        log_path = None if log_file in (None, "none") else _path_in(cwd, log_file)
        session = SessionState(cwd=cwd, threads=default_threads() if threads is None else int(threads),
                               out=logout.Output.open(log_path, screen, echo),
                               variables=VariableStore.from_command_line(variables), engine_run=engine_run,
                               dry=DryRun() if dry_run else None)  # --check: run and write nothing
        # the live progress line goes to a terminal only (`progress`: no | yes | auto)
        session.out.progress_to = None if dry_run else progress_stream(progress, screen)
        for f in dataclasses.fields(SessionState):
            setattr(self, f.name, getattr(session, f.name))
        self.out.both(logout.BANNER + "\n")
        self.reset()

    def reset(self) -> None:
        """`clear`: every DeckState field back to its default (a fresh System)."""
        fresh = DeckState(system=System(threads=self.threads))
        for f in dataclasses.fields(DeckState):
            setattr(self, f.name, getattr(fresh, f.name))

    def _path(self, name: str) -> str:
        return _path_in(self.cwd, name)

    # ---- executing text ----------------------------------------------------------------
    def lookup(self, name: str) -> str:
        """Replacement text of `$x`, `${name}` or `$(expr)` (KeyError if undefined)."""
        try:
            if name.startswith("$("):
                return format_immediate(evaluate_formula(name[2:-1], self.variables, self))
            text = self.variables.text(name, self)
        except VariableError as exc:
            raise DeckError.at(self.current_span, str(exc)) from None
        if text is None:
            if self.dry is not None and name in self.dry.maybe_defined:
                raise UnknownValue(name)  # defined in an `if` branch a dry run did not take
            raise KeyError(name)
        return text

    def execute_line(self, line: LogicalLine) -> None:
        self.current_span = line.span
        line = substitute(line, self.lookup)
        if not line.text.strip():
            return
        cmd = parse_line(line)
        self.execute(cmd)

    def execute(self, cmd: Command) -> None:
        handler = HANDLERS.get(cmd.name)
        if handler is None:
            span = cmd.span
            if len(cmd.name) > 80 and span is not None:  # garbage (a 10 MB line): a short excerpt
                span = dataclasses.replace(span, text=span.text[:120] + " ...", end_column=span.column + 40)
            raise command_problem(cmd.name, span, HANDLERS)
        self.current_span = cmd.span
        try:
            handler(self, cmd)
        except VariableError as exc:
            raise DeckError.at(cmd.span, str(exc)) from None
        except OSError as exc:  # an output file that cannot be opened or written
            raise DeckError.at(cmd.span, logout.describe_os_error(exc)) from None

    # ---- files, echo and flow control --------------------------------------------------
    def push_file(self, path: str, text: str | None = None) -> None:
        # a `jump` loop re-reads its file every pass: parse each (unchanged) file once
        key = None
        if text is None:
            try:
                st = os.stat(path)
                key = (path, st.st_mtime_ns, st.st_size)
            except OSError:
                pass
        cache = self.parsed_files
        if key is not None and key in cache:
            lines, raw = cache[key]
        else:
            if text is None:
                text = read_text(path)
            lines, raw = read_deck(path, text=text), text.splitlines()
            if key is not None:
                cache[key] = (lines, raw)
        self.frames.append(Frame(path, lines, raw))

    def _echo_through(self, frame: Frame, last_line: int, joined: LogicalLine | None) -> None:
        """Echo the physical lines up to `last_line`; the command's own lines as one joined line."""
        first_of_command = joined.span.line if joined is not None else last_line + 1
        while frame.echoed < min(first_of_command - 1, len(frame.raw)):
            self.out.echo(frame.raw[frame.echoed].rstrip())
            frame.echoed += 1
        if joined is not None:
            numbers = [n for n, _ in joined.sources] or [joined.span.line]
            parts = []
            for n in numbers:
                text = frame.raw[n - 1].rstrip() if n - 1 < len(frame.raw) else ""
                if n != numbers[-1] and text.endswith("&"):
                    text = text[:-1]
                parts.append(text)
            joined_text = "".join(parts)
            self.out.echo(joined_text)
            frame.echoed = max(frame.echoed, numbers[-1])
            self._echo_substitutions(joined_text)

    def _echo_substitutions(self, text: str) -> None:
        """LIGGGHTS echoes the line again after each `$` substitution: the text substituted so
        far, the value, then the rest as written (comment already cut), one line per reference."""
        if "$" not in text or self.out.echo_mode == "none":
            return
        text = _strip_comment(text)
        done, k, quote = "", 0, None
        while k < len(text):
            ch = text[k]
            if quote:
                quote = None if ch == quote else quote
            elif ch in "\"'":
                quote = ch
            elif ch == "$":
                try:
                    end, key = _reference_end(text, k, lambda a, b=None: None)
                    value = self.lookup(key)
                except (DeckError, KeyError):
                    return  # the real substitution reports the problem
                done += text[:k] + value
                text, k = text[end:], 0
                self.out.echo(done + text)
                continue
            k += 1

    def run_frames(self, stop_before: str | None = None) -> bool:
        """Execute the file stack; with `stop_before`, stop (True) before the first line whose
        command word is that (e.g. "run"), ready to continue from it."""
        while self.frames:
            frame = self.frames[-1]
            if frame.pc >= len(frame.lines):
                self._echo_through(frame, len(frame.raw), None)
                self.frames.pop()
                continue
            line = frame.lines[frame.pc]
            if stop_before is not None and line.text.split()[:1] == [stop_before]:
                return True
            frame.pc += 1
            self._echo_through(frame, line.span.line, line)
            self.execute_line(line)
        return False

    def jump(self, target: str, label: str | None, span: SourceSpan) -> None:
        """`jump file|SELF [label]`: read `target` from its start, or from after `label`."""
        site = (span.file, span.line) if span is not None else None
        if self.skip_jump:  # the loop of this jump ended: a later loop through it counts afresh
            self.skip_jump = False
            self.jumps.pop(site, None)
            return
        taken = self.jumps[site] = self.jumps.get(site, 0) + 1
        if taken > self.max_jumps:
            raise DeckError.at(span, f"jump taken more than {self.max_jumps} times: the loop never ends",
                               "end it with 'next' on a finite variable (next skips the jump once the "
                               "variable is exhausted) or an 'if' around the jump")
        current = self.frames[-1] if self.frames else None
        if target == "SELF":
            if current is None or current.path in ("<stdin>", "<text>", "<command>"):
                if current is None:
                    raise DeckError.at(span, "jump SELF needs a deck read from a file")
                path, text = current.path, "\n".join(current.raw)
            else:
                path, text = current.path, None
        else:
            path, text = self._path(target), None
        if current is not None:
            self.frames.pop()
        self.push_file(path, text)
        frame = self.frames[-1]
        if label is None:
            return
        for k, line in enumerate(frame.lines):
            words = line.text.split()
            if len(words) >= 2 and words[0] == "label" and words[1] == label:
                frame.pc = k + 1
                frame.echoed = line.span.line  # lines skipped while scanning are not echoed
                return
        raise DeckError.at(span, f"label '{label}' not found in '{path}'")

    def drive(self, stop_before: str | None = None) -> None:
        """Execute the file stack (see `run_frames`); `quit` empties it. Any other failure
        writes its ERROR line, closes the outputs and is raised again."""
        try:
            self.run_frames(stop_before=stop_before)
        except QuitDeck:
            self.frames.clear()
        except BaseException as exc:
            _report_failure(self, exc)
            raise

    def commands(self, text: str) -> None:
        """Execute deck text as a file of its own (`<command>`): its `label`/`jump SELF`/`include`
        work as in a deck, and a deck paused before a `run` stays paused."""
        paused, self.frames = self.frames, []
        try:
            self.push_file("<command>", text)
            self.run_frames()
        except QuitDeck:
            pass
        finally:
            self.frames = paused

    def command(self, text: str) -> None:
        """Execute command text (echoed, variables substituted) in the context of the deck
        being read, which is what `if ... then "jump SELF loop"` needs."""
        for line in read_deck("<command>", text=text):
            self.out.echo(line.text)
            self._echo_substitutions(line.text)
            self.execute_line(line)

    # ---- Environment protocol for formulas -----------------------------------------------
    def thermo_keyword(self, name: str):
        return thermo_value(self, name)

    def compute_value(self, ref: str, index: int | None, per_atom: bool):
        if self.dry is not None:
            return dry_reference_value(self, ref, index, per_atom)
        return reference_value(self, ref, index, per_atom)

    def atom_value(self, name: str):
        if self.system.domain is None:
            raise VariableError(f"atom value '{name}' used before the box exists")
        if self.dry is not None and self.dry.atoms_unknown:
            return UNKNOWN
        return np.asarray(atom_column(self.system.state, self.system.domain, name), dtype=np.float64)

    def atom_value_by_id(self, name: str, atom_id: int):
        from pyliggghts.interp.atoms import atom_value_by_id

        return atom_value_by_id(self, name, atom_id)

    def group_function(self, name: str, args: list[str]):
        return group_function(self, name, args)

    def run_bounds(self):
        return self.run_ramp_steps

    # ---- shutting down -------------------------------------------------------------------
    def close(self) -> None:
        for dump in self.dumps.values():
            dump.close()
        self.out.close()

    def fail(self, message: str) -> None:
        """Write an ERROR line, then close every dump and the log."""
        self.out.both(logout.error_line(message, None))
        self.close()


def _path_in(folder: str, name: str) -> str:
    return name if os.path.isabs(name) else os.path.join(folder, name)


def _strip_comment(text: str) -> str:
    """The text before the first '#' outside quotes."""
    quote = None
    for k, ch in enumerate(text):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            return text[:k]
    return text


def _report_failure(sim: Interpreter, exc: BaseException) -> None:
    if isinstance(exc, RunError):  # names the step and the atoms (RunStopped: also the time step)
        sim.out.both(logout.error_line(f"run stopped: {exc.text if isinstance(exc, RunStopped) else exc}", None))
    elif isinstance(exc, DeckError):
        diag = exc.diagnostics[0] if exc.diagnostics else None
        where = str(diag.span) if diag and diag.span else None
        sim.out.both(logout.error_line(diag.message if diag else str(exc), where))
    elif isinstance(exc, KeyboardInterrupt):
        sim.out.both(logout.error_line(f"interrupted by the user at step {sim.system.step}", None))
    else:
        sim.out.both(logout.error_line(f"{type(exc).__name__}: {exc}", f"step {sim.system.step}"))
    sim.close()


def _run(sim: Interpreter, path: str, text: str | None) -> Interpreter:
    try:
        sim.push_file(path, text)
        sim.run_frames()
    except QuitDeck:
        pass
    except BaseException as exc:
        _report_failure(sim, exc)
        raise
    sim.close()
    return sim


def default_threads() -> int:
    """Engine threads when none are asked for: $PYLIGGGHTS_THREADS, else 1 (like one MPI rank)."""
    value = os.environ.get("PYLIGGGHTS_THREADS", "").strip()
    try:
        return max(1, int(value)) if value else 1
    except ValueError:
        return 1


def run_file(path, *, variables=None, log_file="log.liggghts", screen=sys.stdout, echo="log",
             cwd=None, engine_run=None, threads: int | None = None, progress: str = "auto") -> Interpreter:
    """Run a deck like `liggghts -in path`; DeckError on bad input (outputs closed first).
    `threads`: engine threads (default: $PYLIGGGHTS_THREADS, else 1). `progress`: the live
    progress line on a terminal, `no`, `yes` or `auto` (when the screen is a terminal)."""
    path = os.fspath(path)
    sim = Interpreter(variables=variables, log_file=log_file, screen=screen, echo=echo, cwd=cwd,
                     engine_run=engine_run, threads=threads, progress=progress)
    return _run(sim, path if os.path.isabs(path) or cwd is None else os.path.join(cwd, path), None)


def run_text(text: str, *, variables=None, log_file=None, screen=None, echo="log", cwd=None,
             name="<text>", engine_run=None, threads: int | None = None) -> Interpreter:
    """Run deck text (for tests and stdin); `jump SELF` re-reads the same text."""
    sim = Interpreter(variables=variables, log_file=log_file, screen=screen if screen is not None else io.StringIO(),
                     echo=echo, cwd=cwd, engine_run=engine_run, threads=threads)
    return _run(sim, name, text)
