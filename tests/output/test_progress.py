"""The live progress line: on a terminal (a pseudo-terminal here), never in the log or a
redirected screen; the log is the same with and without it; the compile notice."""

from __future__ import annotations

import io
import os
import pty
import re
import select
import subprocess
import sys
from pathlib import Path

import pytest

from pyliggghts.output import log
from pyliggghts.output.progress import ProgressMeter, progress_line, progress_stream

ROOT = Path(__file__).resolve().parents[2]
HEADON = ROOT / "inputs" / "hertz_headon" / "in.hertz_headon"
TIMES = re.compile(r"^(LIGGGHTS \(Version|Setting up run at|Loop time|Pair  time|Neigh time|Comm  time|"
                   r"Outpt time|Other time).*$", re.M)


def deck(tmp_path: Path, steps: int = 400) -> str:
    """The head-on collision (2 atoms, hertz/history), no dump, `run steps`."""
    text = HEADON.read_text()
    text = re.sub(r"^dump.*\n", "", text, flags=re.M).replace("run 3000", f"run {steps}")
    (tmp_path / "in.deck").write_text(text)
    return "in.deck"


def run_on_pty(tmp_path: Path, *args: str, stdout_file: str | None = None) -> tuple[str, str]:
    """`python -m pyliggghts -in in.deck ARGS` with stderr (and stdout unless `stdout_file`)
    on a pseudo-terminal; returns (what the terminal showed, the log)."""
    master, slave = pty.openpty()
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), PYLIGGGHTS_PROGRESS_INTERVAL="0")
    out = open(tmp_path / stdout_file, "w") if stdout_file else slave
    try:
        proc = subprocess.Popen([sys.executable, "-m", "pyliggghts", "-in", deck(tmp_path), *args],
                                cwd=tmp_path, stdin=subprocess.DEVNULL, stdout=out, stderr=slave, env=env)
    finally:
        os.close(slave)
        if stdout_file:
            out.close()
    chunks = []
    while True:
        ready, _, _ = select.select([master], [], [], 120)
        if not ready:
            proc.kill()
            break
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO: every writer of the terminal has closed it
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    assert proc.wait(timeout=60) == 0
    return b"".join(chunks).decode(), (tmp_path / "log.liggghts").read_text()


def log_without_progress(tmp_path: Path) -> str:
    """The same deck run in this process with `progress="no"` and a plain screen."""
    from pyliggghts.interp.interpreter import run_file

    quiet = tmp_path / "quiet"
    quiet.mkdir()
    run_file(deck(quiet), cwd=str(quiet), screen=io.StringIO(), progress="no")
    return (quiet / "log.liggghts").read_text()


def test_progress_line_on_a_terminal_and_never_in_the_log(tmp_path):
    shown, logged = run_on_pty(tmp_path)  # -progress auto, the screen is the terminal
    lines = re.findall(r"\rstep (\d+)/400 +\d+% \[#* *\] 2 atoms  [\d.]+ k?particle-steps/s  [\d.]+ s, ETA", shown)
    assert len(lines) > 100 and lines[-1] == "400"
    assert re.search(r"\x1b\[K +400 +2 +0.000230", shown)  # the thermo rows are still on the screen
    assert "particle-steps" not in logged and "\r" not in logged and "\033" not in logged
    # the same log as without the progress line (up to the clock times LIGGGHTS prints too)
    assert TIMES.sub(r"\1", logged) == TIMES.sub(r"\1", log_without_progress(tmp_path))


def test_redirected_screen_gets_no_progress_yes_puts_it_on_stderr(tmp_path):
    shown, logged = run_on_pty(tmp_path, "-progress", "yes", stdout_file="screen.txt")
    screen = (tmp_path / "screen.txt").read_text()
    assert "particle-steps/s" in shown and "particle-steps" not in screen + logged
    assert "\r" not in screen and "\033" not in screen and re.search(r"\n +400 +2 +0.000230", screen)
    assert TIMES.sub(r"\1", logged) == TIMES.sub(r"\1", log_without_progress(tmp_path))


def test_auto_shows_nothing_when_the_screen_is_not_a_terminal(tmp_path):
    from pyliggghts.interp.interpreter import Interpreter

    sim = Interpreter(log_file=None, screen=io.StringIO())  # auto, the default
    assert sim.out.progress_to is None
    tty = Tty()
    assert Interpreter(log_file=None, screen=tty).out.progress_to is tty
    assert Interpreter(log_file=None, screen=tty, progress="no").out.progress_to is None


def test_cli_refuses_a_bad_progress_mode(capsys):
    from pyliggghts.tools.cli import main

    assert main(["-progress", "sometimes", "in.x"]) == 2
    assert "-progress takes no, yes or auto, not 'sometimes'" in capsys.readouterr().err


