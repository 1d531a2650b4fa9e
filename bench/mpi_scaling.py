"""Scaling of `mpirun -np P pyliggghts` (spatial domain decomposition) on a 1e5-sphere bed,
with Debian LIGGGHTS 3.8.0 under mpirun beside it, and the check that every rank count gives
the one-process kinetic energy to the last bit.

    PYTHONPATH=src python bench/mpi_scaling.py [--steps 100] [--n 100000] [--out bench/mpi_scaling.md]

Deck: run_bench.py's bed deck (hertz + tangential history, gravity, floor and four side walls)
on its raw simple-cubic lattice (spacing 0.999 d: every sphere touches its six neighbours),
`--steps` steps. Rows: LIGGGHTS -np 1 and 2; pyliggghts one process, mpirun -np 2 and
-np 4 --oversubscribe. Columns: loop time, M particle-steps/s, the step communication time
per step (slowest rank: the one collective of a step, its waiting for slower ranks included)
and forward-communication bytes per step (all ranks), from the log line the decomposed run
writes, and the final kinetic energy (%.17g).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import run_bench as rb  # noqa: E402 - the deck and lattice of the other benchmarks

COMM = re.compile(r"step communication (\S+) s/step \(slowest rank\), forward (\S+) KiB/step")


def run(cmd, cwd, env) -> tuple[str, float]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    return (Path(cwd) / "log").read_text(), time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--n", type=int, default=100000, choices=sorted(rb.LATTICE))
    ap.add_argument("--out", default=str(HERE / "mpi_scaling.md"))
    args = ap.parse_args()
    mpirun = ["mpirun", "--allow-run-as-root", "--oversubscribe"]
    env = rb.env_for(None)
    env["PYTHONPATH"] = str(rb.SRC) + os.pathsep + env.get("PYTHONPATH", "")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        data = tmp / "lattice.data"
        nx, ny, nz = rb.LATTICE[args.n]
        rb.lattice_data(data, nx, ny, nz, 0.999 * rb.D, lambda rng, n: [rb.D] * n)
        deck = tmp / "in.bed"
        rb.write_deck(deck, data, "hertz", args.steps, rb.walls_of(args.n))
        configs = [("LIGGGHTS", 1, ["liggghts"]), ("LIGGGHTS", 2, mpirun + ["-np", "2", "liggghts"]),
                   ("pyliggghts", 1, [sys.executable, "-m", "pyliggghts"]),
                   ("pyliggghts", 2, mpirun + ["-np", "2", sys.executable, "-m", "pyliggghts"]),
                   ("pyliggghts", 4, mpirun + ["-np", "4", sys.executable, "-m", "pyliggghts"])]
        for program, procs, base in configs:
            text, wall = run(base + ["-in", deck.name, "-log", "log", "-screen", "none"], tmp, env)
            loop = rb.LOOP.findall(text)[-1]
            seconds, steps, atoms = float(loop[0]), int(loop[2]), int(loop[3])
            ke = re.findall(r"^\s*(\d+)\s+(\d+)\s+(\S+)\s*$", text, re.M)[-1][2]
            comm = COMM.search(text)
            rows.append((program, procs, seconds, atoms * steps / seconds / 1e6, wall,
                         comm.group(1) if comm else "-", comm.group(2) if comm else "-", ke))
            print(rows[-1], flush=True)
    lines = [f"| program | ranks | loop s | M ps/s | wall s | comm s/step | forward KiB/step | final ke |",
             "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {p} | {r} | {s:.3f} | {m:.3f} | {w:.1f} | {c} | {b} | {ke} |" for p, r, s, m, w, c, b, ke in rows]
    py_ke = {row[7] for row in rows if row[0] == "pyliggghts"}
    lines.append("")
    lines.append(f"pyliggghts final ke identical for 1, 2 and 4 ranks: {len(py_ke) == 1}")
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
