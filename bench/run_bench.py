"""Side-by-side benchmark: Debian LIGGGHTS 3.8.0 (1 and 2 MPI ranks) against pyliggghts
(NUMBA_NUM_THREADS 1 and 2) on the same decks, runs interleaved, medians of repetitions.

    PYTHONPATH=src python bench/run_bench.py [--quick] [--reps 3] [--out bench/results.md]

Decks (all: SI units, spheres d = 2 mm, rho = 2500, E = 5e6, nu = 0.45, e = 0.5, mu = 0.5,
gravity, a floor and four side walls (wall/gran, same model as the pair), dt = 1e-5 s
(about 8 % of the Rayleigh time), skin 0.4 mm, check yes):
- bed_N: N monodisperse spheres on a simple-cubic lattice (spacing 0.999 d, jitter 0.002 d,
  numpy seed 7), settled under gravity once by LIGGGHTS (1 rank, `run 2000`, `write_data`)
  into bench/data/ (regenerated when missing); hertz + tangential history; N = 1e3, 1e4, 1e5.
- bed_1e4 cdt / sjkr: the same settled 1e4 bed with `rolling_friction cdt` or `cohesion sjkr`.
- poly_1e4: 1e4 spheres with diameters uniform in [d, 3 d] on a lattice of spacing 3 d,
  collapsing under gravity (a dense, flowing, polydisperse deck with rebuilds).
- startup: a 1e3 bed, `run 1`, whole-process wall time, cold (empty NUMBA_CACHE_DIR) and warm.

Throughput is particle-steps per second from each program's `Loop time of T ... for S steps
with N atoms` line: N*S/T. Peak memory is /usr/bin/time -v's maximum resident set size.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DATA = HERE / "data"
SRC = ROOT / "src"

D = 0.002
SKIN = 0.0004
DT = 1e-5
LATTICE = {1000: (10, 10, 10), 10000: (20, 20, 25), 100000: (50, 50, 40)}

PAIR = {
    "hertz": "model hertz tangential history",
    "cdt": "model hertz tangential history rolling_friction cdt",
    "sjkr": "model hertz tangential history cohesion sjkr",
}

DECK = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si

read_data {data}

neighbor {skin} bin
neigh_modify delay 0 every 1 check yes

fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
fix m5 all property/global coefficientRollingFriction peratomtypepair 1 0.05
fix m6 all property/global cohesionEnergyDensity peratomtypepair 1 1000.0

pair_style gran {pair}
pair_coeff * *
timestep {dt}

fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran {pair} primitive type 1 zplane 0.0
fix xlo all wall/gran {pair} primitive type 1 xplane {xlo}
fix xhi all wall/gran {pair} primitive type 1 xplane {xhi}
fix ylo all wall/gran {pair} primitive type 1 yplane {ylo}
fix yhi all wall/gran {pair} primitive type 1 yplane {yhi}
fix integr all nve/sphere

thermo {thermo}
thermo_style custom step atoms ke
thermo_modify lost ignore norm no

run {steps}
{tail}"""

LOOP = re.compile(r"^Loop time of (\S+) on (\d+) procs.*? for (\d+) steps with (\d+) atoms", re.M)


# ---- deck generation ------------------------------------------------------------------------

def lattice_data(path: Path, nx: int, ny: int, nz: int, spacing: float, diameters) -> tuple:
    """Write a data file of spheres on a simple-cubic lattice; return the wall positions."""
    rng = np.random.default_rng(7)
    half = 0.5 * nx * spacing, 0.5 * ny * spacing
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    x = np.stack([(i.ravel() + 0.5) * spacing - half[0], (j.ravel() + 0.5) * spacing - half[1],
                  (k.ravel() + 0.5) * spacing], 1)
    x += rng.uniform(-0.002 * D, 0.002 * D, x.shape)
    n = len(x)
    diam = diameters(rng, n)
    top = nz * spacing * 1.05 + D
    lines = ["LIGGGHTS data file written by bench/run_bench.py (numpy seed 7)", "",
             f"{n} atoms", "1 atom types", "",
             f"{-half[0] - D} {half[0] + D} xlo xhi", f"{-half[1] - D} {half[1] + D} ylo yhi",
             f"{-D} {top} zlo zhi", "", "Atoms", ""]
    lines += [f"{a + 1} 1 {float(diam[a])!r} 2500.0 {float(x[a, 0])!r} {float(x[a, 1])!r} {float(x[a, 2])!r}"
              for a in range(n)]
    path.write_text("\n".join(lines) + "\n")
    return -half[0], half[0], -half[1], half[1]


