"""Side-by-side benchmark: Debian LIGGGHTS 3.8.0 (1 and 2 MPI ranks) against pyliggghts
(`-threads 1` and `-threads 2`) on the same decks, runs interleaved, medians of repetitions.

    PYTHONPATH=src python bench/run_bench.py [--quick] [--reps 3] [--big] [--only CASES]
                                             [--out bench/results.md] [--src DIR]

Decks (all: SI units, rho = 2500, E = 5e6, nu = 0.45, e = 0.5, mu = 0.5, gravity, a floor and
four side walls (wall/gran, same model as the pair), dt = 1e-5 s (about 8 % of the Rayleigh
time of a 2 mm sphere), skin 0.4 mm, check yes; thermo ke printed with %.17g so that the
final kinetic energies compare bit for bit):
- bed_N: N monodisperse spheres d = 2 mm on a simple-cubic lattice (spacing 0.999 d, jitter
  0.002 d, numpy seed 7), settled under gravity once by LIGGGHTS (1 rank, `run 2000`,
  `write_data`) into bench/data/ (regenerated when missing); hertz + tangential history;
  N = 1e3, 1e4, 1e5.
- bed_1e4 cdt / sjkr: the same settled 1e4 bed with `rolling_friction cdt` or `cohesion sjkr`.
- poly13_1e4: a dense settled polydisperse bed, 1e4 spheres with diameters uniform in
  [d, 3 d] (radius ratio 1:3), dropped from a 20x20x25 lattice of spacing 3.03 d and run by
  LIGGGHTS (1 rank) in chunks of 1000 steps until the kinetic energy is below 1e-5 of its
  peak (36 000 steps, 66 s on this machine, once), then `write_data` into bench/data/.
- bed_1e6 (pyliggghts only; `--big` or `--only bed_1000000_hertz`): the settled 1e5 bed
  tiled 2x5 in x/y (fresh tags, walls around the whole), 30 steps, peak memory recorded.
- startup: a 1e3 bed, `run 1`, whole-process wall time, cold (empty NUMBA_CACHE_DIR) and warm,
  pyliggghts with 1 and 2 threads.

Throughput is particle-steps per second from each program's `Loop time of T ... for S steps
with N atoms` line: N*S/T. Peak memory is /usr/bin/time -v's maximum resident set size.
The scaling exponent b (M ps/s ~ N^b) is fitted over every N of the hertz beds that ran.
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
POLY_LATTICE, POLY_SPACING = (20, 20, 25), 3.03 * D  # d in [D, 3 D]: lattice gap >= 0.03 D
POLY_SETTLED = 1e-5  # pre-settling stops once ke < POLY_SETTLED * (peak ke)
TILES = (2, 5)  # the 1e6 bed: copies of the settled 1e5 bed along x and y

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
thermo_modify lost ignore norm no format float %.17g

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


def walls_of(n: int, spacing: float = 0.999 * D, dims=None) -> dict:
    nx, ny, _ = dims or LATTICE[n]
    return dict(xlo=-0.5 * nx * spacing, xhi=0.5 * nx * spacing, ylo=-0.5 * ny * spacing,
                yhi=0.5 * ny * spacing)


def write_deck(path: Path, data: Path, pair: str, steps: int, walls: dict, tail: str = "",
               thermo: int | None = None) -> None:
    path.write_text(DECK.format(data=data.name if data.parent == path.parent else data, skin=SKIN,
                                pair=PAIR[pair], dt=DT, thermo=thermo or max(steps, 1), steps=steps,
                                tail=tail, **walls))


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


def poly_walls() -> dict:
    return walls_of(0, POLY_SPACING, POLY_LATTICE)


# LIGGGHTS runs 1000-step chunks (deterministic: same chunks every time) until the kinetic
# energy is below POLY_SETTLED times the largest value seen at a chunk end; the cap keeps a
# bed that never calms down from running forever (poly_bed then deletes the file and says so).
POLY_TAIL = """variable k equal ke
variable peak equal 0.0
variable threshold equal {ratio}*v_peak
variable chunk loop {chunks}
label settle
run 1000
if "${{k}} > ${{peak}}" then "variable peak equal ${{k}}"
print "settle chunk ${{chunk}} ke ${{k}} peak ${{peak}}"
if "${{k}} < ${{threshold}}" then "jump SELF settled"
next chunk
jump SELF settle
label settled
write_data {out}
"""


def poly_bed(n: int = 10000, log=print, chunks: int = 80) -> Path:
    """bench/data/poly13_<n>.data: a dense, settled 1:3 polydisperse bed made by LIGGGHTS once."""
    out = DATA / f"poly13_{n}.data"
    if out.exists():
        return out
    DATA.mkdir(exist_ok=True)
    nx, ny, nz = POLY_LATTICE
    assert nx * ny * nz == n, "POLY_LATTICE must hold n sites"
    raw = DATA / f"lattice_poly13_{n}.data"
    lattice_data(raw, nx, ny, nz, POLY_SPACING, lambda rng, m: rng.uniform(D, 3 * D, m))
    deck = DATA / f"in.settle_poly13_{n}"
    write_deck(deck, raw, "hertz", 0, poly_walls(), thermo=1000,
               tail=POLY_TAIL.format(chunks=chunks, ratio=POLY_SETTLED, out=out.name))
    log(f"settling poly13_{n} with LIGGGHTS (once; about 1-1.5 min) ...", flush=True)
    t0 = time.perf_counter()
    logfile = DATA / f"log.settle_poly13_{n}"
    subprocess.run(["liggghts", "-in", deck.name, "-log", logfile.name, "-screen", "none"], cwd=DATA, check=True)
    took = time.perf_counter() - t0
    rows = re.findall(r"^settle chunk (\d+) ke (\S+) peak (\S+)", logfile.read_text(), re.M)
    chunk, ke, peak = rows[-1] if rows else ("0", "nan", "nan")
    if not float(ke) < POLY_SETTLED * float(peak):  # the chunk loop ran out before the bed calmed down
        out.unlink(missing_ok=True)
        raise RuntimeError(f"poly13_{n}: kinetic energy {ke} still above {POLY_SETTLED:g} of its peak "
                           f"{peak} after {chunks} chunks of 1000 steps (see {logfile})")
    log(f"  poly13_{n} settled by LIGGGHTS in {took:.0f} s: {int(chunk) * 1000} steps, ke {float(ke):.3g} J "
        f"(peak {float(peak):.3g} J, ratio {float(ke) / float(peak):.2g})", flush=True)
    for f in (raw, deck, logfile):
        f.unlink()
    return out


def read_sections(path: Path) -> dict:
    """The numeric sections (Atoms, Velocities) of a LIGGGHTS data file, as float arrays."""
    lines = path.read_text().splitlines()
    heads = [k for k, line in enumerate(lines) if line.strip() in ("Atoms", "Velocities")]
    out = {}
    for a, k in enumerate(heads):
        end = heads[a + 1] if a + 1 < len(heads) else len(lines)
        body = [line for line in lines[k + 1:end] if line.strip()]
        out[lines[k].strip()] = np.array([line.split() for line in body], dtype=float)
    return out


def big_bed(log=print) -> tuple[Path, dict]:
    """bench/data/bed_1000000.data: the settled 1e5 bed tiled TILES times in x/y, fresh tags."""
    n0 = 100000
    tx, ty = TILES
    out = DATA / f"bed_{n0 * tx * ty}.data"
    w0 = walls_of(n0)
    width = w0["xhi"] - w0["xlo"], w0["yhi"] - w0["ylo"]
    walls = dict(xlo=-0.5 * tx * width[0], xhi=0.5 * tx * width[0], ylo=-0.5 * ty * width[1],
                 yhi=0.5 * ty * width[1])
    if out.exists():
        return out, walls
    src = settled_bed(n0, log)
    log(f"tiling {src.name} {tx}x{ty} into {out.name} (once) ...", flush=True)
    sec = read_sections(src)
    atoms = sec["Atoms"][np.argsort(sec["Atoms"][:, 0], kind="stable")]
    vel = sec["Velocities"][np.argsort(sec["Velocities"][:, 0], kind="stable")]
    ztop = float(re.search(r"^\s*\S+\s+(\S+)\s+zlo zhi", src.read_text()[:2000], re.M).group(1))
    tiles_a, tiles_v = [], []
    for i in range(tx):
        for j in range(ty):
            a = atoms.copy()
            a[:, 4] += (i - 0.5 * (tx - 1)) * width[0]
            a[:, 5] += (j - 0.5 * (ty - 1)) * width[1]
            a[:, 7:10] = 0.0
            tiles_a.append(a)
            tiles_v.append(vel.copy())
    a = np.concatenate(tiles_a)
    v = np.concatenate(tiles_v)
    n = len(a)
    a[:, 0] = v[:, 0] = np.arange(1, n + 1)
    with out.open("w") as fh:
        fh.write(f"LIGGGHTS data file: bench/run_bench.py, {src.name} tiled {tx}x{ty}\n\n{n} atoms\n"
                 f"1 atom types\n\n{walls['xlo'] - D!r} {walls['xhi'] + D!r} xlo xhi\n"
                 f"{walls['ylo'] - D!r} {walls['yhi'] + D!r} ylo yhi\n{-D!r} {ztop!r} zlo zhi\n\nAtoms\n\n")
        np.savetxt(fh, a, fmt="%d %d %.17g %.17g %.17g %.17g %.17g %d %d %d")
        fh.write("\nVelocities\n\n")
        np.savetxt(fh, v, fmt="%d %.17g %.17g %.17g %.17g %.17g %.17g")
    return out, walls


# ---- running --------------------------------------------------------------------------------

def env_for(threads: int | None, cache: str | None = None) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(SRC) + os.pathsep + env.get("PYTHONPATH", "")
    env["OMP_NUM_THREADS"] = "1"
    env.pop("PYLIGGGHTS_THREADS", None)  # the thread count comes from -threads alone
    if threads is not None:
        # numba refuses more threads than NUMBA_NUM_THREADS (default: the core count)
        try:
            cap = int(env.get("NUMBA_NUM_THREADS") or os.cpu_count() or 1)
        except ValueError:
            cap = 0
        if cap < threads:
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
    return ([sys.executable, "-m", "pyliggghts", "-in", deck, "-log", log, "-screen", "none",
             "-threads", str(procs)], env_for(procs))


def run_once(program: str, procs: int, deck: Path, *, memory: bool = False, env_extra=None) -> dict:
    """One process; returns loop time, steps, atoms, Mps/s, wall time, last ke and peak RSS (bytes)."""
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
            out["rss"] = int(rss.group(1)) * 1024
        return out


CONFIGS = [("liggghts", 1), ("pyliggghts", 1), ("liggghts", 2), ("pyliggghts", 2)]
PY_ONLY = [("pyliggghts", 1), ("pyliggghts", 2)]


def bench_case(name: str, deck: Path, reps: int, configs=CONFIGS, memory: bool = False, log=print) -> dict:
    """Interleaved repetitions of every configuration; medians of Mps/s (and of peak RSS)."""
    results = {c: [] for c in configs}
    rss = {c: [] for c in configs}
    kes = {c: [] for c in configs}
    for r in range(reps):
        for prog, procs in configs:
            res = run_once(prog, procs, deck, memory=memory)
            results[(prog, procs)].append(res["mps"])
            kes[(prog, procs)].append(res["ke"])
            if memory:
                rss[(prog, procs)].append(res["rss"])
            log(f"  {name} rep {r + 1} {prog} x{procs}: {res['mps']:.2f} M ps/s "
                f"(loop {res['loop']:.3f} s, {res['steps']} steps, {res['atoms']} atoms, ke {res['ke']}"
                + (f", peak RSS {res['rss'] / 2**20:.0f} MiB" if memory else "") + ")", flush=True)
    return {"median": {c: statistics.median(v) for c, v in results.items()}, "all": results, "ke": kes,
            "rss": {c: statistics.median(v) for c, v in rss.items() if v}, "atoms": res["atoms"]}


def warm_cache(work: Path, pair: str, data: Path, walls: dict, threads=(1, 2)) -> None:
    """Compile (or load) the kernels a case needs, `run 2` on its own bed (the engine may pick its
    threaded kernels by size), so that no timed run pays a compile."""
    if data.parent != work:
        shutil.copy(data, work / data.name)
    deck = work / f"in.warm_{pair}"
    write_deck(deck, work / data.name, pair, 2, walls)
    for t in threads:
        run_once("pyliggghts", t, deck)


def startup(workdir: Path, log=print) -> dict:
    """Whole-process wall time of `run 1` on the 1e3 bed: cold (empty cache), then warm; 1 and 2 threads."""
    data = settled_bed(1000)
    deck = workdir / "in.startup"
    shutil.copy(data, workdir / data.name)
    write_deck(deck, workdir / data.name, "hertz", 1, walls_of(1000))
    out = {}
    for threads in (1, 2):
        with tempfile.TemporaryDirectory() as cache:
            env = {"NUMBA_CACHE_DIR": cache}
            out[("cold", threads)] = run_once("pyliggghts", threads, deck, env_extra=env)["wall"]
            out[("warm", threads)] = statistics.median(
                run_once("pyliggghts", threads, deck, env_extra=env)["wall"] for _ in range(3))
        log(f"  startup pyliggghts -threads {threads}: cold {out[('cold', threads)]:.2f} s, "
            f"warm {out[('warm', threads)]:.2f} s", flush=True)
    out["liggghts"] = statistics.median(run_once("liggghts", 1, deck)["wall"] for _ in range(3))
    log(f"  startup liggghts: {out['liggghts']:.2f} s")
    return out


def memory(workdir: Path, steps: int, log=print) -> dict:
    out = {}
    for n in (10000, 100000):
        deck = workdir / f"in.mem_{n}"
        write_deck(deck, settled_bed(n), "hertz", steps, walls_of(n))
        for prog in ("liggghts", "pyliggghts"):
            out[(prog, n)] = run_once(prog, 1, deck, memory=True)["rss"]
            log(f"  memory {prog} N={n}: {out[(prog, n)] / 2**20:.1f} MiB")
    return out


def fit_exponent(ns, mps) -> float:
    """b in throughput ∝ N^b (least squares in log-log)."""
    return float(np.polyfit(np.log(ns), np.log(mps), 1)[0])


BIG = f"bed_{100000 * TILES[0] * TILES[1]} hertz"


def main(argv=None) -> int:
    global SRC
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 repetition, short runs (development)")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--big", action="store_true",
                    help=f"also run {BIG.split()[0]} (pyliggghts only, 1 and 2 threads; a few minutes)")
    ap.add_argument("--out", default=str(HERE / "results.md"))
    ap.add_argument("--only", default="", help="comma-separated case names to run, e.g. bed_1000_hertz,poly13_10000_hertz "
                                               "(default all; start-up and memory rows only without --only)")
    ap.add_argument("--src", default=str(SRC), help="the pyliggghts source tree to run (default ./src)")
    args = ap.parse_args(argv)
    SRC = Path(args.src).resolve()
    reps = 1 if args.quick else args.reps
    scale = 0.25 if args.quick else 1.0
    if shutil.which("liggghts") is None or shutil.which("mpirun") is None:
        print("needs `liggghts` and `mpirun` on PATH", file=sys.stderr)
        return 2
    only = set(filter(None, args.only.split(",")))
    t_all = time.perf_counter()
    steps = {1000: int(4000 * scale), 10000: int(1000 * scale), 100000: int(300 * scale),
             BIG: 10 if args.quick else 30}
    # (name, data file, pair, steps, walls, configurations, peak memory per run)
    cases = [(f"bed_{n} hertz", lambda n=n: (settled_bed(n), walls_of(n)), "hertz", steps[n], CONFIGS, False)
             for n in (1000, 10000, 100000)]
    for pair in ("cdt", "sjkr"):
        cases.append((f"bed_10000 {pair}", lambda: (settled_bed(10000), walls_of(10000)), pair, steps[10000],
                      CONFIGS, False))
    cases.append(("poly13_10000 hertz", lambda: (poly_bed(10000), poly_walls()), "hertz", steps[10000], CONFIGS, False))
    cases.append((BIG, big_bed, "hertz", steps[BIG], PY_ONLY, True))
    selected = [c for c in cases
                if ((c[0] in only or c[0].replace(" ", "_") in only) if only else (c[0] != BIG or args.big))]
    unknown = only - {c[0] for c in cases} - {c[0].replace(" ", "_") for c in cases}
    if unknown:
        print(f"unknown case(s) {sorted(unknown)}; cases: {', '.join(c[0].replace(' ', '_') for c in cases)}",
              file=sys.stderr)
        return 2
    work = Path(tempfile.mkdtemp(prefix="pyliggghts_bench_"))
    results = {}
    try:
        for name, make, pair, nst, configs, mem_runs in selected:
            data, walls = make()
            if data.stat().st_size < 50_000_000:  # the 1e6 bed is read in place
                shutil.copy(data, work / data.name)
                data = work / data.name
            deck = work / f"in.{name.replace(' ', '_')}"
            write_deck(deck, data, pair, nst, walls)
            if name == BIG:  # same kernels as the 1e5 bed, which loads 10x faster
                warm_cache(work, pair, settled_bed(100000), walls_of(100000))
            else:
                warm_cache(work, pair, data, walls)
            print(f"{name}:", flush=True)
            results[name] = bench_case(name, deck, reps, configs, memory=mem_runs)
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


def _cell(m: dict, c, fmt="{:.2f}") -> str:
    return fmt.format(m[c]) if c in m else "–"


def _ratio(m: dict, a, b) -> str:
    return f"{m[a] / m[b]:.2f}" if a in m and b in m else "–"


def _same(kes: dict, a, b) -> str:
    """'yes' when every repetition of a and b printed the same 17-digit final ke."""
    if a not in kes or b not in kes:
        return "–"
    try:
        values = {float(v) for v in kes[a] + kes[b]}
    except ValueError:  # no thermo line
        return "?"
    return "yes" if len(values) == 1 else "NO"


def report(results, start, mem, reps, total, cmdline) -> str:
    l1, p1, l2, p2 = CONFIGS
    lines = [f"# Benchmark results\n", f"Command: `PYTHONPATH=src {cmdline}`  ",
             f"Machine: {os.cpu_count()} cores ({platform_name()}); {reps} interleaved repetitions, medians; "
             f"total bench time {total:.0f} s.  ",
             "Throughput in million particle-steps per second (N·steps / `Loop time`); pyliggghts runs "
             "with `-threads 1` and `-threads 2`.\n",
             "| deck | LIGGGHTS 1 rank | pyliggghts 1 thread | ratio | LIGGGHTS 2 ranks | pyliggghts 2 threads | ratio "
             "| pyliggghts 2 / 1 threads |",
             "|---|---|---|---|---|---|---|---|"]
    for name, res in results.items():
        m = res["median"]
        lines.append(f"| {name} | {_cell(m, l1)} | {_cell(m, p1)} | {_ratio(m, p1, l1)} | {_cell(m, l2)} | "
                     f"{_cell(m, p2)} | {_ratio(m, p2, l2)} | {_ratio(m, p2, p1)} |")
    lines.append("")
    lines.append("Final kinetic energy (thermo `ke` printed with %.17g, last line; the first repetition) per "
                 "program, and whether the runs agree bit for bit (every repetition):\n")
    lines.append("| deck | LIGGGHTS 1 | pyliggghts 1 | LIGGGHTS 2 | pyliggghts 2 | pyliggghts 1 = LIGGGHTS 1 "
                 "| pyliggghts 2 = 1 thread |")
    lines.append("|---|---|---|---|---|---|---|")
    for name, res in results.items():
        k = res["ke"]
        cells = " | ".join(k[c][0] if c in k else "–" for c in CONFIGS)
        lines.append(f"| {name} | {cells} | {_same(k, p1, l1)} | {_same(k, p2, p1)} |")
    beds = sorted((res["atoms"], res) for name, res in results.items()
                  if name.startswith("bed_") and name.endswith("hertz"))
    if len(beds) >= 2:
        lines.append("\nThroughput scaling: exponent b of M ps/s ∝ N^b, least squares over every hertz bed "
                     "that ran (0 = cost linear in N):\n")
        for c in CONFIGS:
            pts = [(n, r["median"][c]) for n, r in beds if c in r["median"]]
            if len(pts) < 2:
                continue
            b = fit_exponent([n for n, _ in pts], [v for _, v in pts])
            lines.append(f"- {c[0]} x{c[1]}: b = {b:+.3f} over N = " + ", ".join(f"{n:.0e}" for n, _ in pts)
                         + " (M ps/s " + ", ".join(f"{v:.2f}" for _, v in pts) + ")")
    if start:
        lines.append(f"\nStart-up, 1e3 bed, `run 1`, whole process: pyliggghts -threads 1 cold (empty "
                     f"NUMBA_CACHE_DIR) {start[('cold', 1)]:.1f} s, warm {start[('warm', 1)]:.2f} s; "
                     f"-threads 2 cold {start[('cold', 2)]:.1f} s, warm {start[('warm', 2)]:.2f} s; "
                     f"LIGGGHTS {start['liggghts']:.2f} s.")
    if mem:
        lines.append("\nPeak resident memory (`/usr/bin/time -v`, 1 process), hertz bed:\n")
        lines.append("| program | N = 1e4 | N = 1e5 | marginal bytes/particle |")
        lines.append("|---|---|---|---|")
        for prog in ("liggghts", "pyliggghts"):
            a, b = mem[(prog, 10000)], mem[(prog, 100000)]
            lines.append(f"| {prog} | {a / 2**20:.1f} MiB | {b / 2**20:.1f} MiB | {(b - a) / 90000:.0f} |")
    if BIG in results and results[BIG]["rss"]:
        rss = results[BIG]["rss"]
        n = results[BIG]["atoms"]
        lines.append(f"\nPeak resident memory, {BIG} ({n} atoms, median of the timed runs): "
                     + "; ".join(f"pyliggghts -threads {c[1]} {v / 2**20:.0f} MiB ({v / n:.0f} bytes/particle"
                                 + (f", {(v - mem[('pyliggghts', 100000)]) / (n - 100000):.0f} marginal from 1e5"
                                    if mem and c[1] == 1 else "") + ")" for c, v in rss.items()) + ".")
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
