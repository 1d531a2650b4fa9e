"""Parameter sweep from Python: coefficient of restitution 0.3 … 0.9 → bed height.

    PYTHONPATH=src python bench/sweep_restitution.py [--steps N] [--values 0.3 0.5 ...]

Each value opens `bench/sweep/in.sweep` (300 spheres poured into a box) with `-var e VALUE`,
stops before the deck's `run`, runs `--steps` steps from Python and measures the bed height
(the 95th percentile of the sphere tops z + r). Only the first value compiles kernels (or loads
them from numba's disk cache): the restitution is a material value, not part of the kernel's
specialisation, so the later values reuse the compiled code. The script counts numba
specialisations before and after each value to show it.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DECK = os.path.join(HERE, "sweep", "in.sweep")


def compiled_specialisations() -> int:
    """Number of compiled numba specialisations in the loaded pyliggghts modules."""
    total = 0
    for name, module in list(sys.modules.items()):
        if not name.startswith("pyliggghts") or module is None:
            continue
        for value in vars(module).values():
            overloads = getattr(value, "overloads", None)
            if isinstance(overloads, dict) and hasattr(value, "py_func"):
                total += len(overloads)
    return total


def bed_height(sim) -> float:
    """95th percentile of the sphere tops (z + r): the bed surface, robust to a few bouncers."""
    return float(np.percentile(sim.x[:, 2] + sim.radius, 95.0))


def sweep(values, steps: int = 6000, deck: str = DECK) -> list[dict]:
    """One run per restitution value; returns per value: e, height, kinetic energy at the end,
    seconds, and the specialisations compiled during that value."""
    from pyliggghts import Simulation

    rows = []
    for e in values:
        before = compiled_specialisations()
        t0 = time.perf_counter()
        with Simulation.from_deck(deck, variables={"e": repr(float(e))}, until_run=True,
                                  log_file=None) as sim:
            sim.run(steps)
            height = bed_height(sim)
            ke = float(sim.thermo["KinEng"][-1])
        rows.append({"e": float(e), "height": height, "ke": ke, "seconds": time.perf_counter() - t0,
                     "compiled": compiled_specialisations() - before})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=6000)
    ap.add_argument("--values", type=float, nargs="+", default=[0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
    args = ap.parse_args(argv)
    rows = sweep(args.values, args.steps)
    print(f"{'e':>5} {'bed height [m]':>15} {'KinEng [J]':>12} {'seconds':>8} {'new kernels':>11}")
    for r in rows:
        print(f"{r['e']:5.2f} {r['height']:15.6f} {r['ke']:12.4g} {r['seconds']:8.2f} {r['compiled']:11d}")
    later = sum(r["compiled"] for r in rows[1:])
    print(f"specialisations compiled after the first value: {later}")
    return 0 if later == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
