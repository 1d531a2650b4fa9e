"""Run a deck over P sub-domains inside one process (one thread per sub-domain, the decomposed
engine of `mpirun -np P` with engine/comm.ThreadTransport in place of MPI): the test suite's
way to exercise the decomposition, uneven cuts included, without mpirun.

    run_virtual(path, nsub, *, grid=None, fractions=None, cwd=None, log_file=..., screen=None)
        -> the rank-0 Interpreter (its outputs are the run's outputs)
"""

from __future__ import annotations

import io
import threading

from pyliggghts.engine.comm import CommAborted, ThreadHub
from pyliggghts.engine.decompose import DecomposedRun
from pyliggghts.interp.interpreter import run_file


def run_virtual(path, nsub: int, *, grid=None, fractions=None, cwd=None, log_file="log.liggghts", screen=None,
                variables=None):
    """`path` run by `nsub` thread ranks; rank 0 writes the log and dumps, the others nothing.
    `grid`: (Px, Py, Pz) (default: `processors`, else LAMMPS's factorisation); `fractions`:
    interior cut fractions per axis. Raises what rank 0 raised (a DeckError, a RunStopped)."""
    hub = ThreadHub(int(nsub))
    results: list = [None] * hub.size
    errors: list = [None] * hub.size

    def rank_main(transport):
        rank = transport.rank
        engine = DecomposedRun(transport, grid=grid, fractions=fractions)
        try:
            results[rank] = run_file(path, cwd=cwd, variables=variables, progress="no", engine_run=engine,
                                     log_file=log_file if rank == 0 else None,
                                     screen=(screen if screen is not None else io.StringIO()) if rank == 0 else io.StringIO())
        except BaseException as exc:  # noqa: BLE001 - handed to the caller below
            errors[rank] = exc
            hub.barrier.abort()

    threads = [threading.Thread(target=rank_main, args=(t,), name=f"subdomain-{t.rank}")
               for t in hub.transports()]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    first = next((e for e in errors if e is not None and not isinstance(e, CommAborted)), None)
    if first is None:
        first = next((e for e in errors if e is not None), None)
    if first is not None:
        raise first
    return results[0]
