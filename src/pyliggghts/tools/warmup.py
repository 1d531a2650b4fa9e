"""`pyliggghts warmup`: compile the kernels most decks use into numba's on-disk cache.

    pyliggghts warmup [NAME ...] [--list]

A deck's first run compiles its kernels (tens of seconds per contact-model combination) and
numba keeps them on disk, so later runs only load them. This runs a few tiny built-in decks
(a few dozen spheres, 20 steps, in a scratch folder) that use the common kernels: the Hertz
and Hooke contacts with tangential history between spheres and against plane walls, an
insertion, gravity, nve/sphere, thermo `ke` and a dump; `mesh` adds a triangle-mesh wall.
A kernel identity is its contact-model combination and options, not the deck's numbers, so
any deck with the same models then starts without compiling.
"""

from __future__ import annotations

import argparse
import io
import tempfile
import time

_HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.05 0.05 -0.05 0.05 0 0.1 units box
create_box 1 reg
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model {model} tangential history
pair_coeff * *
timestep 0.00001
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran model {model} tangential history primitive type 1 zplane 0.0
fix side all wall/gran model {model} tangential history primitive type 1 xplane -0.05
"""
_INSERT_AND_RUN = """fix pts all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.004
fix pdd all particledistribution/discrete 32452843 1 pts 1.0
region ins block -0.04 0.04 -0.04 0.04 0.01 0.09 units box
fix ins all insert/pack seed 32452867 distributiontemplate pdd insert_every once overlapcheck yes &
    particles_in_region 30 region ins
fix integr all nve/sphere
thermo_style custom step atoms ke
thermo 10
dump d all custom 10 dump.warmup id type x y z vx vy vz radius
run 20
"""
_MESH = """fix plate all mesh/surface file plate.stl type 1
fix mesh all wall/gran model hertz tangential history mesh n_meshes 1 meshes plate
"""
# a square plate 5 mm above the floor, two facets
_PLATE_STL = """solid plate
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0.005
vertex 0.05 -0.05 0.005
vertex 0.05 0.05 0.005
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0.005
vertex 0.05 0.05 0.005
vertex -0.05 0.05 0.005
endloop
endfacet
endsolid plate
"""

# name -> (what it compiles, deck text)
DECKS = {
    "hertz": ("hertz + tangential history: pair, plane walls, insertion, nve/sphere, thermo ke",
              _HEAD.format(model="hertz") + _INSERT_AND_RUN),
    "hooke": ("hooke + tangential history: pair, plane walls",
              _HEAD.format(model="hooke") + "fix m5 all property/global characteristicVelocity scalar 2.\n"
              + _INSERT_AND_RUN),
    "mesh": ("hertz + tangential history against a triangle mesh (fix mesh/surface, wall/gran mesh)",
             _HEAD.format(model="hertz") + _MESH + _INSERT_AND_RUN),
}


def warm_deck(name: str) -> tuple[float, float]:
    """Run the built-in deck `name` in a scratch folder: (wall seconds, seconds compiling)."""
    from pyliggghts.engine.compile_watch import CompileWatch
    from pyliggghts.interp.interpreter import run_text

    with tempfile.TemporaryDirectory(prefix="pyliggghts-warmup-") as folder:
        with open(f"{folder}/plate.stl", "w") as f:
            f.write(_PLATE_STL)
        t0 = time.perf_counter()
        with CompileWatch() as watch:
            run_text(DECKS[name][1], cwd=folder, name=f"<warmup {name}>", screen=io.StringIO(), log_file=None)
        return time.perf_counter() - t0, watch.seconds


def warmup_main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="pyliggghts warmup",
        description="Compile the common kernels into numba's cache (a deck's first run does it otherwise).")
    parser.add_argument("names", nargs="*", metavar="NAME", help=f"decks to run (default all: {', '.join(DECKS)})")
    parser.add_argument("--list", action="store_true", help="list the built-in decks and exit")
    args = parser.parse_args(argv)
    if args.list:
        for name, (what, _) in DECKS.items():
            print(f"{name:6s} {what}")
        return 0
    unknown = [n for n in args.names if n not in DECKS]
    if unknown:
        parser.error(f"unknown deck {unknown[0]!r} (one of {', '.join(DECKS)})")
    for name in args.names or list(DECKS):
        print(f"warmup {name}: {DECKS[name][0]} ...", flush=True)
        wall, compiling = warm_deck(name)
        if compiling > 0.0:
            print(f"warmup {name}: compiled in {compiling:.1f} s ({wall:.1f} s in all)", flush=True)
        else:
            print(f"warmup {name}: already cached ({wall:.1f} s)", flush=True)
    return 0
