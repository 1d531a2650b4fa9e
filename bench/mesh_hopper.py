#!/usr/bin/env python3
"""A conical hopper of ~10 000 triangles discharging spheres: pyliggghts against LIGGGHTS 3.8.

    PYTHONPATH=src python bench/mesh_hopper.py [--atoms 10000 100000] [--steps 1000 200] [--reps 3]

The hopper (bench/data/hopper.stl, made here) is a cone from an orifice of radius 0.02 m at
z = 0 to radius R at z = H, and a cylinder of radius R above it, tessellated with 120 segments
around and rings of equal height: 9 600 triangles. The spheres (r = 2 mm, one type) start on a
simple cubic lattice filling the cylinder above the cone, moving down at 0.5 m/s into it.
Each program runs the same deck `reps` times, interleaved (LIGGGHTS, pyliggghts -threads 1,
LIGGGHTS on 2 MPI ranks, pyliggghts -threads 2), and the table reports the medians (and the
spread) of `Loop time` from each log, as particle-steps per second. The cost of the mesh
contacts per particle-step is the difference to the same deck without the mesh wall (the
spheres then fall freely: same pair work while they are still packed, no wall work), divided
by atoms × steps. pyliggghts's numba cache is warmed by one run before timing.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT / "bench" / "data"
SEGMENTS, CONE_RINGS, CYLINDER_RINGS = 120, 24, 16
ORIFICE, R, H, TOP = 0.02, 0.1, 0.12, 0.40


def hopper_stl(path: pathlib.Path) -> int:
    """Write the hopper; returns its triangle count."""
    rings = []
    for k in range(CONE_RINGS + 1):
        z = H * k / CONE_RINGS
        rings.append((ORIFICE + (R - ORIFICE) * k / CONE_RINGS, z))
    for k in range(1, CYLINDER_RINGS + 1):
        rings.append((R, H + (TOP - H) * k / CYLINDER_RINGS))
    tris = []
    for (r0, z0), (r1, z1) in zip(rings, rings[1:]):
        for s in range(SEGMENTS):
            a0, a1 = 2 * math.pi * s / SEGMENTS, 2 * math.pi * (s + 1) / SEGMENTS
            p00 = (r0 * math.cos(a0), r0 * math.sin(a0), z0)
            p01 = (r0 * math.cos(a1), r0 * math.sin(a1), z0)
            p10 = (r1 * math.cos(a0), r1 * math.sin(a0), z1)
            p11 = (r1 * math.cos(a1), r1 * math.sin(a1), z1)
            tris += [(p00, p01, p11), (p00, p11, p10)]
    with open(path, "w") as f:
        f.write("solid hopper\n")
        for t in tris:
            f.write(" facet normal 0 0 0\n  outer loop\n")
            for v in t:
                f.write("   vertex %.9e %.9e %.9e\n" % v)
            f.write("  endloop\n endfacet\n")
        f.write("endsolid hopper\n")
    return len(tris)


def deck(atoms: int, steps: int, mesh: bool) -> str:
    """A lattice of `atoms` spheres in the hopper (spacing 4.2 mm, filled from the cone up)."""
    spacing = 0.0042
    # the lattice fills the cylinder above the cone up to 0.5 mm from the wall (every outer
    # atom is in the mesh lists), height n · a³ / (π (R − 2.5 mm)²); the atoms start at 0.5 m/s
    # downwards, so the lowest layers hit the cone within the first few hundred steps
    z_lo = H + 0.0025
    z_hi = z_lo + atoms * spacing ** 3 / (math.pi * (R - 0.0025) ** 2) + spacing
    walls = ("fix hopper all mesh/surface file hopper.stl type 1\n"
             "fix walls all wall/gran model hertz tangential history mesh n_meshes 1 meshes hopper\n") if mesh else ""
    return f"""atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.11 0.11 -0.11 0.11 -0.6 0.45 units box
create_box 1 box
neighbor 0.001 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.00001
{walls}region fill cylinder z 0 0 {R - 0.0025} {z_lo} {z_hi} units box
lattice sc {spacing}
create_atoms 1 region fill
set group all diameter 0.004 density 2500
velocity all set 0.0 0.0 -0.5
fix 1 all nve/sphere
fix 2 all gravity 9.81 vector 0.0 0.0 -1.0
thermo_style custom step atoms ke
thermo_modify format float %.17g
thermo {steps}
run {steps}
"""


LOOP = re.compile(r"Loop time of (\S+) on \d+ procs for (\d+) steps with (\d+) atoms")


def loop_time(log: pathlib.Path) -> tuple[float, int]:
    m = LOOP.findall(log.read_text())[-1]
    return float(m[0]), int(m[2])


def run(program: str, workers: int, work: pathlib.Path) -> tuple[float, int]:
    if program == "liggghts":
        cmd = ["liggghts", "-in", "in.hopper"] if workers == 1 else \
            ["mpirun", "--allow-run-as-root", "-np", str(workers), "liggghts", "-in", "in.hopper"]
    else:
        cmd = [sys.executable, "-m", "pyliggghts", "-in", "in.hopper", "-threads", str(workers)]
    subprocess.run(cmd, cwd=work, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    return loop_time(work / "log.liggghts")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--atoms", type=int, nargs="*", default=[10000, 100000])
    ap.add_argument("--steps", type=int, nargs="*", default=[1000, 200], help="steps for each --atoms value")
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args(argv)
    DATA.mkdir(parents=True, exist_ok=True)
    ntri = hopper_stl(DATA / "hopper.stl")
    steps_of = dict(zip(args.atoms, args.steps + args.steps[-1:] * len(args.atoms)))
    print(f"hopper: {ntri} triangles; medians of {args.reps} interleaved runs\n")
    print("| atoms | steps | mesh | program | workers | Mparticle-steps/s (median) | spread | loop time s |")
    print("|---|---|---|---|---|---|---|---|")
    for atoms in args.atoms:
        steps = steps_of[atoms]
        for mesh in (True, False):
            with tempfile.TemporaryDirectory() as tmp:
                work = pathlib.Path(tmp)
                shutil.copy(DATA / "hopper.stl", work)
                (work / "in.hopper").write_text(deck(atoms, steps, mesh))
                run("pyliggghts", 1, work)  # warm the numba cache
                order = [("liggghts", 1), ("pyliggghts", 1), ("liggghts", 2), ("pyliggghts", 2)]
                times: dict = {key: [] for key in order}
                n = 0
                for _ in range(args.reps):
                    for key in order:
                        t, n = run(*key, work)
                        times[key].append(t)
                for (program, workers), ts in times.items():
                    rates = [n * steps / t / 1e6 for t in ts]
                    print(f"| {n} | {steps} | {'yes' if mesh else 'no'} | {program} | {workers} | "
                          f"{statistics.median(rates):.3f} | {min(rates):.3f}–{max(rates):.3f} | "
                          f"{statistics.median(ts):.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
