"""Many runs of one deck: `sweep(deck, cases, executor=None) -> SweepResult`.

    from pyliggghts import sweep
    result = sweep("in.heap", [{"mu": 0.2, "mur": 0.1}, {"mu": 0.4, "mur": 0.1}])
    result.table            # numpy structured array, one row per case
    result.frame()          # the same as a pandas DataFrame (needs pandas)

Each case runs in `<out>/case_<key[:16]>/` (see tools/sweep_case.py for its files and for which
printed values are picked up); `<out>/sweep.csv` is the table. `executor`:
- None: a local process pool (`workers` processes, default the CPU count), started with
  forkserver (spawn where there is none: numba's threading layer is not fork-safe), one
  numba thread per worker; workers load the compiled kernels from numba's disk cache and keep
  them for every later case;
- "serial": every case in this process, one after the other;
- "mpi": mpi4py.futures.MPIPoolExecutor (`mpiexec -n N python -m mpi4py.futures -m pyliggghts sweep ...`);
- "tcp://host:port" (any Dask scheduler address) or a `dask.distributed.Client`: the Dask cluster;
- any `concurrent.futures.Executor` (its `submit` is called with `run_case` and one Case).

A case is keyed by the hash of the deck, the files it reads and its variables
(tools/sweep_cases.py); with `resume=True` a case whose folder holds a result with its key is
not run again (failed ones neither, unless `retry_failed=True`).
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import math
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from pyliggghts.tools.sweep_case import Case, CaseResult, read_result, run_case
from pyliggghts.tools.sweep_cases import SweepSpecError, case_key, deck_inputs, normalise_cases

TABLE_FILE = "sweep.csv"
FIXED_FRONT = ("case", "key")
FIXED_MIDDLE = ("status", "seconds")
FIXED_BACK = ("error", "folder")


# ---- the table ------------------------------------------------------------------------------

@dataclass
class SweepResult:
    """The cases of a sweep in the order asked, and where their folders are.

    `names`: the swept variables; `cases`: one CaseResult each; `resumed`: how many were read
    back from an earlier run instead of run."""

    deck: str
    out: str
    names: list[str]
    cases: list[CaseResult]
    resumed: int = 0

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.cases)

    @property
    def failed(self) -> list[CaseResult]:
        return [c for c in self.cases if not c.ok]

    def _layout(self) -> tuple[dict[str, str], dict[str, str]]:
        """Thermo and printed names → their columns (a name already taken gets a prefix)."""
        taken = set(FIXED_FRONT) | set(self.names) | set(FIXED_MIDDLE) | set(FIXED_BACK)
        thermo, printed = {}, {}
        for case in self.cases:
            thermo.update(dict.fromkeys(n for n in case.thermo if n not in thermo))
        for name in thermo:
            thermo[name] = "thermo." + name if name in taken else name
        taken |= set(thermo.values())
        for case in self.cases:
            printed.update(dict.fromkeys(n for n in case.printed if n not in printed))
        for name in printed:
            printed[name] = "print." + name if name in taken else name
        return thermo, printed

    def columns(self) -> list[str]:
        """case, key, the variables, status, seconds, the last thermo row's columns, the
        printed values, error, folder; a thermo or printed name already taken by an earlier
        column gets a `thermo.` / `print.` prefix."""
        thermo, printed = self._layout()
        return [*FIXED_FRONT, *self.names, *FIXED_MIDDLE, *thermo.values(), *printed.values(), *FIXED_BACK]

    def rows(self) -> list[dict]:
        """One dict per case, keys `columns()` (a value the case lacks is None)."""
        thermo, printed = self._layout()
        cols = self.columns()
        out = []
        for k, case in enumerate(self.cases):
            row = dict.fromkeys(cols)
            row.update({n: case.variables.get(n) for n in self.names})
            row.update({thermo[n]: v for n, v in case.thermo.items()})
            row.update({printed[n]: v for n, v in case.printed.items()})
            row.update(case=k, key=case.key, status=case.status, seconds=case.seconds, error=case.error,
                       folder=os.path.relpath(case.folder, self.out))
            out.append(row)
        return out

    @property
    def table(self) -> np.ndarray:
        """The rows as a numpy structured array: numbers as float64 (NaN where missing), `case`
        as int64, text columns as unicode."""
        return structured(self.columns(), [[r[c] for c in self.columns()] for r in self.rows()])

    def frame(self):
        """The table as a pandas DataFrame (ImportError with a hint when pandas is missing)."""
        try:
            import pandas
        except ImportError:
            raise ImportError("frame() needs pandas (pip install pandas); result.table is the same "
                              "table as a numpy structured array") from None
        return pandas.DataFrame(self.table)

    def write_csv(self, path: str | None = None) -> str:
        """Write the table (numbers at full precision, missing values empty); returns the path."""
        path = path or os.path.join(self.out, TABLE_FILE)
        cols = self.columns()
        tmp = path + ".tmp"
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(cols)
            for row in self.rows():
                writer.writerow([_cell(row[c]) for c in cols])
        os.replace(tmp, path)
        return path


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _as_float(text) -> float | None:
    if text is None or text == "":
        return math.nan
    if isinstance(text, (int, float)):
        return float(text)
    try:
        return float(text)
    except ValueError:
        return None


def structured(columns: list[str], rows: list[list]) -> np.ndarray:
    """Rows of values (numbers or text) → a structured array; a column is float64 when every
    non-empty value reads as a number, else text."""
    fields, data = [], []
    for j, name in enumerate(columns):
        values = [row[j] for row in rows]
        if name == "case":
            fields.append((name, np.int64))
            data.append([int(v) for v in values])
            continue
        numbers = [_as_float(v) for v in values]
        if name not in ("key", "status", "error", "folder") and all(v is not None for v in numbers):
            fields.append((name, np.float64))
            data.append(numbers)
        else:
            text = ["" if v is None else str(v) for v in values]
            fields.append((name, f"U{max([1] + [len(t) for t in text])}"))
            data.append(text)
    out = np.zeros(len(rows), dtype=fields)
    for (name, _), column in zip(fields, data):
        out[name] = column
    return out


def read_table(path: str) -> np.ndarray:
    """A sweep.csv back as the structured array `SweepResult.table` gives."""
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        columns = next(reader)
        rows = list(reader)
    return structured(columns, rows)


# ---- executors ------------------------------------------------------------------------------

class SerialExecutor(cf.Executor):
    """Runs each submitted call at once, in this process (a done Future comes back)."""

    def submit(self, fn, /, *args, **kwargs):
        future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:
            future.set_exception(exc)
        return future


def _init_worker() -> None:
    # before numba is imported in this worker: one thread, whatever the parent had
    os.environ["NUMBA_NUM_THREADS"] = "1"
    os.environ["OMP_NUM_THREADS"] = "1"
    os.environ["PYLIGGGHTS_THREADS"] = "1"


def local_pool(workers: int | None = None) -> cf.ProcessPoolExecutor:
    """A process pool of `workers` (default: CPU count) processes, forkserver or spawn started."""
    import multiprocessing

    method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
    return cf.ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1,
                                  mp_context=multiprocessing.get_context(method), initializer=_init_worker)


def dask_client(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise SweepSpecError("a Dask scheduler needs dask.distributed: pip install 'pyliggghts[dask]'") from None
    try:
        return Client(address)
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepSpecError(f"cannot reach the Dask scheduler at {address}: {exc}") from None


def mpi_pool(workers: int | None = None):
    try:
        from mpi4py.futures import MPIPoolExecutor
    except ImportError:
        raise SweepSpecError("--executor mpi needs mpi4py (pip install mpi4py, with an MPI library)") from None
    # main=False: spawned workers must not run this program's main module (the `pyliggghts` command)
    return MPIPoolExecutor(max_workers=workers, main=False) if workers else MPIPoolExecutor(main=False)


@dataclass
class _Backend:
    """The executor a sweep submits to, how many cases it runs at once (None: unknown), and
    what to close at the end (what the sweep opened itself)."""

    executor: cf.Executor
    slots: int | None
    owned: list = field(default_factory=list)

    def close(self, cancel: bool = False) -> None:
        for thing in self.owned:
            if isinstance(thing, cf.Executor):
                thing.shutdown(wait=not cancel, cancel_futures=cancel)
            else:
                thing.close()


def _dask_slots(client) -> int | None:
    try:
        workers = client.scheduler_info()["workers"].values()
        return sum(int(w.get("nthreads", 1)) for w in workers) or None
    except Exception:
        return None


def resolve_executor(executor, workers: int | None = None) -> _Backend:
    """`executor` as `sweep` takes it (see the module doc) → the executor to submit to."""
    if executor is None or executor == "local":
        pool = local_pool(workers)
        return _Backend(pool, pool._max_workers, [pool])
    if executor == "serial":
        return _Backend(SerialExecutor(), 1)
    if executor == "mpi":
        pool = mpi_pool(workers)
        return _Backend(pool, workers, [pool])
    if isinstance(executor, str):
        if "://" not in executor:
            raise SweepSpecError(f"unknown executor '{executor}' (local, serial, mpi or a Dask scheduler address)")
        client = dask_client(executor)
        return _Backend(client.get_executor(pure=False), _dask_slots(client), [client])
    if hasattr(executor, "get_executor") and hasattr(executor, "scheduler_info"):  # a dask Client
        return _Backend(executor.get_executor(pure=False), _dask_slots(executor))
    if hasattr(executor, "submit"):
        return _Backend(executor, getattr(executor, "_max_workers", None))
    raise SweepSpecError(f"executor {executor!r} has no submit()")


# ---- progress -------------------------------------------------------------------------------

def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    return f"{h}:{rest // 60:02d}:{rest % 60:02d}" if h else f"{rest // 60:02d}:{rest % 60:02d}"


class Progress:
    """Cases done / running / failed and the ETA, on `stream`. On a terminal one line redrawn
    in place; otherwise one line per finished case, at most every `every` seconds, and the
    last one always. Failures are printed as they come, each on its own line."""

    def __init__(self, total: int, resumed: int, stream=None, every: float = 10.0):
        self.total, self.resumed = total, resumed
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every = every
        self.start = time.perf_counter()
        self.last = -math.inf

    def line(self, done: int, failed: int, running: int) -> str:
        elapsed = time.perf_counter() - self.start
        ran = done - self.resumed
        left = self.total - done
        eta = f"ETA {_clock(elapsed / ran * left)}" if ran > 0 and left else ("done" if not left else "ETA --:--")
        extra = f", {self.resumed} resumed" if self.resumed else ""
        return (f"sweep: {done}/{self.total} done, {running} running, {failed} failed{extra}; "
                f"{_clock(elapsed)} elapsed, {eta}")

    def update(self, done: int, failed: int, running: int, final: bool = False) -> None:
        now = time.perf_counter()
        if self.tty:
            self.stream.write("\r\x1b[K" + self.line(done, failed, running) + ("\n" if final else ""))
        elif final or now - self.last >= self.every:
            self.stream.write(self.line(done, failed, running) + "\n")
            self.last = now
        self.stream.flush()

    def failure(self, result: CaseResult) -> None:
        values = " ".join(f"{k}={v}" for k, v in result.variables.items())
        self.stream.write(("\r\x1b[K" if self.tty else "") + f"sweep: case {values} failed: {result.error}\n")
        self.stream.flush()


class _Quiet(Progress):
    def update(self, *args, **kwargs) -> None:
        pass

    def failure(self, result: CaseResult) -> None:
        pass


# ---- the sweep ------------------------------------------------------------------------------

def default_out(deck: str) -> str:
    return os.path.abspath(os.path.basename(deck) + ".sweep")


def make_cases(deck: str, cases: list[dict[str, str]], out: str) -> list[Case]:
    """Case objects (key, folder, inputs) for the variable dicts."""
    deck = os.path.abspath(deck)
    cache: dict = {}
    made = []
    for values in cases:
        inputs = deck_inputs(deck, values)
        key = case_key(deck, inputs, values, cache)
        made.append(Case(deck=deck, variables=tuple(values.items()), folder=os.path.join(out, f"case_{key[:16]}"),
                         key=key, inputs=inputs.files, out_folders=inputs.folders))
    return made


def _failed_result(case: Case, exc: BaseException) -> CaseResult:
    from pyliggghts.tools.sweep_case import one_line

    return CaseResult(key=case.key, variables=case.values, status="failed", seconds=math.nan,
                      folder=case.folder, error=f"the worker did not return: {one_line(exc)}")


def sweep(deck, cases, executor=None, *, out: str | None = None, resume: bool = False,
          retry_failed: bool = False, workers: int | None = None, progress=None) -> SweepResult:
    """Run the deck once per case (a dict of variable values, as `-var NAME VALUE`) and gather
    the results; `<out>/sweep.csv` is written at the end (and when interrupted).

    progress: None (a line on stderr, see Progress), False (silent) or a text stream."""
    deck = os.fspath(deck)
    if not os.path.isfile(deck):
        raise SweepSpecError(f"deck '{deck}' does not exist")
    values = normalise_cases(list(cases))
    names: list[str] = []
    for row in values:
        names += [n for n in row if n not in names]
    out = os.path.abspath(out) if out else default_out(deck)
    os.makedirs(out, exist_ok=True)
    todo = make_cases(deck, values, out)
    results: list[CaseResult | None] = [None] * len(todo)
    if resume:
        for k, case in enumerate(todo):
            stored = read_result(case.folder, case.key)
            if stored is not None and (stored.ok or not retry_failed):
                results[k] = stored
    resumed = sum(r is not None for r in results)
    report = progress if isinstance(progress, Progress) else (
        _Quiet(len(todo), resumed) if progress is False else Progress(len(todo), resumed, progress))
    result = SweepResult(deck=os.path.abspath(deck), out=out, names=names, cases=[])
    first = {}
    for k, case in enumerate(todo):  # a case listed twice runs once (both would write one folder)
        first.setdefault(case.key, k)
    pending = [k for k, r in enumerate(results) if r is None and first[todo[k].key] == k]
    if pending:
        backend = resolve_executor(executor, workers)
        try:
            _run_all(backend, todo, pending, results, report)
        except BaseException:
            backend.close(cancel=True)
            result.cases = [r for r in results if r is not None]
            result.resumed = resumed
            result.write_csv()
            raise
        backend.close()
    else:
        report.update(len(todo), sum(not r.ok for r in results), 0, final=True)
    result.cases = [r if r is not None else results[first[todo[k].key]] for k, r in enumerate(results)]
    result.resumed = resumed
    result.write_csv()
    return result


def _run_all(backend: _Backend, todo: list[Case], pending: list[int], results: list, report: Progress) -> None:
    """Submit the pending cases (a window of twice the slots in flight) and collect them."""
    window = 2 * backend.slots if backend.slots else len(pending)
    queue = list(pending)
    flying: dict[cf.Future, int] = {}
    done = len(todo) - len(pending)
    failed = sum(1 for r in results if r is not None and not r.ok)

    def running() -> int:
        return min(len(flying), backend.slots) if backend.slots else len(flying)

    report.update(done, failed, 0)
    try:
        while queue or flying:
            while queue and len(flying) < window:
                k = queue.pop(0)
                flying[backend.executor.submit(run_case, todo[k])] = k
                if not queue or len(flying) >= window:
                    report.update(done, failed, running())
            finished, _ = cf.wait(list(flying), return_when=cf.FIRST_COMPLETED)
            for future in finished:
                k = flying.pop(future)
                try:
                    results[k] = future.result()
                except Exception as exc:  # the worker died or the executor failed the task
                    results[k] = _failed_result(todo[k], exc)
                done += 1
                if not results[k].ok:
                    failed += 1
                    report.failure(results[k])
            report.update(done, failed, running(), final=not queue and not flying)
    except BaseException:
        for future in flying:  # an executor the caller owns keeps running: withdraw what is queued
            future.cancel()
        raise
