"""Speed of thermo's `ke` sum (output/thermo.translational_ke) at 1e5 atoms: a timing, so a
bench script and not a test (the unit suite asserts values, never times).

    PYTHONPATH=src python bench/thermo_ke_speed.py [atoms] [calls]

Measured ~0.4 ms per call at 1e5 atoms; the Python loop it replaced took 116-300 ms.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from pyliggghts.output import thermo


def per_call_seconds(atoms: int = 100_000, calls: int = 20) -> float:
    rng = np.random.default_rng(1)
    v, m = rng.normal(size=(atoms, 3)), rng.uniform(1e-6, 1e-5, atoms)
    thermo.translational_ke(v, m, "si")  # compile / warm up
    t0 = time.perf_counter()
    for _ in range(calls):
        thermo.translational_ke(v, m, "si")
    return (time.perf_counter() - t0) / calls


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    k = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    print(f"translational_ke: {1e3 * per_call_seconds(n, k):.3f} ms per call at {n} atoms")
