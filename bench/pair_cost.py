"""Pair-kernel cost per contact on a settled bed: LIGGGHTS 3.8.0 (1 rank) against one or more
pyliggghts source trees (and modes), runs interleaved, medians.

    PYTHONPATH=src python bench/pair_cost.py [--n 100000] [--steps 300] [--reps 5]
        [--tree before=/tmp/old/src] [--tree after=src] [--fast after] [--pair hertz]

ns per contact = `Pair time` of the log / (steps × touching pairs). Both programs time the
same thing there: the pair loop alone (walls, integration and the neighbour build are
elsewhere in the breakdown). The touching pairs are counted once, in the settled data file
(centre distance < R_i + R_j); the bed hardly moves in a few hundred steps. Each run is one
fresh process; pyliggghts's kernels come from a warm numba cache (one untimed run first).
`--fast LABEL` adds a `-mode fast` run of that tree.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import run_bench as rb  # noqa: E402

PAIR_TIME = re.compile(r"^Pair\s+time \(%\) = (\S+)", re.M)


def touching_pairs(data: Path) -> int:
    """Pairs with centre distance < R_i + R_j in a LIGGGHTS data file (equal spheres)."""
    from scipy.spatial import cKDTree

    text = data.read_text().split("Atoms", 1)[1].split("Velocities", 1)[0]
    rows = np.array([line.split()[:7] for line in text.strip().splitlines() if line.strip()], dtype=float)
    diameter = rows[:, 2]
    if not np.all(diameter == diameter[0]):
        raise ValueError("touching_pairs counts equal spheres only")
    return len(cKDTree(rows[:, 4:7]).query_pairs(float(diameter[0]), output_type="ndarray"))


def run(config: tuple, deck: Path) -> dict:
    label, src, fast = config
    with tempfile.TemporaryDirectory(dir=deck.parent) as tmp:
        log = Path(tmp) / "log"
        if src is None:
            cmd, env = ["liggghts", "-in", deck.name, "-log", str(log), "-screen", "none"], rb.env_for(None)
        else:
            cmd = [sys.executable, "-m", "pyliggghts", "-in", deck.name, "-log", str(log), "-screen", "none",
                   "-threads", "1"] + (["-mode", "fast"] if fast else [])
            env = rb.env_for(1)
            env["PYTHONPATH"] = str(src) + os.pathsep + os.environ.get("PYTHONPATH", "")
        done = subprocess.run(cmd, cwd=deck.parent, env=env, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{label} failed:\n{done.stdout[-2000:]}{done.stderr[-2000:]}")
        text = log.read_text()
    loop = rb.LOOP.findall(text)[-1]
    ke = re.findall(r"^\s*(\d+)\s+(\d+)\s+(\S+)\s*$", text, re.M)
    return {"pair": float(PAIR_TIME.findall(text)[-1]), "loop": float(loop[0]), "steps": int(loop[2]),
            "ke": ke[-1][2] if ke else "?"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100000, choices=sorted(rb.LATTICE))
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--pair", default="hertz", choices=sorted(rb.PAIR))
    ap.add_argument("--tree", action="append", default=[], help="LABEL=SRC_DIR (repeatable; default now=src)")
    ap.add_argument("--fast", action="append", default=[], help="also run tree LABEL with -mode fast")
    ap.add_argument("--no-liggghts", action="store_true")
    opts = ap.parse_args(argv)
    trees = [t.split("=", 1) for t in opts.tree] or [["now", str(rb.SRC)]]
    configs = [] if opts.no_liggghts else [("liggghts", None, False)]
    for label, src in trees:
        configs.append((label, Path(src).resolve(), False))
        if label in opts.fast:
            configs.append((f"{label} fast", Path(src).resolve(), True))
    data = rb.settled_bed(opts.n)
    contacts = touching_pairs(data)
    work = Path(tempfile.mkdtemp(prefix="pair-cost-"))
    deck = work / "in.bed"
    rb.write_deck(deck, data, opts.pair, opts.steps, rb.walls_of(opts.n))
    print(f"bed_{opts.n} {opts.pair}: {contacts} touching pairs, {opts.steps} steps, {opts.reps} interleaved reps")
    for config in configs[1 if not opts.no_liggghts else 0:]:
        run(config, deck)  # warm the numba cache of every tree and mode
    samples = {c[0]: [] for c in configs}
    for _ in range(opts.reps):
        for config in configs:
            samples[config[0]].append(run(config, deck))
    base = statistics.median(s["pair"] for s in samples[configs[0][0]])
    print(f"| program | ns/contact (median) | range | pair s | loop s | pair / {configs[0][0]} | final ke |")
    print("|---|---|---|---|---|---|---|")
    for label, runs in samples.items():
        ns = [r["pair"] / (r["steps"] * contacts) * 1e9 for r in runs]
        pair = statistics.median(r["pair"] for r in runs)
        print(f"| {label} | {statistics.median(ns):.1f} | {min(ns):.1f}-{max(ns):.1f} | {pair:.3f} | "
              f"{statistics.median(r['loop'] for r in runs):.3f} | {pair / base:.2f} | {runs[0]['ke']} |")
    for path in work.iterdir():
        path.unlink()
    work.rmdir()
    return 0


if __name__ == "__main__":
    sys.exit(main())
