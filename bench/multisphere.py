"""Clump throughput: 10⁴ clumps of 4 spheres (insert/pack, overlap check) settling under gravity
on a zplane floor, pyliggghts against LIGGGHTS 3.8, time per particle-step (= member sphere
and step) from each program's `Loop time`; also whether the thermo tables agree.

    PYTHONPATH=src python bench/multisphere.py [--clumps N] [--steps S]

Not a test; needs `liggghts` on PATH. Prints one markdown table.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

DECK = """atom_style sphere
atom_modify map array sort 0 0
boundary m m m
newton off
communicate single vel yes
units si
region reg block -0.25 0.25 -0.25 0.25 0. 0.6 units box
create_box 1 reg
neighbor 0.001 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 0.00001
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran model hertz tangential history primitive type 1 zplane 0.0
fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2500 nspheres 4 ntry 100000 &
    spheres 0. 0. 0. 0.004 0.005 0. 0. 0.0035 0.0015 0.0045 0. 0.003 0.002 0.0015 0.004 0.003 type 1
fix pdd1 all particledistribution/discrete 15485867 1 pts1 1.0
region bc block -0.24 0.24 -0.24 0.24 0.01 0.59 units box
fix ins all insert/pack seed 32452843 distributiontemplate pdd1 vel constant 0. 0. -0.5 &
    insert_every once overlapcheck yes region bc particles_in_region {clumps}
fix integr all multisphere
thermo_style custom step atoms ke
thermo {thermo}
thermo_modify lost ignore norm no format float %.17g
run 1
run {steps}
"""


def loop_times(log: str) -> list[float]:
    return [float(m.group(1)) for m in re.finditer(r"^Loop time of (\S+) on", log, re.M)]


def thermo_rows(log: str) -> list[str]:
    return [line for line in log.splitlines() if re.match(r"^\s+\d+\s+\d+\s+\S+\s*$", line)]


SRC = pathlib.Path(__file__).resolve().parents[1] / "src"


def run(cmd: list[str], folder: pathlib.Path) -> str:
    env = {**os.environ, "PYTHONPATH": str(SRC)}  # this tree's pyliggghts, whatever the cwd
    subprocess.run(cmd, cwd=folder, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, env=env)
    return (folder / "log.liggghts").read_text()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clumps", type=int, default=10_000)
    ap.add_argument("--steps", type=int, default=1000)
    args = ap.parse_args()
    if shutil.which("liggghts") is None:
        print("needs liggghts on PATH", file=sys.stderr)
        return 2
    deck = DECK.format(clumps=args.clumps, steps=args.steps, thermo=max(1, args.steps // 5))
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, cmd in (("LIGGGHTS 3.8", ["liggghts", "-in", "in.bench"]),
                          ("pyliggghts", [sys.executable, "-m", "pyliggghts", "in.bench"])):
            folder = pathlib.Path(tmp) / name.split()[0]
            folder.mkdir()
            (folder / "in.bench").write_text(deck)
            log = run(cmd, folder)
            n = int(thermo_rows(log)[-1].split()[1])
            rows[name] = (loop_times(log)[-1], n, thermo_rows(log))
    same = rows["LIGGGHTS 3.8"][2] == rows["pyliggghts"][2]
    print(f"{args.clumps} clumps of 4 spheres, {args.steps} steps (after the insertion step)\n")
    print("| program | atoms | loop time (s) | µs per particle-step |")
    print("|---|---|---|---|")
    for name, (t, n, _) in rows.items():
        print(f"| {name} | {n} | {t:.3f} | {1e6 * t / (n * args.steps):.3f} |")
    print(f"\nthermo tables identical: {same}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
