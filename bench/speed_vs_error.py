"""Speed against accuracy: error versus wall time as the time step goes from 1 % to 30 % of
the Rayleigh time, for pyliggghts (`-threads 1` and `-threads 2`) and (same decks) Debian LIGGGHTS.

    PYTHONPATH=src python bench/speed_vs_error.py [--quick] [--src DIR]

Writes bench/speed_vs_error.md (table) and bench/speed_vs_error.png (plot).

Cases (SI; spheres d = 2 mm, rho = 2500, E = 5e6, nu = 0.45, e = 0.5, mu = 0.5; the Rayleigh
time T_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)), is 1.26e-4 s):
- collision: two spheres, head-on at +-0.5 m/s, hertz + history; observable: the rebound
  velocity of sphere 1 after 1 ms (about 4 contact times).
- slide_roll: one sphere launched along a hertz floor at 1 m/s without spin, under gravity;
  observable: its velocity after 100 ms (it rolls without slip from about 58 ms on, at 5/7 of
  the start speed).
- settling: 1000 spheres on a 10x10x10 lattice of spacing 1.2 d falling into a box of five
  hertz walls for 30 ms; observables: kinetic energy and the centre-of-mass height.
Error: |q - q_ref| / scale against the run at the finest step (0.5 % of T_R, pyliggghts
`-threads 1`), where scale is the start speed (collision, slide_roll) or the reference value
(settling: the larger of the KE and height errors). Wall time is the program's `Loop time`
(setup excluded).
Modes: pyliggghts `-threads 1` (reproduces LIGGGHTS 3.8 bit for bit) and `-threads 2` (the
threaded engine, meant to give the same bits). The script does not assume it: every 2-thread
run's final dump (positions and velocities at %.17g) is compared with the 1-thread run's, and
the table says whether they are identical (and, if not, the largest difference). The opt-in
`-mode fast` (fastmath kernels) is measured by bench/fast_mode.py; its section of the output
file is kept when this script rewrites the file.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

D = 0.002
RHO = 2500.0
E = 5e6
NU = 0.45
G = E / (2.0 * (1.0 + NU))
T_RAYLEIGH = math.pi * (0.5 * D) * math.sqrt(RHO / G) / (0.1631 * NU + 0.8766)
FRACTIONS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.3)
REFERENCE = 0.005

HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data data.case
neighbor {skin} bin
neigh_modify delay 0 every 1 check yes
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep {dt!r}
"""

TAIL = """fix integr all nve/sphere
thermo {steps}
thermo_style custom step atoms ke
thermo_modify lost ignore norm no
dump d all custom {steps} dump.case id x y z vx vy vz
dump_modify d sort id format "%d %.17g %.17g %.17g %.17g %.17g %.17g"
run {steps}
"""

WALL = "fix {name} all wall/gran model hertz tangential history primitive type 1 {plane} {pos!r}\n"


def data_file(path: Path, x, v, box) -> None:
    n = len(x)
    lines = ["speed_vs_error case", "", f"{n} atoms", "1 atom types", "",
             f"{box[0]!r} {box[1]!r} xlo xhi", f"{box[2]!r} {box[3]!r} ylo yhi", f"{box[4]!r} {box[5]!r} zlo zhi",
             "", "Atoms", ""]
    lines += [f"{a + 1} 1 {D!r} {RHO!r} {float(x[a][0])!r} {float(x[a][1])!r} {float(x[a][2])!r}" for a in range(n)]
    lines += ["", "Velocities", ""]
    lines += [f"{a + 1} {float(v[a][0])!r} {float(v[a][1])!r} {float(v[a][2])!r} 0.0 0.0 0.0" for a in range(n)]
    path.write_text("\n".join(lines) + "\n")


def case_collision(work: Path, dt: float, steps_for) -> tuple[str, float]:
    x = [(-0.0011, 0.0, 0.01), (0.0011, 0.0, 0.01)]
    v = [(0.5, 0.0, 0.0), (-0.5, 0.0, 0.0)]
    data_file(work / "data.case", x, v, (-0.01, 0.01, -0.01, 0.01, 0.0, 0.02))
    steps = steps_for(1e-3)
    return HEAD.format(skin=0.0005, dt=dt) + TAIL.format(steps=steps), 0.5


def case_slide_roll(work: Path, dt: float, steps_for) -> tuple[str, float]:
    data_file(work / "data.case", [(0.0, 0.0, 0.5 * D)], [(1.0, 0.0, 0.0)], (-0.01, 0.1, -0.01, 0.01, -0.001, 0.01))
    deck = HEAD.format(skin=0.0005, dt=dt) + "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0\n"
    deck += WALL.format(name="floor", plane="zplane", pos=0.0)
    return deck + TAIL.format(steps=steps_for(0.1)), 1.0


