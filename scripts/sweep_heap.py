"""Calibration example: the heap angle of inputs/sweep_heap over sliding and rolling friction.

    PYTHONPATH=src python scripts/sweep_heap.py [--out DIR] [--workers 2] [--plot docs/sweep_heap.png]
    PYTHONPATH=src python scripts/sweep_heap.py --table DIR/sweep.csv --plot angle.png   # plot only

Runs `pyliggghts.sweep` over mu x mur (a grid, long enough runs for the heap to come to rest:
settle 15000 and flow 30000 steps), resumable (cases already in DIR are not run again), prints
the table (mu, mur, angle, heights) and plots the angle against mu, one line per mur, and
against mur, one line per mu (needs matplotlib: pip install pyliggghts[plot]).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DECK = ROOT / "inputs" / "sweep_heap" / "in.sweep_heap"
MU = ("0.2", "0.4", "0.6", "0.8")
MUR = ("0.02", "0.1", "0.3")
LENGTHS = {"settle": "15000", "flow": "30000"}


def run(out: str, workers: int):
    from pyliggghts.tools.sweep import sweep

    cases = [{"mu": mu, "mur": mur, **LENGTHS} for mu in MU for mur in MUR]
    return sweep(DECK, cases, out=out, workers=workers, resume=True).table


def plot(table, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    ok = table[table["status"] == "ok"]
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    for mur in np.unique(ok["mur"]):
        rows = np.sort(ok[ok["mur"] == mur], order="mu")
        left.plot(rows["mu"], rows["angle"], "o-", label=f"mur = {mur:g}")
    for mu in np.unique(ok["mu"]):
        rows = np.sort(ok[ok["mu"] == mu], order="mur")
        right.plot(rows["mur"], rows["angle"], "s-", label=f"mu = {mu:g}")
    left.set_xlabel("sliding friction mu")
    right.set_xlabel("rolling friction mur")
    left.set_ylabel("heap angle [deg]")
    for ax in (left, right):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("inputs/sweep_heap: angle of the collapsed column")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="sweep_heap.sweep", help="sweep folder (default ./sweep_heap.sweep)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--table", help="plot this sweep.csv instead of running")
    ap.add_argument("--plot", help="write the plot to this PNG")
    args = ap.parse_args(argv)
    if args.table:
        from pyliggghts.tools.sweep import read_table

        table = read_table(args.table)
    else:
        table = run(args.out, args.workers)
    print(f"{'mu':>5} {'mur':>5} {'angle [deg]':>12} {'band heights h1..h4 [mm]':>26} {'atoms':>6} "
          f"{'KinEng [J]':>11} {'seconds':>8}")
    for row in table:
        heights = " ".join(f"{row[h] * 1e3:5.1f}" for h in ("h1", "h2", "h3", "h4"))
        print(f"{row['mu']:5g} {row['mur']:5g} {row['angle']:12.2f} {heights:>26} {int(row['Atoms']):6d} "
              f"{row['KinEng']:11.2e} {row['seconds']:8.1f}")
    if args.plot:
        plot(table, args.plot)
        print(f"plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
