"""What the live progress line costs: the settled 1e4 bed, `-progress no` against `-progress
yes` (its line drawn on a pseudo-terminal, stdout to a file), runs interleaved, medians.

    PYTHONPATH=src python bench/progress_cost.py [--reps 7] [--steps 1000]

Throughput is N*steps / `Loop time` from each run's log, as in run_bench.py. It also times
the per-step check itself (the clock read and comparison the run's output callback does)
in this process, to bound the cost independently of the machine's noise.
"""

from __future__ import annotations

import argparse
import os
import pty
import re
import resource
import select
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import run_bench as rb


def drain(fd: int, sink: list) -> None:
    while True:
        ready, _, _ = select.select([fd], [], [], 1.0)
        if not ready:
            continue
        try:
            data = os.read(fd, 65536)
        except OSError:
            return
        if not data:
            return
        sink.append(data)


def run_once(deck: Path, mode: str) -> tuple[float, int, float]:
    """(M particle-steps/s, progress redraws seen on the terminal, CPU seconds of the whole
    process) of one process."""
    master, slave = pty.openpty()
    shown: list[bytes] = []
    reader = threading.Thread(target=drain, args=(master, shown), daemon=True)
    reader.start()
    log = deck.parent / f"log.{mode}"
    env = dict(os.environ, PYTHONPATH=str(rb.SRC))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(deck.parent / f"screen.{mode}", "w") as screen:
        subprocess.run([sys.executable, "-m", "pyliggghts", "-in", deck.name, "-log", log.name,
                        "-threads", "1", "-progress", mode], cwd=deck.parent, stdout=screen, stderr=slave,
                       env=env, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    os.close(slave)
    reader.join(timeout=10)
    os.close(master)
    t, _, steps, atoms = rb.LOOP.findall(log.read_text())[-1]
    redraws = b"".join(shown).count(b"particle-steps/s")
    return int(atoms) * int(steps) / float(t) / 1e6, redraws, cpu


def check_cost(n: int = 1_000_000) -> float:
    """Seconds per step of the output callback's progress test (clock read + comparison)."""
    from pyliggghts.output.progress import ProgressMeter

    meter = ProgressMeter(0, n, time.perf_counter(), interval=3600.0)
    t0 = time.perf_counter()
    for _ in range(n):
        now = time.perf_counter()
        if meter.due(now):
            pass
    return (time.perf_counter() - t0) / n


def redraw_cost(n: int = 2000) -> float:
    """Seconds per redraw: the line built and written to a pseudo-terminal (and read off)."""
    from pyliggghts.output.log import Output

    master, slave = pty.openpty()
    shown: list[bytes] = []
    reader = threading.Thread(target=drain, args=(master, shown), daemon=True)
    reader.start()
    terminal = os.fdopen(slave, "w")
    out = Output(screen=terminal, progress_to=terminal)
    from pyliggghts.output.progress import ProgressMeter

    meter = ProgressMeter(0, 10 * n, time.perf_counter(), interval=0.0)
    t0 = time.perf_counter()
    for k in range(n):
        out.progress(meter.line(k, 10000, time.perf_counter()))
    seconds = (time.perf_counter() - t0) / n
    terminal.close()
    reader.join(timeout=10)
    os.close(master)
    return seconds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--steps", type=int, default=1000)
    args = ap.parse_args(argv)
    n = 10000
    work = Path(tempfile.mkdtemp(prefix="pyliggghts_progress_"))
    try:
        data = work / "bed.data"
        shutil.copy(rb.settled_bed(n), data)
        warm = work / "in.warm"
        rb.write_deck(warm, data, "hertz", 2, rb.walls_of(n))
        run_once(warm, "no")
        deck = work / "in.bed"
        rb.write_deck(deck, data, "hertz", args.steps, rb.walls_of(n))
        results: dict[str, list[float]] = {"no": [], "yes": []}
        cpus: dict[str, list[float]] = {"no": [], "yes": []}
        redraws = []
        for r in range(args.reps):
            for mode in (("no", "yes") if r % 2 == 0 else ("yes", "no")):
                mps, seen, cpu = run_once(deck, mode)
                results[mode].append(mps)
                cpus[mode].append(cpu)
                if mode == "yes":
                    redraws.append(seen)
                print(f"rep {r + 1} -progress {mode}: {mps:.3f} M ps/s, process CPU {cpu:.2f} s" +
                      (f" ({seen} redraws on the terminal)" if mode == "yes" else ""), flush=True)
        med = {m: statistics.median(v) for m, v in results.items()}
        ratios = [y / x for x, y in zip(results["no"], results["yes"])]
        cpu_ratios = [y / x for x, y in zip(cpus["no"], cpus["yes"])]
        print(f"process CPU seconds (whole process: start-up, setup, steps), medians: -progress no "
              f"{statistics.median(cpus['no']):.2f}, yes {statistics.median(cpus['yes']):.2f}; median of the "
              f"pairwise ratios yes/no {statistics.median(cpu_ratios):.4f} "
              f"(min {min(cpu_ratios):.4f}, max {max(cpu_ratios):.4f})")
        per_step = check_cost()
        step_time = n / (med["no"] * 1e6)
        print(f"\nbed_10000 hertz, {args.steps} steps, {args.reps} interleaved pairs, 1 thread")
        print(f"median M ps/s: -progress no {med['no']:.3f} "
              f"({min(results['no']):.3f}-{max(results['no']):.3f}), "
              f"-progress yes {med['yes']:.3f} ({min(results['yes']):.3f}-{max(results['yes']):.3f})")
        print(f"median of the pairwise ratios yes/no: {statistics.median(ratios):.4f} "
              f"(min {min(ratios):.4f}, max {max(ratios):.4f}); redraws per run: {statistics.median(redraws)}")
        redraw = redraw_cost()
        print(f"per-step progress test: {per_step * 1e9:.0f} ns against a step of {step_time * 1e3:.2f} ms "
              f"({per_step / step_time * 100:.4f} %)")
        print(f"one redraw: {redraw * 1e6:.1f} us; at most 2 a second: {2 * redraw * 100:.4f} % of the run")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
