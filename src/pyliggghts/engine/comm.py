"""Transports of the domain decomposition: the few collective operations engine/decompose.py
needs, over MPI (mpi4py, imported only when the process runs under mpirun) or between threads
of one process (the "virtual" decomposition the test suite uses: the same comm code paths,
P sub-domains, no MPI).

A transport has `rank`, `size` and:
    allgather(obj) -> list          every rank's object, by rank
    alltoall(objs) -> list          objs[d] goes to rank d; returns what each rank sent here
    bcast(obj, root=0) -> obj
    barrier()
    abort()                         a rank failed: release the others (they raise CommAborted)
Objects are numpy arrays, tuples and dicts of them; the thread transport passes references
(receivers copy what they keep), MPI pickles them.
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass, field


class CommAborted(RuntimeError):
    """Another rank stopped with an error while this one waited for it."""


def launched_by_mpirun() -> int:
    """The rank count of the MPI launcher this process runs under (Open MPI's
    OMPI_COMM_WORLD_SIZE, MPICH/PMI's PMI_SIZE), 0 when not launched by one."""
    for name in ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE"):
        value = os.environ.get(name, "").strip()
        if value.isdigit():
            return int(value)
    return 0


def launcher_rank() -> int:
    """This process's rank as the MPI launcher set it (before MPI is initialised), 0 if none."""
    for name in ("OMPI_COMM_WORLD_RANK", "PMI_RANK"):
        value = os.environ.get(name, "").strip()
        if value.isdigit():
            return int(value)
    return 0


class MpiTransport:
    """COMM_WORLD of mpi4py, pickled collectives."""

    def __init__(self):
        try:
            from mpi4py import MPI  # only under mpirun: a serial run never imports it
        except ImportError:
            raise RuntimeError("pyliggghts was started by mpirun but mpi4py is not installed: "
                               "pip install 'pyliggghts[mpi]' (needs an MPI library, e.g. Open MPI)") from None
        self._mpi = MPI
        self.comm = MPI.COMM_WORLD
        self.rank = self.comm.Get_rank()
        self.size = self.comm.Get_size()
        self.bytes_sent = 0  # forward-communication payload, for the scaling table

    def allgather(self, obj):
        return self.comm.allgather(obj)

    def alltoall(self, objs):
        return self.comm.alltoall(objs)

    def bcast(self, obj, root: int = 0):
        return self.comm.bcast(obj, root=root)

    def barrier(self) -> None:
        self.comm.Barrier()

    def abort(self) -> None:
        self.comm.Abort(1)


@dataclass
class ThreadHub:
    """The shared mailbox of P thread ranks: one slot per rank, a barrier around each use."""

    size: int
    slots: list = field(default_factory=list)
    barrier: threading.Barrier | None = None

    def __post_init__(self):
        self.slots = [None] * self.size
        self.barrier = threading.Barrier(self.size)

    def transports(self) -> list[ThreadTransport]:
        return [ThreadTransport(self, r) for r in range(self.size)]


class ThreadTransport:
    """Rank `rank` of a ThreadHub: every collective is write own slot, wait, read, wait."""

    def __init__(self, hub: ThreadHub, rank: int):
        self.hub = hub
        self.rank = rank
        self.size = hub.size
        self.bytes_sent = 0

    def _wait(self) -> None:
        try:
            self.hub.barrier.wait()
        except threading.BrokenBarrierError:
            raise CommAborted("another sub-domain stopped with an error") from None

    def _exchange(self, obj) -> list:
        self.hub.slots[self.rank] = obj
        self._wait()
        out = list(self.hub.slots)
        self._wait()
        return out

    def allgather(self, obj):
        return self._exchange(obj)

    def alltoall(self, objs):
        return [sent[self.rank] for sent in self._exchange(list(objs))]

    def bcast(self, obj, root: int = 0):
        return self._exchange(obj if self.rank == root else None)[root]

    def barrier(self) -> None:
        self._wait()

    def abort(self) -> None:
        self.hub.barrier.abort()
