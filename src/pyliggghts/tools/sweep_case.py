"""One case of a sweep, run in its own folder: `run_case(case) -> CaseResult`.

`run_case` is a module-level function of one picklable argument, so any
`concurrent.futures.Executor` (a process pool, Dask's `Client.get_executor()`, mpi4py's
`MPIPoolExecutor`) can call it. It runs the deck in the calling process, as
`pyliggghts -var NAME VALUE ... deck` run in the case folder would (the same interpreter
call, one engine thread): the dumps are the same bytes. The files the deck reads are copied
into the folder under the relative names the deck uses (files over 8 MiB are symbolic
links), so the run finds them there.

The folder holds `log.liggghts`, `screen.txt` (what the terminal would show), the deck's
dumps, `case.json` (the case) and, once the case has finished, `result.json` (the
CaseResult): its presence is what marks the case done for `--resume`.

Values the deck reports (its `print` lines, read from `screen.txt`): a line that is only
`NAME = VALUE` (several such pairs may share a line, separated by spaces or commas),
`NAME: VALUE` or `NAME VALUE`, with NAME an identifier and VALUE a number. So
`print "angle ${angle}"` or `print "angle = ${angle} height = ${h}"` are picked up; when a
deck prints a name twice the last value counts.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import sys
import time
import traceback
from dataclasses import asdict, dataclass, field

NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?(?:nan|inf)"
_PAIR = re.compile(rf"([A-Za-z_][A-Za-z0-9_.]*)\s*=\s*({NUMBER})(?=[\s,;]|$)")
_SINGLE = re.compile(rf"^\s*([A-Za-z_][A-Za-z0-9_.]*)\s*:?\s+({NUMBER})\s*$|^\s*([A-Za-z_][A-Za-z0-9_.]*):({NUMBER})\s*$")
_SEPARATORS = re.compile(r"[\s,;]*")

RESULT_FILE = "result.json"
CASE_FILE = "case.json"
SCREEN_FILE = "screen.txt"
LOG_FILE = "log.liggghts"
LINK_ABOVE = 8 << 20  # input files larger than this (meshes) are linked, smaller ones copied


@dataclass(frozen=True)
class Case:
    """A deck and its `-var` values, to be run in `folder` (absolute paths).

    variables: (name, value text) pairs; inputs: files the deck reads (relative to the
    deck's folder); out_folders: folders its outputs go to (made in the case folder)."""

    deck: str
    variables: tuple[tuple[str, str], ...]
    folder: str
    key: str
    inputs: tuple[str, ...] = ()
    out_folders: tuple[str, ...] = ()

    @property
    def values(self) -> dict[str, str]:
        return dict(self.variables)


@dataclass
class CaseResult:
    """What one case gave. status: "ok" or "failed" (then `error`, one line, says why);
    seconds: wall time of the run in the worker; thermo: the last thermo row (header name →
    value, full precision); printed: the values the deck printed (see the module doc)."""

    key: str
    variables: dict[str, str]
    status: str
    seconds: float
    folder: str
    error: str = ""
    thermo: dict[str, float | int] = field(default_factory=dict)
    printed: dict[str, float] = field(default_factory=dict)
    worker: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=1, allow_nan=True)

    @classmethod
    def from_json(cls, text: str) -> CaseResult:
        return cls(**json.loads(text))


def printed_values(text: str) -> dict[str, float]:
    """The `NAME = VALUE` / `NAME: VALUE` / `NAME VALUE` lines of a run's screen text."""
    found: dict[str, float] = {}
    for line in text.splitlines():
        pairs = list(_PAIR.finditer(line))
        if pairs and not _SEPARATORS.sub("", _PAIR.sub("", line)):
            for m in pairs:
                found[m.group(1)] = float(m.group(2))
            continue
        m = _SINGLE.match(line)
        if m:
            name, value = (m.group(1), m.group(2)) if m.group(1) else (m.group(3), m.group(4))
            found[name] = float(value)
    return found


