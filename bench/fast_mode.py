"""`-mode fast` against the exact mode, per contact model, on the settled 1e4 bed: speed gain
of the pair loop and the whole loop, and how far the results move.

    PYTHONPATH=src python bench/fast_mode.py [--n 10000] [--steps 2000] [--reps 3]
                                             [--models hertz,hooke,cdt,sjkr,epsd2]
                                             [--out bench/speed_vs_error.md | --out none]

Each model runs the bench deck of run_bench.py (the settled bed, gravity, five wall/gran
planes with the pair's model) for `--steps` steps in both modes, interleaved, one process per
run, kernels from a warm numba cache (one untimed run per mode first). Reported:
- pair and loop speed-up: median exact time / median fast time (`Pair time`, `Loop time`);
- positions after N steps: per particle |x_fast − x_exact| / d (d = 2 mm, the diameter), max
  and mean over the particles;
- kinetic energy: |ke_fast − ke_exact| / ke_exact at every thermo line (every 100 steps),
  max and mean over them, and at step N.
The exact mode is checked to give LIGGGHTS's result bit for bit elsewhere (run_bench.py,
tests/regression); here it is the reference. The table replaces the "## Fast mode" section
of `--out` (speed_vs_error.py keeps that section when it rewrites the file).
"""

from __future__ import annotations

import argparse
import datetime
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

MODELS = {
    "hertz": "model hertz tangential history",
    "hooke": "model hooke tangential history",
    "cdt": "model hertz tangential history rolling_friction cdt",
    "sjkr": "model hertz tangential history cohesion sjkr",
    "epsd2": "model hertz tangential history rolling_friction epsd2",
}
EXTRA = "fix m7 all property/global characteristicVelocity scalar 1.0\n"
THERMO_EVERY = 100
PAIR_TIME = re.compile(r"^Pair\s+time \(%\) = (\S+)", re.M)


def write_deck(path: Path, data: Path, model: str, steps: int, walls: dict) -> None:
    text = rb.DECK.format(data=data, skin=rb.SKIN, pair=MODELS[model], dt=rb.DT, thermo=THERMO_EVERY,
                          steps=steps, tail="", **walls)
    dump = f"dump fin all custom {steps} final.dump id x y z\ndump_modify fin sort id format \"%d %.17g %.17g %.17g\"\n"
    text = text.replace("pair_style gran", EXTRA + "pair_style gran", 1).replace(f"\nrun {steps}", f"\n{dump}run {steps}")
    path.write_text(text)


def run(deck: Path, fast: bool) -> dict:
    with tempfile.TemporaryDirectory(dir=deck.parent) as tmp:
        cmd = [sys.executable, "-m", "pyliggghts", "-in", str(deck), "-log", "log", "-screen", "none",
               "-threads", "1"] + (["-mode", "fast"] if fast else [])
        done = subprocess.run(cmd, cwd=tmp, env=rb.env_for(1), capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{deck.name} fast={fast} failed:\n{done.stdout[-2000:]}{done.stderr[-2000:]}")
        text = (Path(tmp) / "log").read_text()
        dump = (Path(tmp) / "final.dump").read_text()
    last = dump.rsplit("ITEM: TIMESTEP", 1)[1]
    atoms = np.array([line.split() for line in last.split("ITEM: ATOMS", 1)[1].splitlines()[1:] if line.strip()],
                     dtype=float)
    ke = np.array([float(k) for _, _, k in re.findall(r"^\s*(\d+)\s+(\d+)\s+(\S+)\s*$", text, re.M)])
    loop = rb.LOOP.findall(text)[-1]
    return {"pair": float(PAIR_TIME.findall(text)[-1]), "loop": float(loop[0]), "ke": ke,
            "x": atoms[np.argsort(atoms[:, 0]), 1:4]}


def compare(exact: dict, fast: dict) -> dict:
    dx = np.linalg.norm(fast["x"] - exact["x"], axis=1) / rb.D
    dke = np.abs(fast["ke"] - exact["ke"]) / exact["ke"]
    return {"x_max": dx.max(), "x_mean": dx.mean(), "ke_max": dke.max(), "ke_mean": dke.mean(), "ke_end": dke[-1]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10000, choices=sorted(rb.LATTICE))
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--out", default=str(HERE / "speed_vs_error.md"))
    opts = ap.parse_args(argv)
    data = rb.settled_bed(opts.n)
    work = Path(tempfile.mkdtemp(prefix="fast-mode-"))
    rows = []
    for model in opts.models.split(","):
        deck = work / f"in.{model}"
        write_deck(deck, data.resolve(), model, opts.steps, rb.walls_of(opts.n))
        run(deck, False), run(deck, True)  # warm both modes' caches
        runs = {False: [], True: []}
        for _ in range(opts.reps):
            for fast in (False, True):
                runs[fast].append(run(deck, fast))
        diff = compare(runs[False][0], runs[True][0])
        same = all(np.array_equal(r["x"], runs[False][0]["x"]) for r in runs[False][1:])
        pair = statistics.median(r["pair"] for r in runs[False]) / statistics.median(r["pair"] for r in runs[True])
        loop = statistics.median(r["loop"] for r in runs[False]) / statistics.median(r["loop"] for r in runs[True])
        pair_min = min(r["pair"] for r in runs[False]) / min(r["pair"] for r in runs[True])
        rows.append((model, pair, loop, diff, same, pair_min))
        print(model, f"pair x{pair:.2f} loop x{loop:.2f}", {k: f"{v:.2e}" for k, v in diff.items()}, flush=True)
    table = ["| model | pair speed-up | (of the minima) | loop speed-up | positions max | positions mean | ke max | "
             "ke mean | ke at N |", "|---|---|---|---|---|---|---|---|---|"]
    for model, pair, loop, d, same, pair_min in rows:
        table.append(f"| {MODELS[model]} | {pair:.2f} | {pair_min:.2f} | {loop:.2f} | {d['x_max']:.1e} | {d['x_mean']:.1e} | "
                     f"{d['ke_max']:.1e} | {d['ke_mean']:.1e} | {d['ke_end']:.1e} |"
                     + ("" if same else " (exact runs differ!)"))
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%d %b %Y %H:%M UTC")
    section = [
        "## Fast mode\n",
        f"Command: `PYTHONPATH=src python bench/fast_mode.py {' '.join(argv if argv is not None else sys.argv[1:])}`"
        f"; {os.cpu_count()} cores, {when}. `-mode fast` (fastmath pair and wall kernels) against the "
        f"exact mode on the settled bed_{opts.n} (gravity, five wall/gran planes), {opts.steps} steps of "
        f"dt = {rb.DT:g} s, {opts.reps} interleaved repetitions per mode, medians. Speed-up: exact time / "
        "fast time of `Pair time` and of `Loop time` (medians; also the ratio of the fastest runs, less "
        "sensitive to other load on the machine). Positions: |x_fast - x_exact| / d per particle "
        "(d = 2 mm) at step N, max and mean over the particles. ke: |ke_fast - ke_exact| / ke_exact at "
        f"every thermo line (every {THERMO_EVERY} steps), max and mean, and at step N.\n",
        *table, ""]
    print("\n".join(section))
    if opts.out != "none":
        out = Path(opts.out)
        head = out.read_text().split("## Fast mode", 1)[0].rstrip("\n") + "\n\n" if out.exists() else ""
        out.write_text(head + "\n".join(section))
    for path in work.iterdir():
        path.unlink()
    work.rmdir()
    return 0


if __name__ == "__main__":
    sys.exit(main())
