"""Sweep overhead: 20 small cases as a shell loop, serially in one process, on a local pool of 2
and on a Dask LocalCluster of 2 workers.

    PYTHONPATH=src python bench/sweep.py [--repeat 3] [--cases 20] [--modes loop serial pool dask]

The case is tests/tools/data/sweep/in.pair (two spheres, 200 steps: a run of a few tens of
milliseconds), so the wall time is almost all overhead: process start, imports, loading the
compiled kernels from numba's disk cache, the case folder and its files. Every mode starts
from a fresh process (`pyliggghts ...` or a Python driver), as a user would; the numba cache
is warm (run the tests or this script once first). Prints one row per mode: the median wall
time over the repetitions and its spread (min-max), the wall time per case, and the median
in-worker run time of the cases (result.json `seconds`) of the last repetition; for Dask also
the cluster's start and the sweep alone (the driver's own clock).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DECK = ROOT / "tests" / "tools" / "data" / "sweep" / "in.pair"
SRC = ROOT / "src"
SPLITS: list[tuple[float, float]] = []  # dask: (cluster start, sweep) of each repetition

DASK_DRIVER = """
import sys, time
from distributed import LocalCluster, Client
from pyliggghts.tools.sweep import sweep
deck, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
t0 = time.perf_counter()
with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \\
        Client(cluster) as client:
    t1 = time.perf_counter()
    result = sweep(deck, [{"e": f"{0.3 + 0.6 * k / (n - 1):.10g}", "mu": "0.3"} for k in range(n)], client,
                   out=out, progress=False)
    t2 = time.perf_counter()
print(f"cluster {t1 - t0:.3f} sweep {t2 - t1:.3f}", flush=True)
assert result.ok
"""


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(SRC) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _values(n: int) -> list[str]:
    return [f"{0.3 + 0.6 * k / (n - 1):.10g}" for k in range(n)]


def run_mode(mode: str, n: int, work: Path) -> tuple[float, list[float]]:
    """Wall time of one repetition, and the in-worker run times (empty for the shell loop)."""
    env = _env()
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    var = ["--var", "e=" + ",".join(_values(n)), "--var", "mu=0.3", "--out", str(work / "out"), "-q"]
    start = time.perf_counter()
    if mode == "loop":  # what a shell loop over `pyliggghts -var ...` costs
        for k, e in enumerate(_values(n)):
            case = work / f"case{k}"
            shutil.copytree(DECK.parent, case)
            subprocess.run([sys.executable, "-m", "pyliggghts", "-var", "e", e, "-var", "mu", "0.3", "-in", "in.pair",
                            "-screen", "none"], cwd=case, env=env, check=True)
        return time.perf_counter() - start, []
    if mode == "serial":
        cmd = [sys.executable, "-m", "pyliggghts", "sweep", str(DECK), *var, "--workers", "0"]
    elif mode == "pool":
        cmd = [sys.executable, "-m", "pyliggghts", "sweep", str(DECK), *var, "--workers", "2"]
    elif mode == "dask":
        cmd = [sys.executable, "-c", DASK_DRIVER, str(DECK), str(work / "out"), str(n)]
    else:
        raise ValueError(mode)
    proc = subprocess.run(cmd, env=env, check=True, stdout=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    if mode == "dask":  # the driver's own split: cluster start, then the sweep on the running cluster
        words = proc.stdout.split()
        SPLITS.append((float(words[words.index("cluster") + 1]), float(words[words.index("sweep") + 1])))
    from pyliggghts.tools.sweep import read_table

    seconds = [float(s) for s in read_table(str(work / "out" / "sweep.csv"))["seconds"]]
    return wall, seconds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cases", type=int, default=20)
    ap.add_argument("--modes", nargs="+", default=["loop", "serial", "pool", "dask"])
    args = ap.parse_args(argv)
    sys.path.insert(0, str(SRC))
    root = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    print(f"{args.cases} cases of {DECK.name}, {args.repeat} repetitions, {os.cpu_count()} CPUs")
    print(f"{'mode':8} {'wall median [s]':>16} {'spread [s]':>14} {'per case [s]':>13} "
          f"{'run in worker, median [s]':>26} {'first case [s]':>15}")
    for mode in args.modes:
        walls, seconds = [], []
        for rep in range(args.repeat):
            wall, seconds = run_mode(mode, args.cases, root / f"{mode}{rep}")
            walls.append(wall)
        med = statistics.median(walls)
        run = f"{statistics.median(seconds):.3f}" if seconds else "-"
        first = f"{max(seconds):.2f}" if seconds else "-"
        print(f"{mode:8} {med:16.2f} {min(walls):6.2f}-{max(walls):6.2f} {med / args.cases:13.3f} {run:>26} {first:>15}",
              flush=True)
        if mode == "dask":
            for label, values in (("cluster start", [a for a, _ in SPLITS]), ("sweep only", [b for _, b in SPLITS])):
                print(f"  {label:14} {statistics.median(values):9.2f} {min(values):6.2f}-{max(values):6.2f}", flush=True)
    shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