def walls_of(n: int, spacing: float = 0.999 * D) -> dict:
    nx, ny, _ = LATTICE[n]
    return dict(xlo=-0.5 * nx * spacing, xhi=0.5 * nx * spacing, ylo=-0.5 * ny * spacing,
                yhi=0.5 * ny * spacing)


def write_deck(path: Path, data: Path, pair: str, steps: int, walls: dict, tail: str = "") -> None:
    path.write_text(DECK.format(data=data.name if data.parent == path.parent else data, skin=SKIN,
                                pair=PAIR[pair], dt=DT, thermo=max(steps, 1), steps=steps, tail=tail,
                                **walls))


def settled_bed(n: int, log=print) -> Path:
    """bench/data/bed_<n>.data: the lattice bed after 2000 steps of LIGGGHTS (1 rank)."""
    out = DATA / f"bed_{n}.data"
    if out.exists():
        return out
    DATA.mkdir(exist_ok=True)
    nx, ny, nz = LATTICE[n]
    raw = DATA / f"lattice_{n}.data"
    lattice_data(raw, nx, ny, nz, 0.999 * D, lambda rng, m: np.full(m, D))
    deck = DATA / f"in.settle_{n}"
    write_deck(deck, raw, "hertz", 2000, walls_of(n), tail=f"write_data {out.name}\n")
    log(f"settling bed_{n} with LIGGGHTS (once) ...")
    subprocess.run(["liggghts", "-in", deck.name, "-log", "none", "-screen", "none"], cwd=DATA, check=True)
    raw.unlink()
    deck.unlink()
    return out


def poly_bed(n: int = 10000) -> Path:
    out = DATA / f"poly_{n}.data"
    if not out.exists():
        nx, ny, nz = LATTICE[n]
        lattice_data(out, nx, ny, nz, 3 * D, lambda rng, m: rng.uniform(D, 3 * D, m))
    return out


# ---- running --------------------------------------------------------------------------------

def env_for(threads: int | None, cache: str | None = None) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(SRC) + os.pathsep + env.get("PYTHONPATH", "")
    env["OMP_NUM_THREADS"] = "1"
    if threads is not None:
        env["NUMBA_NUM_THREADS"] = str(threads)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    return env


def command(program: str, procs: int, deck: str, log: str) -> tuple[list[str], dict]:
    if program == "liggghts":
        base = ["liggghts", "-in", deck, "-log", log, "-screen", "none"]
        if procs > 1:
            base = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(procs)] + base
        return base, env_for(None)
    return [sys.executable, "-m", "pyliggghts", "-in", deck, "-log", log, "-screen", "none"], env_for(procs)