def case_settling(work: Path, dt: float, steps_for) -> tuple[str, float]:
    s = 1.2 * D
    idx = np.arange(10)
    i, j, k = np.meshgrid(idx, idx, idx, indexing="ij")
    x = np.stack([(i.ravel() - 4.5) * s, (j.ravel() - 4.5) * s, (k.ravel() + 0.5) * s + 0.1 * D], 1)
    rng = np.random.default_rng(3)
    x += rng.uniform(-0.05 * D, 0.05 * D, x.shape)
    half = 5 * s
    data_file(work / "data.case", x, np.zeros_like(x), (-half - D, half + D, -half - D, half + D, -D, 12 * s + 2 * D))
    deck = HEAD.format(skin=0.0004, dt=dt) + "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0\n"
    deck += WALL.format(name="floor", plane="zplane", pos=0.0)
    for name, plane, pos in (("xlo", "xplane", -half), ("xhi", "xplane", half), ("ylo", "yplane", -half),
                             ("yhi", "yplane", half)):
        deck += WALL.format(name=name, plane=plane, pos=pos)
    return deck + TAIL.format(steps=steps_for(0.03)), 0.0


CASES = {"collision": case_collision, "slide_roll": case_slide_roll, "settling": case_settling}
LOOP = re.compile(r"^Loop time of (\S+) on \d+ procs.*? for (\d+) steps", re.M)


def last_frame(path: Path) -> np.ndarray:
    text = path.read_text().split("ITEM: TIMESTEP")[-1]
    body = text.split("ITEM: ATOMS", 1)[1].splitlines()[1:]
    return np.array([[float(w) for w in line.split()] for line in body if line.strip()])


# the modes compared: (label, program, threads)
MODES = (("pyliggghts", "pyliggghts", 1), ("pyliggghts -threads 2", "pyliggghts", 2), ("liggghts", "liggghts", 1))


def pyliggghts_env(src: Path, threads: int) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=str(src))
    env.pop("PYLIGGGHTS_THREADS", None)  # the thread count comes from -threads alone
    try:
        cap = int(env.get("NUMBA_NUM_THREADS") or os.cpu_count() or 1)
    except ValueError:
        cap = 0
    if cap < threads:  # numba refuses more threads than NUMBA_NUM_THREADS
        env["NUMBA_NUM_THREADS"] = str(threads)
    return env


def run_case(program: str, name: str, fraction: float, src: Path, threads: int = 1) -> dict:
    dt = fraction * T_RAYLEIGH
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        deck, scale = CASES[name](work, dt, lambda t: max(1, round(t / dt)))
        (work / "in.case").write_text(deck)
        if program == "liggghts":
            env = dict(os.environ, OMP_NUM_THREADS="1")
            cmd = ["liggghts", "-in", "in.case", "-log", "log.case", "-screen", "none"]
        else:
            env = pyliggghts_env(src, threads)
            cmd = [sys.executable, "-m", "pyliggghts", "-in", "in.case", "-log", "log.case", "-screen", "none",
                   "-threads", str(threads)]
        proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"{program} {name} dt={dt}: {proc.stdout[-1500:]}{proc.stderr[-1500:]}")
        loop = LOOP.findall((work / "log.case").read_text())[-1]
        frame = last_frame(work / "dump.case")
    v = frame[:, 4:7]
    out = {"dt": dt, "fraction": fraction, "wall": float(loop[0]), "steps": int(loop[1]), "scale": scale,
           "frame": frame}
    if name == "collision":
        out["q"] = (v[0, 0],)
    elif name == "slide_roll":
        out["q"] = (v[0, 0],)
    else:
        ke = 0.5 * (RHO * math.pi / 6.0 * D ** 3) * float((v * v).sum())
        out["q"] = (ke, float(frame[:, 3].mean()))
    return out


def error(res: dict, ref: dict) -> float:
    if res["scale"] > 0.0:
        return abs(res["q"][0] - ref["q"][0]) / res["scale"]
    return max(abs(a - b) / abs(b) for a, b in zip(res["q"], ref["q"]))


