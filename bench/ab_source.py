"""Interleaved A/B of two pyliggghts source trees on one bench bed, LIGGGHTS 1 rank beside them.

    python bench/ab_source.py --a /path/to/old/src --b src [--case bed_10000_hertz] [--reps 5]

Each repetition runs LIGGGHTS, tree A and tree B once each (in that order, rotated every
repetition so neither tree always runs right after the other), one thread / one rank. It
prints every run, then the median particle-steps per second with the spread (min–max) per
program, the ratios B/A and B/LIGGGHTS, and whether A and B ended on the same thermo `ke`.
Both trees get their own numba cache directory, warmed before timing.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

import run_bench as rb

CASES = {
    "bed_1000_hertz": (1000, "hertz", 4000),
    "bed_10000_hertz": (10000, "hertz", 1000),
    "bed_10000_cdt": (10000, "cdt", 1000),
    "bed_10000_sjkr": (10000, "sjkr", 1000),
}


def run(label: str, trees: dict, deck: Path, caches: dict) -> dict:
    if label == "liggghts":
        return rb.run_once("liggghts", 1, deck)
    rb.SRC = trees[label]
    return rb.run_once("pyliggghts", 1, deck, env_extra={"NUMBA_CACHE_DIR": caches[label]})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", required=True, help="source tree A (the 'before', a src/ folder)")
    ap.add_argument("--b", required=True, help="source tree B (the 'after')")
    ap.add_argument("--case", default="bed_10000_hertz", choices=sorted(CASES))
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args(argv)
    if shutil.which("liggghts") is None:
        print("needs `liggghts` on PATH", file=sys.stderr)
        return 2
    n, pair, steps = CASES[args.case]
    trees = {"A": Path(args.a).resolve(), "B": Path(args.b).resolve()}
    work = Path(tempfile.mkdtemp(prefix="pyliggghts_ab_"))
    caches = {k: str(work / f"numba_{k}") for k in trees}
    try:
        data = work / "bed.data"
        shutil.copy(rb.settled_bed(n), data)
        warm = work / "in.warm"
        rb.write_deck(warm, data, pair, 2, rb.walls_of(n))
        for label in trees:
            run(label, trees, warm, caches)
        deck = work / f"in.{args.case}"
        rb.write_deck(deck, data, pair, steps, rb.walls_of(n))
        order = ["liggghts", "A", "B"]
        results = {k: [] for k in order}
        kes = {k: set() for k in order}
        for r in range(args.reps):
            for label in order[r % 3:] + order[:r % 3]:
                res = run(label, trees, deck, caches)
                results[label].append(res["mps"])
                kes[label].add(res["ke"])
                print(f"rep {r + 1} {label:8s} {res['mps']:.3f} M ps/s (loop {res['loop']:.3f} s, ke {res['ke']})",
                      flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    med = {k: statistics.median(v) for k, v in results.items()}
    print(f"\n{args.case}, {args.reps} interleaved repetitions, M particle-steps/s: median (min–max)")
    for k in order:
        name = {"A": f"A {trees['A']}", "B": f"B {trees['B']}"}.get(k, "LIGGGHTS 3.8, 1 rank")
        print(f"  {name}: {med[k]:.3f} ({min(results[k]):.3f}–{max(results[k]):.3f})")
    print(f"  B/A = {med['B'] / med['A']:.3f}; A/LIGGGHTS = {med['A'] / med['liggghts']:.3f}; "
          f"B/LIGGGHTS = {med['B'] / med['liggghts']:.3f}")
    print(f"  final ke: A {sorted(kes['A'])}, B {sorted(kes['B'])}, LIGGGHTS {sorted(kes['liggghts'])}"
          f" — A and B {'identical' if kes['A'] == kes['B'] else 'DIFFER'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