def last_thermo_row(interpreter) -> dict[str, float]:
    """The last thermo row the run printed, by header name (`c_name` → `name`, as in the log)."""
    from pyliggghts.output.thermo import INT_KEYWORDS, header_cell

    if not interpreter.thermo_rows:
        return {}
    _, keywords, values = interpreter.thermo_rows[-1]
    return {header_cell(k).strip(): (int(v) if k in INT_KEYWORDS else float(v))
            for k, v in zip(keywords, values)}


def one_line(exc: BaseException) -> str:
    """An error as one line: a DeckError's `file:line:col: error: ...`, else `Type: message`."""
    from pyliggghts.deck.errors import DeckError

    text = str(exc).strip()
    if isinstance(exc, DeckError):
        return text.splitlines()[0] if text else "DeckError"
    first = text.splitlines()[0] if text else ""
    return f"{type(exc).__name__}: {first}" if first else type(exc).__name__


def prepare_folder(case: Case) -> None:
    """A clean case folder: what an interrupted earlier try left is removed; the deck's input
    files are copied (linked when large) and its output folders made."""
    if os.path.isdir(case.folder):
        shutil.rmtree(case.folder)
    os.makedirs(case.folder)
    base = os.path.dirname(case.deck)
    for rel in case.out_folders:
        os.makedirs(os.path.join(case.folder, rel), exist_ok=True)
    for rel in case.inputs:
        target = os.path.join(case.folder, rel)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        source = os.path.join(base, rel)
        if os.path.getsize(source) <= LINK_ABOVE:
            shutil.copyfile(source, target)  # a copy: a run that writes it cannot change the deck's folder
        else:
            try:
                os.symlink(source, target)
            except OSError:
                shutil.copyfile(source, target)
    with open(os.path.join(case.folder, CASE_FILE), "w", encoding="utf-8") as fh:
        json.dump({"deck": case.deck, "variables": case.values, "key": case.key}, fh, indent=1)


def write_result(result: CaseResult) -> None:
    """result.json, written whole or not at all (renamed into place)."""
    path = os.path.join(result.folder, RESULT_FILE)
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(result.to_json())
    os.replace(tmp, path)


def read_result(folder: str, key: str) -> CaseResult | None:
    """The stored result of the case with this key, or None (absent, unreadable, other key)."""
    try:
        with open(os.path.join(folder, RESULT_FILE), encoding="utf-8") as fh:
            result = CaseResult.from_json(fh.read())
    except (OSError, ValueError, TypeError):
        return None
    return result if result.key == key else None


def _single_threaded() -> None:
    # numba reads its thread count once, at import; a worker that has not loaded it yet gets one
    if "numba" not in sys.modules:
        os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def _worker_name() -> str:
    import socket

    return f"{socket.gethostname()}:{os.getpid()}"


def run_case(case: Case) -> CaseResult:
    """Run one case in its folder and return (and store as result.json) what it gave. A deck
    error or a failed run is a result with status "failed", never an exception."""
    _single_threaded()
    start = time.perf_counter()
    interpreter = None
    error = ""
    try:
        prepare_folder(case)
        from pyliggghts.interp.interpreter import run_file

        with open(os.path.join(case.folder, SCREEN_FILE), "w", encoding="utf-8") as screen:
            interpreter = run_file(case.deck, variables={k: [v] for k, v in case.variables},
                                   log_file=LOG_FILE, screen=screen, echo="log", cwd=case.folder, threads=1)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # a bad value, a blow-up, a bug: recorded, the sweep goes on
        error = one_line(exc)
        if not error:
            error = traceback.format_exc().strip().splitlines()[-1]
    seconds = time.perf_counter() - start
    try:
        with open(os.path.join(case.folder, SCREEN_FILE), encoding="utf-8", errors="replace") as fh:
            printed = printed_values(fh.read())
    except OSError:
        printed = {}
    result = CaseResult(key=case.key, variables=case.values, status="failed" if error else "ok",
                        seconds=seconds, folder=case.folder, error=error,
                        thermo=last_thermo_row(interpreter) if interpreter is not None else {},
                        printed=printed,
                        worker=_worker_name())
    if os.path.isdir(case.folder):
        write_result(result)
    return result