def same_frames(a: np.ndarray, b: np.ndarray) -> float:
    """0.0 when two final dumps are identical bit for bit, else the largest absolute difference."""
    if a.shape != b.shape:
        return math.inf
    return float(np.abs(a - b).max()) if a.size else 0.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer time steps (development)")
    ap.add_argument("--src", default=str(ROOT / "src"))
    ap.add_argument("--out", default=str(HERE / "speed_vs_error"))
    args = ap.parse_args(argv)
    src = Path(args.src).resolve()
    fractions = (0.05, 0.3) if args.quick else FRACTIONS
    modes = [m for m in MODES if m[1] != "liggghts" or shutil.which("liggghts")]
    programs = [label for label, _, _ in modes]
    rows = []
    for name in CASES:
        for threads in (1, 2):  # kernels compiled (or loaded) before any timed run
            run_case("pyliggghts", name, fractions[-1], src, threads)
        ref = run_case("pyliggghts", name, REFERENCE, src)
        print(f"{name}: reference dt {ref['dt']:.3g} s, q = {ref['q']}, {ref['wall']:.2f} s", flush=True)
        for fraction in fractions:
            res = {label: run_case(prog, name, fraction, src, threads) for label, prog, threads in modes}
            one = res["pyliggghts"]
            row = {"case": name, "fraction": fraction, "dt": one["dt"], "steps": one["steps"]}
            for p in programs:
                row[p] = (error(res[p], ref), res[p]["wall"], res[p]["q"])
            two = res["pyliggghts -threads 2"]
            row["threads_diff"] = same_frames(one["frame"], two["frame"])
            if "liggghts" in res:
                row["diff"] = max(abs(a - b) for a, b in zip(one["q"], res["liggghts"]["q"]))
            rows.append(row)
            print("  " + "  ".join(f"{p}: err {row[p][0]:.3e} in {row[p][1]:.3f} s" for p in programs)
                  + f"  (dt = {fraction:.0%} T_R; 2 threads "
                  + ("identical" if row["threads_diff"] == 0.0 else f"DIFFER by {row['threads_diff']:.3g}")
                  + ")", flush=True)
    write_outputs(rows, programs, Path(args.out), " ".join(["python", "bench/speed_vs_error.py"] + (argv or sys.argv[1:])))
    return 0


FAST_SECTION = "## Fast mode"


def write_outputs(rows, programs, out: Path, cmdline: str) -> None:
    same = sum(r["threads_diff"] == 0.0 for r in rows)
    lines = ["# Speed against error\n", f"Command: `PYTHONPATH=src {cmdline}`; {os.cpu_count()} cores. "
             f"Rayleigh time T_R = {T_RAYLEIGH:.4g} s; reference run at {REFERENCE:.1%} T_R (pyliggghts, "
             "1 thread). Wall time = `Loop time` (s). Modes: pyliggghts `-threads 1` and `-threads 2`; "
             "'2 = 1 thread' compares the two final dumps (positions, velocities, %.17g) bit for bit "
             "(`yes`, or the largest absolute difference). The opt-in fastmath mode (`-mode fast`) is "
             "measured separately (section \"Fast mode\" below, bench/fast_mode.py).\n",
             f"pyliggghts -threads 2 identical to -threads 1 in {same} of {len(rows)} runs.\n",
             "| case | dt / T_R | steps | pyliggghts error | pyliggghts s | pyliggghts 2 threads error | "
             "pyliggghts 2 threads s | 2 = 1 thread | LIGGGHTS error | LIGGGHTS s | "
             "max abs difference pyliggghts - LIGGGHTS |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lig = r.get("liggghts")
        two = r["pyliggghts -threads 2"]
        same_cell = "yes" if r["threads_diff"] == 0.0 else f"NO ({r['threads_diff']:.3g})"
        lines.append(f"| {r['case']} | {r['fraction']:.0%} | {r['steps']} | {r['pyliggghts'][0]:.3e} | "
                     f"{r['pyliggghts'][1]:.3f} | {two[0]:.3e} | {two[1]:.3f} | {same_cell} | "
                     + (f"{lig[0]:.3e} | {lig[1]:.3f} | {r['diff']:.3g} |" if lig else "– | – | – |"))
    md = out.with_suffix(".md")
    kept = md.read_text().split(FAST_SECTION, 1) if md.exists() else [""]
    tail = "\n" + FAST_SECTION + kept[1] if len(kept) == 2 else ""  # bench/fast_mode.py's section
    md.write_text("\n".join(lines) + "\n" + tail)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    for name, colour in zip(CASES, ("C0", "C1", "C2")):
        sel = [r for r in rows if r["case"] == name]
        for p, marker, ls in (("pyliggghts", "o", "-"), ("pyliggghts -threads 2", "^", ":"), ("liggghts", "s", "--")):
            if p not in programs:
                continue
            walls = [max(r[p][1], 1e-4) for r in sel]
            errs = [max(r[p][0], 1e-16) for r in sel]
            ax.loglog(walls, errs, marker=marker, ls=ls, color=colour, label=f"{name} ({p})")
            if p == "pyliggghts":
                for r, w, e in zip(sel, walls, errs):
                    ax.annotate(f"{r['fraction']:.0%}", (w, e), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set_xlabel("wall time (Loop time, s)")
    ax.set_ylabel("relative error vs 0.5 % T_R reference")
    ax.set_title("Error vs wall time, dt = 1 % ... 30 % of the Rayleigh time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=110)
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
