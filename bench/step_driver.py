"""The compiled step driver (engine/driver.py) against the Python step loop, LIGGGHTS beside them.

    PYTHONPATH=src python bench/step_driver.py [--reps 3] [--only demo ...] [--full]

Decks: the README demo (inputs/demo), the tutorials pyliggghts runs (shortened as
scripts/run_tutorials.py --short does, unless --full) and two two-body decks. Each repetition
runs `liggghts`, pyliggghts with the Python loop (PYLIGGGHTS_STEP_DRIVER=0) and pyliggghts with
the driver (default mode, "auto") once each, in an order rotated every repetition, each in a
fresh scratch folder. Before timing, one driver run per deck (PYLIGGGHTS_STEP_DRIVER=1) fills
the numba cache, so "auto" finds the driver compiled. Reported per deck and program: the
median whole-process wall time and `Loop time` (summed over the deck's runs, from its
log.liggghts) with their spread (min-max), the ratios driver / Python loop, and whether the
two pyliggghts runs wrote the same dump files byte for byte.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("run_tutorials", ROOT / "scripts" / "run_tutorials.py")
tutorials = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tutorials)

CASE_DECKS = {"demo": "in.settle", "hertz_headon": "in.hertz_headon",
              "hertz_oblique_history": "in.hertz_oblique_history"}
TUTORIAL_DECKS = ("cohesion", "newModels", "packing", "insert_stream")
PROGRAMS = ("liggghts", "python loop", "driver")


def prepare(name: str, full: bool, where: Path) -> Path:
    """A scratch copy of deck `name` with the files it reads."""
    if name in CASE_DECKS:
        shutil.copytree(ROOT / "inputs" / name, where)
        return where / CASE_DECKS[name]
    return tutorials.prepare(name, not full, where)


def run_once(program: str, deck: Path, src: Path) -> tuple[float, float]:
    """(whole-process wall seconds, summed `Loop time`) of one run in the deck's folder."""
    if program == "liggghts":
        cmd, env = ["liggghts", "-in", deck.name], dict(os.environ)
    else:
        cmd = [sys.executable, "-c", "from pyliggghts.tools.cli import main; main()", "-in", deck.name]
        env = dict(os.environ, PYTHONPATH=str(src),
                   PYLIGGGHTS_STEP_DRIVER={"python loop": "0", "driver": "auto", "warm": "1"}[program])
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=deck.parent, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    wall = time.perf_counter() - t0
    log = (deck.parent / "log.liggghts").read_text(errors="replace")
    loop = sum(float(m) for m in re.findall(r"^Loop time of ([0-9.eE+-]+)", log, re.M))
    return wall, loop


def dumps_of(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and ("dump" in p.name or p.suffix in (".vtk", ".vtu")) and "log" not in p.name}


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.3f} ({min(values):.3f}-{max(values):.3f})"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--only", nargs="*", default=None, help="deck names (default: all)")
    ap.add_argument("--full", action="store_true", help="tutorials at their full length")
    ap.add_argument("--src", default=str(ROOT / "src"), help="the pyliggghts source tree to run")
    args = ap.parse_args(argv)
    names = args.only or ["demo", *TUTORIAL_DECKS, "hertz_headon", "hertz_oblique_history"]
    src = Path(args.src).resolve()
    work = Path(tempfile.mkdtemp(prefix="pyliggghts_driver_bench_"))
    rows = []
    try:
        for name in names:
            run_once("warm", prepare(name, args.full, work / f"{name}_warm"), src)
            times = {p: [] for p in PROGRAMS}
            same = True
            for rep in range(args.reps):
                order = PROGRAMS[rep % 3:] + PROGRAMS[:rep % 3]
                outputs = {}
                for program in order:
                    folder = work / f"{name}_{rep}_{program.replace(' ', '_')}"
                    deck = prepare(name, args.full, folder)
                    times[program].append(run_once(program, deck, src))
                    outputs[program] = dumps_of(folder)
                    print(f"{name} rep {rep} {program}: wall {times[program][-1][0]:.3f} s, "
                          f"loop {times[program][-1][1]:.3f} s", flush=True)
                same &= outputs["python loop"] == outputs["driver"] and bool(outputs["driver"])
            rows.append((name, times, same))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"\n{args.reps} interleaved repetitions, medians (min-max), seconds\n")
    print("| deck | LIGGGHTS wall | Python loop wall | driver wall | wall driver/loop | LIGGGHTS Loop time "
          "| Python loop Loop time | driver Loop time | Loop time driver/loop | same dumps |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, times, same in rows:
        wall = {p: [t[0] for t in times[p]] for p in PROGRAMS}
        loop = {p: [t[1] for t in times[p]] for p in PROGRAMS}
        ratio_wall = statistics.median(wall["driver"]) / statistics.median(wall["python loop"])
        ratio_loop = statistics.median(loop["driver"]) / max(statistics.median(loop["python loop"]), 1e-12)
        print(f"| {name} | {spread(wall['liggghts'])} | {spread(wall['python loop'])} | {spread(wall['driver'])} "
              f"| {ratio_wall:.2f} | {spread(loop['liggghts'])} | {spread(loop['python loop'])} "
              f"| {spread(loop['driver'])} | {ratio_loop:.2f} | {'yes' if same else 'NO'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