def run_once(program: str, procs: int, deck: Path, *, memory: bool = False, env_extra=None) -> dict:
    """One process; returns loop time, steps, atoms, Mps/s, wall time and peak RSS (kB)."""
    with tempfile.TemporaryDirectory(dir=deck.parent) as tmp:
        log = Path(tmp) / "log"
        cmd, env = command(program, procs, deck.name, str(log))
        if env_extra:
            env.update(env_extra)
        timefile = Path(tmp) / "time"
        if memory:
            cmd = ["/usr/bin/time", "-v", "-o", str(timefile)] + cmd
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=deck.parent, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise RuntimeError(f"{program} x{procs} on {deck.name} failed:\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
        text = log.read_text()
        loops = LOOP.findall(text)
        if not loops:
            raise RuntimeError(f"no 'Loop time' line in {program}'s log for {deck.name}")
        t, _, steps, atoms = loops[-1]
        out = {"loop": float(t), "steps": int(steps), "atoms": int(atoms), "wall": wall}
        out["mps"] = out["atoms"] * out["steps"] / out["loop"] / 1e6 if out["loop"] > 0 else float("nan")
        ke = re.findall(r"^\s*(\d+)\s+(\d+)\s+(\S+)\s*$", text, re.M)
        out["ke"] = ke[-1][2] if ke else "?"
        if memory:
            rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", timefile.read_text())
            out["rss_kb"] = int(rss.group(1))
        return out


CONFIGS = [("liggghts", 1), ("pyliggghts", 1), ("liggghts", 2), ("pyliggghts", 2)]


def bench_case(name: str, deck: Path, reps: int, log=print) -> dict:
    """Interleaved repetitions of every configuration; medians of Mps/s."""
    results = {c: [] for c in CONFIGS}
    kes = {}
    for r in range(reps):
        for prog, procs in CONFIGS:
            res = run_once(prog, procs, deck)
            results[(prog, procs)].append(res["mps"])
            kes[(prog, procs)] = res["ke"]
            log(f"  {name} rep {r + 1} {prog} x{procs}: {res['mps']:.2f} M ps/s "
                f"(loop {res['loop']:.3f} s, {res['steps']} steps, {res['atoms']} atoms, ke {res['ke']})", flush=True)
    return {"median": {c: statistics.median(v) for c, v in results.items()}, "all": results, "ke": kes}


def startup(workdir: Path, log=print) -> dict:
    """Whole-process wall time of `run 1` on the 1e3 bed: cold (empty cache), then warm."""
    data = settled_bed(1000)
    deck = workdir / "in.startup"
    shutil.copy(data, workdir / data.name)
    write_deck(deck, workdir / data.name, "hertz", 1, walls_of(1000))
    with tempfile.TemporaryDirectory() as cache:
        cold = run_once("pyliggghts", 1, deck, env_extra={"NUMBA_CACHE_DIR": cache})
        warm = [run_once("pyliggghts", 1, deck, env_extra={"NUMBA_CACHE_DIR": cache})["wall"] for _ in range(3)]
    lig = [run_once("liggghts", 1, deck)["wall"] for _ in range(3)]
    out = {"cold": cold["wall"], "warm": statistics.median(warm), "liggghts": statistics.median(lig)}
    log(f"  startup: cold {out['cold']:.2f} s, warm {out['warm']:.2f} s, liggghts {out['liggghts']:.2f} s")
    return out


def memory(workdir: Path, steps: int, log=print) -> dict:
    out = {}
    for n in (10000, 100000):
        deck = workdir / f"in.mem_{n}"
        write_deck(deck, settled_bed(n), "hertz", steps, walls_of(n))
        for prog in ("liggghts", "pyliggghts"):
            out[(prog, n)] = run_once(prog, 1, deck, memory=True)["rss_kb"] * 1024
            log(f"  memory {prog} N={n}: {out[(prog, n)] / 2**20:.1f} MiB")
    return out


def fit_exponent(ns, mps) -> float:
    """b in throughput ∝ N^b (least squares in log-log)."""
    return float(np.polyfit(np.log(ns), np.log(mps), 1)[0])


def main(argv=None) -> int:
    global SRC
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 repetition, short runs (development)")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--out", default=str(HERE / "results.md"))
    ap.add_argument("--only", default="", help="comma-separated case names to run (default all)")
    ap.add_argument("--src", default=str(SRC), help="the pyliggghts source tree to run (default ./src)")
    ap.add_argument("--keep", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    SRC = Path(args.src).resolve()
    reps = 1 if args.quick else args.reps
    scale = 0.25 if args.quick else 1.0
    if shutil.which("liggghts") is None or shutil.which("mpirun") is None:
        print("needs `liggghts` and `mpirun` on PATH", file=sys.stderr)
        return 2
    t_all = time.perf_counter()
    steps = {1000: int(4000 * scale), 10000: int(1000 * scale), 100000: int(300 * scale)}
    work = Path(tempfile.mkdtemp(prefix="pyliggghts_bench_"))
    cases = []
    for n in (1000, 10000, 100000):
        cases.append((f"bed_{n} hertz", settled_bed(n), "hertz", steps[n], walls_of(n)))
    for pair in ("cdt", "sjkr"):
        cases.append((f"bed_10000 {pair}", settled_bed(10000), pair, steps[10000], walls_of(10000)))
    cases.append(("poly_10000 hertz", poly_bed(10000), "hertz", steps[10000], walls_of(10000, 3 * D)))
    only = set(filter(None, args.only.split(",")))
    results = {}
    try:
        for name, data, pair, nst, walls in cases:
            key = name.replace(" ", "_")
            if only and key not in only and name not in only:
                continue
            shutil.copy(data, work / data.name)
            deck = work / f"in.{key}"
            write_deck(deck, work / data.name, pair, nst, walls)
            run_once("pyliggghts", 1, deck)  # fills the numba cache: no timed run pays a compile
            print(f"{name}:", flush=True)
            results[name] = bench_case(name, deck, reps)
        start = startup(work) if not only else None
        mem = memory(work, steps[100000]) if not only else None
    finally:
        shutil.rmtree(work, ignore_errors=True)
    total = time.perf_counter() - t_all
    text = report(results, start, mem, reps, total, " ".join(["python", "bench/run_bench.py"] + (argv or sys.argv[1:])))
    if not only:
        Path(args.out).write_text(text)
    print(text)
    return 0


def report(results, start, mem, reps, total, cmdline) -> str:
    lines = [f"# Benchmark results\n", f"Command: `PYTHONPATH=src {cmdline}`  ",
             f"Machine: {os.cpu_count()} cores ({platform_name()}); {reps} interleaved repetitions, medians; "
             f"total bench time {total:.0f} s.  ",
             "Throughput in million particle-steps per second (N·steps / `Loop time`).\n",
             "| deck | LIGGGHTS 1 rank | pyliggghts 1 thread | ratio | LIGGGHTS 2 ranks | pyliggghts 2 threads | ratio |",
             "|---|---|---|---|---|---|---|"]
    for name, res in results.items():
        m = res["median"]
        l1, p1, l2, p2 = m[("liggghts", 1)], m[("pyliggghts", 1)], m[("liggghts", 2)], m[("pyliggghts", 2)]
        lines.append(f"| {name} | {l1:.2f} | {p1:.2f} | {p1 / l1:.2f} | {l2:.2f} | {p2:.2f} | {p2 / l2:.2f} |")
    lines.append("")
    lines.append("Final kinetic energy (thermo `ke`, last line) per program, as a same-physics check:\n")
    lines.append("| deck | LIGGGHTS 1 | pyliggghts 1 | LIGGGHTS 2 | pyliggghts 2 |")
    lines.append("|---|---|---|---|---|")
    for name, res in results.items():
        k = res["ke"]
        lines.append(f"| {name} | {k[('liggghts', 1)]} | {k[('pyliggghts', 1)]} | {k[('liggghts', 2)]} | "
                     f"{k[('pyliggghts', 2)]} |")
    beds = [(int(name.split()[0].split("_")[1]), res) for name, res in results.items()
            if name.startswith("bed_") and name.endswith("hertz")]
    big = [(n, r) for n, r in beds if n >= 10000]
    if len(big) >= 2:
        lines.append("\nThroughput scaling, exponent b of M ps/s ∝ N^b between N = 1e4 and 1e5 "
                     "(0 = linear cost):\n")
        for c in CONFIGS:
            b = fit_exponent([n for n, _ in big], [r["median"][c] for _, r in big])
            lines.append(f"- {c[0]} x{c[1]}: b = {b:+.3f} "
                         f"(1e5/1e4 throughput ratio {big[-1][1]['median'][c] / big[0][1]['median'][c]:.2f})")
    if start:
        lines.append(f"\nStart-up, 1e3 bed, `run 1`, whole process: pyliggghts cold (empty NUMBA_CACHE_DIR) "
                     f"{start['cold']:.1f} s, warm {start['warm']:.2f} s; LIGGGHTS {start['liggghts']:.2f} s.")
    if mem:
        lines.append("\nPeak resident memory (`/usr/bin/time -v`, 1 process), hertz bed:\n")
        lines.append("| program | N = 1e4 | N = 1e5 | marginal bytes/particle |")
        lines.append("|---|---|---|---|")
        for prog in ("liggghts", "pyliggghts"):
            a, b = mem[(prog, 10000)], mem[(prog, 100000)]
            lines.append(f"| {prog} | {a / 2**20:.1f} MiB | {b / 2**20:.1f} MiB | {(b - a) / 90000:.0f} |")
    return "\n".join(lines) + "\n"


def platform_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


if __name__ == "__main__":
    sys.exit(main())
