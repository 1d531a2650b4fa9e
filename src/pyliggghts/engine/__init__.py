"""The contact engine: state, neighbour lists, kernels and the step loop.

Threads (`-threads N`): numba's OpenMP layer is asked for first. Measured here, a parallel loop
starts in ~2 µs with GNU OpenMP against ~13 µs with TBB and ~20 µs with the workqueue layer,
and a process that used TBB could hang in TBB's finalisation at exit. numba falls back to
the next layer in the list when one is not installed; NUMBA_THREADING_LAYER still wins.
"""

import numba

if numba.config.THREADING_LAYER == "default":
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]