class Tty(io.StringIO):
    def isatty(self):
        return True


class FakeEngine:
    """Steps without physics (the atoms stay put), calling on_step like engine.loop.run."""

    def __call__(self, system, nsteps, *, pre=True, on_step=None):
        on_step(system.step)
        for _ in range(nsteps):
            system.step += 1
            on_step(system.step)


def test_progress_stream_modes():
    tty, plain = Tty(), io.StringIO()
    assert progress_stream("auto", tty) is tty and progress_stream("yes", tty) is tty
    assert progress_stream("auto", plain) is None and progress_stream("no", tty) is None
    assert progress_stream("auto", None) is None
    with pytest.raises(ValueError):
        progress_stream("maybe", tty)


def test_meter_counts_particle_steps_and_leaves_compiles_out():
    meter = ProgressMeter(100, 1100, started=10.0, interval=0.5)
    assert not meter.due(10.2) and meter.due(10.5)
    meter.restart(10.0, 1000)
    assert meter.line(300, 1000, 12.0) == progress_line(300, 100, 1100, 1000, 2.0, 200_000.0)
    assert "100.00 kparticle-steps/s  2.0 s, ETA 8.0 s" in progress_line(300, 100, 1100, 1000, 2.0, 200_000.0)
    meter.skip(3.0, 15.0)  # a 3 s compile: out of the rate
    line = meter.line(500, 2000, 16.0)  # 200 steps with 1000 → 2000 atoms: 300 000 more
    assert "step 400/1000  40%" in line and "2000 atoms  166.67 kparticle-steps/s  3.0 s, ETA 4.5 s" in line


def test_compile_notice_goes_to_the_progress_terminal_only(tmp_path):
    """A run whose engine compiles a function says so on the terminal, not in the log."""
    import numba

    from pyliggghts.interp.interpreter import Interpreter

    def compiling_engine(system, nsteps, *, pre=True, on_step=None):
        fresh = numba.njit(lambda k: k + 1)  # a new function: compiled now
        on_step(system.step)
        for _ in range(nsteps):
            system.step += 1
            fresh(system.step)
            on_step(system.step)

    text = HEADON.read_text().replace("run 3000", "run 5")
    logs, shown = [], []
    for terminal in (None, Tty()):
        screen = io.StringIO()
        engine = compiling_engine if terminal is not None else FakeEngine()
        sim = Interpreter(log_file=f"log.{len(logs)}", screen=screen, cwd=str(tmp_path), engine_run=engine)
        sim.out.progress_to = terminal
        sim.push_file("<deck>", text)
        sim.run_frames()
        if terminal is not None:
            shown.append(terminal.getvalue())
        sim.close()
        assert "compil" not in screen.getvalue()
        logs.append((tmp_path / f"log.{len(logs)}").read_text())
    assert shown[0].count("compiling kernels for this deck, first run only ... (numba caches them for "
                          "later runs)\n") == 1
    assert re.search(r"kernels compiled in [\d.]+ s \(not counted in Loop time\)\n", shown[0])
    assert "compil" not in logs[1] and re.search(r"\n +5 +2 +0.000230", logs[1])
    assert TIMES.sub(r"\1", logs[0]) == TIMES.sub(r"\1", logs[1])


def test_a_compile_during_the_steps_is_taken_out_of_loop_time_and_its_parts():
    from pyliggghts.interp.runner import without_compile

    # 10 s loop: pair 6, neigh 1, comm 1, output 1 (other 1); a 3 s compile inside the pair timer
    seconds, parts = without_compile(10.0, [6.0, 1.0, 1.0, 1.0], 3.0)
    assert seconds == 7.0 and parts == [4.0, 1.0, 1.0, 1.0]
    assert without_compile(10.0, [6.0, 1.0, 1.0, 1.0], 0.5) == (9.5, [6.0, 1.0, 1.0, 1.0])
    assert without_compile(1.0, [0.5, 0.5, 0.0, 0.0], 5.0) == (0.0, [0.0, 0.0, 0.0, 0.0])


def test_a_terminal_note_once_is_shown_once_and_only_on_a_terminal():
    from pyliggghts.output.log import Output

    for progress_to, screen in ((Tty(), io.StringIO()), (None, Tty()), (None, io.StringIO())):
        out = Output(screen=screen, progress_to=progress_to)
        for _ in range(3):
            out.terminal_note_once("compiling ...")
        out.terminal_note("compiled in 1 s")
        shown = (progress_to or screen).getvalue()
        if progress_to is None and not screen.isatty():
            assert shown == ""
        else:
            assert shown.count("compiling ...\n") == 1 and shown.count("compiled in 1 s\n") == 1
        if progress_to is not None:
            assert screen.getvalue() == ""
