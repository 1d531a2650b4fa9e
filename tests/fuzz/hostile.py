"""Helpers for the hostile-input tests: run a deck through the CLI in-process, and check that
every dump frame and the log are whole."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

from pyliggghts.tools import cli

ROOT = Path(__file__).resolve().parents[2]
INPUTS = ROOT / "inputs"
# small decks (a few single atoms, no lattice, no insertion): fast, and their kernels are cached
DECKS = ["hertz_e1", "wall_hertz", "hooke_history", "freeze", "two_runs_pre_no", "history_sort_flip",
         "hooke_viscous", "three_particles_wall"]
# a diagnostic: 'file:line:col: error: ...' (or, for a deck that cannot be read at all, 'error: ...')
DIAGNOSTIC = re.compile(r"^(\S+:\d+:\d+: error: |error: cannot read deck |error: '.*' is not a text file)")


def deck_text(name: str, max_steps: int = 30) -> str:
    path = next((INPUTS / name).glob("in.*"))
    return cap_runs(path.read_text(), max_steps)


def cap_runs(text: str, max_steps: int = 30) -> str:
    """Every `run N` with N > max_steps becomes `run max_steps` (fuzzing is about input, not time)."""
    def cap(m):
        try:
            n = int(m.group(2))
        except ValueError:
            return m.group(0)
        return m.group(1) + (str(max_steps) if n > max_steps else m.group(2))
    return re.sub(r"(?m)^(\s*run\s+)(\S+)", cap, text)


def main(argv: list[str]) -> tuple[int, str, str]:
    """cli.main in-process: (exit status, stdout, stderr); any exception escaping it is a bug."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    return rc, out.getvalue(), err.getvalue()


def assert_clean_exit(rc: int, err: str) -> None:
    """0, or 2 with a `file:line:col: error:` first line; never a traceback."""
    assert "Traceback" not in err
    assert rc in (0, 2), (rc, err[-2000:])
    if rc == 2:
        assert DIAGNOSTIC.match(err), err[:500]


def assert_dump_complete(path: Path) -> int:
    """Every frame of a `dump custom` text file is whole; returns the number of frames."""
    text = path.read_text()
    if not text:
        return 0
    assert text.startswith("ITEM: TIMESTEP\n") and text.endswith("\n"), f"{path}: cut short"
    frames = text.split("ITEM: TIMESTEP\n")[1:]
    for frame in frames:
        lines = frame.splitlines()
        assert lines[1] == "ITEM: NUMBER OF ATOMS" and lines[3].startswith("ITEM: BOX BOUNDS"), path
        n = int(lines[2])
        assert lines[7].startswith("ITEM: ATOMS ") and len(lines) == 8 + n, f"{path}: frame {lines[0]} incomplete"
        width = len(lines[7].split()) - 2
        assert all(len(row.split()) == width for row in lines[8:]), f"{path}: a row is cut short"
    return len(frames)


def assert_outputs_whole(folder: Path) -> None:
    """All dumps in `folder` are whole and the log, if any, ends with a complete line."""
    for path in folder.iterdir():
        if path.is_file() and path.read_bytes()[:15] == b"ITEM: TIMESTEP\n":
            assert_dump_complete(path)
    log = folder / "log.liggghts"
    if log.exists() and log.stat().st_size:
        assert log.read_text(errors="replace").endswith("\n")
